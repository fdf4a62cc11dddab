"""On-line model updating for a model-based controller (`mpc-id`, `mpc-preview-id`, controllers/mpc.py): the
building's three correction factors theta = (dM, dK, dC), M = (1 + dM) M_0, K = (1 + dK) K_0, C = (1 + dC) C_0 of
the designer's description (the dampers kept), fitted to what the sensors have recorded so far.

These are the global correction factors of model updating, and also the family the testbed's perturbed plants are
drawn from (atmd_mujoco/spec.py, Plant): on those plants the structure is exact and, the sensors being noise-free
by default, so is the fit after a second of record. That is an optimistic structure, and its results say what an
identified model is worth, not what identification costs. A real building departs from its model story by story
(study model_update_stories): the fit then finds the three-factor building nearest it (docs/mpc.md).

The fit, at each time t_K of `at_periods` (in the designer's first-mode periods: a fit over about one period keeps
a frequency error of 25 % within a quarter cycle of phase, the output error's convex basin around the truth, and
each later fit starts from the last; on the 11-story building 0.95, 1.9, 3.8, 7.6 and 15.2 s), an output error
over every 5th control period of the record so far:

    theta = argmin_{|theta_i| <= box}  sum_k sum_c ((y_c,k - y_c(t_k; theta)) / max_k |y_c,k|)^2

y the roof displacement, roof velocity and stroke; y(t; theta) the exact response (atmd_mujoco.statespace) of the
description with theta, from rest, to the measured ground acceleration and the measured force over each period
(the load cell). The table's accelerometer reads late (in this testbed by one physics step: a_g(t_k - h) at step
k), so the ground acceleration at t_k is taken as (1 - lam) r_k + lam r_(k+1) from the readings r, and the latency
lam (in control periods: lam dt = h) is fitted with the factors, within [0, 1] (1 at the default stepping, 0.2 on
the laboratory model's 0.2 ms step). The fit is taken when its cost is below `accept` times that of the model in
use (at the fitted latency, which is kept either way) and it moves a factor by more than 0.5 %: on the designer's
own building the model never moves. A yielding building is not fitted (the elastic family cannot describe its
hysteresis).
"""
from __future__ import annotations

import time

import numpy as np
from scipy.optimize import least_squares

from atmd_mujoco.spec import BuildingSpec, Plant
from atmd_mujoco.statespace import simulate, state_space
from atmd_mujoco.structure import structural_matrices

EVERY = 5          # the residual's sampling, in control periods (the response is smooth at 1 ms)
LEAST_MOVE = 0.005  # a fit that moves no factor by more than this keeps the model (and the controller's design)


def updated(spec: BuildingSpec, theta) -> BuildingSpec:
    """The designer's description with the correction factors theta = (dM, dK, dC)."""
    return spec.perturbed(Plant("identified", *(float(t) for t in theta)))


class ModelUpdate:
    """The sensors' record and the fits. `observe(y)` every control period (y: roof displacement, roof velocity,
    stroke, table acceleration, load cell); `due(k)` at the fit times; `fit()` returns new factors or None."""

    def __init__(self, spec: BuildingSpec, C: np.ndarray, dt: float, at_periods, accept: float, box: float):
        self.spec, self.C, self.dt = spec, C, dt
        period = 2.0 * np.pi / spec.frequencies_rad_s[0]
        self.at = {max(1, int(round(n * period / dt))) for n in at_periods}
        self.accept, self.box = accept, box
        self.theta = np.zeros(3)
        self.lam = 1.0  # the accelerometer's latency, in control periods
        self.rows: list[np.ndarray] = []
        self.fits: list[dict] = []
        self.updates = 0
        self.fit_s = 0.0

    def observe(self, y: np.ndarray) -> None:
        self.rows.append(np.array(y[:5], dtype=float))

    def due(self, k: int) -> bool:
        return k in self.at

    def response(self, theta, ag: np.ndarray, f: np.ndarray) -> np.ndarray:
        """y(t_k; theta) at the samples of ag (the force f held over each period between them)."""
        ss = state_space(structural_matrices(updated(self.spec, theta), with_tmd=True))
        r = simulate(ss, self.dt, ag, u=f)
        return np.hstack([r.x, r.v]) @ self.C.T

    def fit(self) -> np.ndarray | None:
        t0 = time.perf_counter()
        rows = np.array(self.rows)
        r, f, y = rows[:, 3], rows[1:-1, 4], rows[:-1, :3]  # aligned: the force over [t_k, t_(k+1)), y_k
        scale = np.abs(y).max(axis=0) + 1e-12

        def residual(q):  # q = (dM, dK, dC, lam)
            ag = (1.0 - q[3]) * r[:-1] + q[3] * r[1:]
            return ((self.response(q[:3], ag, f) - y) / scale)[::EVERY].ravel()
        b = self.box
        sol = least_squares(residual, np.append(self.theta, self.lam), bounds=([-b, -b, -b, 0.0], [b, b, b, 1.0]),
                            x_scale=0.1, ftol=1e-12, xtol=1e-12, gtol=1e-12)
        cost, theta = 2.0 * float(sol.cost), sol.x[:3]
        r_now = residual(np.append(self.theta, sol.x[3]))  # the model in use, at the fitted latency
        cost_now = float(r_now @ r_now)
        take = cost < self.accept * cost_now and float(np.abs(theta - self.theta).max()) > LEAST_MOVE
        self.fits.append({"t_s": (len(rows) - 1) * self.dt, "factors": [float(v) for v in theta],
                          "latency": float(sol.x[3]), "cost": cost, "cost_before": cost_now, "taken": bool(take)})
        self.lam = float(sol.x[3])
        self.fit_s += time.perf_counter() - t0
        if not take:
            return None
        self.theta = np.array(theta)
        self.updates += 1
        return self.theta
