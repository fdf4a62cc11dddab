"""`mpc`: constrained linear model-predictive control on the nominal model; `mpc-preview`: the same controller told
the next P seconds of the ground acceleration (an early-warning system's view); `mpc-preview:whole`: told the whole
record, it follows the bound's own LP instead of a QP.

Sensors: roof displacement and velocity relative to the ground, the damper's stroke, the shaking table's (the
foundation's) accelerometer, and the actuator's load cell (a hydraulic actuator closes its force loop on one):
disp_n, vel_n, stroke, table_acc, damper_force. Parameters: controllers/params/mpc.yaml. The parts, each a module
with its own equations and tests:

- the state: a Kalman filter on the nominal building with the force and the ground acceleration as measured
  inputs, and on a building whose stories can yield the residual drift as an offset of the roof
  (controllers/mpc_filter.py, StateFilter). The plan regulates the motion about the permanent set that the force
  can move (the excess term's peak so far stays the measured one); the prediction runs the actuator's model
  forward from the measured force (f_k = f_(k-1) + alpha (u_k - f_(k-1)), alpha = 1 - exp(-dt / lag), the rate
  limit a constraint);
- the ground motion ahead: the causal forecast (controllers/mpc_forecast.py, Forecast: `disturbance`), or for
  `mpc-preview` the true ground acceleration over the preview window, zero beyond it;
- the plan: the condensed QP over H blocks of N = block_periods control periods, the command held over each
  (controllers/mpc_qp.py, BlockQP), re-optimised every solve_every control periods (a divisor of N) and its first
  command held until then, and every near_peak_solve_every periods while the last plan's roof over the next
  NEAR_PEAK_S comes within near_peak_fraction of the peak measured so far (solve_due: the cycle that may set the
  peak gets the faster feedback; 0: off). On a device with a stroke guard the QP's guard rows are linearised about
  the last plan shifted by the blocks passed since (the controller knows the guard it commands through, and the
  guard then seldom has to change its force);
- `mpc-preview:whole`'s plan and follower: the whole-record LP re-solved from the estimate
  (controllers/mpc_follower.py, WholeRecordFollower);
- `mpc-id` and `mpc-preview-id:<P or whole>`: on-line model updating (controllers/model_update.py): at the fit
  times the building's mass, stiffness and damping factors are fitted to the record of the sensors, and on a fit
  taken the model's parts (the filter, the QP or the follower's model) are designed again on the fitted model, the
  run's state carried over and the new filter run over the record so far.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from atmd_mujoco import UserError
from atmd_mujoco.device import StrokeGuard, actuator_alpha

from .base import ControlContext, Controller, register
from .lqr import nominal_design
from .model_update import ModelUpdate, updated
from .mpc_filter import StateFilter
from .mpc_follower import WholeRecordFollower
from .mpc_forecast import DISTURBANCES, Forecast
from .mpc_qp import BlockQP, plan_blocks, shifted
from .params import fraction, integer, load_params, number, numbers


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


def solve_due(k: int, solve_every: int, near_every: int, near: bool) -> bool:
    """Whether the plan is re-optimised at control period k: every solve_every periods, and every near_every while
    the last plan came near the peak (near_every 0: never)."""
    return k % solve_every == 0 or (near and k % near_every == 0)


def linearisation_plan(v_plan: np.ndarray, plan_block: int, k: int, N: int) -> np.ndarray:
    """The last plan (made in block plan_block) as seen at control period k, about which the QP's guard rows are
    linearised: shifted by the block boundaries passed since (1 at a boundary, 0 between them, more after failed
    solves)."""
    return shifted(v_plan, min(k // N - plan_block, len(v_plan)))


class MPC(Controller):
    """The parts of the module docstring, designed at reset on the nominal model (and again on an updated one):
    `filter`, `forecast` (None with a preview), `qp` (None for the whole record) or `follower` (the whole record
    only), `updater` (mpc-id only)."""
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

    def reset(self, context: ControlContext) -> None:
        p = self.p
        self.context = context
        dt = context.control_dt
        self.dt, self.u_max = dt, context.force_limit_N
        self.N = N = p["block_periods"]
        self.solve_every = p["solve_every"]
        if N % self.solve_every:
            raise UserError(f"mpc: block_periods ({N}) must be a multiple of solve_every ({self.solve_every}) "
                            f"in controllers/params/mpc.yaml")
        self.near_every = p["near_peak_solve_every"]
        if self.near_every and (N % self.near_every or self.near_every >= self.solve_every):
            raise UserError(f"mpc: near_peak_solve_every ({self.near_every}) must divide block_periods ({N}) and be "
                            f"below solve_every ({self.solve_every}) in controllers/params/mpc.yaml (0: off)")
        self.preview = context.ground_preview
        if self.preview_s > 0 and self.preview is None:
            raise UserError("mpc-preview needs the ground acceleration ahead (run it through run or study)")
        self.whole = math.isinf(self.preview_s)
        lag, rate = context.actuator_lag_s, context.actuator_rate_limit_N_per_s
        self.alpha = actuator_alpha(dt, lag)
        self.step = rate * dt if math.isfinite(rate) else math.inf
        # the run's state: its time, the peak measured so far, the command held and the last plan
        self.k = 0
        self.peak = 0.0
        self.u = 0.0
        self.near = False
        self.forecast = self.qp = self.follower = None
        if not self.whole:
            self.H = plan_blocks(p["horizon_s"], self.preview_s, N, dt)
            if self.preview_s == 0:
                self.forecast = Forecast(p["disturbance"], self.H, N, dt, p["persistence_s"], p["kanai_tajimi"],
                                         p["ar_order"], p["ar_forgetting"],
                                         ar_window=round(p["horizon_s"] / (N * dt)))
            self.v_plan = np.zeros(self.H)   # the last solve's commands (the guard rows' linearisation point)
            self.plan_block = -1             # the block in which they were planned
            self.solves, self.iterations, self.solve_failures = 0, 0, 0
            self.solve_s = self.max_solve_s = 0.0
        self._design(context.nominal)
        self.updater = None
        if self.identify and context.nominal.hysteresis is None:  # fitted on the filter's sensors
            self.updater = ModelUpdate(context.nominal, self.filter.C, dt, p["identify_at_periods"],
                                       p["identify_accept"], p["identify_box"])

    def _design(self, spec) -> None:
        """The model's parts on the description spec: the filter, and the QP or the follower's model."""
        p, context = self.p, self.context
        design = nominal_design(replace(context, nominal=spec))  # the model with the actuator's lag (LQR unused)
        d = design.disc
        C = spec.outputs().rows(self.sensors[:3])
        # a yielding building's residual drift: an offset d of the measured roof displacement, a random walk
        drift = p["residual_drift_sigma_m"] if spec.hysteresis is not None else 0.0
        self.filter = StateFilter(d.Phi, d.Gu, d.Ga, C, p["sigma_process"], p["sigma_sensors"], drift)
        guard = None
        if context.stroke_guard:
            guard = StrokeGuard(spec, context.actuator_lag_s, context.actuator_rate_limit_N_per_s)
        if self.whole:
            if self.follower is None:
                self.follower = WholeRecordFollower(design.ss, spec, p, self.preview.accel, dt=self.dt,
                                                    u_max=self.u_max, alpha=self.alpha, step=self.step,
                                                    stroke_guard=guard)
            else:  # the plan and the guard's cuts carry on
                self.follower.redesign(design.ss, spec)
            return
        self.qp = BlockQP(design, spec, p, u_max=self.u_max, dt=self.dt, alpha=self.alpha, step=self.step, H=self.H,
                          N=self.N, stroke_guard=guard,
                          basis=None if self.forecast is None else self.forecast.basis)

    # --- every control period ----------------------------------------------------------------------------------
    def update(self, y) -> float:
        y = np.asarray(y, dtype=float)
        if self.updater is not None:
            self.updater.observe(y)
            if self.updater.due(self.k):
                theta = self.updater.fit()
                if theta is not None:
                    self._redesign(theta)
        z_hat = self.filter.update(y)
        self.peak = max(self.peak, abs(float(y[0])))
        if self.forecast is not None:
            self.forecast.observe(float(y[3]), self.k)
        if self.whole:
            u = self.follower.command(self.k, z_hat, self.filter.f)
        else:
            if solve_due(self.k, self.solve_every, self.near_every, self.near):
                self.u = self._solve(z_hat)
            u = self.u
        self.k += 1
        return u

    def _ground_share(self) -> np.ndarray | None:
        """The ground motion's share of the QP: of the true ground acceleration over the preview window for
        mpc-preview; of the causal forecast, from the shares of its columns, for mpc."""
        if self.preview_s > 0:
            return self.qp.ground_terms(self.preview.window(self.k, self.H * self.N))
        w = None if self.forecast is None else self.forecast.weights()
        return None if w is None else self.qp.forecast_terms(w)

    def _solve(self, z_hat: np.ndarray) -> float:
        """The QP from the estimate and the measured force; on a failed solve the present force is kept (always
        feasible; counted in the summary's signals)."""
        t0 = time.perf_counter()
        xi0 = np.append(z_hat, self.filter.f)
        v_lin = linearisation_plan(self.v_plan, self.plan_block, self.k, self.N)
        sol = self.qp.solve(xi0, self._ground_share(), self.peak, v_lin)
        self.solves += 1
        self.iterations += sol.iterations
        if sol.v is None:
            self.solve_failures += 1
            u = self.filter.f
        else:
            self.v_plan, self.plan_block, self.near = sol.v, self.k // self.N, sol.near
            u = float(sol.v[0]) * self.u_max
        took = time.perf_counter() - t0
        self.solve_s += took
        self.max_solve_s = max(self.max_solve_s, took)
        return u

    def _redesign(self, theta: np.ndarray) -> None:
        """The model's parts designed again on the description with the updated factors, and the new filter run
        over the record so far to the last period's estimate (this period's update then goes on as usual)."""
        self._design(updated(self.context.nominal, theta))
        self.filter.rerun(self.updater.rows[:-1])  # through the last period; this one's is the update in progress

    def signals(self) -> dict:
        return {"roof_estimate_m": self.filter.roof_estimate_m}

    def stats(self) -> dict:
        if self.whole:
            solver = self.follower.stats()
        else:
            solver = {"solves": self.solves, "solve_failures": self.solve_failures, "solve_s": self.solve_s,
                      "max_solve_s": self.max_solve_s,
                      "mean_iterations": self.iterations / self.solves if self.solves else 0.0}
        return {**solver,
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
