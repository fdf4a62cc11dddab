"""`lqr`: full-state linear-quadratic regulator, designed on the nominal model (an idealised reference).

Sensors: every floor's displacement and velocity relative to the ground and the TMD's (disp_1..n, disp_tmd,
vel_1..n, vel_tmd): the state z = [x; x'] of the analytic model. The gain is designed once, on the *nominal*
building, for the control period (discrete-time Riccati equation with the zero-order-hold model), and is kept when
the plant is perturbed.

Cost  J = sum_k (x_roof,k / X_REF)^2 + (u_k / (rho u_max))^2,  X_REF = 1 cm: the roof displacement is what the
comparison measures, and a force of rho u_max costs as much as 1 cm of roof displacement. rho = 0.5 (default) puts
the peak force at the limit on all four benchmark records. Measured on the nominal plant against the passive TMD
(peak roof / average of floor peaks): El Centro -29% / -20%, Northridge -8% / -20%, Kobe -44% / -39%,
Hachinohe -45% / -40%, with peak strokes 0.6, 1.6, 2.3 and 0.7 m (Northridge and Kobe beyond s_max = 1.5 m: no end
stops here). Weights tried and rejected: the structure's energy Q = blockdiag(K, M) (peak force well below the limit
on the far-field records and worse than passive on El Centro), the sum of all floors' squared displacements
(worse than passive on Northridge's roof). The force is clipped at the limit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from atmd_mujoco.device import actuator_alpha
from atmd_mujoco.statespace import discretise, state_space
from atmd_mujoco.structure import structural_matrices

from .base import ControlContext, Controller, register
from .linear import LinearLaw


def lqr_gain(Phi: np.ndarray, Gamma: np.ndarray, Q: np.ndarray, R: float) -> tuple[np.ndarray, np.ndarray]:
    """Discrete LQR: P = Phi' P Phi - Phi' P G (R + G' P G)^-1 G' P Phi + Q,  u = -K z,  K = (R + G'PG)^-1 G'P Phi."""
    G = Gamma.reshape(-1, 1)
    P = scipy.linalg.solve_discrete_are(Phi, G, Q, np.array([[R]]))
    K = np.linalg.solve(R + G.T @ P @ G, G.T @ P @ Phi)
    return K.ravel(), P


@dataclass(frozen=True)
class NominalDesign:
    ss: object        # continuous state space of the nominal building with its TMD
    disc: object      # its zero-order-hold discretisation at the control period
    K: np.ndarray     # LQR gain, u = -K xi
    P: np.ndarray     # Riccati solution
    Phi: np.ndarray   # the design model xi_{k+1} = Phi xi_k + Gu u_k + Ga a_k: xi = z, or [z; f_{k-1}] with the
    Gu: np.ndarray    # actuator's lag (f_k = (1 - alpha) f_{k-1} + alpha u_k is the force applied over period k)
    Ga: np.ndarray
    alpha: float      # 1 without a lag


X_REF = 0.01  # m
STROKE_WEIGHT = 0.0  # weight of (stroke / s_max)^2 against (x_roof / X_REF)^2 (see the module docstring)
AMD_STROKE_WEIGHT = 1.0  # the least stroke weight for a damper without a spring (an active mass driver)


def lqr_weights(mats, context: ControlContext, rho: float, stroke_weight: float = STROKE_WEIGHT
                ) -> tuple[np.ndarray, float]:
    """Q = e_roof e_roof' / X_REF^2 + w e_s e_s' / s_max^2 on z = [x; x'], r = 1 / (rho u_max)^2."""
    Q = np.zeros((2 * mats.n_dof, 2 * mats.n_dof))
    out = context.nominal.outputs(mats.with_tmd)
    e_r = out.row("roof_displacement")
    Q += np.outer(e_r, e_r) / X_REF**2
    if mats.with_tmd and context.nominal.active.stiffness_N_per_m == 0:
        # an active mass driver has no spring: its position is a pole at z = 1 that the roof alone does not see,
        # and the Riccati equation needs every such pole weighted (its stroke, as much as 1 cm of roof at s_max)
        stroke_weight = max(stroke_weight, AMD_STROKE_WEIGHT)
    if mats.with_tmd and stroke_weight > 0:
        e_s = out.row("stroke")
        Q += stroke_weight * np.outer(e_s, e_s) / context.nominal.stroke_limit_m**2
    return Q, 1.0 / (rho * context.force_limit_N) ** 2


def nominal_design(context: ControlContext, rho: float = 0.5, stroke_weight: float = STROKE_WEIGHT) -> NominalDesign:
    """The nominal discrete model at the control period, with the actuator's lag when the device has one, and the
    LQR gain with the documented weights."""
    mats = structural_matrices(context.nominal)
    ss = state_space(mats)
    d = discretise(ss, context.control_dt)
    Q, R = lqr_weights(mats, context, rho, stroke_weight)
    Phi, Gu, Ga, alpha = d.Phi, d.Gu, d.Ga, 1.0
    if context.actuator_lag_s > 0:
        alpha = actuator_alpha(context.control_dt, context.actuator_lag_s)
        nz = len(Gu)
        Phi = np.block([[d.Phi, (1 - alpha) * d.Gu[:, None]], [np.zeros((1, nz)), np.array([[1 - alpha]])]])
        Gu = np.append(alpha * d.Gu, alpha)
        Ga = np.append(d.Ga, 0.0)
        Q = np.block([[Q, np.zeros((nz, 1))], [np.zeros((1, nz)), np.zeros((1, 1))]])
    K, P = lqr_gain(Phi, Gu, Q, R)
    return NominalDesign(ss, d, K, P, Phi, Gu, Ga, alpha)


class LQR(Controller):
    name = "lqr"

    def __init__(self, rho: float = 0.5):
        self.rho = rho
        self.sensors: tuple[str, ...] = ()

    def sensors_for(self, nominal) -> tuple[str, ...]:
        """The full state: every floor's and damper's displacement and velocity."""
        return nominal.outputs().state_names()

    def reset(self, context: ControlContext) -> None:
        design = nominal_design(context, self.rho)
        self.sensors = self.sensors_for(context.nominal)
        nz = len(self.sensors)
        self.K, self.K_f, self.alpha = design.K[:nz], design.K[nz:], design.alpha
        self.u_max = context.force_limit_N
        self.f = 0.0  # the actuator's force as the design model predicts it (f_{k-1})

    def update(self, y) -> float:
        u = -float(self.K @ y)
        if len(self.K_f):
            u -= float(self.K_f[0]) * self.f
            u = min(max(u, -self.u_max), self.u_max)
            self.f += self.alpha * (u - self.f)
        return u

    def linear_law(self) -> LinearLaw:
        """u = -K y (ideal actuator), or with the actuator's lag the state f: u = clip(-K y - K_f f),
        f <- (1 - alpha) f + alpha u (controllers/linear.py)."""
        if not len(self.K_f):
            return LinearLaw.static(-self.K)
        return LinearLaw(A=np.array([[1.0 - self.alpha]]), B=np.zeros((1, len(self.K))), C=-self.K_f[:1],
                         D=-self.K, E=np.array([self.alpha]), x0=np.array([self.f]), u_clip=self.u_max)


register("lqr", LQR, "full-state LQR on the nominal model (all floors' displacements and velocities)")
