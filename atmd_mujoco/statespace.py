"""The analytic state-space model and its exact simulation. Pure numpy/scipy.

    z = [x; x'],   z' = A z + B u + H xg'',   A = [[0, I], [-M^-1 K, -M^-1 C]],  B = [0; M^-1 D],  H = [0; -L]

`simulate` is exact (to round-off) for a force held constant over each step (zero-order hold, as MuJoCo applies
a control) and a ground acceleration linear between steps (first-order hold, as the record is interpolated): it
discretises the system augmented with the inputs' own dynamics through one matrix exponential.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

from .structure import StructuralMatrices


@dataclass(frozen=True)
class StateSpace:
    A: np.ndarray
    B: np.ndarray
    H: np.ndarray
    n_dof: int


def state_space(mats: StructuralMatrices) -> StateSpace:
    n = mats.n_dof
    Minv = np.linalg.inv(mats.M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ mats.K
    A[n:, n:] = -Minv @ mats.C
    B = np.concatenate([np.zeros(n), Minv @ mats.D])
    H = np.concatenate([np.zeros(n), -mats.L])
    return StateSpace(A, B, H, n)


@dataclass(frozen=True)
class Discretised:
    """z_{k+1} = Phi z_k + Gu u_k + Ga a_k + Gr (a_{k+1} - a_k) / h, exact for ZOH u and FOH a."""
    Phi: np.ndarray
    Gu: np.ndarray
    Ga: np.ndarray
    Gr: np.ndarray
    h: float


def discretise(ss: StateSpace, h: float) -> Discretised:
    nz = 2 * ss.n_dof
    # augmented state [z, u, a, r]: u' = 0, a' = r, r' = 0
    F = np.zeros((nz + 3, nz + 3))
    F[:nz, :nz] = ss.A
    F[:nz, nz] = ss.B
    F[:nz, nz + 1] = ss.H
    F[nz + 1, nz + 2] = 1.0
    E = scipy.linalg.expm(F * h)
    return Discretised(E[:nz, :nz], E[:nz, nz], E[:nz, nz + 1], E[:nz, nz + 2], h)


@dataclass(frozen=True)
class LinearResponse:
    """Histories at t_k = k h, k = 0..N (relative to the ground, DOF order of the matrices)."""
    t: np.ndarray
    x: np.ndarray       # (N+1, n) displacements
    v: np.ndarray       # (N+1, n) velocities
    a_rel: np.ndarray   # (N+1, n) accelerations relative to the ground
    a_abs: np.ndarray   # (N+1, n) absolute accelerations


def simulate(ss: StateSpace, h: float, ag: np.ndarray, u: np.ndarray | None = None,
             z0: np.ndarray | None = None) -> LinearResponse:
    """Exact response to the ground acceleration samples ag[k] at t_k (linear in between) and forces u[k]
    held over [t_k, t_k+1). ag has N+1 samples, u has N (or N+1: the last is only used for the end accelerations).

    The recursion runs in the eigenbasis of Phi, one first-order filter per mode (scipy.signal.lfilter), so a
    minute of 1 ms steps costs milliseconds rather than a Python loop.
    """
    ag = np.asarray(ag, dtype=float)
    N = len(ag) - 1
    u_full = np.zeros(N + 1) if u is None else np.asarray(u, dtype=float)
    if len(u_full) == N:
        u_full = np.append(u_full, u_full[-1] if N else 0.0)
    if len(u_full) != N + 1:
        raise ValueError(f"u has {len(u_full)} samples, expected {N} or {N + 1}")
    d = _discretised_cached(ss, h)
    slope = np.diff(ag) / h
    forcing = (np.outer(u_full[:N], d.Gu) + np.outer(ag[:N], d.Ga) + np.outer(slope, d.Gr))  # (N, nz)
    z0 = np.zeros(2 * ss.n_dof) if z0 is None else np.asarray(z0, dtype=float)
    lam, V = np.linalg.eig(d.Phi)
    g = np.linalg.solve(V, forcing.T)  # (nz, N) modal forcing
    q0 = np.linalg.solve(V, z0)
    q = np.empty((len(lam), N + 1), dtype=complex)
    q[:, 0] = q0
    for i, li in enumerate(lam):
        q[i, 1:], _ = scipy.signal.lfilter([1.0], [1.0, -li], g[i], zi=[li * q0[i]])
    z = (V @ q).real.T  # (N+1, nz)
    n = ss.n_dof
    zdot = z @ ss.A.T + np.outer(u_full, ss.B) + np.outer(ag, ss.H)
    a_rel = zdot[:, n:]
    return LinearResponse(np.arange(N + 1) * h, z[:, :n], z[:, n:], a_rel, a_rel + ag[:, None])


_cache: dict = {}


def _discretised_cached(ss: StateSpace, h: float) -> Discretised:
    key = (ss.A.tobytes(), ss.B.tobytes(), float(h))
    if key not in _cache:
        if len(_cache) > 64:
            _cache.clear()
        _cache[key] = discretise(ss, h)
    return _cache[key]
