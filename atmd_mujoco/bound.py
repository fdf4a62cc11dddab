"""The clairvoyant bounds: the smallest peak roof displacement that any force history the device can apply could
reach if the whole earthquake were known in advance, as a certified number.

- `bound`, the device as built: the applied force is held over each control period, within +-u_max, within the
  actuator's rate limit and first-order lag (the force sequences a_k the actuator can produce from any command
  within +-u_max are exactly  |a_k - a_{k-1}| <= r dt,  a_k <= (1 - alpha) a_{k-1} + alpha u_max,
  a_k >= (1 - alpha) a_{k-1} - alpha u_max,  a_{-1} = 0), and the stroke within +-s_max;
- `bound-ideal`: the force limit only.

Step 1, the LP (an achievable design). The response is the free response (the record, zero force, exact at the
physics step) plus the force-induced response, exact at a grid of GRID_S (20 ms) in the real modal basis of A
(w = T^-1 y, 2x2 blocks, so the equality constraints are sparse):

    minimise  t   subject to  |roof_free(t_j) + r' w_j| <= t  at every grid point t_j,  w_{j+1} = Phi w_j + G f

with, for `bound-ideal`, a force f_j held over each grid interval, |f_j| <= u_max; for `bound`, a force linear
between grid nodes f_j (f_0 = 0) and held over each control period inside, w_{j+1} = Phi w_j + G0 f_j + G1 f_{j+1},
with the rate and lag constraints above written for its per-period steps (linear in f: the lag constraint binds
at an interval's ends), and |stroke(t_j)| <= s_max. Its optimum is the peak *on the grid* of a force the device
can really apply: the MuJoCo replay of that force (not passed through the guard or the actuator: it already is
a device force) peaks a little above it between grid points.

Step 2, the certificate (weak duality). Let lambda_j^+-, mu_j^+- >= 0 be the LP's multipliers of the roof and
stroke constraints (sum lambda = 1). For any force sequence a over *control periods* (free at every period, far
finer than the LP's grid) that keeps |stroke(t_j)| <= s_max, and whose peak |roof| over the run is p:

    p >= sum_j (lambda_j^+ - lambda_j^-) roof_j(a) + sum_j (mu_j^+ - mu_j^-) stroke_j(a) - s_max sum_j (mu_j^+ + mu_j^-)
      =  c0 + sum_k g_k a_k  >=  c0 - u_max sum_k |g_k|          (|a_k| <= u_max)

roof_j and stroke_j are affine in a; g_k = d(...)/d a_k comes from one backward (adjoint) pass at the control
period. The last number, `certified_peak_roof_displacement_m`, is below the peak of every force history within the
force limit (and, for `bound`, the stroke limit) at the control period, so no controller on that device can beat
it; it is the number every table shows. The box |a_k| <= u_max relaxes the actuator's rate limit and lag (a valid
lower bound, only looser); the gap to the LP optimum is reported. A controller whose damper hits the end stops
gets the bumper's force on top of the actuator's and is outside the certificate (the acceptance asks for none).
Results are cached per record, plant, building, device, stepping and grid in $ATMD_CACHE_DIR (default
logs/cache/bound).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.optimize import OptimizeResult, linprog

from . import UserError
from .device import IDEAL, Device, StrokeGuard
from .io import atomic_savez
from .records import Record
from .spec import BuildingSpec, Plant
from .statespace import discretise, simulate, state_space
from .structure import structural_matrices

GRID_S = 0.02


@dataclass
class BoundResult:
    force: np.ndarray        # (K,) the LP's force per control period (held over each)
    grid_s: float
    peak_roof_m: float       # the LP optimum: peak roof displacement on the grid
    certified_m: float       # the weak-duality lower bound: no force history on the device does better
    solve_s: float
    cached: bool
    device: str = "ideal device"
    stroke_limited: bool = False  # the LP held |stroke| <= s_max at its grid points

    def summary(self) -> dict:
        return {"grid_s": self.grid_s, "device": self.device, "stroke_limited": self.stroke_limited,
                "lp_peak_roof_displacement_m": self.peak_roof_m,
                "certified_peak_roof_displacement_m": self.certified_m,
                "gap": (self.peak_roof_m - self.certified_m) / self.peak_roof_m if self.peak_roof_m > 0 else 0.0,
                "solve_s": self.solve_s, "cached": self.cached}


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
                      grid_s: float = GRID_S, device: Device = IDEAL, control_dt: float | None = None,
                      cache_dir: Path | None = None) -> BoundResult:
    """The LP and its certificate (module docstring) for this device: stroke limit when the device has end stops or
    a guard, the actuator's rate limit and lag when it has them."""
    dt = h if control_dt is None else control_dt
    n_c, m_c = int(round(dt / h)), int(round(grid_s / dt))
    if n_c < 1 or abs(n_c * h - dt) > 1e-9 or m_c < 1 or abs(m_c * dt - grid_s) > 1e-9:
        raise UserError(f"the bound's grid {grid_s} s must be a whole number of control periods ({dt} s), and the "
                        f"control period a whole number of physics steps ({h} s)")
    stroke_limit = device.end_stops or device.stroke_guard
    lag, rate = device.lag(spec), device.rate_limit(spec)
    shaped = lag > 0 or np.isfinite(rate)
    u_max = spec.force_limit_N
    r_step = rate * dt / u_max if np.isfinite(rate) else np.inf  # the actuator per control period, in u_max
    alpha = 1.0 - np.exp(-dt / lag) if lag > 0 else 1.0
    key = _cache_key(spec, plant, record, h, n_steps, grid_s, dt, stroke_limit, lag, rate)
    cache_dir = Path(cache_dir or os.environ.get("ATMD_CACHE_DIR", "logs/cache")) / "bound"
    path = cache_dir / f"{key}.npz"
    if path.is_file():
        with np.load(path) as f:
            return BoundResult(f["force"], grid_s, float(f["peak"]), float(f["certified"]), float(f["solve_s"]),
                               True, device.label, stroke_limit)

    t0 = time.perf_counter()
    sol = solve_bound(spec, plant, record, h, n_steps, dt, m_c, stroke_limit, r_step, alpha, shaped)
    solve_s = time.perf_counter() - t0
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_savez(path, {"force": sol.force, "peak": np.array(sol.peak_m), "certified": np.array(sol.certified_m),
                        "solve_s": np.array(solve_s)})
    return BoundResult(sol.force, grid_s, sol.peak_m, sol.certified_m, solve_s, False, device.label, stroke_limit)


