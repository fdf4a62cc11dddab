"""A linear control law declared as such, so that the loop can evaluate it natively (atmd_mujoco/native.py).

Per control period, from the readings y (the controller's sensors, in its order) and the state x:

    v = C x + D y,   u = clip(v, -u_clip, u_clip),   x <- A x + B y + E u,   returns u,

and each named signal s = Sx x + Sy y (x before the update) is what the controller's `signals()` says after it.
The clip inside the recursion is a controller's own model of its saturated force (lqr's actuator state, lqg's
prediction with the force it applies); u_clip = inf for a law without it. `evaluate` runs the law in Python: the
declaration's test against the controller's own `update`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class LinearLaw:
    A: np.ndarray  # (nx, nx)
    B: np.ndarray  # (nx, ny)
    C: np.ndarray  # (nx,)
    D: np.ndarray  # (ny,)
    E: np.ndarray  # (nx,)
    x0: np.ndarray  # (nx,) the state after reset
    u_clip: float = math.inf
    signals: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)  # name: (Sx (nx,), Sy (ny,))

    @classmethod
    def static(cls, D, u_clip: float = math.inf) -> "LinearLaw":
        """u = clip(D y): no state."""
        D = np.asarray(D, dtype=float)
        return cls(np.zeros((0, 0)), np.zeros((0, len(D))), np.zeros(0), D, np.zeros(0), np.zeros(0), u_clip)

    def evaluate(self, Y: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The forces (and signals) for the readings Y (K, ny) of K successive periods."""
        x = self.x0.copy()
        u_out, sig = np.empty(len(Y)), {k: np.empty(len(Y)) for k in self.signals}
        for k, y in enumerate(Y):
            for name, (sx, sy) in self.signals.items():
                sig[name][k] = sx @ x + sy @ y
            v = self.C @ x + self.D @ y
            u = min(max(v, -self.u_clip), self.u_clip)
            x = self.A @ x + self.B @ y + self.E * u
            u_out[k] = u
        return u_out, sig
