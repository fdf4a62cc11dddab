"""`mpc`: constrained linear model-predictive control on the nominal model; `mpc-preview`: the same controller told
the next P seconds of the ground acceleration (an early-warning system's view).

Sensors: roof displacement and velocity relative to the ground, the damper's stroke, the shaking table's (the
foundation's) accelerometer, and the actuator's load cell (a hydraulic actuator closes its force loop on one):
disp_n, vel_n, stroke, table_acc, damper_force. Parameters: controllers/params/mpc.yaml.

State. A steady-state Kalman filter on the nominal building at the control period dt (zero-order hold), with the
measured ground acceleration a_g and the measured actuator force f as known inputs:

    z_pred,k = Phi z_hat,k-1 + G_f f_k-1 + G_a a_g,k-1,   z_hat,k = z_pred,k + L (y_k - C z_pred,k)

process noise sigma_process (m/s^2) through the ground-influence vector (what the held sample misses, and the
model's error), measurement noise sigma_sensors. On a building whose stories can yield (the nominal description
has yielding stories) the filter also estimates the residual drift as a slowly varying offset d of the measured
roof displacement, a random walk (d_k = d_k-1 + w, std residual_drift_sigma_m per control period; offset-free MPC):
y_roof = C_roof z + d. The plan regulates z, the motion about the permanent set that the force can move (the excess
term's peak so far stays the measured one); without d the elastic model cannot explain a roof at rest away from
zero, and the plan keeps pushing against it. The force is measured, not estimated, so a stroke-guard correction
does not throw the estimate off; the prediction runs the actuator's model forward from it
(f_k = f_(k-1) + alpha (u_k - f_(k-1)), alpha = 1 - exp(-dt / lag), the rate limit a constraint).

Prediction. The plan is H blocks of N = block_periods control periods (T = N dt), the command held over each
(the actuator's lag smooths it; the rate limit is a constraint, so the actuator never clips it); it is
re-optimised every solve_every control periods (a divisor of N) and its first command held until then
(and every near_peak_solve_every periods while the last plan's roof over the next NEAR_PEAK_S comes within
near_peak_fraction of the peak measured so far: the cycle that may set the peak gets the faster feedback; 0: off).
The block
model on xi = [z; f_(k-1)] is the control-period model with the lag, N steps at a time:
xi_(j+1) = Phi_T xi_j + G_T u_j + sum_i Phi^(N-1-i) G_a a_(jN+i), exact for a held command. The future ground
acceleration is the disturbance model's prediction (`disturbance`):
- `zero`: none;
- `kanai-tajimi`: the Kanai-Tajimi filter (omega_g, zeta_g) whose two states a second Kalman filter estimates from
  the table's accelerometer, predicted by the filter's free response;
- `persistent`: a first-order (Ornstein-Uhlenbeck) noise model: the present ground acceleration, fading as
  exp(-tau / persistence_s) (what a near-fault pulse does for a few tenths of a second);
- `autoregressive` (the default: measured best, see mpc.yaml): an AR(p) model of the ground acceleration (one
  sample per block, its mean; a solve between block boundaries uses the forecast from the last one), fitted
  online by recursive least squares with forgetting, iterated over the horizon and faded like the persistent
  model (exp(-tau / persistence_s): its forecast is trusted for about that long); its share of the QP is linear
  in the H block values, computed once at reset as a matrix;
and, for `mpc-preview`, the true ground acceleration over the preview window, the model beyond it (zero).

Objective (a QP over the H = horizon_s / T held commands v_j = u_j / u_max):

    min  sum_j [q (x_roof,j / X_REF)^2 + q_v (v_roof,j / (w_1 X_REF))^2 + w_s q (s_j / 1.5 m)^2
                + r v_j^2 + w_x (max(|x_roof,j| - beta x_peak, 0) / X_REF)^2]
         + w_T xi_H' P xi_H + stroke penalty
    s.t. |v_j| <= 1,  alpha |v_j - f_j / u_max| <= rate dt / u_max,  |stroke_j| <= stroke_limit_m (soft)

with s_j the damper's stroke, per the 1.5 m of the damper
mpc.yaml was tuned for on every building (as the roof is per X_REF = 1 cm); w_s = stroke_weight, a weight on the
damper's motion that shapes how the actuator drives the mass, not a reserve of stroke (on El Centro the stroke stays
below 0.9 m); x_peak the largest roof displacement measured so far and w_x = excess_weight: a quadratic cost
sees every cycle alike, and the excess term weighs the one cycle that would set a new peak (the peak counted so
far, so that the term is not myopic; soft rows |x_roof,j| <= beta x_peak in the QP), counted from beta =
excess_fraction of that peak: the causal forecast fades to zero, so a predicted cycle falls short of the real one,
and a cycle predicted to come within beta of the peak is the one that may set it; P the block model's LQR
cost-to-go of the same stage weights (the excess term left out) and w_T = terminal_weight (at 1, without
constraints the MPC is the LQR of the same weights; above 1 the motion beyond the horizon weighs more than the
stage cost would give it);
the stroke constraint softened by a quadratic penalty s^2 / (2 stroke_rho) (the problem is always feasible),
solved by DAQP (a dual active-set QP solver), warm-started from the previous active set. On a device with a
stroke guard the plan also keeps clear of it: the guard's cap at the first guard_blocks blocks' starts
(StrokeGuard.cut: convex in the plan for a held reaction time), linearised about the last plan shifted by the
blocks passed since, as rows softened like the stroke's; the controller knows the guard it commands through, as
the whole-record LP does, and the guard then seldom has to change its force.

`mpc-preview:whole` (the whole record known) solves the bound's own LP (atmd_mujoco.lp.peak_lp: the least
peak roof displacement over the rest of the record) from the estimated state and the actuator's force, every
replan_s, and follows the LP's force through the actuator (the command that makes the lagged actuator produce
it). On a device with a stroke guard the plan is one the guard passes (GuardCuts: the guard's cap as cutting
planes, kept over the re-solves), so the guard does not cut it and throw the plan off. The run's peak is
max(peak so far, peak ahead), least when the peak ahead is least: the LP needs no floor at the peak so far, and
with one it would be degenerate (any plan below the floor is optimal) and let the peak creep up by a grid's worth
at every re-solve (El Centro measured 1.57 cm with the floor, against the bound's 1.47).

`mpc-id` and `mpc-preview-id:<P or whole>` are the same with on-line model updating (controllers/model_update.py):
at the fit times the building's mass, stiffness and damping factors are fitted to the record of the sensors, and on
a fit taken the controller is designed again on the fitted model (_redesign: the run's state carried over, the new
filter run over the record so far).
"""
from __future__ import annotations