class Certificate(NamedTuple):
    """Step 2's pieces: for any force sequence a (N per control period, K of them) the multipliers' combination
    of the grid rows, sum_j w_roof_j roof_j(a) + w_stroke_j stroke_j(a) - s_max sum_j mu_j, is affine in a,
    `const + g @ a`, and at most the peak |roof| on the grid of every a that keeps |stroke(t_j)| <= s_max."""
    const: float
    g: np.ndarray
    w_roof: np.ndarray
    w_stroke: np.ndarray

    def lagrangian(self, a: np.ndarray) -> float:
        return self.const + float(self.g @ a)


class BoundSolution(NamedTuple):
    force: np.ndarray        # the LP's force per control period
    peak_m: float            # the LP optimum
    certified_m: float       # const + the least g @ a over the forces the actuator can produce
    certificate: Certificate
    roof_free: np.ndarray    # the free response at the grid points t_j = j m_c control periods
    stroke_free: np.ndarray


def solve_bound(spec: BuildingSpec, plant: Plant, record: Record, h: float, n_steps: int, dt: float, m_c: int,
                stroke_limit: bool, r_step: float, alpha: float, shaped: bool) -> BoundSolution:
    """The LP (step 1) and its certificate (step 2), uncached: clairvoyant_bound's work."""
    mats = structural_matrices(spec, plant, with_tmd=True)
    ss = state_space(mats)
    out = spec.outputs()
    c_roof, c_stroke = out.row("roof_displacement"), out.row("stroke")
    u_max = spec.force_limit_N
    ag = record.ground_acceleration(h, n_steps)
    free = simulate(ss, h, ag)
    m = int(round(dt / h)) * m_c  # physics steps per grid interval
    J = n_steps // m  # grid intervals; the grid points are t_j = j m h, j = 1..J
    z_free = np.hstack([free.x[m::m], free.v[m::m]])[:J]  # the grid points' states only
    roof_free, stroke_free = z_free @ c_roof, z_free @ c_stroke
    s_max = spec.stroke_limit_m
    try:
        lp = peak_lp(ss, dt, m_c, roof_free, stroke_free, u_max, s_max if stroke_limit else None, r_step, alpha,
                     shaped, c_roof=c_roof, c_stroke=c_stroke)
    except ArithmeticError as exc:
        raise UserError(f"the bound's linear program failed on {record.name} ({exc})"
                        + ("; the stroke limit may be infeasible" if stroke_limit else "")) from None
    res, K = lp.res, J * m_c  # K: control periods covered by the grid
    ctl = discretise(ss, dt)  # one control period, force held
    n_roof = 2 * J
    # the certificate: multipliers of the <= rows (HiGHS reports d objective / d b <= 0)
    lam = np.maximum(-res.ineqlin.marginals, 0.0)
    weights_roof = lam[:J] - lam[J:n_roof]
    total = lam[:n_roof].sum()
    if total > 1.0:  # sum lambda <= 1 keeps the bound valid (the LP's dual has it = 1 up to round-off)
        weights_roof /= total
    const = float(weights_roof @ roof_free)
    weights_stroke = np.zeros(J)
    if stroke_limit:
        mu = lam[n_roof:n_roof + 2 * J]
        weights_stroke = mu[:J] - mu[J:]
        const += float(weights_stroke @ stroke_free) - s_max * float(mu.sum())
    g = _adjoint(ctl.Phi, ctl.Gu, c_roof, c_stroke, weights_roof, weights_stroke, m_c, K)
    certified = const + u_max * _least_force_term(g, r_step, alpha)
    return BoundSolution(lp.force, float(res.x[-1]), certified, Certificate(const, g, weights_roof, weights_stroke),
                         roof_free, stroke_free)


