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

from atmd_mujoco.statespace import discretise, state_space
from atmd_mujoco.structure import structural_matrices

from .base import ControlContext, register


def lqr_gain(Phi: np.ndarray, Gamma: np.ndarray, Q: np.ndarray, R: float) -> tuple[np.ndarray, np.ndarray]:
    """Discrete LQR: P = Phi' P Phi - Phi' P G (R + G' P G)^-1 G' P Phi + Q,  u = -K z,  K = (R + G'PG)^-1 G'P Phi."""
    G = Gamma.reshape(-1, 1)
    P = scipy.linalg.solve_discrete_are(Phi, G, Q, np.array([[R]]))
    K = np.linalg.solve(R + G.T @ P @ G, G.T @ P @ Phi)
    return K.ravel(), P


def state_sensors(n_floors: int) -> tuple[str, ...]:
    return tuple([f"disp_{i + 1}" for i in range(n_floors)] + ["disp_tmd"] +
                 [f"vel_{i + 1}" for i in range(n_floors)] + ["vel_tmd"])


@dataclass(frozen=True)
class NominalDesign:
    ss: object      # continuous state space of the nominal building with its TMD
    disc: object    # its zero-order-hold discretisation at the control period
    K: np.ndarray   # LQR gain, u = -K z
    P: np.ndarray   # Riccati solution


X_REF = 0.01  # m


def lqr_weights(mats, context: ControlContext, rho: float) -> tuple[np.ndarray, float]:
    """Q = e_roof e_roof' / X_REF^2 on z = [x; x'], r = 1 / (rho u_max)^2: the documented weights."""
    Q = np.zeros((2 * mats.n_dof, 2 * mats.n_dof))
    roof = context.nominal.n_floors - 1
    Q[roof, roof] = 1.0 / X_REF**2
    return Q, 1.0 / (rho * context.force_limit_N) ** 2


def nominal_design(context: ControlContext, rho: float = 0.5) -> NominalDesign:
    """The nominal discrete model at the control period and the LQR gain with the documented weights."""
    mats = structural_matrices(context.nominal)
    ss = state_space(mats)
    d = discretise(ss, context.control_dt)
    Q, R = lqr_weights(mats, context, rho)
    K, P = lqr_gain(d.Phi, d.Gu, Q, R)
    return NominalDesign(ss, d, K, P)


class LQR:
    name = "lqr"

    def __init__(self, rho: float = 0.5):
        self.rho = rho
        self.sensors: tuple[str, ...] = ()

    def reset(self, context: ControlContext) -> None:
        self.K = nominal_design(context, self.rho).K
        self.sensors = state_sensors(context.nominal.n_floors)

    def update(self, y) -> float:
        return -float(self.K @ y)


register("lqr", LQR, "full-state LQR on the nominal model (all floors' displacements and velocities)")
