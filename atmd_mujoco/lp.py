"""The building's peak LP on a grid, and the stroke guard's cutting planes: the least peak roof displacement any
force history within the device's limits reaches over a record known in advance, exact at the grid points. Used
by the clairvoyant bound (atmd_mujoco/bound.py: from rest, the whole record) and by the whole-record follower
(controllers/mpc_follower.py: from the estimated state and the actuator's force, the rest of the record).

The response is the free response (the record and any initial state, zero force) plus the force-induced
response, exact at a grid of m_c control periods in the real modal basis of A (w = T^-1 y, 2x2 blocks, so the
equality constraints are sparse):

    minimise  t   subject to  |roof_free(t_j) + r' w_j| <= t  at every grid point t_j,  w_{j+1} = Phi w_j + G f

with either a force f_j held over each grid interval, |f_j| <= u_max (the ideal device), or (`shaped`, the
device as built) a force linear between grid nodes f_j (f_0 = the actuator's present force) and held over each
control period inside, w_{j+1} = Phi w_j + G0 f_j + G1 f_{j+1}, within the actuator's rate limit and first-order
lag (the force sequences a_k the actuator can produce from any command within +-u_max are exactly
|a_k - a_{k-1}| <= r dt,  a_k <= (1 - alpha) a_{k-1} + alpha u_max,  a_k >= (1 - alpha) a_{k-1} - alpha u_max),
written for its per-period steps (linear in f: the lag constraint binds at an interval's ends), and, when given,
|stroke(t_j)| <= s_max.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.optimize import OptimizeResult, linprog

from .device import StrokeGuard
from .statespace import discretise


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
    shrinking-horizon LP of `mpc-preview:whole` (controllers/mpc_follower.py) restarts it from the estimated state
    and the actuator's force. With `guard` (GuardCuts) the plan also keeps the stroke guard from acting at the grid
    points guard_at (cutting planes, see there); presolve and iterations: see _solve_lp. Raises ArithmeticError
    when HiGHS fails."""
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