@dataclass
class PeakLP:
    res: object          # scipy's OptimizeResult (its marginals give the certificate's multipliers)
    force: np.ndarray    # (J m_c,) the applied force per control period, N
    peak_m: float        # the optimum: the peak |roof| on the grid


class GuardPoints(NamedTuple):
    """Where GuardCuts reads the plan: the free response's state z_free and the ground acceleration ag at the grid
    points t_1..t_J, which are the control periods start + j m_c."""
    z_free: np.ndarray
    ag: np.ndarray
    start: int


class LPIterations(NamedTuple):
    """Iteration limits per HiGHS attempt (a count, not a wall time: the same problem fails or solves the same way
    under any load; not across installations, whose round-off differs). `ipm` bounds an interior-point attempt's
    iterations and the simplex clean-up after its crossover (the crossover itself is finite and not counted);
    `simplex`, a dual-simplex attempt's."""
    ipm: int
    simplex: int


class GuardCuts:
    """Keeps a plan clear of the stroke guard (atmd_mujoco/device.py). At each grid point t_j the guard reads the
    plan's stroke s, rate v and acceleration a0 and the actuator's force u_a, and passes the command u the
    follower sends (the one whose lagged response is the plan's force) when, on each side sigma = +-1, the cap of
    StrokeGuard.cut holds, g <= 0 (with `margin` h_zone to spare), or it predicts the mass back inside L
    (v_p <= 0, s_p <= L). For a fixed reaction time T the prediction is linear in the plan and g convex in it;
    T = (u_a + F) / R depends on the force and is taken from the iterate. Kelley's cutting planes: solve, add g's
    linearisation at every grid point where the plan breaks it, solve again, until no point breaks it by more than
    `tolerance` h_zone.

    A cut is kept in physical terms, G . (s, v, a0, u) <= c at a control period: the shrinking-horizon follower
    (mpc-preview:whole) keeps one GuardCuts over its re-solves, and each re-solve starts from the earlier cuts
    still ahead (at the nearest grid point), so it rarely needs more than one round."""

    def __init__(self, guard: StrokeGuard, c_stroke: np.ndarray, c_rate: np.ndarray, margin: float = 0.0,
                 tolerance: float = 0.05, max_rounds: int = 8):
        self.guard, self.c_stroke, self.c_rate = guard, c_stroke, c_rate
        self.margin, self.tolerance, self.max_rounds = margin, tolerance, max_rounds
        self.kept: list[tuple[np.ndarray, np.ndarray, float]] = []  # (control periods, G (n, 4), c (n,)) per round
        self.rounds = self.cuts = 0  # LP solves and cuts, over every refine
        self.worst = -np.inf         # the last plan's largest g / h_zone

    def refine(self, res, solve, at: GuardPoints, *, T, ss, J, nz, nw, m_c, u_max, a0, alpha):
        """The plan res re-solved with cuts (solve(rows, rhs): the LP with extra rows) until it keeps g <= 0 at
        the grid points `at`."""
        z_free, ag, start = at
        gd = self.guard
        beta = 1.0 / alpha - 1.0  # the follower's command u = a_(k-1) + (a_k - a_(k-1)) / alpha
        s_w, v_w = self.c_stroke @ T, self.c_rate @ T
        a_w, b_a = self.c_rate @ ss.A @ T, float(self.c_rate @ ss.B)
        s_free, v_free = z_free @ self.c_stroke, z_free @ self.c_rate
        a_free = z_free @ (ss.A.T @ self.c_rate) + ag * float(self.c_rate @ ss.H)
        f0 = a0 / u_max
        # q = (s, v, a0, u) at grid point j: q_const,j + rows on (w_j, f_j, f_(j-1)); f_0 = a0 is no variable
        q_const = np.column_stack([s_free, v_free, a_free, np.zeros(J)])
        q_const[0, 2] += b_a * u_max * f0 / m_c
        q_const[0, 3] -= u_max * beta * f0 / m_c
        on_w = np.stack([s_w, v_w, a_w, np.zeros(nz)])                            # (4, nz)
        on_f = u_max * np.array([0.0, 0.0, b_a * (1 - 1 / m_c), 1 + beta / m_c])  # f_j
        on_fp = u_max * np.array([0.0, 0.0, b_a / m_c, -beta / m_c])              # f_(j-1)

        def rows(j, G, c):  # G . q_j <= c as rows on the LP's variables
            n = len(j)
            cols = np.column_stack([j[:, None] * nz + np.arange(nz), nw + j, nw + np.maximum(j - 1, 0)])
            vals = np.column_stack([G @ on_w, G @ on_f, np.where(j > 0, G @ on_fp, 0.0)])
            M = sp.csr_matrix((vals.ravel(), (np.repeat(np.arange(n), nz + 2), cols.ravel())), shape=(n, len(res.x)))
            return M, c - np.einsum("ij,ij->i", G, q_const[j])

        A_cut, b_cut = [], []
        self.kept = [(k, G, c) for k, G, c in self.kept if k.max() > start]  # those behind are spent
        for k, G, c in self.kept:  # the earlier re-solves' cuts still ahead, at the nearest grid point
            j = np.rint((k - start) / m_c).astype(int) - 1
            ok = (j >= 0) & (j < J)
            if ok.any():
                M, b = rows(j[ok], G[ok], c[ok])
                A_cut.append(M)
                b_cut.append(b)
        if A_cut:
            res = solve(sp.vstack(A_cut, format="csr"), np.concatenate(b_cut))
        self.rounds += 1
        for r in range(self.max_rounds):
            x = res.x
            W = x[:nw].reshape(J, nz)
            f = x[nw:nw + J]
            fp = np.concatenate([[f0], f[:-1]])
            d = (f - fp) / m_c
            u_a, u = u_max * (f - d), u_max * (f + beta * d)
            s, v = s_free + W @ s_w, v_free + W @ v_w
            acc = a_free + W @ a_w + b_a * u_a
            worst, new = -np.inf, 0
            for sigma in (1.0, -1.0):
                g, G = gd.cut(sigma, s, v, u_a, acc, u, self.margin)
                worst = max(worst, float(g.max()) / gd.h_zone)
                bad = np.flatnonzero(g > 0.0)
                if len(bad) == 0:
                    continue
                G = G[bad]
                q = np.column_stack([s[bad], v[bad], acc[bad], u[bad]])
                c = np.einsum("ij,ij->i", G, q) - g[bad]  # g(q_k) + G (q - q_k) <= 0
                self.kept.append((start + (bad + 1) * m_c, G, c))
                M, b = rows(bad, G, c)
                A_cut.append(M)
                b_cut.append(b)
                new += len(bad)
            self.worst = worst
            self.cuts += new
            if worst <= self.tolerance or new == 0 or r == self.max_rounds - 1:
                return res
            res = solve(sp.vstack(A_cut, format="csr"), np.concatenate(b_cut))
            self.rounds += 1
        return res


