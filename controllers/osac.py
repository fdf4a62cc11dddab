"""`osac`: online simple adaptive control (SAC in the implicit-reference-model form, gains tuned by an EKF).

Plant output (normalised, dimensionless):  y_p = - sum_i c_i s_i / s_ref,i  over the sensors in `sensors` (default
the roof displacement and velocity, with refs 0.1 m and 0.5 m/s; the blend c is in controllers/params/osac.yaml).
Reference model (bounded):  y_m = y_p while |y_p| < Y_max, else sign(y_p) Y_max;  x_m = [integral of y_m; y_m].
Error e_y = y_m - y_p;  r = [e_y; x_m];  control  u = u_max (K_I + K_p) r,  with
    dK_I/dt = e_y r' Gamma_I - sigma K_I,     K_p = e_y r' Gamma_p          (Gamma_I, Gamma_p scalar gains)
integrated once per control period (explicit Euler). With the default Y_max = 0, y_m = x_m = 0, so u = K(t) e_y
with e_y = -y_p: a gain that grows with the error energy and leaks back with sigma.
Anti-windup: while the force saturates, K_I is not integrated further (conditional integration).
Gain projection: K_I is kept within +-K_max and the total gain K_I + K_p within K_max (`K_max` in the YAML). Why:
the EKF's one-step target always asks for more gain, and without a cap K_I grew for the whole record (El Centro:
16.6 at 60 s, gamma_I at its box, sigma falling to 0.008); the nominal loop's slowest decay rate falls with the gain
(-0.27 1/s at K = 1, -0.07 at K = 30, with the actuator's 20 ms lag), and with the force saturated the high-gain
loop acts as a relay and sustained a +-5 cm limit cycle after the quake (RMS 3.4 cm over the last 10 s of a 30 s
free-vibration tail). K_max is the largest gain that leaves no such cycle (measured: see osac.yaml).

"Online": theta = (log Gamma_I, log Gamma_p, log sigma) is tuned during the record by an extended Kalman filter
whose state is theta (random walk, covariance Q_theta per step) and whose measurement is the plant output one
identification period T later, linearised in theta by the local model  d y_p(t + T) / d u(t) = T b_hat / u_max:
the SAC assumption that the sign of the output's response to the force is known (b_hat > 0: the force raises y_p,
so u = -K y_p opposes it),
nothing else about the building. The target measurement is y_p = 0 (the reference model's), so each EKF step is
theta += G (0 - y_p) with H = T b_hat (d u / d theta) / u_max, d u / d theta carried through K_I's integration by
forward sensitivities. theta is kept within [theta_min, theta_max] (a box in the YAML) so that no gain explodes; a
non-finite value trips the loop's fallback to the passive TMD.
The EKF runs at the identification period `ekf_dt` (default 20 ms: over one 1 ms step the force moves the roof by
micrometres, lost against decimetres of response), the SAC law at every control period.
"""
from __future__ import annotations

import math

import numpy as np

from atmd_mujoco import UserError
from .base import ControlContext, Controller, Diverged, register
from .params import load_params, names, number, numbers, params_path

PARAMS = {  # what controllers/params/osac.yaml must hold (documented there)
    "sensors": names, "refs": numbers(item=number(positive=True)), "blend": numbers(), "Y_max": number(low=0.0),
    "gamma_I": number(positive=True), "gamma_p": number(positive=True), "sigma": number(positive=True),
    "theta_box": numbers(2, numbers(3, number(positive=True))), "ekf_dt": number(positive=True),
    "ekf_P0": numbers(3, number(positive=True)), "ekf_Q": numbers(3, number(low=0.0)),
    "ekf_R": number(positive=True), "b_hat": number(), "K_max": number(positive=True),
}


