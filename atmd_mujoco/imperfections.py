"""Real hardware is not ideal: sensor and actuator imperfections, and the damper's end stops.

Configured as a mapping (YAML in a study, or `run --imperfections FILE`), each part off unless given:

    sensors:
      noise_std: 0.001          # absolute standard deviation (SI units of each sensor), or
      noise_fraction: 0.01      # of each sensor's peak in the ideal run (the same controller without imperfections)
      bias: 0.0                 # added to every reading
      quantum: 0.0              # quantisation step (0: none)
      delay_periods: 0          # sampling delay, whole control periods
      dropout: {t1: 5.0, t2: 6.0, mode: zero}     # or mode: hold (the last good reading)
    actuator:
      lag_s: 0.02               # replaces the device's first-order lag time constant (default: the spec's)
      delay_s: 0.0              # pure delay (rounded to control periods)
      rate_limit_N_per_s: 1e7   # replaces the device's |du/dt| limit (default: the spec's)
      failure: {t1: 10.0, mode: zero}             # or mode: hold (stuck at its last value)
    end_stops: true             # stroke limited to +-s_max by a stiff damped bumper (MuJoCo tendon limit)
    seed: 0                     # noise seed, added to the run's --seed

The actuator's lag and rate limit, and the end stops, are part of the device as built (atmd_mujoco/device.py): here
`lag_s` and `rate_limit_N_per_s` replace the device's values (a slower or a worn actuator), and `end_stops: true`
adds the stops to a run whose device has none. Sensor models act on everything the controller and the stroke
guard read; the delay and the failure act on the force the device delivers, once per control period, so the force
MuJoCo applies is still held over each period and the cross-validation still replays it exactly. End stops are
physics: a tendon limit in the MJCF (solref BUMPER_SOLREF); see crossval.py for how an impact is cross-checked.
Order: noise, bias, quantisation, then the delay line (a delayed reading carries its own noise), then dropout;
force: controller, guard, actuator (device.py), then delay, then failure. The stages are run in that order by the
device's force path (device.ForcePath), which these imperfections are a part of (`Device.imperfections`).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass

import numpy as np

from . import UserError
from .validate import known, mapping, number

BUMPER_SOLREF = (0.02, 1.0)  # 20 ms time constant, critically damped: a stiff, damped bumper (about 10 MN at 2 m/s)
MAX_ACTUATOR_DELAY_S = 10.0  # a longer pure delay is refused: no event is left for the damper to act on


@dataclass(frozen=True)
class Window:
    t1: float
    t2: float = math.inf
    mode: str = "zero"


@dataclass(frozen=True)
class SensorModel:
    noise_std: float = 0.0
    noise_fraction: float = 0.0
    bias: float = 0.0
    quantum: float = 0.0
    delay_periods: int = 0
    dropout: Window | None = None


@dataclass(frozen=True)
class ActuatorModel:
    lag_s: float | None = None               # None: the device's
    delay_s: float = 0.0
    rate_limit_N_per_s: float | None = None  # None: the device's
    failure: Window | None = None


@dataclass(frozen=True)
class Imperfections:
    sensors: SensorModel | None = None
    actuator: ActuatorModel | None = None
    end_stops: bool = False
    seed: int = 0

    @property
    def any_signal_model(self) -> bool:
        return self.sensors is not None or self.actuator is not None

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, raw, where: str = "imperfections") -> "Imperfections":
        if raw is None:
            return cls()
        if not isinstance(raw, dict):
            raise UserError(f"{where}: expected a mapping (sensors, actuator, end_stops, seed)")
        known(raw, {"sensors", "actuator", "end_stops", "seed"}, where)
        s = a = None
        if raw.get("sensors") is not None:
            r = mapping(raw["sensors"], f"{where}.sensors", empty_ok=False)
            known(r, {"noise_std", "noise_fraction", "bias", "quantum", "delay_periods", "dropout"}, f"{where}.sensors")
            s = SensorModel(number(r.get("noise_std", 0.0), "noise_std", where, low=0), number(r.get("noise_fraction", 0.0), "noise_fraction", where, low=0),
                            number(r.get("bias", 0.0), "bias", where), number(r.get("quantum", 0.0), "quantum", where, low=0),
                            int(number(r.get("delay_periods", 0), "delay_periods", where, low=0, integer=True)),
                            _window(r.get("dropout"), f"{where}.sensors.dropout", two_sided=True))
        if raw.get("actuator") is not None:
            r = mapping(raw["actuator"], f"{where}.actuator", empty_ok=False)
            known(r, {"lag_s", "delay_s", "rate_limit_N_per_s", "failure"}, f"{where}.actuator")
            delay = number(r.get("delay_s", 0.0), "delay_s", where, low=0)
            if delay > MAX_ACTUATOR_DELAY_S:  # its queue is held in memory, one force per control period
                raise UserError(f"{where}: delay_s {delay:g} is more than {MAX_ACTUATOR_DELAY_S:g} s (the damper "
                                f"would stay passive through the whole strong motion)")
            a = ActuatorModel(number(r.get("lag_s", 0.0), "lag_s", where, low=0) if "lag_s" in r else None,
                              delay,
                              number(r.get("rate_limit_N_per_s", math.inf), "rate_limit_N_per_s", where, low=0, allow_inf=True)
                              if "rate_limit_N_per_s" in r else None,
                              _window(r.get("failure"), f"{where}.actuator.failure", two_sided=False))
        stops = raw.get("end_stops", False)
        if not isinstance(stops, bool):
            raise UserError(f"{where}.end_stops must be true or false")
        return cls(s, a, stops, int(number(raw.get("seed", 0), "seed", where, low=0, integer=True)))


class SensorReadings:
    """The sensor models on every reading of one run (the module docstring's order), one call per control period."""

    def __init__(self, model: SensorModel, std: np.ndarray, rng: np.random.Generator):
        self.model, self.std, self.rng = model, std, rng
        self.readings = deque(maxlen=model.delay_periods + 1)
        self.last_good = np.zeros(len(std))

    def read(self, y: np.ndarray, t: float) -> np.ndarray:
        s = self.model
        z = y + s.bias
        if s.noise_std > 0 or s.noise_fraction > 0:
            z = z + self.std * self.rng.standard_normal(len(y))
        if s.quantum > 0:
            z = s.quantum * np.round(z / s.quantum)
        self.readings.append(z)
        z = self.readings[0]  # the oldest: delay_periods behind (fewer at the start)
        d = s.dropout
        if d is not None and d.t1 <= t < d.t2:
            return np.zeros_like(z) if d.mode == "zero" else self.last_good
        self.last_good = z
        return z


class ActuatorFaults:
    """The actuator's pure delay and failure on the force the device delivers, one call per control period."""

    def __init__(self, model: ActuatorModel, control_dt: float):
        self.model = model
        self.delay_n = int(round(model.delay_s / control_dt))
        self.queue = deque([0.0] * self.delay_n)
        self.u = 0.0  # the last force delivered (a failure in mode hold keeps it)

    def apply(self, u: float, t: float) -> float:
        if self.delay_n:
            self.queue.append(u)
            u = self.queue.popleft()
        f = self.model.failure
        if f is not None and t >= f.t1:
            u = 0.0 if f.mode == "zero" else self.u
        self.u = u
        return u


# --- validation helpers -------------------------------------------------------------------------------------------

def _window(raw, where: str, two_sided: bool) -> Window | None:
    if raw is None:
        return None
    r = mapping(raw, where, empty_ok=False)
    known(r, {"t1", "t2", "mode"} if two_sided else {"t1", "mode"}, where)
    t1 = number(r.get("t1", 0.0), "t1", where, low=0)
    t2 = number(r.get("t2", math.inf), "t2", where, low=t1, allow_inf=True) if two_sided else math.inf
    mode = r.get("mode", "zero")
    if mode not in ("zero", "hold"):
        raise UserError(f"{where}: mode must be zero or hold, got {mode!r}")
    return Window(float(t1), float(t2), mode)