def peak_lp(ss, dt: float, m_c: int, roof_free: np.ndarray, stroke_free: np.ndarray, u_max: float,
            s_max: float | None, r_step: float, alpha: float, shaped: bool, a0: float = 0.0, *,
            c_roof: np.ndarray, c_stroke: np.ndarray, guard: GuardCuts | None = None,
            guard_at: GuardPoints | None = None, presolve: bool = True,
            iterations: LPIterations | None = None) -> PeakLP:
    """The LP of the module docstring on J = len(roof_free) grid intervals of m_c control periods dt:

        minimise t  subject to  |roof_free_j + r' w_j| <= t,  |stroke_free_j + s' w_j| <= s_max

    roof_free, stroke_free: the response at the grid points t_1..t_J to everything but the force (the ground
    motion and any initial state); c_roof, c_stroke: those outputs' rows on the state (atmd_mujoco/outputs.py).
    The force starts from a0 (N; the actuator's present force, 0 for the bound) and, when `shaped`, is linear
    between nodes within the rate limit r_step and the lag alpha (units of u_max per control period). The
    shrinking-horizon LP of `mpc-preview:whole` (controllers/mpc.py) restarts it from the estimated state and the
    actuator's force. With `guard` (GuardCuts) the plan also keeps the stroke guard from acting at the grid points
    guard_at (cutting planes, see there); presolve and iterations: see _solve_lp. Raises ArithmeticError when
    HiGHS fails."""
    if guard is not None and guard_at is None:
        raise ValueError("peak_lp: guard cuts need guard_at, the grid points where the guard reads the plan")
    nf_roof = np.abs(roof_free).max() if len(roof_free) else 0.0
    J = len(roof_free)
    n2 = ss.A.shape[0]
    T = real_modal_basis(ss.A)  # all modes: no truncation error
    T = T / np.abs(T).max(axis=0) * max(nf_roof, 1e-6)  # modal coordinates of the size of the response
    Tinv = np.linalg.inv(T)
    ctl = discretise(ss, dt)  # one control period, force held
    Phi_c, Gam_c = ctl.Phi, ctl.Gu
    # over one grid interval: the force held per control period i at f_j (1 - i/m_c) + f_{j+1} i/m_c
    G0, G1 = np.zeros(n2), np.zeros(n2)
    P = np.eye(n2)
    for i in range(m_c - 1, -1, -1):  # P = Phi_c^(m_c - 1 - i)
        G0 += P @ Gam_c * (1 - i / m_c)
        G1 += P @ Gam_c * (i / m_c)
        P = Phi_c @ P
    Phi_w = Tinv @ P @ T  # P = Phi_c^m_c
    Phi_w[np.abs(Phi_w) < 1e-14 * np.abs(Phi_w).max()] = 0.0  # block diagonal up to round-off
    nz = T.shape[1]
    r_w, s_w = c_roof @ T, c_stroke @ T

    nw = J * nz
    a0s = a0 / u_max
    # force variables, scaled to O(1): u = u_max v. Held per interval (J) or nodes f_1..f_J (f_0 = a0) when shaped.
    nu = J
    nvar = nw + nu + 1  # [w_1..w_J, f, t]
    I = sp.identity(nz, format="csr")
    eq_w = sp.kron(sp.identity(J), I) - sp.kron(sp.eye(J, k=-1), sp.csr_matrix(Phi_w))
    b_eq = np.zeros(nw)
    if shaped:  # w_j = Phi w_{j-1} + G0 f_{j-1} + G1 f_j, with f_0 = a0
        eq_u = (sp.kron(sp.identity(J), sp.csr_matrix(-(Tinv @ G1)[:, None]))
                + sp.kron(sp.eye(J, k=-1), sp.csr_matrix(-(Tinv @ G0)[:, None])))
        b_eq[:nz] = (Tinv @ G0) * a0
    else:     # w_j = Phi w_{j-1} + G f_{j-1}, held over interval j-1 (variables f_0..f_{J-1})
        eq_u = sp.kron(sp.identity(J), sp.csr_matrix(-(Tinv @ (G0 + G1))[:, None]))
    A_eq = sp.hstack([eq_w, eq_u * u_max, sp.csr_matrix((nw, 1))], format="csr")
    R = sp.kron(sp.identity(J), sp.csr_matrix(r_w[None, :]))
    ones = sp.csr_matrix(np.ones((J, 1)))
    zu = sp.csr_matrix((J, nu))
    blocks = [sp.hstack([R, zu, -ones]), sp.hstack([-R, zu, -ones])]
    rhs = [-roof_free, roof_free]
    if s_max is not None:
        S = sp.kron(sp.identity(J), sp.csr_matrix(s_w[None, :]))
        zeros = sp.csr_matrix((J, nu + 1))
        blocks += [sp.hstack([S, zeros]), sp.hstack([-S, zeros])]
        rhs += [s_max - stroke_free, s_max + stroke_free]
    if shaped:  # per-period step d = (f_{j+1} - f_j) / m_c from the values f_j + i d, i = 0..m_c-1
        D = (sp.identity(J) - sp.eye(J, k=-1)) / m_c        # rows: d_j, j = 0..J-1, in the variables f_1..f_J
        F0 = sp.eye(J, k=-1)                                 # f_j (f_0 = a0: the constant below)
        Fend = F0 + (m_c - 1) * D                            # f_j + (m_c - 1) d_j
        cD, cF0 = np.zeros(J), np.zeros(J)                   # the rows' constant parts (a0's share, row 0)
        cD[0], cF0[0] = -a0s / m_c, a0s
        cFend = cF0 + (m_c - 1) * cD
        wz, tz = sp.csr_matrix((J, nw)), sp.csr_matrix((J, 1))
        rows = []
        if np.isfinite(r_step):
            rows += [(D, cD, r_step), (-D, -cD, r_step)]
        if alpha < 1.0:  # d <= alpha (1 - a) and -d <= alpha (1 + a) at both ends a of the interval
            for Fa, ca in ((F0, cF0), (Fend, cFend)):
                rows += [(D + alpha * Fa, cD + alpha * ca, alpha), (-D - alpha * Fa, -cD - alpha * ca, alpha)]
        for Mx, c_row, b in rows:
            blocks.append(sp.hstack([wz, Mx, tz]))
            rhs.append(b - c_row)
    A_ub = sp.vstack(blocks, format="csr")
    b_ub = np.concatenate(rhs)
    c = np.zeros(nvar)
    c[-1] = 1.0
    bounds = [(None, None)] * nw + [(-1.0, 1.0)] * nu + [(0, None)]
    res = _solve_lp(c, A_ub, b_ub, A_eq, b_eq, bounds, presolve, iterations)
    if guard is not None:
        res = guard.refine(res, lambda rows, rhs: _solve_lp(c, sp.vstack([A_ub, rows], format="csr"),
                                                             np.concatenate([b_ub, rhs]), A_eq, b_eq, bounds,
                                                             presolve, iterations),
                           guard_at, T=T, ss=ss, J=J, nz=nz, nw=nw,
                           m_c=m_c, u_max=u_max, a0=a0, alpha=alpha)
    v = res.x[nw:nw + nu]
    if shaped:
        nodes = np.concatenate([[a0s], v]) * u_max
        frac = np.arange(m_c) / m_c
        force = (nodes[:-1, None] * (1 - frac) + nodes[1:, None] * frac).ravel()
    else:
        force = np.repeat(v * u_max, m_c)
    return PeakLP(res, force, float(res.x[-1]))


