"""The native closed loop of a linear controller on the device as built (`run_linear`), compiled by cc.py.

A controller that declares its law linear (`linear_law()`, controllers/linear.py) is evaluated,
together with the device's force path (clip, stroke guard, actuator lag and rate limit: device.py), by a C control
callback (mjcb_control), and the physics steps are taken by a C loop calling `mj_step`: no Python per step. The
timing is the Python loop's (sim.py's module docstring): the flag raised at the step that opens a control period,
the update at that step's first callback from the sensors then in `sensordata`, the force held, the readings copied
after every step, the physical bound checked every tenth step. The guard and the actuator are the same arithmetic
in the same order as device.py (compiled without contraction into fused multiply-adds), so they agree to the last
bit on the same inputs; the linear law's sums run in another order than numpy's, so a run differs from the Python
path by rounding only (tests/test_native.py holds it to 1e-12 of each history's peak).
"""
from __future__ import annotations

import ctypes
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from .cc import build_library

LOOP_SOURCE = r"""
#include <math.h>
#include <string.h>
#include <mujoco/mujoco.h>

/* a linear law on the device as built; field order mirrors native.py's _Law */
typedef struct {
  int nx, ny, nsig, actuator, guard, max_updates;
  const int* obs;               /* sensordata addresses: the law's ny readings, then the guard's stroke, rate, acc */
  const double *A, *B, *C, *D, *E, *Sx, *Sy;
  double *x, *xn, *y;           /* work: state, next state, readings */
  double *corr, *sig;           /* per update: the guard's correction, the law's signals (nsig each) */
  double u_clip, u_max, alpha, rate_step;
  double gm, gk, gc, w2, F, L, decel, h_zone, lag, per_rate, jerk;
  int pending, n_updates, fallback_at, active_updates;
  double u_a, correction;
} atmd_law;

static atmd_law* LAW = 0;

void atmd_linear_bind(atmd_law* law) { LAW = law; }

/* device.py StrokeGuard.ceiling (with predict and headroom), the same operations in the same order */
static double ceiling(const atmd_law* g, double s, double v, double u_a, double a_roof) {
  double F = g->F, L = g->L;
  double a0 = (u_a - g->gk * s - g->gc * v) / g->gm - a_roof;
  double tau = g->lag, T = (u_a + F) * g->per_rate, j = g->jerk;
  double s1 = s + v * tau + 0.5 * a0 * tau * tau;
  double v1 = v + a0 * tau;
  double s_p = s1 + v1 * T + 0.5 * a0 * T * T - j * T * T * T / 6.0;
  double v_p = v1 + a0 * T - 0.5 * j * T * T;
  if (v_p <= 0.0 && s_p <= L && s1 <= L) return F;
  if (s >= L && v >= 0.0) return -F;
  double h = g->decel * (L - s_p) + 0.5 * g->w2 * (L * L - s_p * s_p) - 0.5 * v_p * fabs(v_p);
  double r = h / g->h_zone;
  return r >= 1.0 ? F : (r <= 0.0 ? -F : F * (2.0 * r - 1.0));
}

static double guard_limit(const atmd_law* g, double u, double s, double v, double u_a, double a_roof) {
  double hi = ceiling(g, s, v, u_a, a_roof);
  double lo = -ceiling(g, -s, -v, -u_a, -a_roof);
  if (lo > hi) return v >= 0.0 ? hi : lo;
  return u > hi ? hi : (u < lo ? lo : u);
}

/* mjcb_control: the law and the device once per control period (sim.py _ControlCallback, device.py ForcePath) */
void atmd_linear_control(const mjModel* m, mjData* d) {
  atmd_law* w = LAW;
  if (!w || !w->pending) return;
  w->pending = 0;
  if (w->fallback_at >= 0) return;  /* passive for the rest of the record */
  int nx = w->nx, ny = w->ny, n = w->n_updates;
  for (int i = 0; i < ny + 3 * w->guard; i++) w->y[i] = d->sensordata[w->obs[i]];
  double v = 0.0;
  for (int j = 0; j < ny; j++) v += w->D[j] * w->y[j];
  for (int j = 0; j < nx; j++) v += w->C[j] * w->x[j];
  double u = v > w->u_clip ? w->u_clip : (v < -w->u_clip ? -w->u_clip : v);
  if (n < w->max_updates)
    for (int s = 0; s < w->nsig; s++) {
      double a = 0.0;
      for (int j = 0; j < ny; j++) a += w->Sy[s * ny + j] * w->y[j];
      for (int j = 0; j < nx; j++) a += w->Sx[s * nx + j] * w->x[j];
      w->sig[(size_t)n * w->nsig + s] = a;
    }
  for (int i = 0; i < nx; i++) {
    double a = w->E[i] * u;
    for (int j = 0; j < nx; j++) a += w->A[i * nx + j] * w->x[j];
    for (int j = 0; j < ny; j++) a += w->B[i * ny + j] * w->y[j];
    w->xn[i] = a;
  }
  double* t = w->x; w->x = w->xn; w->xn = t;
  double out = u;
  if (isfinite(u)) {  /* device.py DeviceForce.shape */
    double u_max = w->u_max;
    u = u > u_max ? u_max : (u < -u_max ? -u_max : u);
    if (w->guard) {
      double u_g = guard_limit(w, u, w->y[ny], w->y[ny + 1], w->u_a, w->y[ny + 2]);
      w->correction = u_g - u;
      if (u_g != u) w->active_updates++;
      u = u_g;
    }
    double du = w->alpha * (u - w->u_a), step = w->rate_step;
    w->u_a += du > step ? step : (du < -step ? -step : du);
    out = w->u_a;
  }
  if (n < w->max_updates) w->corr[n] = w->correction;
  if (!isfinite(out)) {
    w->fallback_at = n;
    out = 0.0;
  }
  d->ctrl[w->actuator] = out > w->u_max ? w->u_max : (out < -w->u_max ? -w->u_max : out);
  w->n_updates = n + 1;
}

/* sim.py's loop: N physics steps under the table drive's slopes, readings after each into sens (N x nsensordata);
   returns the step at which a floor passed the bound (checked every tenth step), or -1 */
int atmd_linear_run(const mjModel* m, mjData* d, void (*step)(const mjModel*, mjData*), int N, int spc,
                    int drive, const double* slope, int roof_q, double bound, double* sens) {
  int ns = m->nsensordata;
  for (int k = 0; k < N; k++) {
    if (k % spc == 0) LAW->pending = 1;
    d->ctrl[drive] = slope[k];
    step(m, d);
    memcpy(sens + (size_t)k * ns, d->sensordata, ns * sizeof(mjtNum));
    if (k % 10 == 0 && !(fabs(d->qpos[roof_q]) <= bound)) {
      LAW->pending = 0;
      return k;
    }
  }
  LAW->pending = 0;
  return -1;
}
"""