class OSAC(Controller):
    name = "osac"

    def __init__(self, params: dict | None = None, ekf: bool = True):
        p = params or load_params("osac", PARAMS)
        if not len(p["sensors"]) == len(p["refs"]) == len(p["blend"]):
            raise UserError(f"controller 'osac': {params_path('osac')}: sensors, refs and blend must have the same "
                            f"length, got {len(p['sensors'])}, {len(p['refs'])}, {len(p['blend'])}")
        self.p = p
        self.ekf_on = ekf
        self.sensors = tuple(p["sensors"])  # output names (atmd_mujoco/outputs.py), e.g. roof_displacement

    def reset(self, context: ControlContext) -> None:
        p = self.p
        self.c = [float(b) / float(r) for b, r in zip(p["blend"], p["refs"])]
        self.u_max = context.force_limit_N
        self.dt = context.control_dt
        self.y_max = float(p["Y_max"])
        self.theta = np.log([p["gamma_I"], p["gamma_p"], p["sigma"]]).astype(float)
        self.theta_lo = np.log(p["theta_box"][0])
        self.theta_hi = np.log(p["theta_box"][1])
        self.P = np.diag(np.square(p["ekf_P0"])).astype(float)
        self.Qt = np.diag(np.square(p["ekf_Q"])).astype(float)
        self.R = float(p["ekf_R"]) ** 2
        self.b_hat = float(p["b_hat"])
        self.K_max = float(p["K_max"])
        self.ekf_every = max(1, int(round(p["ekf_dt"] / self.dt)))
        self.gains = tuple(float(v) for v in np.exp(self.theta))
        self.K_I = [0.0, 0.0, 0.0]
        self.S = [[0.0] * 3 for _ in range(3)]   # d K_I / d theta (rows: K_I components, columns: theta)
        self.int_ym = 0.0
        self.k = 0
        self.u = 0.0
        self.e = 0.0
        self.saturated = False
        self.du_dtheta = np.zeros(3)

    def update(self, y) -> float:
        # plain floats: this runs every millisecond and numpy's per-call overhead on 3-vectors would dominate
        c = self.c
        yp = -sum(c[i] * y[i] for i in range(len(c)))
        if self.y_max > 0.0:
            ym = yp if abs(yp) < self.y_max else math.copysign(self.y_max, yp)
        else:
            ym = 0.0
        self.int_ym += ym * self.dt
        e = ym - yp
        r = (e, self.int_ym, ym)
        g_I, g_p, sigma = self.gains
        if self.ekf_on and self.k > 0 and self.k % self.ekf_every == 0:
            self._ekf_step(yp)  # compares the output with what the last identification step expected
            g_I, g_p, sigma = self.gains
        K_I = self.K_I
        er = (e * r[0], e * r[1], e * r[2])
        K_max = self.K_max
        gains = [K_I[i] + er[i] * g_p for i in range(3)]
        capped = [g if -K_max <= g <= K_max else math.copysign(K_max, g) for g in gains]
        u_norm = sum(capped[i] * r[i] for i in range(3))
        u = u_norm * self.u_max
        self.saturated = abs(u) >= self.u_max
        u = max(-self.u_max, min(self.u_max, u))
        if self.k % self.ekf_every == 0:  # d u / d theta, for the next EKF step (zero in saturation)
            if self.saturated:
                self.du_dtheta = np.zeros(3)
            else:
                S = self.S
                self.du_dtheta = np.array([sum(S[i][j] * r[i] for i in range(3)) for j in range(3)])
                self.du_dtheta[1] += g_p * sum(er[i] * r[i] for i in range(3))
        if not self.saturated:  # conditional integration: no wind-up against the force limit
            dt = self.dt
            S = self.S
            for i in range(3):
                S[i][0] += dt * (er[i] * g_I - sigma * S[i][0])
                S[i][1] += dt * (-sigma * S[i][1])
                S[i][2] += dt * (-sigma * S[i][2] - sigma * K_I[i])
            K_I = [K_I[i] + dt * (er[i] * g_I - sigma * K_I[i]) for i in range(3)]
            for i in range(3):  # projection: at the cap K_I stops, and so does its sensitivity
                if abs(K_I[i]) > K_max:
                    K_I[i] = math.copysign(K_max, K_I[i])
                    S[i][0] = S[i][1] = S[i][2] = 0.0
            self.K_I = K_I
        self.e = e
        self.u = u
        self.k += 1
        return u

    def _ekf_step(self, yp: float) -> None:
        H = self.ekf_every * self.dt * self.b_hat * self.du_dtheta  # d y_p(t + T) / d theta
        P = self.P + self.Qt
        s = self.R + H @ P @ H
        gain = P @ H / s
        self.theta = np.clip(self.theta + gain * (0.0 - yp), self.theta_lo, self.theta_hi)
        self.P = P - np.outer(gain, H @ P)
        self.gains = tuple(float(v) for v in np.exp(self.theta))
        if not all(math.isfinite(v) for v in self.gains):
            raise Diverged("osac: the EKF's gains became non-finite")

    def signals(self) -> dict:
        g_I, g_p, sigma = self.gains
        return {"gamma_I": float(g_I), "gamma_p": float(g_p), "sigma": float(sigma), "K_I": float(self.K_I[0]),
                "e_y": self.e, "force_N": self.u}


class SACFixed(OSAC):
    """The same SAC with the EKF off: Gamma_I, Gamma_p and sigma stay at their initial values (the ablation)."""
    name = "sac-fixed"

    def __init__(self, params: dict | None = None):
        super().__init__(params, ekf=False)


register("osac", OSAC, "online simple adaptive control: SAC on roof motion, gains tuned by an EKF")
register("sac-fixed", SACFixed, "SAC with the EKF off (ablation of osac)", in_default=False)