def _solve_lp(c, A_ub, b_ub, A_eq, b_eq, bounds, presolve: bool = True, iterations: LPIterations | None = None):
    """HiGHS. IPM (with crossover) is 10x faster here than simplex; on a few problems its presolve ends in a solve
    error (Hachinohe, model 3, device as built) and the same IPM without presolve solves it in 30 s, where the dual
    simplex took more than 10 minutes: simplex is the last resort. presolve=False tries the IPM without presolve
    first: on some of the follower's re-solves the presolved IPM ends in a simplex clean-up of minutes (El Centro,
    mpc-preview:whole, 8th re-solve: > 60 s and 14000 iterations, against 10.5 s without presolve). `iterations`
    bounds each attempt (the follower's: on Northridge one of its re-solves failed without presolve and then ran
    over 30 minutes with it). Before the simplex comes the presolved IPM without crossover (_ipm_interior): on
    Hachinohe's first plan from rest the IPM without presolve ends in a solve error and the presolved one's
    clean-up runs past 1000 iterations, the simplex past 20000, while the interior point itself converges in 31
    iterations (13 s). Its duals are interior too; the bound's certificate is valid for any multipliers (it
    evaluates the dual function exactly), only possibly looser. Raises ArithmeticError when all fail."""
    def with_linprog(method: str, options: dict):  # an attempt through scipy, its iterations bounded
        if iterations is not None:
            options = options | {"maxiter": iterations.ipm if method == "highs-ipm" else iterations.simplex}
        return lambda: linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method=method,
                               options=options)

    ipm = [with_linprog("highs-ipm", {}), with_linprog("highs-ipm", {"presolve": False})]

    def interior():
        return _ipm_interior(c, A_ub, b_ub, A_eq, b_eq, bounds, None if iterations is None else iterations.ipm)

    simplex = [with_linprog("highs-ds", {}), with_linprog("highs", {})]
    for attempt in (ipm if presolve else ipm[::-1]) + [interior] + simplex:
        res = attempt()
        if res.status == 0:
            return res
    raise ArithmeticError(res.message)