import collections
import math
import time
from dataclasses import replace

import numpy as np
import scipy.linalg

from atmd_mujoco import UserError
from atmd_mujoco.device import StrokeGuard

from .base import ControlContext, register
from .lqg import correct, filter_gains, kalman_gain
from .lqr import AMD_STROKE_WEIGHT, X_REF, lqr_gain, nominal_design
from .model_update import ModelUpdate, updated
from .params import fraction, integer, load_params, number, numbers

DISTURBANCES = ("zero", "kanai-tajimi", "persistent", "autoregressive")


def _disturbance(value, key, where) -> str:
    if value not in DISTURBANCES:
        raise UserError(f"{where}: {key} must be one of {', '.join(DISTURBANCES)}, got {value!r}")
    return value


PARAMS = {  # what controllers/params/mpc.yaml must hold (documented there)
    "solve_every": integer(1),
    "near_peak_solve_every": integer(0),
    "near_peak_fraction": number(0.0),
    "block_periods": integer(1),
    "horizon_s": number(positive=True),
    "roof_weight": number(positive=True),
    "force_weight": number(positive=True),
    "terminal_weight": number(positive=True),
    "excess_weight": number(0.0),
    "excess_fraction": number(positive=True),
    "velocity_weight": number(0.0),
    "stroke_weight": number(0.0),
    "stroke_limit_m": number(positive=True),
    "stroke_rho": number(positive=True),
    "guard_blocks": integer(0),
    "disturbance": _disturbance,
    "kanai_tajimi": numbers(2, number(positive=True)),
    "persistence_s": number(positive=True),
    "ar_order": integer(1),
    "ar_forgetting": fraction,
    "sigma_process": number(positive=True),
    "sigma_sensors": numbers(3, number(positive=True)),
    "residual_drift_sigma_m": number(0.0),
    "preview_s": number(0.0),
    "replan_s": number(positive=True),
    "lp_grid_s": number(positive=True),
    "lp_stroke_limit_m": number(positive=True),
    "lp_iterations": numbers(2, integer(1)),
    "replan_off_plan_N": number(positive=True),
    "replan_min_s": number(0.0),
    "identify_at_periods": numbers(None, number(positive=True)),
    "identify_accept": fraction,
    "identify_box": number(positive=True),
}


