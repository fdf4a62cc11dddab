"""`lqg`: the `lqr` gain on the state estimated by a steady-state Kalman filter, both on the nominal model (with
the device's actuator lag in the model, as the `lqr` design has it: without it, the filter predicted with the force
it commanded while the actuator applied a lagged one, and the loop sustained a 2 mm, near-full-force cycle after
every record).

Sensors: roof displacement and velocity relative to the ground and the TMD stroke (vel_n, disp_n, stroke): what
a real building can run. The filter's model is the nominal building at the control period (zero-order hold), with
the unmeasured ground acceleration as process noise (standard deviation SIGMA_GROUND m/s^2 entering through the
ground-influence vector) and measurement noise SIGMA_SENSORS (1 cm, 10 cm/s, 1 cm). These are design values, not
the sensors' datasheet: they set how fast the filter trusts its measurements, and so how robust the loop is to the
nominal model's error. With 1 mm, 1 cm/s, 1 mm the linear closed loop (filter and gain on the nominal building, the
plant perturbed) is unstable over the study's uncertainty box: spectral radius per period 1.00049 at dM -15 %,
dK +25 % (model 3), 1.00032 on model 2, where a plant mode lands near 4.1 Hz; after every record lqg kept a
740-770 kN limit cycle on both. At 10x (a slower filter) the box's worst is 0.99962 (5x: 1.00007, 7x: 0.99986);
measured, 80 s runs of the four records on the six plants: 24 of 24 at rest (below 10 kN rms over 70-80 s), against
16 of 24, and nominal peaks El Centro 5.75 -> 5.80, Northridge 22.71 -> 21.28, Kobe 33.53 -> 32.46, Hachinohe
5.56 -> 5.71 cm. The estimator is the
predictor-corrector form:  z_hat = z_pred + L (y - C z_pred);  u = clip(-K z_hat);  z_pred' = Phi z_hat + Gamma u.
It uses the force it actually applies (clipped at the limit), so the estimate does not wind up in saturation.
On a building whose stories can yield the filter also estimates the residual drift as an offset of the measured
roof displacement (`filter_gains`, as mpc's): the elastic model cannot explain a roof at rest away from zero, and
without the offset lqg pushed a steady 425 kN against Kobe's permanent set (61 kN with the faster filter).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from .base import ControlContext, Controller, register
from .linear import LinearLaw
from .lqr import nominal_design

SIGMA_GROUND = 3.0  # m/s^2
RESIDUAL_DRIFT_SIGMA = 1e-5  # m per control period: a yielding building's residual drift (mpc's, mpc.yaml)
SIGMA_SENSORS = (1e-2, 1e-1, 1e-2)  # roof displacement (m), roof velocity (m/s), stroke (m): design values (above)


def kalman_gain(Phi: np.ndarray, C: np.ndarray, Qn: np.ndarray, Rn: np.ndarray) -> np.ndarray:
    """Steady-state measurement-update gain L = P C' (C P C' + Rn)^-1, P the a-priori covariance."""
    P = scipy.linalg.solve_discrete_are(Phi.T, C.T, Qn, Rn)
    return P @ C.T @ np.linalg.inv(C @ P @ C.T + Rn)


def filter_gains(Phi: np.ndarray, C: np.ndarray, Qn: np.ndarray, Rn: np.ndarray, drift_sigma: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray | None]:
    """(L, L_drift): the Kalman gain of the state, and with drift_sigma > 0 that of a yielding building's residual
    drift, an offset d of the first measurement (the roof displacement) that walks randomly (offset-free
    estimation):  y = C z + [d, 0, 0],  d_k = d_k-1 + w,  std(w) = drift_sigma per period.  L_drift is None
    without it. The update:  e = y - C z_pred - [d, 0, 0];  z_hat = z_pred + L e;  d += L_drift e."""
    if drift_sigma <= 0:
        return kalman_gain(Phi, C, Qn, Rn), None
    n = len(Phi)
    offset = np.zeros(len(C))
    offset[0] = 1.0
    L = kalman_gain(scipy.linalg.block_diag(Phi, 1.0), np.column_stack([C, offset]),
                    scipy.linalg.block_diag(Qn, drift_sigma**2), Rn)
    return L[:n], L[n]


def correct(z_pred: np.ndarray, y, C: np.ndarray, L: np.ndarray, L_drift: np.ndarray | None, d_hat: float
            ) -> tuple[np.ndarray, float]:
    """The measurement update of `filter_gains`' filter, (z_hat, d_hat):  e = y - C z_pred - [d, 0, 0];
    z_hat = z_pred + L e;  d += L_drift e  (d stays 0 without L_drift)."""
    e = np.asarray(y, dtype=float) - C @ z_pred
    if L_drift is not None:
        e[0] -= d_hat  # d_pred = d_hat: a random walk
        d_hat += float(L_drift @ e)
    return z_pred + L @ e, d_hat


class LQG(Controller):
    name = "lqg"

    def __init__(self, rho: float = 0.5):
        self.rho = rho
        self.sensors = ("roof_displacement", "roof_velocity", "stroke")

    def reset(self, context: ControlContext) -> None:
        design = nominal_design(context, self.rho)
        nx = len(design.Gu)  # 2 n, plus the actuator's force when the device has a lag
        C = context.nominal.outputs().rows(self.sensors)
        C = np.pad(C, ((0, 0), (0, nx - C.shape[1])))
        Qn = SIGMA_GROUND**2 * np.outer(design.Ga, design.Ga) + 1e-12 * np.eye(nx)
        Rn = np.diag(np.square(SIGMA_SENSORS))
        drift = RESIDUAL_DRIFT_SIGMA if context.nominal.hysteresis is not None else 0.0
        self.L, self.L_drift = filter_gains(design.Phi, C, Qn, Rn, drift)
        self.K, self.C, self.Phi, self.Gu = design.K, C, design.Phi, design.Gu
        self.u_max = context.force_limit_N
        self.z_pred = np.zeros(nx)
        self.z_hat = self.z_pred
        self.d_hat = 0.0  # the residual drift's estimate (0 on an elastic building)

    def update(self, y) -> float:
        z_hat, self.d_hat = correct(self.z_pred, y, self.C, self.L, self.L_drift, self.d_hat)
        u = min(max(-float(self.K @ z_hat), -self.u_max), self.u_max)
        self.z_pred = self.Phi @ z_hat + self.Gu * u
        self.z_hat = z_hat
        return u

    def linear_law(self) -> LinearLaw:
        """The filter and gain on the state x = [z_pred; d] (controllers/linear.py): with e0 = [1, 0, 0] (the drift's
        offset of the roof displacement, zero without L_drift) and G = I - L C,
        z_hat = G z_pred - L e0 d + L y,  u = clip(-K z_hat),  z_pred <- Phi z_hat + Gu u,
        d <- d + L_drift (y - C z_pred - e0 d)."""
        nz, ny = len(self.z_pred), len(self.sensors)
        e0 = np.zeros(ny)
        e0[0] = 1.0
        Ld = self.L_drift if self.L_drift is not None else np.zeros(ny)
        on = 1.0 if self.L_drift is not None else 0.0
        Zx = np.column_stack([np.eye(nz) - self.L @ self.C, -on * (self.L @ e0)])  # z_hat = Zx x + L y
        Dx = np.append(-Ld @ self.C, 1.0 - Ld @ e0)                               # d_new = Dx x + Ld y
        A = np.vstack([self.Phi @ Zx, Dx])
        B = np.vstack([self.Phi @ self.L, Ld])
        i = self.C[0].argmax()
        return LinearLaw(A=A, B=B, C=-self.K @ Zx, D=-self.K @ self.L, E=np.append(self.Gu, 0.0),
                         x0=np.append(self.z_pred, self.d_hat), u_clip=self.u_max,
                         signals={"roof_estimate_m": (Zx[i] + Dx, self.L[i] + Ld)})

    def signals(self) -> dict:
        return {"roof_estimate_m": float(self.z_hat[self.C[0].argmax()]) + self.d_hat}


register("lqg", LQG, "LQR gain + Kalman filter from roof displacement, roof velocity and stroke")
