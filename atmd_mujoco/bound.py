"""The clairvoyant bound: the smallest peak roof displacement that any force history within the limit could reach
if the whole earthquake were known in advance. A linear program over the exact discretised analytic model, solved
with HiGHS (scipy.optimize.linprog).

Formulation. The response is the free response (the record, zero force, simulated exactly at the physics step)
plus the force-induced response. The force is held over a grid of GRID_S (default 20 ms); the force-induced
state obeys, exactly at that grid,  y_{j+1} = Phi y_j + Gamma u_j,  written in the real modal basis of A (2x2
blocks, so the equality constraints are sparse):  w = T^-1 y.  Then

    minimise  t   subject to  |roof_free(t_j) + c' T w_j| <= t,  |u_j| <= u_max   (and |stroke| <= s_max if asked)

at every grid point t_j up to the run's end. The peak is taken on the grid, so the replayed force history peaks a
little above t between grid points, and a causal controller with a 1 ms force could in principle do slightly better
than any 20 ms-held one: the test allows for both (see tests/test_bound.py for the tolerance).
With every mode kept and HiGHS's interior point method it takes 2 to 12 s per record here (20 ms grid; a 10 ms
grid changes the optimum by under 0.1% and costs 2 to 4 times more). Results are cached per record, plant, building, stepping and grid in $ATMD_CACHE_DIR (default logs/cache/bound).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.optimize import linprog

from . import UserError
from .io import atomic_savez
from .records import Record
from .spec import BuildingSpec, Plant
from .statespace import simulate, state_space
from .structure import structural_matrices

GRID_S = 0.02


@dataclass
class BoundResult:
    force: np.ndarray        # (J,) force on the grid, held over each interval
    grid_s: float
    peak_roof_m: float       # the LP optimum: peak roof displacement on the grid
    solve_s: float
    cached: bool


def real_modal_basis(A: np.ndarray) -> np.ndarray:
    """T with T^-1 A T block diagonal: one 2x2 block [[s, w], [-w, s]] per complex pair, 1x1 for real ones."""
    lam, V = np.linalg.eig(A)
    cols, used = [], np.zeros(len(lam), bool)
    for i in np.argsort(-np.abs(lam.imag)):
        if used[i]:
            continue
        used[i] = True
        if abs(lam[i].imag) > 1e-12 * max(1.0, abs(lam[i])):
            j = int(np.argmin(np.abs(lam - lam[i].conj()) + used * 1e300))
            used[j] = True
            cols += [V[:, i].real, V[:, i].imag]
        else:
            cols.append(V[:, i].real)
    return np.column_stack(cols)


def clairvoyant_bound(spec: BuildingSpec, plant: Plant, record: Record, h: float, n_steps: int,
                      grid_s: float = GRID_S, stroke_limit: bool = False, cache_dir: Path | None = None) -> BoundResult:
    m = int(round(grid_s / h))
    if m < 1 or abs(m * h - grid_s) > 1e-9:
        raise UserError(f"the bound's grid {grid_s} s must be a whole number of physics steps ({h} s)")
    key = _cache_key(spec, plant, record, h, n_steps, grid_s, stroke_limit)
    cache_dir = Path(cache_dir or os.environ.get("ATMD_CACHE_DIR", "logs/cache")) / "bound"
    path = cache_dir / f"{key}.npz"
    if path.is_file():
        with np.load(path) as f:
            return BoundResult(f["force"], grid_s, float(f["peak"]), float(f["solve_s"]), True)

    t0 = time.perf_counter()
    mats = structural_matrices(spec, plant, with_tmd=True)
    ss = state_space(mats)
    n = mats.n_dof
    nf = spec.n_floors
    ag = record.ground_acceleration(h, n_steps)
    free = simulate(ss, h, ag)
    J = n_steps // m  # force intervals; the grid points are t_j = j m h, j = 1..J
    roof_free = free.x[m::m, nf - 1][:J]
    stroke_free = (free.x[m::m, nf] - free.x[m::m, nf - 1])[:J]

    T = real_modal_basis(ss.A)  # all modes: no truncation error
    T = T / np.abs(T).max(axis=0) * np.abs(roof_free).max()  # modal coordinates of the size of the response
    Tinv = np.linalg.inv(T)
    E = scipy.linalg.expm(np.block([[ss.A, ss.B[:, None]], [np.zeros((1, 2 * n + 1))]]) * (m * h))
    Phi_w = Tinv @ E[:2 * n, :2 * n] @ T
    Phi_w[np.abs(Phi_w) < 1e-14 * np.abs(Phi_w).max()] = 0.0  # block diagonal up to round-off
    G_w = Tinv @ E[:2 * n, 2 * n]
    c_roof = np.zeros(2 * n)
    c_roof[nf - 1] = 1.0
    c_stroke = np.zeros(2 * n)
    c_stroke[nf], c_stroke[nf - 1] = 1.0, -1.0
    r_w, s_w = c_roof @ T, c_stroke @ T

    nz = T.shape[1]
    nw, nu = J * nz, J
    nvar = nw + nu + 1  # [w_1..w_J, u_0..u_{J-1}, t]
    # equalities: w_{j+1} - Phi w_j - G u_j = 0, w_0 = 0
    I = sp.identity(nz, format="csr")
    eq_w = sp.kron(sp.identity(J), I) - sp.kron(sp.eye(J, k=-1), sp.csr_matrix(Phi_w))
    eq_u = sp.kron(sp.identity(J), sp.csr_matrix(-G_w[:, None]))
    A_eq = sp.hstack([eq_w, eq_u, sp.csr_matrix((nw, 1))], format="csr")
    b_eq = np.zeros(nw)
    # inequalities: +-(roof_free_j + r w_j) <= t
    R = sp.kron(sp.identity(J), sp.csr_matrix(r_w[None, :]))
    ones = sp.csr_matrix(np.ones((J, 1)))
    blocks = [sp.hstack([R, sp.csr_matrix((J, nu)), -ones]), sp.hstack([-R, sp.csr_matrix((J, nu)), -ones])]
    rhs = [-roof_free, roof_free]
    if stroke_limit:
        S = sp.kron(sp.identity(J), sp.csr_matrix(s_w[None, :]))
        zeros = sp.csr_matrix((J, nu + 1))
        blocks += [sp.hstack([S, zeros]), sp.hstack([-S, zeros])]
        rhs += [spec.stroke_limit_m - stroke_free, spec.stroke_limit_m + stroke_free]
    A_ub = sp.vstack(blocks, format="csr")
    b_ub = np.concatenate(rhs)
    c = np.zeros(nvar)
    c[-1] = 1.0
    u_max = spec.force_limit_N
    bounds = np.array([(-np.inf, np.inf)] * nw + [(-u_max, u_max)] * nu + [(0, np.inf)])
    # scale the force variables to O(1) for the solver: u = u_max v
    col_scale = np.ones(nvar)
    col_scale[nw:nw + nu] = u_max
    A_eq = A_eq @ sp.diags(col_scale)
    A_ub = A_ub @ sp.diags(col_scale)
    bounds[nw:nw + nu] = [(-1.0, 1.0)] * nu
    res = None
    for method in ("highs-ipm", "highs-ds", "highs"):  # IPM (with crossover) is 10x faster here
        res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method=method)
        if res.status == 0:
            break
    if res.status != 0:
        raise UserError(f"the bound's linear program failed on {record.name} ({res.message})"
                        + ("; the stroke limit may be infeasible" if stroke_limit else ""))
    force = res.x[nw:nw + nu] * u_max
    solve_s = time.perf_counter() - t0
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_savez(path, {"force": force, "peak": np.array(res.x[-1]), "solve_s": np.array(solve_s)})
    return BoundResult(force, grid_s, float(res.x[-1]), solve_s, False)


def _cache_key(spec, plant, record, h, n_steps, grid_s, stroke_limit) -> str:
    blob = json.dumps({"spec": spec.to_dict(), "plant": plant.params(), "record": record.sha256,
                       "accel": hashlib.sha256(record.accel.tobytes()).hexdigest(), "dt": record.dt, "h": h,
                       "n": n_steps, "grid": grid_s, "stroke": stroke_limit, "v": 1}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


class Replay:
    """Plays a precomputed force history (held over grid intervals) through the control callback."""
    name = "bound"
    sensors: tuple[str, ...] = ()

    def __init__(self, force: np.ndarray, grid_s: float):
        self.force, self.grid_s = force, grid_s

    def reset(self, context) -> None:
        self.per = int(round(self.grid_s / context.control_dt))
        if self.per < 1 or abs(self.per * context.control_dt - self.grid_s) > 1e-9:
            raise UserError(f"the bound's grid {self.grid_s} s must be a whole number of control periods")
        self.k = 0

    def update(self, y) -> float:
        j = self.k // self.per
        self.k += 1
        return float(self.force[j]) if j < len(self.force) else 0.0
