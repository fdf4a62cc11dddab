"""Yielding stories: the Bouc-Wen story law, integrated by MuJoCo with the rest of the state, and an independent
integration of the same equations for the cross-check.

Story i (drift x = x_i - x_{i-1}, rate v) restores with  alpha k x + (1 - alpha) k x_y z,  where

    dz/dt = (A v - beta |v| |z|^(n-1) z - gamma v |z|^n) / x_y,    A = 1,

z dimensionless (|z| <= (A / (beta + gamma))^(1/n), 1 for beta + gamma = 1): elastic (slope k) while z is small,
yielded (slope alpha k) once |z| saturates, at the yield force ~ k x_y. The Rayleigh damping stays on the initial
stiffness (the story's dashpot is unchanged). A perturbed plant's dK scales k and keeps x_y, so the yield force
scales with it.

In MuJoCo (mjcf.py): the story's tendon carries alpha k; one actuator per story on the same tendon, of user
dynamics, its activation z, its force gain -(1 - alpha) k x_y, its dynprm [x_y, beta, gamma, n, A]. MuJoCo's RK4
integrates z with the positions and velocities (its act_dot comes from `mjcb_act_dyn`). That callback is compiled C
(below, built once with the system's C compiler against the mujoco wheel's headers, and loaded by ctypes: MuJoCo
calls it natively, 4 x per RK4 step per story); without a compiler the same law runs as a Python callback (correct,
about 30 x slower) and the run says so.

The cross-check integrates the same equations with the same force history and ground motion by a separate C routine:
classical RK4 at half the physics step on [x, v, z] (`reference_response`).
"""
from __future__ import annotations

import ctypes
from functools import lru_cache

import mujoco
import numpy as np

A_BW = 1.0  # the Bouc-Wen A: with beta + gamma = 1, |z| saturates at 1 (the yield force (1 - alpha) k x_y + alpha k x)


def bouc_wen_rate(z, v, x_y, beta, gamma, n, A: float = A_BW):
    """dz/dt of the module docstring (numpy, elementwise)."""
    az = np.abs(z)
    return (A * v - beta * np.abs(v) * az ** (n - 1) * z - gamma * v * az**n) / x_y


def story_restoring_force(x, z, k, alpha, x_y):
    """The story's restoring force alpha k x + (1 - alpha) k x_y z (N)."""
    return alpha * k * x + (1.0 - alpha) * k * x_y * z


C_SOURCE = r"""
#include <math.h>
#include <string.h>
#include <mujoco/mujoco.h>

/* MuJoCo's act_dyn callback: the Bouc-Wen rate of a story's hysteretic variable (dynprm x_y, beta, gamma, n, A) */
mjtNum atmd_bouc_wen_act_dyn(const mjModel* m, const mjData* d, int id) {
  const mjtNum* p = m->actuator_dynprm + id * mjNDYN;
  mjtNum z = d->act[m->actuator_actadr[id]], v = d->actuator_velocity[id], az = fabs(z);
  return (p[4] * v - p[1] * fabs(v) * pow(az, p[3] - 1) * z - p[2] * v * pow(az, p[3])) / p[0];
}

static void rate(int n, int ns, const double* y, double ag, double u, const double* Minv, const double* C,
                 const double* K, const double* S, const double* gz, const double* prm, const double* D,
                 double* f, double* F) {
  const double *x = y, *v = y + n, *z = y + 2 * n;
  for (int i = 0; i < n; i++) {
    double s = D[i] * u;
    for (int j = 0; j < n; j++) s -= C[i * n + j] * v[j] + K[i * n + j] * x[j];
    F[i] = s;
  }
  for (int r = 0; r < ns; r++) {
    double sv = 0.0;
    for (int j = 0; j < n; j++) sv += S[r * n + j] * v[j];
    const double* p = prm + 5 * r;
    double zr = z[r], az = fabs(zr);
    f[2 * n + r] = (p[4] * sv - p[1] * fabs(sv) * pow(az, p[3] - 1) * zr - p[2] * sv * pow(az, p[3])) / p[0];
    for (int j = 0; j < n; j++) F[j] -= S[r * n + j] * gz[r] * zr;
  }
  for (int i = 0; i < n; i++) {
    double a = 0.0;
    for (int j = 0; j < n; j++) a += Minv[i * n + j] * F[j];
    f[i] = v[i];
    f[n + i] = a - ag;
  }
}

/* the reference: RK4 at h / sub on y = [x, v, z]; force u held over each step, ground acceleration linear */
void atmd_bouc_wen_reference(int n, int ns, int N, double h, int sub, const double* Minv, const double* C,
                             const double* K, const double* S, const double* gz, const double* prm,
                             const double* D, const double* ag, const double* u, double* x_out) {
  int m = 2 * n + ns;
  double y[m], k1[m], k2[m], k3[m], k4[m], t[m], F[n];
  memset(y, 0, sizeof y);
  memcpy(x_out, y, n * sizeof(double));
  double hs = h / sub;
  for (int k = 0; k < N; k++) {
    double a0 = ag[k], slope = (ag[k + 1] - ag[k]) / h;
    for (int s = 0; s < sub; s++) {
      double t0 = s * hs;
      rate(n, ns, y, a0 + slope * t0, u[k], Minv, C, K, S, gz, prm, D, k1, F);
      for (int i = 0; i < m; i++) t[i] = y[i] + 0.5 * hs * k1[i];
      rate(n, ns, t, a0 + slope * (t0 + 0.5 * hs), u[k], Minv, C, K, S, gz, prm, D, k2, F);
      for (int i = 0; i < m; i++) t[i] = y[i] + 0.5 * hs * k2[i];
      rate(n, ns, t, a0 + slope * (t0 + 0.5 * hs), u[k], Minv, C, K, S, gz, prm, D, k3, F);
      for (int i = 0; i < m; i++) t[i] = y[i] + hs * k3[i];
      rate(n, ns, t, a0 + slope * (t0 + hs), u[k], Minv, C, K, S, gz, prm, D, k4, F);
      for (int i = 0; i < m; i++) y[i] += hs / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    memcpy(x_out + (size_t)(k + 1) * n, y, n * sizeof(double));
  }
}
"""


