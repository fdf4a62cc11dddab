"""`lqr`: full-state linear-quadratic regulator, designed on the nominal model (an idealised reference).

Sensors: every floor's displacement and velocity relative to the ground and the TMD's (disp_1..n, disp_tmd,
vel_1..n, vel_tmd): the state z = [x; x'] of the analytic model. The gain is designed once, on the *nominal*
building, for the control period (discrete-time Riccati equation with the zero-order-hold model), and is kept when
the plant is perturbed.

Cost  J = sum_k z_k' Q z_k + r u_k^2  with Q = blockdiag(K, M) of the nominal building with its TMD (twice the
structure's strain plus kinetic energy: weighs every story's drift and every mass's velocity) and
r = 0.01 k_roof / (rho u_max)^2 (a force rho u_max costs as much as 1 cm of roof-story drift). rho = 3 (default)
puts the peak force at the limit on the strong records (1.07 MN on Northridge, 1.03 MN on Kobe; 0.37 MN on El
Centro); the force is clipped at the limit. Larger rho saturates more and gains little (measured: rho = 10 and 30
lower Kobe's peak roof displacement by 2% and 3% more).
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


def lqr_weights(mats, context: ControlContext, rho: float) -> tuple[np.ndarray, float]:
    """Q = blockdiag(K, M), r = 0.01 k_roof / (rho u_max)^2: the documented weights."""
    Q = scipy.linalg.block_diag(mats.K, mats.M)
    k_roof = context.nominal.story_stiffness_N_per_m[-1]
    return Q, k_roof / (rho * context.force_limit_N) ** 2 * 1e-2  # 1 cm of roof drift costs as much as rho u_max


def nominal_design(context: ControlContext, rho: float = 3.0) -> NominalDesign:
    """The nominal discrete model at the control period and the LQR gain with the documented weights."""
    mats = structural_matrices(context.nominal)
    ss = state_space(mats)
    d = discretise(ss, context.control_dt)
    Q, R = lqr_weights(mats, context, rho)
    K, P = lqr_gain(d.Phi, d.Gu, Q, R)
    return NominalDesign(ss, d, K, P)


class LQR:
    name = "lqr"

    def __init__(self, rho: float = 3.0):
        self.rho = rho
        self.sensors: tuple[str, ...] = ()

    def reset(self, context: ControlContext) -> None:
        self.K = nominal_design(context, self.rho).K
        self.sensors = state_sensors(context.nominal.n_floors)

    def update(self, y) -> float:
        return -float(self.K @ y)


register("lqr", LQR, "full-state LQR on the nominal model (all floors' displacements and velocities)")
