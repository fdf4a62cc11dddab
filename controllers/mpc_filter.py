"""mpc's state estimate: a steady-state Kalman filter on the nominal building at the control period dt (zero-order
hold), with the measured ground acceleration a_g and the measured actuator force f as known inputs:

    z_pred,k = Phi z_hat,k-1 + G_f f_k-1 + G_a a_g,k-1,   z_hat,k = z_pred,k + L (y_k - C z_pred,k)

y the roof displacement, roof velocity and stroke; process noise sigma_process (m/s^2) through the ground-influence
vector (what the held sample misses, and the model's error), measurement noise sigma_sensors. With a drift sigma
(a building whose stories can yield) the filter also estimates the residual drift as a slowly varying offset d of
the measured roof displacement, a random walk (d_k = d_k-1 + w, std drift_sigma_m per control period; offset-free
MPC): y_roof = C_roof z + d (controllers/lqg.py, filter_gains and correct). The force is measured, not estimated,
so a stroke-guard correction does not throw the estimate off.
"""
from __future__ import annotations

import numpy as np

from .lqg import correct, filter_gains


class StateFilter:
    """`update(y)` every control period, y = (roof displacement, roof velocity, stroke, table acceleration, load
    cell): the estimate z_hat after it (and d_hat, the roof's offset; 0 without a drift sigma). `f` and `a_g` are
    the last readings of the load cell and the table's accelerometer, the known inputs of the next time update."""

    def __init__(self, Phi: np.ndarray, G_f: np.ndarray, G_a: np.ndarray, C: np.ndarray, sigma_process: float,
                 sigma_sensors, drift_sigma_m: float = 0.0):
        n2 = len(G_f)
        Qn = sigma_process ** 2 * np.outer(G_a, G_a) + 1e-12 * np.eye(n2)
        Rn = np.diag(np.square(sigma_sensors))
        self.L, self.L_drift = filter_gains(Phi, C, Qn, Rn, drift_sigma_m)
        self.Phi, self.G_f, self.G_a, self.C = Phi, G_f, G_a, C
        self.z_pred = np.zeros(n2)
        self.z_hat = self.z_pred
        self.d_hat = 0.0   # the residual drift's estimate (0 on an elastic building)
        self.f = 0.0       # the actuator's force over the last period (its load cell)
        self.a_g = 0.0     # the table's last reading
        self.started = False

    def predict(self, z_hat: np.ndarray, f_applied: float, a_g: float) -> np.ndarray:
        """The time update over one control period: the force applied, the ground acceleration read."""
        return self.Phi @ z_hat + self.G_f * f_applied + self.G_a * a_g

    def update(self, y) -> np.ndarray:
        """The time update with the force the actuator really applied (its load cell; none at the first period),
        then the measurement update with this period's readings."""
        a_g, f_applied = float(y[3]), float(y[4])
        if self.started:
            self.z_pred = self.predict(self.z_hat, f_applied, self.a_g)
        self.started = True
        self.f, self.a_g = f_applied, a_g
        self.z_hat, self.d_hat = correct(self.z_pred, y[:3], self.C, self.L, self.L_drift, self.d_hat)
        return self.z_hat

    def rerun(self, rows) -> None:
        """The filter run from rest over a record of readings (each as update takes them), to the estimate after the
        last: how a filter designed again on an updated model catches up with the run so far."""
        for row in rows:
            self.update(row)

    @property
    def roof_estimate_m(self) -> float:
        """The estimated roof displacement relative to the ground, the offset included."""
        return float(self.z_hat[self.C[0].argmax()]) + self.d_hat