@lru_cache(maxsize=1)
def native_library():
    """The compiled C routines (ctypes.CDLL), built once per mujoco version (cc.build_library), or None without
    a C compiler."""
    from .cc import build_library
    lib = build_library("bouc_wen", C_SOURCE)
    if lib is None:
        return None
    lib.atmd_bouc_wen_act_dyn.restype = ctypes.c_double
    lib.atmd_bouc_wen_act_dyn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
    ptr = ctypes.POINTER(ctypes.c_double)
    lib.atmd_bouc_wen_reference.restype = None
    lib.atmd_bouc_wen_reference.argtypes = [ctypes.c_int] * 3 + [ctypes.c_double, ctypes.c_int] + [ptr] * 10
    return lib


def _python_act_dyn(m, d, i):
    """The same law as a Python callback (the fallback without a C compiler)."""
    p = m.actuator_dynprm[i]
    z, v = d.act[m.actuator_actadr[i]], d.actuator_velocity[i]
    return float(bouc_wen_rate(z, v, p[0], p[1], p[2], p[3], p[4]))


def install_act_dyn() -> str:
    """Set MuJoCo's (process-global) act_dyn callback to the Bouc-Wen law; only actuators of user dynamics (the
    yielding stories) call it. Returns "native" or "python"."""
    lib = native_library()
    if lib is not None:
        mujoco.set_mjcb_act_dyn(lib.atmd_bouc_wen_act_dyn)
        return "native"
    mujoco.set_mjcb_act_dyn(_python_act_dyn)
    return "python"


def _c(a: np.ndarray):
    a = np.ascontiguousarray(a, dtype=np.float64)
    return a, a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def reference_response(mats, stories, ag: np.ndarray, force: np.ndarray, h: float, sub: int = 2) -> np.ndarray:
    """Floor (and damper) displacements at t_k from RK4 at h / sub on the Bouc-Wen system with M, C, K_alpha, D
    of `mats` (K_alpha: the stories' elastic parts), `stories` = (S, g, prm): the drift rows (ns, n), the gains
    (1 - alpha) k x_y and the rows [x_y, beta, gamma, n, A]; force held over each step. Needs the C library."""
    lib = native_library()
    if lib is None:
        raise RuntimeError("the Bouc-Wen reference needs a C compiler (cc) to build its routine")
    S, g, prm = stories
    n, ns, N = mats.M.shape[0], S.shape[0], len(ag) - 1
    keep = [_c(a) for a in (np.linalg.inv(mats.M), mats.C, mats.K, S, g, prm, mats.D, ag, force[:N])]
    out = np.zeros((N + 1, n))
    lib.atmd_bouc_wen_reference(n, ns, N, h, sub, *(p for _, p in keep),
                                out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
    return out


def bouc_wen_system(spec, plant=None, with_tmd: bool = True):
    """The plant's matrices with each yielding story's spring at alpha k (M, C, K_alpha, D) and its stories as
    (S, g, prm) for `reference_response`: drift rows, gains (1 - alpha) k x_y, rows [x_y, beta, gamma, n, A]."""
    from dataclasses import replace
    from .structure import plant_properties, story_stiffness_matrix, structural_matrices
    hyst = spec.hysteresis
    mats = structural_matrices(spec, plant, with_tmd)
    k = plant_properties(spec, plant).story_stiffness_N_per_m
    n, nd = spec.n_floors, mats.M.shape[0]
    K_alpha = mats.K.copy()
    K_alpha[:n, :n] -= story_stiffness_matrix((1.0 - hyst.post_yield_ratio) * k)
    S = np.zeros((n, nd))
    for i in range(n):
        S[i, i] = 1.0
        if i > 0:
            S[i, i - 1] = -1.0
    x_y = np.asarray(hyst.yield_drift_m)
    g = (1.0 - hyst.post_yield_ratio) * k * x_y
    prm = np.column_stack([x_y, np.full(n, hyst.beta), np.full(n, hyst.gamma), np.full(n, hyst.n), np.full(n, A_BW)])
    return replace(mats, K=K_alpha), (S, g, prm)