def _ipm_interior(c, A_ub, b_ub, A_eq, b_eq, bounds, max_iterations: int | None) -> OptimizeResult:
    """The presolved HiGHS interior-point method without crossover (highspy: scipy's linprog cannot switch it
    off): an optimum to HiGHS's tolerances (primal feasibility 1e-7), interior rather than a vertex, which is all
    a force plan needs. Returns linprog's fields that the plan and the certificate read: status (0: optimal), x,
    fun, message and ineqlin.marginals (HiGHS's row duals, d objective / d b_ub, as linprog reports them)."""
    import highspy  # noqa: PLC0415 (only this fallback needs it)
    if A_eq is None:  # no equality rows
        A_eq, b_eq = sp.csr_matrix((0, len(c))), np.zeros(0)
    A = sp.vstack([sp.csr_matrix(A_ub), sp.csr_matrix(A_eq)]).tocsc()
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = len(c), A.shape[0]
    lp.col_cost_ = np.asarray(c, dtype=float)
    lp.col_lower_ = np.array([-np.inf if lo is None else lo for lo, _ in bounds], dtype=float)
    lp.col_upper_ = np.array([np.inf if hi is None else hi for _, hi in bounds], dtype=float)
    lp.row_lower_ = np.concatenate([np.full(len(b_ub), -np.inf), b_eq])
    lp.row_upper_ = np.concatenate([b_ub, b_eq])
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = A.indptr, A.indices, A.data
    h = highspy.Highs()
    for key, value in (("output_flag", False), ("solver", "ipm"), ("run_crossover", "off")):
        h.setOptionValue(key, value)
    if max_iterations is not None:
        h.setOptionValue("ipm_iteration_limit", max_iterations)
    h.passModel(lp)
    h.run()
    status = h.getModelStatus()
    ok = status == highspy.HighsModelStatus.kOptimal
    sol = h.getSolution()
    return OptimizeResult(status=0 if ok else 1, x=np.array(sol.col_value), fun=h.getInfo().objective_function_value,
                          ineqlin=OptimizeResult(marginals=np.array(sol.row_dual)[:len(b_ub)]),
                          message=f"HiGHS IPM without crossover: {h.modelStatusToString(status)}")


