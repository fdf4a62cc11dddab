"""`osmc`: optimal sliding mode control, full-state like `lqr`, designed on the nominal model.

Sliding surface  s = S z  with S = B' P, P the continuous Riccati solution for the `lqr` weights (Q, r): on
s = 0 the motion is the LQR-optimal reduced motion (Yang et al. 1995). Control law, with the ground acceleration
unknown:
    u = lambda u_eq + u_sw,   u_eq = -(S B)^-1 S A z,   u_sw = -eta u_max sat(s / phi)
The switching term has amplitude eta u_max (default eta = 1) and a boundary layer |s| < phi against chattering,
phi = |S e_roof| * layer (the surface value of a roof displacement of `layer_roof_m`). With lambda = 1 (the textbook
law) and no disturbance, outside the layer ds/dt = -(S B) eta u_max: the surface is reached in finite time
|s_0| / ((S B) eta u_max) (the test pins this down). Default lambda = 0.1: the full equivalent control is a
high-gain state feedback that, saturated at u_max on the strong records, sustains a limit cycle (measured: a 35 cm
roof oscillation that persists for the rest of Kobe and Northridge after the ground is quiet); weighted by 0.1 the
switching term dominates and the loop settles (Kobe peak roof 22.1 cm, Northridge 23.9 cm, El Centro 4.6 cm,
Hachinohe 5.2 cm; lambda = 0: 22.1, 23.0, 4.6, 5.2; lambda = 0.3: 24.5, 25.9, 4.6, 5.3).
Sensors: every floor's displacement and velocity and the TMD's (as `lqr`). The force is clipped at the limit.
On a device with an actuator lag tau (the device as built) the design model is augmented with the applied force f,
f' = (u - f) / tau, and f is tracked from the commanded force as the actuator applies it per control period (as
`lqr` does): the surface, the equivalent control and the layer are those of the augmented model. The actuator's
rate limit (the switching term asks for +-u_max across a thin layer) is met by a wider layer: 10 cm of roof
(default), measured on the device as built, peak roof El Centro / Kobe / Northridge / Hachinohe (cm): layer 1 cm
6.28 / 31.65 / 22.97 / 5.53, 3 cm 5.53 / 31.68 / 23.21 / 5.34, 10 cm 5.35 / 31.65 / 22.94 / 5.11 (lambda = 0.1;
lambda = 0.3 with 10 cm: 5.12 / 30.27 / 24.69 / 5.14). The numbers above the device paragraph are the ideal
device's with a 1 cm layer.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from atmd_mujoco.device import actuator_alpha
from atmd_mujoco.statespace import state_space
from atmd_mujoco.structure import structural_matrices

from .base import ControlContext, Controller, register
from .lqr import lqr_weights


def sliding_surface(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: float) -> np.ndarray:
    """S = B' P with P from A'P + P A - P B R^-1 B' P + Q = 0."""
    P = scipy.linalg.solve_continuous_are(A, B.reshape(-1, 1), Q, np.array([[R]]))
    return B @ P


class OSMC(Controller):
    name = "osmc"

    def __init__(self, eta: float = 1.0, layer_roof_m: float = 0.1, rho: float = 0.5, eq_weight: float = 0.1):
        self.eta, self.layer_roof_m, self.rho, self.eq_weight = eta, layer_roof_m, rho, eq_weight
        self.sensors: tuple[str, ...] = ()
        self.alpha = 1.0  # no actuator model until reset says otherwise

    def sensors_for(self, nominal) -> tuple[str, ...]:
        """The full state, as lqr's."""
        return nominal.outputs().state_names()

    def reset(self, context: ControlContext) -> None:
        mats = structural_matrices(context.nominal)
        out = context.nominal.outputs()
        ss = state_space(mats)
        Q, R = lqr_weights(mats, context, self.rho)
        A, B = ss.A, ss.B
        tau = context.actuator_lag_s
        self.alpha = actuator_alpha(context.control_dt, tau)
        if tau > 0:  # augmented with the applied force f: f' = (u - f) / tau
            nz = len(B)
            A = np.block([[A, B[:, None]], [np.zeros((1, nz)), np.array([[-1.0 / tau]])]])
            B = np.append(np.zeros(nz), 1.0 / tau)
            Q = np.pad(Q, ((0, 1), (0, 1)))
        self.configure(A, B, sliding_surface(A, B, Q, R), context.force_limit_N,
                       roof_index=out["roof_displacement"].dof)
        self.sensors = self.sensors_for(context.nominal)
        self.u_max = context.force_limit_N
        self.f = 0.0  # the applied force as the actuator model tracks it

    def configure(self, A, B, S, u_max: float, roof_index: int) -> None:
        self.S = S
        self.SB = float(S @ B)
        self.k_eq = self.eq_weight * (S @ A) / self.SB  # lambda u_eq = -k_eq z
        self.u_sw = self.eta * u_max
        self.phi = abs(S[roof_index]) * self.layer_roof_m
        self.s = 0.0

    def update(self, y) -> float:
        if self.alpha < 1.0:
            y = np.append(y, self.f)
        self.s = s = float(self.S @ y)
        sat = s / self.phi
        sat = 1.0 if sat > 1.0 else (-1.0 if sat < -1.0 else sat)
        u = -float(self.k_eq @ y) - self.u_sw * sat
        if self.alpha < 1.0:
            self.f += self.alpha * (min(max(u, -self.u_max), self.u_max) - self.f)
        return u

    def signals(self) -> dict:
        return {"sliding_variable": self.s}


register("osmc", OSMC, "optimal sliding mode: LQR-designed surface, equivalent control + boundary-layer switching")
