"""`fopid`: fractional-order PID on the roof displacement, u = Kp e + Ki D^-lambda e + Kd D^mu e, e = -x_roof.

The fractional operators are Grunwald-Letnikov with a bounded memory of MEMORY_S seconds (the short-memory
principle):  D^a f(t_k) ~= h^-a sum_{j=0}^{L} w_j f(t_{k-j}),  w_0 = 1,  w_j = w_{j-1} (1 - (a + 1) / j),
with h the control period; a = -lambda gives the fractional integral. Gains are given normalised, as they are
tuned: Kp = kp u_max / E_REF, Ki = ki u_max / E_REF, Kd = kd u_max / E_REF (E_REF = 0.1 m, time in s).
Sensors: the roof displacement only. Gains and orders come from controllers/params/fopid.yaml, the result of
`python -m atmd_mujoco.tune fopid` (differential evolution on El Centro,
device as built and ideal, and Kobe's first 15 s, as built; nominal plant; see atmd_mujoco/tune.py).
"""
from __future__ import annotations

import numpy as np

from .base import ControlContext, Controller, register
from .params import load_params, number

PARAMS = {"kp": number(), "ki": number(), "kd": number(), "lambda": number(positive=True), "mu": number(positive=True)}

E_REF = 0.1
MEMORY_S = 2.0


def gl_weights(alpha: float, n: int) -> np.ndarray:
    """w_j = (-1)^j binom(alpha, j), j = 0..n-1, by the recursion w_j = w_{j-1} (1 - (alpha + 1) / j)."""
    w = np.empty(n)
    w[0] = 1.0
    for j in range(1, n):
        w[j] = w[j - 1] * (1.0 - (alpha + 1.0) / j)
    return w


class GrunwaldLetnikov:
    """D^alpha of a sampled signal, one sample at a time, with a memory of n samples (ring buffer, doubled so that
    the newest-first window is always one contiguous slice)."""

    def __init__(self, alpha: float, h: float, n: int):
        self.w_rev = (gl_weights(alpha, n) * h ** (-alpha))[::-1].copy()  # oldest first, as the window
        self.n = n
        self.buf = np.zeros(2 * n)
        self.i = n  # next write position in the upper half; the window is buf[i - n + 1 : i + 1] reversed

    def __call__(self, x: float) -> float:
        i = self.i
        self.buf[i] = x
        self.buf[i - self.n] = x
        window = self.buf[i - self.n + 1:i + 1]  # oldest .. newest
        self.i = i + 1 if i + 1 < 2 * self.n else self.n
        return float(self.w_rev @ window)


class FOPID(Controller):
    name = "fopid"

    def __init__(self, kp=None, ki=None, kd=None, lam=None, mu=None):
        self.given = {"kp": kp, "ki": ki, "kd": kd, "lambda": lam, "mu": mu}  # None: the building's file's
        self.sensors = ("roof_displacement",)  # output names (atmd_mujoco/outputs.py)

    def reset(self, context: ControlContext) -> None:
        p = self.given
        if any(v is None for v in p.values()):
            p = load_params("fopid", PARAMS, context.nominal) | {k: v for k, v in p.items() if v is not None}
        self.kp, self.ki, self.kd, self.lam, self.mu = p["kp"], p["ki"], p["kd"], p["lambda"], p["mu"]
        h = context.control_dt
        n = max(2, int(round(MEMORY_S / h)))
        g = context.force_limit_N / E_REF
        self.Kp, self.Ki, self.Kd = self.kp * g, self.ki * g, self.kd * g
        self.integral = GrunwaldLetnikov(-self.lam, h, n)
        self.derivative = GrunwaldLetnikov(self.mu, h, n)
        self.parts = (0.0, 0.0, 0.0)

    def update(self, y) -> float:
        e = -float(y[0])
        p, i, d = self.Kp * e, self.Ki * self.integral(e), self.Kd * self.derivative(e)
        self.parts = (p, i, d)
        return p + i + d

    def signals(self) -> dict:
        return {"P": self.parts[0], "I": self.parts[1], "D": self.parts[2]}


register("fopid", FOPID, "fractional-order PID on the roof displacement (Grunwald-Letnikov), tuned on El Centro "
         "and Kobe's first 15 s (controllers/params/fopid.yaml)", params="fopid")