def _adjoint(Phi, Gam, c_roof, c_stroke, w_roof, w_stroke, m_c, K) -> np.ndarray:
    """g_k = d/d a_k of sum_j w_roof_j roof(t_j) + w_stroke_j stroke(t_j), for a force a_k held over control
    period k, t_j = j m_c periods: psi_K = 0; psi_k = Phi' psi_{k+1} (+ the weights at a grid point);
    g_k = Gam' psi_{k+1}."""
    g = np.zeros(K)
    psi = np.zeros(len(Gam))
    PhiT = Phi.T.copy()
    for k in range(K - 1, -1, -1):
        if (k + 1) % m_c == 0:
            j = (k + 1) // m_c - 1
            psi = psi + w_roof[j] * c_roof + w_stroke[j] * c_stroke
        g[k] = Gam @ psi
        psi = PhiT @ psi
    return g


LP_MARGIN = 1e-6  # of sum |g|: covers HiGHS's feasibility tolerance (1e-7) in the inner minimum


def _least_force_term(g: np.ndarray, r_step: float, alpha: float) -> float:
    """min sum_k g_k a_k over the force sequences the actuator can produce (units of u_max): |a_k| <= 1 and, when
    shaped, |a_k - a_{k-1}| <= r_step, a_k <= (1 - alpha) a_{k-1} + alpha, a_k >= (1 - alpha) a_{k-1} - alpha,
    a_{-1} = 0. Without shaping it is -sum |g_k| exactly; with it an LP (HiGHS), less LP_MARGIN sum |g| so that
    the solver's tolerance cannot lift the certificate."""
    total = float(np.abs(g).sum())
    if not np.isfinite(r_step) and alpha >= 1.0:
        return -total
    K = len(g)
    scale = total / K if total > 0 else 1.0
    Dm = sp.identity(K, format="csr") - sp.eye(K, k=-1, format="csr")   # a_k - a_{k-1}
    Lm = sp.identity(K, format="csr") - (1 - alpha) * sp.eye(K, k=-1, format="csr")
    blocks, rhs = [], []
    if np.isfinite(r_step):
        blocks += [Dm, -Dm]
        rhs += [np.full(K, r_step)] * 2
    if alpha < 1.0:
        blocks += [Lm, -Lm]
        rhs += [np.full(K, alpha)] * 2
    res = linprog(g / scale, A_ub=sp.vstack(blocks, format="csr"), b_ub=np.concatenate(rhs),
                  bounds=[(-1.0, 1.0)] * K, method="highs-ds")
    if res.status != 0:
        return -total  # the box alone: valid, only looser
    return max(-total, float(res.fun) * scale - LP_MARGIN * total)


