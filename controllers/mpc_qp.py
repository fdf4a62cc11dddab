"""mpc's plan: the condensed QP over H blocks of N control periods on the nominal building with the actuator's lag,
solved by DAQP (a dual active-set QP solver), warm-started from the previous active set.

The block model on xi = [z; f_(k-1)] is the control-period model with the lag, N steps at a time:
xi_(j+1) = Phi_T xi_j + G_T v_j + sum_i Phi^(N-1-i) G_a a_(jN+i), exact for a command v_j = u_j / u_max held over
the block. Objective:

    min  sum_j [q (x_roof,j / X_REF)^2 + q_v (v_roof,j / (w_1 X_REF))^2 + w_s q (s_j / 1.5 m)^2 + r v_j^2
                + w_x (max(|x_roof,j| - beta x_peak, 0) / X_REF)^2]  + w_T xi_H' P xi_H + stroke penalty
    s.t. |v_j| <= 1,  alpha |v_j - f_j / u_max| <= rate dt / u_max,  |stroke_j| <= stroke_limit_m (soft)

s_j the damper's stroke, per the 1.5 m of the damper mpc.yaml was tuned for on every building (as the roof is per
X_REF = 1 cm); w_s = stroke_weight; x_peak the largest roof displacement measured so far, w_x = excess_weight,
beta = excess_fraction (soft rows |x_roof,j| <= beta x_peak); P the block model's LQR cost-to-go of the same stage
weights (the excess term left out), w_T = terminal_weight (at 1, without constraints the QP's first move is that
LQR's); the stroke constraint softened by a quadratic penalty s^2 / (2 stroke_rho) (always feasible). On a device
with a stroke guard the guard's cap at the first guard_blocks blocks' starts (StrokeGuard.cut: convex in the plan
for a held reaction time), linearised about a given plan, as rows softened like the stroke's.

The ground acceleration enters through its share of the QP (ground_terms: linear in the H N samples), of a preview
window or of a forecast (controllers/mpc_forecast.py) whose columns' shares are computed once (forecast_terms).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from atmd_mujoco import UserError
from atmd_mujoco.device import StrokeGuard

from .lqr import AMD_STROKE_WEIGHT, X_REF, lqr_gain

REFERENCE_STROKE_M = 1.5  # the damper stroke mpc.yaml's stroke limits were chosen for
NEAR_PEAK_S = 0.1         # how far ahead the plan's roof is compared with the peak so far (near_peak_*)
MAX_HORIZON_BLOCKS = 1000  # the condensed QP's matrices grow with the square of the horizon: 0.8 GB at 1000


def stroke_scale(spec) -> float:
    """mpc.yaml's stroke limits are the 11-story's (s_max 1.5 m, where they were tuned): they scale with s_max."""
    return spec.stroke_limit_m / REFERENCE_STROKE_M


def block_model(Phi: np.ndarray, Gu: np.ndarray, Ga: np.ndarray, N: int):
    """Phi^N, sum_i Phi^i Gu (a command held over N periods), and [Phi^(N-1-i) Ga]_i (a ground sample per period)."""
    nz = len(Gu)
    P = np.eye(nz)
    Gu_T = np.zeros(nz)
    Ga_cols = np.zeros((nz, N))
    for i in range(N):
        Gu_T = Gu_T + P @ Gu
        Ga_cols[:, N - 1 - i] = P @ Ga
        P = Phi @ P
    return P, Gu_T, Ga_cols


def plan_blocks(horizon_s: float, preview_s: float, N: int, dt: float) -> int:
    """H: the plan's blocks over the horizon, or over the preview when that is longer; refused above
    MAX_HORIZON_BLOCKS before any matrix is built (not after the memory runs out)."""
    seconds = max(horizon_s, preview_s)
    H = max(1, int(round(seconds / (N * dt))))
    if H > MAX_HORIZON_BLOCKS:
        what = "a preview of" if preview_s > horizon_s else "horizon_s"
        raise UserError(f"mpc: {what} {seconds:g} s is {H} plan blocks of {N * dt * 1e3:g} ms, more than "
                        f"the {MAX_HORIZON_BLOCKS} the QP is built for (at most "
                        f"{MAX_HORIZON_BLOCKS * N * dt:g} s here); for the whole record known use "
                        f"mpc-preview:whole")
    return H


def shifted(v_plan: np.ndarray, blocks: int) -> np.ndarray:
    """A plan made `blocks` blocks ago, as seen now: its commands from then on, the last one held."""
    return np.append(v_plan[blocks:], [v_plan[-1]] * blocks)


class QPSolution(NamedTuple):
    v: np.ndarray | None  # the plan's commands per u_max (clipped to +-1); None: DAQP failed
    iterations: int
    near: bool            # the plan's roof over the next NEAR_PEAK_S comes within near_peak_fraction of the peak


class BlockQP:
    """The QP of the module docstring for one model: its matrices (public, as the tests read them) built once;
    `solve(xi0, ground, peak, v_lin)` at each re-optimisation. xi0 = [z_hat; f] (the actuator's force, N); ground
    the ground motion's share (ground_terms or forecast_terms; None: no ground motion ahead); peak the largest
    measured |roof| so far (m); v_lin the plan the guard's rows are linearised about."""

    def __init__(self, design, spec, p: dict, *, u_max: float, dt: float, alpha: float, step: float, H: int,
                 N: int, stroke_guard: StrokeGuard | None = None, basis: np.ndarray | None = None):
        self.H, self.N, self.u_max, self.p = H, N, u_max, p
        out = spec.outputs()
        C = out.rows(("roof_displacement", "roof_velocity", "stroke"))
        c_rate_z = out.row("stroke_rate")
        n2 = len(design.disc.Gu)
        Phi, Gu, Ga = design.Phi, design.Gu, design.Ga
        if len(Gu) == n2:  # no lag: append the force state anyway (f_(k-1) = u_(k-1), Phi's column is zero)
            Phi = np.block([[Phi, np.zeros((n2, 1))], [np.zeros((1, n2)), np.zeros((1, 1))]])
            Gu, Ga = np.append(Gu, 1.0), np.append(Ga, 0.0)
        nx = len(Gu)
        Phi_T, Gu_T, self.Ga_cols = block_model(Phi, Gu * u_max, Ga, N)  # command in units of u_max
        self.Phi_T, self.Gu_T = Phi_T, Gu_T
        powers = [np.eye(nx)]
        for _ in range(H):
            powers.append(Phi_T @ powers[-1])
        O = np.stack(powers)                   # (H+1, nx, nx): xi_j = O_j xi_0 + M_j v + W_j
        M = np.zeros((H + 1, nx, H))
        for j in range(1, H + 1):
            M[j, :, :j] = np.stack([powers[j - 1 - i] @ Gu_T for i in range(j)], axis=1)
        c_roof, c_stroke = np.append(C[0], 0.0), np.append(C[2], 0.0)  # on xi = [z; f]
        e_f = np.zeros(nx)
        e_f[-1] = 1.0 / u_max
        self.c_roof, self.c_stroke, self.e_f = c_roof, c_stroke, e_f
        q = p["roof_weight"] / X_REF**2
        r = p["force_weight"]
        # the roof's velocity, per first-mode frequency: (v_roof / (w_1 X_REF))^2 weighs like (x_roof / X_REF)^2
        c_vel = np.append(C[1], 0.0) / spec.frequencies_rad_s[0]
        q_v = p["velocity_weight"] / X_REF**2
        Q_T = q * np.outer(c_roof, c_roof) + q_v * np.outer(c_vel, c_vel)
        if spec.active.stiffness_N_per_m == 0:  # an active mass driver: its position weighted (controllers/lqr.py)
            Q_T = Q_T + q * AMD_STROKE_WEIGHT * X_REF**2 / spec.stroke_limit_m**2 * np.outer(c_stroke, c_stroke)
        # the state's further weight, stage and terminal: the damper's stroke, per the reference stroke on every
        # building, as the roof is per X_REF on every building (per this damper's s_max, an active mass driver with
        # 3 cm of stroke would weigh its stroke 2500 times as much against its roof)
        Q_x = p["stroke_weight"] * q * (X_REF / REFERENCE_STROKE_M) ** 2 * np.outer(c_stroke, c_stroke)
        self.state_weighted = p["stroke_weight"] > 0
        Q_T = Q_T + Q_x
        _, P = lqr_gain(Phi_T, Gu_T, Q_T, r)
        P = p["terminal_weight"] * P
        self.Q_x, self.P = Q_x, P

        def rows(c, blocks):  # c' X_j for each block j
            return np.einsum("x,jxy->jy", c, blocks)
        Mr, Or = rows(c_roof, M[1:]), rows(c_roof, O[1:])   # (H, H), (H, nx): the roof at the blocks' ends
        Ms, Os = rows(c_stroke, M[1:]), rows(c_stroke, O[1:])
        Mf, Of = rows(e_f, M[:-1]), rows(e_f, O[:-1])      # the force at each block's start
        MH, OH = M[H], O[H]
        Mv, Ov = rows(c_vel, M[1:]), rows(c_vel, O[1:])
        # stage costs on j = 1..H-1 (the terminal cost P holds the stage at H and beyond)
        Mr_c, Or_c, Mv, Ov = Mr[:-1], Or[:-1], Mv[:-1], Ov[:-1]
        QM = np.einsum("xy,jyh->jxh", Q_x, M[1:H])                  # Q_x M_j, j = 1..H-1 (the terminal has P)
        flat = QM.reshape(-1, H)
        ME = M[1:H].reshape(-1, H).T @ flat                          # sum_j M_j' Q_x M_j
        OE = flat.T @ O[1:H].reshape(-1, nx)                         # sum_j M_j' Q_x O_j
        self.ME_w = flat.T                                           # the disturbance's share: sum_j M_j' Q_x W_j
        Hqp = 2 * (q * Mr_c.T @ Mr_c + q_v * Mv.T @ Mv + ME + MH.T @ P @ MH + r * np.eye(H))
        # linear term f = F0 xi0 + Fw_r Wr + Fw_v Wv + Fw_E W + Fw_H W_H
        self.F0 = 2 * (q * Mr_c.T @ Or_c + q_v * Mv.T @ Ov + OE + MH.T @ P @ OH)
        self.Fw_r, self.Fw_v, self.Fw_H = 2 * q * Mr_c.T, 2 * q_v * Mv.T, 2 * MH.T @ P
        self.c_vel = c_vel
        self.Or, self.Os, self.Of, self.O = Or, Os, Of, O
        self.Mr_x = Mr / X_REF
        self.near_blocks = max(1, min(H, int(round(NEAR_PEAK_S / (N * dt)))))
        # constraints: rate rows (v_j - f_j), stroke rows (soft)
        rows_ = [np.eye(H) - Mf, Ms]
        # the roof's excess over the peak measured so far, at the blocks' ends: soft rows |x_roof,j| <= peak whose
        # penalty w_x (excess / X_REF)^2 is the objective's excess term
        self.excess_w = p["excess_weight"]
        if self.excess_w > 0:
            rows_.append(self.Mr_x)
        self.Hqp = 0.5 * (Hqp + Hqp.T)
        # the stroke guard's cap over the first guard_blocks blocks, linearised at each solve (guard_rows): the
        # state, the actuator's force and the stroke's acceleration at the blocks' starts on [xi0; v]
        self.guard, self.Hg = None, min(H, p["guard_blocks"])
        if stroke_guard is not None and self.Hg > 0:
            self.guard = stroke_guard
            c_rate = np.append(c_rate_z, 0.0)
            e_u = np.zeros(nx)
            e_u[-1] = 1.0   # the actuator's force (N)
            ss = design.ss
            c_acc = np.append(ss.A.T @ c_rate_z, float(c_rate_z @ ss.B))
            self.guard_c = np.stack([c_stroke, c_rate, c_acc, e_u])      # (4, nx): s, v, a0 (less the ground), u_a
            self.guard_ag = float(c_rate_z @ ss.H)                       # the ground's share of a0
            self.guard_O = np.einsum("cx,jxy->jcy", self.guard_c, O[:self.Hg])   # (Hg, 4, nx)
            self.guard_M = np.einsum("cx,jxh->jch", self.guard_c, M[:self.Hg])   # (Hg, 4, H)
            rows_.append(np.zeros((2 * self.Hg, rows_[0].shape[1])))  # filled at each solve
        self.A = np.vstack(rows_)
        self.rate_b = (step / alpha / u_max) if math.isfinite(step) else 1e30
        self.s_lim = p["stroke_limit_m"] * stroke_scale(spec)
        import daqp  # noqa: PLC0415 (the solver is only needed by this controller)
        self.daqp = daqp
        # a forecast whose QP share is computed once (the share is linear in it) is a weighted sum of columns
        self.basis_terms = self.ground_terms(basis) if basis is not None else None
        nv = self.A.shape[1]
        self.sense = np.zeros(nv + len(self.A), dtype=np.int32)
        self.sense[nv + H:nv + 2 * H] = 8  # the stroke rows are soft
        self.rho = np.full(len(self.sense), 1e-6)
        self.rho[nv + H:nv + 2 * H] = p["stroke_rho"]
        if self.excess_w > 0:  # soft, a penalty e^2 / (2 rho) on an excess e
            self.sense[nv + 2 * H:nv + 3 * H] = 8
            self.rho[nv + 2 * H:nv + 3 * H] = 1.0 / (2.0 * self.excess_w)
        if self.guard is not None:  # the guard's rows (the last 2 Hg) soft like the stroke's
            self.sense[-2 * self.Hg:] = 8
            self.rho[-2 * self.Hg:] = p["stroke_rho"]
        self.model = None  # DAQP's, set up at the first solve

    def ground_terms(self, a: np.ndarray) -> np.ndarray:
        """The ground acceleration a's share of the QP, stacked [linear term (H); stroke (H); force at the blocks'
        starts (H); roof (H); with the guard's rows their s, v, a0 (3 Hg)], from W_j (j = 0..H), the state the
        ground motion alone drives the block model to. a is one forecast (H N samples) or a matrix of them
        (H N, m): the share of each column."""
        H, N = self.H, self.N
        a2 = a.reshape(H, N, -1)
        D = np.einsum("xn,hnm->hxm", self.Ga_cols, a2)  # each block's ground term
        W = np.zeros((H + 1, D.shape[1], D.shape[2]))
        for j in range(H):
            W[j + 1] = self.Phi_T @ W[j] + D[j]
        f_lin = self.Fw_r @ (self.c_roof @ W[1:H]) + self.Fw_v @ (self.c_vel @ W[1:H]) + self.Fw_H @ W[H]
        if self.state_weighted:
            f_lin = f_lin + 2 * self.ME_w @ W[1:H].reshape(-1, W.shape[2])
        parts = [f_lin, self.c_stroke @ W[1:], self.e_f @ W[:-1], self.c_roof @ W[1:]]
        if self.guard is not None:  # the guard rows' s, v, a0 at the first Hg blocks' starts (their first sample)
            Hg = self.Hg
            q = np.einsum("cx,jxm->jcm", self.guard_c[:3], W[:Hg])
            q[:, 2] += self.guard_ag * a2[:Hg, 0]
            parts.append(q.reshape(3 * Hg, -1))
        out = np.concatenate(parts)
        return out[:, 0] if a.ndim == 1 else out

    def forecast_terms(self, weights: np.ndarray) -> np.ndarray:
        """The share of the forecast basis @ weights (the basis given at construction), from the columns' shares."""
        return self.basis_terms @ weights

    def solve(self, xi0: np.ndarray, ground: np.ndarray | None, peak: float, v_lin: np.ndarray) -> QPSolution:
        H = self.H
        f_lin = self.F0 @ xi0
        stroke0, force0 = self.Os @ xi0, self.Of @ xi0
        g = ground
        if g is not None:
            f_lin += g[:H]
            stroke0 = stroke0 + g[H:2 * H]
            force0 = force0 + g[2 * H:3 * H]
        b = self.rate_b
        bu = [np.ones(H), force0 + b, self.s_lim - stroke0]
        bl = [-np.ones(H), force0 - b, -self.s_lim - stroke0]
        near_every = self.p["near_peak_solve_every"]
        roof = None
        if self.excess_w > 0 or near_every:  # the roof at the blocks' ends, no plan, per X_REF
            roof = (self.Or @ xi0 + (g[3 * H:4 * H] if g is not None else 0.0)) / X_REF
        if self.excess_w > 0:
            level = self.p["excess_fraction"] * peak / X_REF
            bu.append(level - roof)
            bl.append(-level - roof)
        A = None  # the constraint matrix changes only with the guard's rows (DAQP refactors it when given)
        if self.guard is not None:
            rows, b_g = self.guard_rows(xi0, g, v_lin)
            block = self.A[-len(rows):, :H]
            if not np.array_equal(block, rows):  # mostly all empty, far from the guard: no refactoring then
                block[:] = rows
                A = self.A
            bu.append(b_g)
            bl.append(np.full(len(b_g), -1e30))
        bu, bl = np.concatenate(bu), np.concatenate(bl)
        if self.model is None:
            self.model = self.daqp.Model()
            self.model.setup(self.Hqp, f_lin, self.A, bu, bl, self.sense)
            self.model.soft_weights(rho_l=self.rho, rho_u=self.rho)
        else:
            self.model.update(f=f_lin, A=A, bupper=bu, blower=bl)
        v, _, flag, info = self.model.solve()
        iterations = int(info.get("iterations", 0)) if isinstance(info, dict) else 0
        if flag < 0:
            return QPSolution(None, iterations, False)
        v = np.clip(v[:H], -1.0, 1.0)
        near = False
        if near_every:
            n = self.near_blocks
            ahead = self.Mr_x[:n] @ v + roof[:n]
            near = bool(np.abs(ahead).max() > self.p["near_peak_fraction"] * peak / X_REF)
        return QPSolution(v, iterations, near)

    def guard_rows(self, xi0: np.ndarray, g: np.ndarray | None, v_lin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The stroke guard's cap at the first Hg blocks' starts as rows R v <= b (both sides): StrokeGuard.cut
        linearised at the commands v_lin, at blocks within one h_zone of the cap (the others, and where the guard
        would pass any force, get an empty row). q_j = (s, v, a0, u_a)_j = Q0_j xi0 + Q_j v (+ the ground's share
        g), and the command u_j = u_max v_j. Over the first blocks only: a cap linearised far along an open-loop
        prediction binds where the closed loop never goes (measured: over the whole 0.82 s horizon Northridge's
        peak rises 3 %)."""
        gd, Hg, F = self.guard, self.Hg, self.u_max
        q0 = self.guard_O @ xi0                                   # (Hg, 4)
        if g is not None:
            q0[:, :3] += g[4 * self.H:].reshape(Hg, 3)
        q = q0 + self.guard_M @ v_lin
        stroke, rate, a0, u_a = q.T
        u = F * v_lin[:Hg]
        rows, b = np.zeros((2, Hg, self.H)), np.full((2, Hg), 1e30)
        for side, sigma in enumerate((1.0, -1.0)):
            g_cap, G = gd.cut(sigma, stroke, rate, u_a, a0, u)
            near = np.flatnonzero(g_cap > -gd.h_zone)
            if len(near) == 0:
                continue
            # G on (s, v, a0), whose rows on v are guard_M's (u_a enters through a0; T is held), and on the command
            Gq = G[near][:, [0, 1, 2]]
            R = np.einsum("jc,jch->jh", Gq, self.guard_M[near, :3])
            R[np.arange(len(near)), near] += G[near, 3] * F
            rows[side, near] = R
            b[side, near] = R @ v_lin - g_cap[near]  # g + G (q - q_lin) <= 0, q - q_lin = the rows on v - v_lin
        return rows.reshape(2 * Hg, self.H), b.ravel()