_P = ctypes.POINTER(ctypes.c_double)


class _Law(ctypes.Structure):
    _fields_ = ([(k, ctypes.c_int) for k in ("nx", "ny", "nsig", "actuator", "guard", "max_updates")]
                + [("obs", ctypes.POINTER(ctypes.c_int))]
                + [(k, _P) for k in ("A", "B", "C", "D", "E", "Sx", "Sy", "x", "xn", "y", "corr", "sig")]
                + [(k, ctypes.c_double) for k in ("u_clip", "u_max", "alpha", "rate_step", "gm", "gk", "gc", "w2",
                                                   "F", "L", "decel", "h_zone", "lag", "per_rate", "jerk")]
                + [(k, ctypes.c_int) for k in ("pending", "n_updates", "fallback_at", "active_updates")]
                + [(k, ctypes.c_double) for k in ("u_a", "correction")])


def _libmujoco_path() -> Path | None:
    """The libmujoco the bindings load (the wheel's, next to the package): its mj_step is the one to call."""
    found = sorted(Path(mujoco.__file__).parent.glob("libmujoco.so*")) or sorted(
        Path(mujoco.__file__).parent.glob("libmujoco*.dylib"))
    return found[0] if found else None


@lru_cache(maxsize=1)
def loop_library():
    """(the compiled loop, mj_step's address) or None without a compiler or the wheel's libmujoco."""
    path = _libmujoco_path()
    # -ffp-contract=off: no fused multiply-adds, so the guard's arithmetic rounds as Python's does
    # PyDLL: the loop holds the GIL, so a Python callback MuJoCo calls inside it (a fallback act_dyn) may run
    lib = (build_library("linear_loop", LOOP_SOURCE, ("-O2", "-ffp-contract=off"), ctypes.PyDLL)
           if path is not None else None)
    if lib is None:
        return None
    lib.atmd_linear_bind.argtypes = [ctypes.c_void_p]
    lib.atmd_linear_bind.restype = None
    lib.atmd_linear_control.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    lib.atmd_linear_control.restype = None
    lib.atmd_linear_run.restype = ctypes.c_int
    lib.atmd_linear_run.argtypes = ([ctypes.c_void_p] * 3 + [ctypes.c_int] * 3 + [_P, ctypes.c_int, ctypes.c_double, _P])
    mj = ctypes.CDLL(str(path))
    return lib, ctypes.cast(mj.mj_step, ctypes.c_void_p).value