def _cache_key(spec, plant, record, h, n_steps, grid_s, dt, stroke_limit, lag, rate) -> str:
    blob = json.dumps({"spec": spec.to_dict(), "plant": plant.params(), "record": record.sha256,
                       "accel": hashlib.sha256(record.accel.tobytes()).hexdigest(), "dt": record.dt, "h": h,
                       "n": n_steps, "grid": grid_s, "control_dt": dt, "stroke": stroke_limit, "lag": lag,
                       "rate": rate, "v": 2}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


class Replay:
    """Plays a precomputed force history (one value per control period) through the control callback."""
    name = "bound"
    sensors: tuple[str, ...] = ()

    def __init__(self, force: np.ndarray, control_dt: float):
        self.force, self.control_dt = force, control_dt

    def reset(self, context) -> None:
        if abs(context.control_dt - self.control_dt) > 1e-12:
            raise UserError(f"the bound was computed for a control period of {self.control_dt} s")
        self.k = 0

    def update(self, y) -> float:
        k = self.k
        self.k += 1
        return float(self.force[k]) if k < len(self.force) else 0.0

    def open_loop_force(self, n: int) -> np.ndarray:
        """The forces of the first n control periods (what update returns one by one): sim replays them through
        mujoco.rollout."""
        out = np.zeros(n)
        m = min(n, len(self.force))
        out[:m] = self.force[:m]
        return out