class AutoRegressive:
    """a_j = theta' [a_(j-1) .. a_(j-p)] + e_j, theta by recursive least squares with forgetting lambda:
    k = P phi / (lambda + phi' P phi), theta += k (a - theta' phi), P = (P - k phi' P) / lambda.
    `forecast(n)` iterates the model n samples ahead from the last p (zeros before any data), each clipped at
    twice the largest |a| of the last `window` samples: an unstable fit is not trusted beyond the recent amplitude
    (over the last p samples alone that would clip a slow wave's forecast near its zero crossings)."""

    def __init__(self, order: int, forgetting: float, window: int):
        self.theta = np.zeros(order)
        self.P = np.eye(order) * 1e2
        self.lam = forgetting
        self.hist = np.zeros(order)   # the last p samples, newest first
        self.recent = collections.deque([0.0], maxlen=max(window, order))   # the last |a|

    def add(self, a: float) -> None:
        phi = self.hist
        Pphi = self.P @ phi
        k = Pphi / (self.lam + phi @ Pphi)
        self.theta = self.theta + k * (a - self.theta @ phi)
        self.P = (self.P - np.outer(k, Pphi)) / self.lam
        self.hist = np.concatenate([[a], self.hist[:-1]])
        self.recent.append(abs(a))

    def forecast(self, n: int) -> np.ndarray:
        th, h = self.theta.tolist(), self.hist.tolist()   # plain floats: n short dot products, every solve
        bound = 2.0 * max(self.recent)
        out = []
        for _ in range(n):
            a = sum(t * x for t, x in zip(th, h))
            a = bound if a > bound else (-bound if a < -bound else a)
            out.append(a)
            h = [a, *h[:-1]]
        return np.array(out)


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


def kanai_tajimi(omega: float, zeta: float, dt: float):
    """The filter x'' + 2 zeta omega x' + omega^2 x = -w, a_g = -(2 zeta omega x' + omega^2 x): its discrete
    transition at dt, its output row and its noise input (zero-order hold)."""
    A = np.array([[0.0, 1.0], [-omega**2, -2 * zeta * omega]])
    E = scipy.linalg.expm(np.block([[A, np.array([[0.0], [-1.0]])], [np.zeros((1, 3))]]) * dt)
    return E[:2, :2], np.array([-omega**2, -2 * zeta * omega]), E[:2, 2]


REFERENCE_STROKE_M = 1.5  # the damper stroke mpc.yaml's stroke limits were chosen for
NEAR_PEAK_S = 0.1         # how far ahead the last plan's roof is compared with the peak so far (near_peak_*)
MAX_HORIZON_BLOCKS = 1000  # the condensed QP's matrices grow with the square of the horizon: 0.8 GB at 1000