@dataclass
class NativeRun:
    """What the native loop leaves for sim.py: the step it stopped at (None: ran through), the updates made, the
    fallback, the guard's corrections and the law's signals per update."""
    stop: int | None
    n_updates: int
    fallback_at: int | None
    active_updates: int
    corrections: np.ndarray
    signals: dict[str, np.ndarray]
    u_a: float
    correction: float


_python_only = False


@contextmanager
def python_loop():
    """Within the block every closed loop runs in Python (the benchmark's 'before', the tests' reference)."""
    global _python_only
    before, _python_only = _python_only, True
    try:
        yield
    finally:
        _python_only = before


def native_law(controller, settings):
    """The linear law of a controller on its device's force path that declares one (after its reset), or None: the
    run then takes the Python loop (no compiler, a paced run, a controller that is not linear, imperfections)."""
    from .device import ForcePath
    if _python_only or settings.realtime or not isinstance(controller, ForcePath):
        return None
    law = controller.linear_law()
    if law is None or loop_library() is None:
        return None
    return law


def run_linear(bm, law, controller, obs_idx: np.ndarray, slope: np.ndarray, N: int, spc: int, roof_q: int,
               bound: float, sens: np.ndarray) -> NativeRun:
    """N steps of the closed loop in C (the module docstring); `controller` is the reset ForcePath whose device
    force (DeviceForce) the C callback runs, `law` its controller's LinearLaw, `obs_idx` the sensor
    addresses (the law's, then the guard's). Fills sens[:N] (or up to the stop)."""
    from .physics import control_callback
    lib, step = loop_library()
    force = controller.force
    g = force.guard
    nx, ny = law.A.shape[0], law.D.shape[0]
    names = list(law.signals)
    updates = -(-N // spc)
    keep = {}

    def arr(name, a, dtype=np.float64):
        keep[name] = np.ascontiguousarray(a, dtype=dtype).ravel()
        if keep[name].size == 0:
            keep[name] = np.zeros(1, dtype=dtype)
        return keep[name].ctypes.data_as(ctypes.POINTER(ctypes.c_int if dtype == np.int32 else ctypes.c_double))

    sig = np.zeros((updates, len(names)))
    corr = np.zeros(updates)
    w = _Law(nx=nx, ny=ny, nsig=len(names), actuator=bm.damper, guard=int(g is not None), max_updates=updates,
             obs=arr("obs", obs_idx, np.int32),
             A=arr("A", law.A), B=arr("B", law.B), C=arr("C", law.C), D=arr("D", law.D), E=arr("E", law.E),
             Sx=arr("Sx", [law.signals[k][0] for k in names]), Sy=arr("Sy", [law.signals[k][1] for k in names]),
             x=arr("x", law.x0), xn=arr("xn", np.zeros(nx)), y=arr("y", np.zeros(len(obs_idx))),
             corr=corr.ctypes.data_as(_P), sig=sig.ctypes.data_as(_P),
             u_clip=law.u_clip, u_max=force.u_max, alpha=force.alpha, rate_step=force.step,
             pending=0, n_updates=0, fallback_at=-1, active_updates=0, u_a=force.u_a, correction=force.correction)
    if g is not None:
        for k, v in (("gm", g.m), ("gk", g.k), ("gc", g.c), ("w2", g.w2), ("F", g.F), ("L", g.L),
                     ("decel", g.decel), ("h_zone", g.h_zone), ("lag", g.lag), ("per_rate", g.per_rate),
                     ("jerk", g.jerk)):
            setattr(w, k, v)
    slope = np.ascontiguousarray(slope, dtype=np.float64)
    assert sens.flags.c_contiguous and sens.dtype == np.float64
    lib.atmd_linear_bind(ctypes.addressof(w))
    try:
        with control_callback(lib.atmd_linear_control):
            stop = lib.atmd_linear_run(bm.mj_model._address, bm.mj_data._address, step, N, spc, bm.drive,
                                       slope.ctypes.data_as(_P), roof_q, bound, sens.ctypes.data_as(_P))
    finally:
        lib.atmd_linear_bind(None)
    n = w.n_updates
    done = n if w.fallback_at < 0 else w.fallback_at + 1  # the updates that logged (the fallback's own included)
    return NativeRun(None if stop < 0 else stop, n, None if w.fallback_at < 0 else w.fallback_at, w.active_updates,
                     corr[:done], {k: sig[:done, i] for i, k in enumerate(names)}, w.u_a, w.correction)
