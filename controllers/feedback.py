"""`velocity-feedback`: the simplest closed loop, u = g_v * m_T * w_1 * (roof velocity).

Not a design from the literature: a transparent reference that exercises the control callback, the hold over the
control period and the force limit. Sensors: the roof velocity only. The gain is scaled by the nominal TMD mass and
the nominal first frequency, so that it means the same on another building.
"""
from __future__ import annotations

from .base import ControlContext, Controller, register
from .linear import LinearLaw


class VelocityFeedback(Controller):
    name = "velocity-feedback"

    def __init__(self, gain: float = 1.0):
        self.gain = gain
        self.sensors = ("roof_velocity",)
        self._k = 0.0

    def reset(self, context: ControlContext) -> None:
        spec = context.nominal
        self._k = self.gain * spec.active.mass_kg * spec.frequencies_rad_s[0]

    def update(self, y) -> float:
        return self._k * y[0]  # D = [.., -1, +1]: the roof feels -u, so +u opposes its velocity

    def linear_law(self) -> LinearLaw:
        """u = k y, no state (controllers/linear.py): the loop may evaluate it natively."""
        return LinearLaw.static([self._k])


register("velocity-feedback", VelocityFeedback, "u = m_T w_1 * roof velocity (a reference closed loop, not in the default comparison)",
         in_default=False)