class MPC:
    name = "mpc"

    def __init__(self, params: dict | None = None, preview_s: float | None = None, identify: bool = False):
        self.p = params or load_params("mpc", PARAMS)
        self.preview_s = self.p["preview_s"] if preview_s is None else preview_s
        self.identify = identify  # on-line model updating (controllers/model_update.py): mpc-id, mpc-preview-id
        if self.preview_s > 0:
            self.name = "mpc-preview"
        if identify:
            self.name += "-id"
        # output names (atmd_mujoco/outputs.py): the table's accelerometer and the actuator's load cell are inputs
        self.sensors = ("roof_displacement", "roof_velocity", "stroke", "table_acc", "damper_force")

    # --- design (once per run, and again on an updated model) ---------------------------------------------------
    def reset(self, context: ControlContext) -> None:
        self.context = context
        self._design(context)
        self.updater = None
        if self.identify and context.nominal.hysteresis is None:  # fitted on the filter's sensors (self.C)
            self.updater = ModelUpdate(context.nominal, self.C, context.control_dt, self.p["identify_at_periods"],
                                       self.p["identify_accept"], self.p["identify_box"])

    def _design(self, context: ControlContext) -> None:
        p = self.p
        spec = context.nominal
        dt = context.control_dt
        out = spec.outputs()
        self.dt, self.u_max = dt, context.force_limit_N
        # the YAML's stroke limits are the 11-story's (s_max 1.5 m, where they were tuned): they scale with s_max
        self.stroke_scale = spec.stroke_limit_m / REFERENCE_STROKE_M
        self.N = N = p["block_periods"]
        self.solve_every = p["solve_every"]
        if N % self.solve_every:
            raise UserError(f"mpc: block_periods ({N}) must be a multiple of solve_every ({self.solve_every}) "
                            f"in controllers/params/mpc.yaml")
        # near the peak: re-solve every near_peak_solve_every periods while the last plan's roof over the next
        # NEAR_PEAK_S comes within near_peak_fraction of the peak measured so far (0: off)
        self.near_every = p["near_peak_solve_every"]
        if self.near_every and (N % self.near_every or self.near_every >= self.solve_every):
            raise UserError(f"mpc: near_peak_solve_every ({self.near_every}) must divide block_periods ({N}) and be "
                            f"below solve_every ({self.solve_every}) in controllers/params/mpc.yaml (0: off)")
        self.near = False
        self.preview = context.ground_preview
        if self.preview_s > 0 and self.preview is None:
            raise UserError("mpc-preview needs the ground acceleration ahead (run it through run or study)")
        self.whole = math.isinf(self.preview_s)
        design = nominal_design(context)  # the nominal model with the actuator's lag (its LQR gain is unused)
        self.ss, d = design.ss, design.disc
        lag, rate = context.actuator_lag_s, context.actuator_rate_limit_N_per_s
        self.alpha = 1.0 - math.exp(-dt / lag) if lag > 0 else 1.0
        self.step = rate * dt if math.isfinite(rate) else math.inf

        # the Kalman filter on z (2n states), force and ground acceleration known
        n2 = len(d.Gu)
        self.C = out.rows(self.sensors[:3])
        self.c_roof_z, self.c_stroke_z = self.C[0], self.C[2]
        self.c_rate_z = out.row("stroke_rate")
        Qn = p["sigma_process"] ** 2 * np.outer(d.Ga, d.Ga) + 1e-12 * np.eye(n2)
        Rn = np.diag(np.square(p["sigma_sensors"]))
        # a yielding building's residual drift: an offset d of the measured roof displacement, a random walk
        drift = p["residual_drift_sigma_m"] if spec.hysteresis is not None else 0.0
        self.L, self.L_drift = filter_gains(d.Phi, self.C, Qn, Rn, drift)
        self.Phi_z, self.G_f, self.G_a = d.Phi, d.Gu, d.Ga
        self.z_pred = np.zeros(n2)
        self.z_hat = self.z_pred
        self.d_hat = 0.0      # the residual drift's estimate (0 on an elastic building)
        self.f = 0.0          # the actuator's force over the last period (its load cell)
        self.a_prev = 0.0
        self.u = 0.0          # the command held
        self.k = 0
        self.peak = 0.0       # the largest measured |roof| so far (the peak term's floor)
        self.solves, self.iterations, self.solve_failures = 0, 0, 0
        self.solve_s = self.max_solve_s = 0.0

        if p["disturbance"] == "kanai-tajimi" and self.preview_s == 0:
            om, ze = p["kanai_tajimi"]
            self.kt = kanai_tajimi(om, ze, dt)
            Af, cf, gf = self.kt
            # the ground filter's own Kalman gain from the accelerometer (noise 1 % of 1 m/s^2: nearly exact)
            self.kt_L = kalman_gain(Af, cf[None, :], np.outer(gf, gf), np.array([[1e-4]]))
            self.kt_pred = np.zeros(2)
        else:
            self.kt = None
        self.ar = None
        if p["disturbance"] == "autoregressive" and self.preview_s == 0:
            self.ar = AutoRegressive(p["ar_order"], p["ar_forgetting"], window=round(p["horizon_s"] / (N * dt)))
            self.ar_acc = 0.0
        if self.whole:
            # the plan keeps the device's stroke guard from acting (it knows the guard it commands through)
            self.guard_cuts = None
            if context.stroke_guard:
                from atmd_mujoco.lp import GuardCuts  # noqa: PLC0415 (atmd_mujoco imports controllers)
                self.guard_cuts = GuardCuts(StrokeGuard(spec, lag, rate), self.c_stroke_z, self.c_rate_z)
            self.plan = np.zeros(0)
            self.first_plan_peak = None
            self.plan_start = 0
            self.last_forced = -10**9
            return

        # the block model on xi = [z; f_(k-1)] and the condensed QP
        Phi, Gu, Ga = design.Phi, design.Gu, design.Ga
        if len(Gu) == n2:  # no lag: append the force state anyway (f_(k-1) = u_(k-1), Phi's column is zero)
            Phi = np.block([[Phi, np.zeros((n2, 1))], [np.zeros((1, n2)), np.zeros((1, 1))]])
            Gu, Ga = np.append(Gu, 1.0), np.append(Ga, 0.0)
        nx = len(Gu)
        Phi_T, Gu_T, self.Ga_cols = block_model(Phi, Gu * self.u_max, Ga, N)  # command in units of u_max
        self.Phi_T, self.Gu_T = Phi_T, Gu_T
        horizon_s = max(p["horizon_s"], self.preview_s)
        H = max(1, int(round(horizon_s / (N * dt))))
        if H > MAX_HORIZON_BLOCKS:  # refused before the matrices are built, not after the memory runs out
            what = "a preview of" if self.preview_s > p["horizon_s"] else "horizon_s"
            raise UserError(f"mpc: {what} {horizon_s:g} s is {H} plan blocks of {N * dt * 1e3:g} ms, more than "
                            f"the {MAX_HORIZON_BLOCKS} the QP is built for (at most "
                            f"{MAX_HORIZON_BLOCKS * N * dt:g} s here); for the whole record known use "
                            f"mpc-preview:whole")
        self.H = H
        powers = [np.eye(nx)]
        for _ in range(H):
            powers.append(Phi_T @ powers[-1])
        O = np.stack(powers)                   # (H+1, nx, nx): xi_j = O_j xi_0 + M_j v + W_j
        M = np.zeros((H + 1, nx, H))
        for j in range(1, H + 1):
            M[j, :, :j] = np.stack([powers[j - 1 - i] @ Gu_T for i in range(j)], axis=1)
        c_roof, c_stroke = np.append(self.C[0], 0.0), np.append(self.C[2], 0.0)  # on xi = [z; f]
        e_f = np.zeros(nx)
        e_f[-1] = 1.0 / self.u_max
        self.c_roof, self.c_stroke, self.e_f = c_roof, c_stroke, e_f
        q = p["roof_weight"] / X_REF**2
        r = p["force_weight"]
        # the roof's velocity, per first-mode frequency: (v_roof / (w_1 X_REF))^2 weighs like (x_roof / X_REF)^2
        c_vel = np.append(self.C[1], 0.0) / spec.frequencies_rad_s[0]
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
        # the stroke guard's cap over the first guard_blocks blocks, linearised at each solve (_guard_rows): the
        # state, the actuator's force and the stroke's acceleration at the blocks' starts on [xi0; v]
        self.guard, self.Hg = None, min(H, p["guard_blocks"])
        if context.stroke_guard and self.Hg > 0:
            self.guard = StrokeGuard(spec, lag, rate)
            c_rate = np.append(self.c_rate_z, 0.0)
            e_u = np.zeros(nx)
            e_u[-1] = 1.0   # the actuator's force (N)
            ss = self.ss
            c_acc = np.append(ss.A.T @ self.c_rate_z, float(self.c_rate_z @ ss.B))
            self.guard_c = np.stack([c_stroke, c_rate, c_acc, e_u])      # (4, nx): s, v, a0 (less the ground), u_a
            self.guard_ag = float(self.c_rate_z @ ss.H)                  # the ground's share of a0
            self.guard_O = np.einsum("cx,jxy->jcy", self.guard_c, O[:self.Hg])   # (Hg, 4, nx)
            self.guard_M = np.einsum("cx,jxh->jch", self.guard_c, M[:self.Hg])   # (Hg, 4, H)
            rows_.append(np.zeros((2 * self.Hg, rows_[0].shape[1])))  # filled at each solve
        self.A = np.vstack(rows_)
        self.rate_b = (self.step / self.alpha / self.u_max) if math.isfinite(self.step) else 1e30
        self.s_lim = p["stroke_limit_m"] * self.stroke_scale
        import daqp  # noqa: PLC0415 (the solver is only needed by this controller)
        self.daqp = daqp
        if self.kt is not None:
            Af, cf, _ = self.kt
            rows, x = [], cf
            for _ in range(H * N):  # cf Af^i: the free response's samples from the filter's state
                rows.append(x)
                x = x @ Af
            self.kt_rows = np.array(rows)
        self.decay = np.exp(-np.arange(H * N) * dt / p["persistence_s"])
        # a forecast whose QP share is computed once (the share is linear in it) is a weighted sum of columns,
        # the weights from _forecast_weights at each solve: the fixed shapes, or the AR forecast's H block values,
        # each held over its block and fading
        columns = []
        if self.preview_s == 0 and self.kt is not None:
            columns = [self.kt_rows[:, 0], self.kt_rows[:, 1]]
        if self.preview_s == 0 and p["disturbance"] == "persistent":
            columns.append(self.decay)
        if self.ar is not None:
            columns = list((np.kron(np.eye(H), np.ones((N, 1))) * self.decay[:, None]).T)
        self.ground_basis = self._ground_terms(np.column_stack(columns)) if columns else None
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
        self.v_plan = np.zeros(H)   # the last solve's commands (the guard rows' linearisation point)
        self.plan_block = -1        # the block in which they were planned
        self.model = None

    # --- every control period ----------------------------------------------------------------------------------
    def update(self, y) -> float:
        y = np.asarray(y, dtype=float)
        if self.updater is not None:
            self.updater.observe(y)
            if self.updater.due(self.k):
                theta = self.updater.fit()
                if theta is not None:
                    self._redesign(theta)
        a_g, f_applied = float(y[3]), float(y[4])
        if self.k > 0:  # the time update, with the force the actuator really applied (its load cell)
            self.z_pred = self._predict(self.z_hat, f_applied, self.a_prev)
        self.f, self.a_prev = f_applied, a_g
        z_hat, self.d_hat = correct(self.z_pred, y[:3], self.C, self.L, self.L_drift, self.d_hat)
        self.z_hat = z_hat
        self.peak = max(self.peak, abs(float(y[0])))
        if self.kt is not None:
            Af, cf, _ = self.kt
            self.kt_hat = self.kt_pred + self.kt_L[:, 0] * (a_g - cf @ self.kt_pred)
            self.kt_pred = Af @ self.kt_hat
        if self.whole:
            u = self._follow_plan(z_hat)
        else:
            if self.ar is not None:
                self.ar_acc += a_g
                if (self.k + 1) % self.N == 0:  # one sample per block: its mean
                    self.ar.add(self.ar_acc / self.N)
                    self.ar_acc = 0.0
            if self.k % self.solve_every == 0 or (self.near and self.k % self.near_every == 0):
                self.u = self._solve(z_hat)
            u = self.u
        self.k += 1
        return u

    def _predict(self, z_hat: np.ndarray, f_applied: float, a_prev: float) -> np.ndarray:
        """The filter's time update over one control period: the force applied, the ground acceleration read."""
        return self.Phi_z @ z_hat + self.G_f * f_applied + self.G_a * a_prev

    def _forecast_weights(self) -> np.ndarray | None:
        """The causal forecast as its weights on ground_basis' columns (None: no forecast): the fixed shapes' (the
        Kanai-Tajimi filter's state, the present ground acceleration) or the autoregressive forecast's H block
        values."""
        kind = self.p["disturbance"]
        if kind == "kanai-tajimi":
            return self.kt_hat  # the filter's free response: kt_rows @ kt_hat
        if kind == "persistent":
            return np.array([self.a_prev])  # the present ground acceleration, fading (decay)
        if kind == "autoregressive":
            return self.ar.forecast(self.H)
        return None

    def _ground_share(self) -> np.ndarray | None:
        """The predicted ground motion's share of the QP (_ground_terms): of the true ground acceleration over the
        preview window for mpc-preview; of the causal forecast, from the terms computed at reset, for mpc."""
        if self.preview_s > 0:
            return self._ground_terms(self.preview.window(self.k, self.H * self.N))
        w = self._forecast_weights()
        return None if w is None else self.ground_basis @ w

    def _ground_terms(self, a: np.ndarray) -> np.ndarray:
        """The forecast a's share of the QP, stacked [linear term (H); stroke (H); force at the blocks' starts (H);
        roof (H)], from W_j (j = 0..H), the state the ground motion alone drives the block model to. a is one
        forecast (H N samples) or a matrix of them (H N, m): the share of each column."""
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

    def _solve(self, z_hat: np.ndarray) -> float:
        t0 = time.perf_counter()
        u = self._solve_qp(z_hat)
        dt = time.perf_counter() - t0
        self.solve_s += dt
        self.max_solve_s = max(self.max_solve_s, dt)
        return u

    def _solve_qp(self, z_hat: np.ndarray) -> float:
        xi0 = np.append(z_hat, self.f)
        H = self.H
        f_lin = self.F0 @ xi0
        stroke0, force0 = self.Os @ xi0, self.Of @ xi0
        g = self._ground_share()
        if g is not None:
            f_lin += g[:H]
            stroke0 = stroke0 + g[H:2 * H]
            force0 = force0 + g[2 * H:3 * H]
        b = self.rate_b
        bu = [np.ones(H), force0 + b, self.s_lim - stroke0]
        bl = [-np.ones(H), force0 - b, -self.s_lim - stroke0]
        roof = None
        if self.excess_w > 0 or self.near_every:  # the roof at the blocks' ends, no plan, per X_REF
            roof = (self.Or @ xi0 + (g[3 * H:4 * H] if g is not None else 0.0)) / X_REF
        if self.excess_w > 0:
            level = self.p["excess_fraction"] * self.peak / X_REF
            bu.append(level - roof)
            bl.append(-level - roof)
        A = None  # the constraint matrix changes only with the guard's rows (DAQP refactors it when given)
        if self.guard is not None:
            rows, b_g = self._guard_rows(xi0, g)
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
        self.solves += 1
        self.iterations += int(info.get("iterations", 0)) if isinstance(info, dict) else 0
        if flag < 0:  # keep the present force (always feasible); counted in the summary's signals
            self.solve_failures += 1
            return self.f
        self.v_plan = np.clip(v[:H], -1.0, 1.0)
        self.plan_block = self.k // self.N
        if self.near_every:
            n = self.near_blocks
            ahead = self.Mr_x[:n] @ self.v_plan + roof[:n]
            self.near = bool(np.abs(ahead).max() > self.p["near_peak_fraction"] * self.peak / X_REF)
        return float(self.v_plan[0]) * self.u_max

    def _guard_rows(self, xi0: np.ndarray, g: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """The stroke guard's cap at the first Hg blocks' starts as rows R v <= b (both sides): StrokeGuard.cut
        linearised at the last solve's commands, shifted by the block boundaries passed since, at blocks within one
        h_zone of the cap (the others, and where the guard would pass any force, get an empty row).
        q_j = (s, v, a0, u_a)_j = Q0_j xi0 + Q_j v (+ the forecast's share), and the command u_j = u_max v_j. Over
        the first blocks only: a cap linearised far along an open-loop prediction binds where the closed loop never
        goes (measured: over the whole 0.82 s horizon Northridge's peak rises 3 %)."""
        gd, Hg, F = self.guard, self.Hg, self.u_max
        q0 = self.guard_O @ xi0                                   # (Hg, 4)
        if g is not None:
            q0[:, :3] += g[4 * self.H:].reshape(Hg, 3)
        # the block boundaries passed since that plan: 1 at a boundary, 0 between them, more after failed solves
        shift = min(self.k // self.N - self.plan_block, self.H)
        v_lin = np.append(self.v_plan[shift:], [self.v_plan[-1]] * shift)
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

    def _follow_plan(self, z_hat: np.ndarray) -> float:
        """The whole-record LP, re-solved every replan_s from the state, the force and the peak so far."""
        p = self.p
        i = self.k - self.plan_start
        off_plan = 0 < i <= len(self.plan) and abs(self.f - self.plan[i - 1]) > p["replan_off_plan_N"] \
            and self.k - self.last_forced >= round(p["replan_min_s"] / self.dt)
        if self.k == 0 or i >= round(p["replan_s"] / self.dt) or i >= len(self.plan) or off_plan:
            if off_plan:  # the guard changed the force: the plan's state is not the building's any more
                self.last_forced = self.k
            self._replan(z_hat)
            i = 0
        target = self.plan[i] if i < len(self.plan) else 0.0
        # the command whose lagged response is the target force: f_k = f_(k-1) + alpha (u - f_(k-1))
        u = self.f + (target - self.f) / self.alpha
        return min(max(u, -self.u_max), self.u_max)

    def _replan(self, z_hat: np.ndarray) -> None:
        from atmd_mujoco.lp import GuardPoints, LPIterations, peak_lp  # noqa: PLC0415 (atmd_mujoco imports us)
        from atmd_mujoco.statespace import simulate  # noqa: PLC0415
        t0 = time.perf_counter()
        p, dt = self.p, self.dt
        m_c = max(1, int(round(p["lp_grid_s"] / dt)))
        ag = self.preview.accel[self.k:]
        J = (len(ag) - 1) // m_c
        rest = self.plan[self.k - self.plan_start:]  # what the last plan still has ahead
        self.plan_start = self.k
        if J < 1:
            self.plan = np.zeros(0)
            return
        free = simulate(self.ss, dt, ag[:J * m_c + 1], z0=z_hat)
        z_free = np.hstack([free.x[m_c::m_c], free.v[m_c::m_c]])[:J]  # the grid points' states only
        roof_free, stroke_free = z_free @ self.c_roof_z, z_free @ self.c_stroke_z
        r_step = self.step / self.u_max
        try:
            lp = peak_lp(self.ss, dt, m_c, roof_free, stroke_free, self.u_max,
                         p["lp_stroke_limit_m"] * self.stroke_scale, r_step, self.alpha,
                         self.alpha < 1.0 or math.isfinite(r_step), a0=self.f, c_roof=self.c_roof_z,
                         c_stroke=self.c_stroke_z, guard=self.guard_cuts,
                         guard_at=GuardPoints(z_free, ag[m_c::m_c][:J], self.k),
                         presolve=False, iterations=LPIterations(*p["lp_iterations"]))
            self.plan = lp.force
            if self.k == 0:  # from rest, the whole record ahead: the least grid peak of a plan this device passes
                self.first_plan_peak = lp.peak_m
        except ArithmeticError:  # HiGHS failed (or ran out of iterations): keep to the last plan, else hold the force
            self.solve_failures += 1
            self.plan = rest if len(rest) else np.full(J * m_c, self.f)
        self.solves += 1
        took = time.perf_counter() - t0
        self.solve_s += took
        self.max_solve_s = max(self.max_solve_s, took)

    # what a redesign on an updated model carries over: the run so far (its time, peak, force and command, the
    # forecast's fit, the counters, the last plan and the guard's cuts); the rest is the model's and _design rebuilds it
    RUN_STATE = ("k", "peak", "f", "a_prev", "u", "near", "ar", "ar_acc", "kt_pred", "solves", "iterations",
                 "solve_failures", "solve_s", "max_solve_s", "v_plan", "plan_block", "plan", "plan_start",
                 "first_plan_peak", "last_forced", "guard_cuts")

    def _redesign(self, theta: np.ndarray) -> None:
        """The controller designed again on the description with the updated factors (the filter, the QP or the
        LP's model), and the new filter run over the record so far to the last period's estimate (this period's
        update then goes on as usual)."""
        run = {name: getattr(self, name) for name in self.RUN_STATE if hasattr(self, name)}
        self._design(replace(self.context, nominal=updated(self.context.nominal, theta)))
        for name, value in run.items():
            setattr(self, name, value)
        rows = self.updater.rows[:-1]  # through the last period; this one's is the update in progress
        z_hat, d_hat = np.zeros(len(self.G_f)), 0.0
        for i, row in enumerate(rows):
            z_pred = self._predict(z_hat, row[4], rows[i - 1][3]) if i else z_hat
            z_hat, d_hat = correct(z_pred, row[:3], self.C, self.L, self.L_drift, d_hat)
        self.z_hat, self.d_hat = z_hat, d_hat

    def signals(self) -> dict:
        return {"roof_estimate_m": float(self.z_hat[self.C[0].argmax()]) + self.d_hat}

    def stats(self) -> dict:
        return {"solves": self.solves, "solve_failures": self.solve_failures, "solve_s": self.solve_s,
                "max_solve_s": self.max_solve_s,
                "mean_iterations": self.iterations / self.solves if self.solves else 0.0,
                **({"first_plan_peak_m": self.first_plan_peak} if self.whole else {}),
                **({"guard_lp_rounds": self.guard_cuts.rounds, "guard_cuts": self.guard_cuts.cuts}
                   if self.whole and self.guard_cuts is not None else {}),
                **({"model_factors": self.updater.theta.tolist(), "model_updates": self.updater.updates,
                    "model_fit_s": self.updater.fit_s, "model_fits": self.updater.fits}
                   if self.updater is not None else {})}


def preview_variant(arg: str, identify: bool = False) -> MPC:
    """mpc-preview:<seconds> or mpc-preview:whole (mpc-preview-id:..., with on-line model updating)."""
    if arg == "whole":
        return MPC(preview_s=math.inf, identify=identify)
    try:
        seconds = float(arg)
    except ValueError:
        seconds = math.nan
    if not math.isfinite(seconds) or seconds < 0:
        base = "mpc-preview-id" if identify else "mpc-preview"
        raise UserError(f"{base}:{arg}: the preview must be a number of seconds >= 0 or 'whole' "
                        f"(for example {base}:0.5)")
    return MPC(preview_s=seconds, identify=identify)


register("mpc", MPC, "constrained MPC (QP, DAQP) on the nominal model with the actuator's lag and rate limit, "
         "Kalman-filtered from roof displacement, roof velocity, stroke and the table's accelerometer")
register("mpc-preview", lambda: preview_variant("whole"), "mpc told the ground acceleration ahead "
         "(mpc-preview:<seconds>, mpc-preview:whole = the bound's LP re-solved with a shrinking horizon; not causal)",
         in_default=False, variant=preview_variant)
register("mpc-id", lambda: MPC(identify=True), "mpc with on-line model updating: the building's mass, stiffness and "
         "damping factors fitted to its sensors after 1, 2, 4, 8 and 16 first-mode periods, the controller "
         "redesigned on each fit taken (controllers/model_update.py)", in_default=False)
register("mpc-preview-id", lambda: preview_variant("whole", identify=True), "mpc-preview with mpc-id's model "
         "updating (mpc-preview-id:<seconds>, mpc-preview-id:whole; not causal)", in_default=False,
         variant=lambda arg: preview_variant(arg, identify=True))
