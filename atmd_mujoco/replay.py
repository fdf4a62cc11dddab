"""`bound` and `bound-ideal` as a run's force: the clairvoyant bound's LP force (atmd_mujoco/bound.py), one value
per control period, played through the control callback (and by sim through mujoco.rollout, open loop), so that
the MuJoCo run of the bound is checked like any controller's."""
from __future__ import annotations

import numpy as np

from controllers.base import Controller

from . import UserError


class Replay(Controller):
    """Plays a precomputed force history (one value per control period) through the control callback."""
    name = "bound"
    sensors: tuple[str, ...] = ()

    def __init__(self, force: np.ndarray, control_dt: float):
        self.force, self.control_dt = force, control_dt

    def reset(self, context) -> None:
        if abs(context.control_dt - self.control_dt) > 1e-12:
            raise UserError(f"the bound was computed for a control period of {self.control_dt} s")
        self.k = 0

    def update(self, y) -> float:
        k = self.k
        self.k += 1
        return float(self.force[k]) if k < len(self.force) else 0.0

    def open_loop_force(self, n: int) -> np.ndarray:
        """The forces of the first n control periods (what update returns one by one): sim replays them through
        mujoco.rollout."""
        out = np.zeros(n)
        m = min(n, len(self.force))
        out[:m] = self.force[:m]
        return out
