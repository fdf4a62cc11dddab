"""The device as built: every active controller's force passes a stroke guard and a real actuator.

Force path (`ForcePath`), once per control period (the applied force is then held over the period, so the
cross-validation replays it exactly):

    sensor models -> controller -> clip to +-u_max -> stroke guard -> actuator (lag, rate limit) -> delay, failure
    -> MuJoCo

(the sensor models, the delay and the failure: the device's imperfections, imperfections.py; the force is clipped
once, and every later stage keeps it within +-u_max, as does the actuator's ctrlrange in the MJCF)

and the damper has end stops at +-s_max (a stiff, damped bumper in the MJCF). `Device()` is the device as built
(all three on); `IDEAL` is the ideal device of the earlier comparisons (no guard, no stops, an instantaneous
actuator), always labelled as such.

Stroke guard. The damper mass m_T moves relative to the roof by s (the stroke, rate v):

    m_T s'' = u - k_T s - c_T v - m_T a_roof          (a_roof: the roof's absolute acceleration)

Moving towards +L (L = s_max - margin), the least deceleration the device can count on when it brakes with -u_max
is (u_max + k_T s) / m_T - A, with A the design roof acceleration (the roof pushing the mass outwards, worst
case; the dashpot also brakes and is left out, on the safe side). Its work from s to L is the stopping capacity

    W(s) = (u_max / m_T - A) (L - s) + w_T^2 (L^2 - s^2) / 2,        w_T^2 = k_T / m_T,

and the mass can be stopped by L when v^2 / 2 <= W(s). Braking is not instantaneous: the actuator holds its
present force u_a for about its lag, then slews to -u_max at its rate limit R, over T = (u_a + u_max) / R. The
guard predicts the stroke through that reaction with the stroke's present acceleration
a0 = (u_a - k_T s - c_T v) / m_T - a_roof (a_roof from the roof's accelerometer) and the ramp's jerk R / m_T:
s1 = s + v lag + a0 lag^2 / 2, v1 = v + a0 lag; s_p = s1 + v1 T + a0 T^2 / 2 - R T^3 / (6 m_T),
v_p = v1 + a0 T - R T^2 / (2 m_T); judges it by its headroom h = W(s_p) - v_p |v_p| / 2, and caps the force that
pushes the mass outwards:

    u <= u_hi = -u_max + 2 u_max clip(h / h_zone, 0, 1),      h_zone = (u_max / m_T) zone,

(and u_hi = -u_max outright once the mass is at or past L still moving outwards, unless it is predicted back
inside: a damper without a spring, an active mass driver, would otherwise creep past L under a steady push).
Where the two sides' caps conflict, the side the mass moves towards wins (StrokeGuard.limit). So far from the
limit (h >= h_zone) the controller's force passes untouched, and as the headroom runs out the cap falls through
zero to full braking, a force that opposes the outward velocity and dissipates the mass's energy (the
dissipative layer of Venanzi et al., here sized from the stopping capacity instead of a fixed gain). The mirror
image caps the force towards -L. The guard reads the stroke and its rate (the damper's own sensors) and
knows the device it protects (m_T, k_T, c_T, u_max, the actuator); it never reads the plant.

Actuator: u_a <- u_a + clip(alpha (u_g - u_a), -rate dt, +rate dt),  alpha = 1 - exp(-dt / lag): a first-order
lag of the commanded force, limited in rate, evaluated once per control period.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from controllers.base import Controller, as_controller
from . import UserError
from .imperfections import ActuatorFaults, Imperfections, SensorReadings
from .results import LinkReport
from .spec import BuildingSpec

def actuator_alpha(control_dt: float, lag_s: float) -> float:
    """alpha = 1 - exp(-dt / lag): the share of the gap between the command and the force that the actuator's
    first-order lag (time constant lag) closes over one control period dt with the command held; 1 without a lag.
    The one derivation of the discrete actuator: the device, the bound's LP and every design that models it."""
    return 1.0 - math.exp(-control_dt / lag_s) if lag_s > 0 else 1.0


def guard_sensors(spec: BuildingSpec) -> tuple[str, ...]:
    """What the guard reads: the damper's stroke and stroke rate, the accelerometer of the floor it stands on."""
    return ("stroke", "stroke_rate", spec.outputs().damper_floor_acceleration)


@dataclass(frozen=True)
class Device:
    """What a run's damper is, the one configuration of its force path: stroke guard on, end stops, the actuator as
    built (or `lag_s`, `rate_limit` given), and its `imperfections` (faults and sensor models, imperfections.py),
    whose file may replace the actuator's lag and rate limit and add end stops (the values in force: `lag`,
    `rate_limit`, `has_end_stops`)."""
    stroke_guard: bool = True
    end_stops: bool = True
    actuator: str = "built"                   # "built": the spec's lag and rate limit; "ideal": instantaneous
    lag_s: float | None = None                # overrides of the built actuator (None: the spec's)
    rate_limit_N_per_s: float | None = None
    imperfections: Imperfections = field(default=Imperfections(), repr=False)  # (a study's key names them apart)

    def __post_init__(self):
        if self.actuator not in ("built", "ideal"):
            raise ValueError(f"actuator must be 'built' or 'ideal', got {self.actuator!r}")

    @property
    def parts(self) -> "Device":
        """The device's own parts with the imperfections' actuator values in force, no signal model and no added
        end stops (what labels it; the run without imperfections that scales a relative sensor noise)."""
        a = self.imperfections.actuator
        if a is None:
            return replace(self, imperfections=Imperfections())
        return replace(self, lag_s=self.lag_s if a.lag_s is None else a.lag_s,
                       rate_limit_N_per_s=self.rate_limit_N_per_s if a.rate_limit_N_per_s is None
                       else a.rate_limit_N_per_s, imperfections=Imperfections())

    @property
    def label(self) -> str:
        parts = self.parts
        if parts == Device():
            return "as built"
        if parts == IDEAL:
            return "ideal device"
        return "custom device"

    @property
    def has_end_stops(self) -> bool:
        return self.end_stops or self.imperfections.end_stops

    def lag(self, spec: BuildingSpec) -> float:
        parts = self.parts
        if parts.lag_s is not None:
            return parts.lag_s
        return spec.actuator_lag_s if self.actuator == "built" else 0.0

    def rate_limit(self, spec: BuildingSpec) -> float:
        parts = self.parts
        if parts.rate_limit_N_per_s is not None:
            return parts.rate_limit_N_per_s
        return spec.actuator_rate_limit_N_per_s if self.actuator == "built" else math.inf

    def with_imperfections(self, imperfections: Imperfections | None) -> "Device":
        """This device with these imperfections (None: none)."""
        return replace(self, imperfections=imperfections or Imperfections())

    def to_dict(self, spec: BuildingSpec) -> dict:
        """The device as recorded in a summary: its label, its parts and the values in force."""
        return {"label": self.label, "stroke_guard": self.stroke_guard, "end_stops": self.has_end_stops,
                "actuator_lag_s": self.lag(spec), "actuator_rate_limit_N_per_s": self.rate_limit(spec),
                "force_limit_N": spec.force_limit_N, "stroke_limit_m": spec.stroke_limit_m}

    def guard_params(self, spec: BuildingSpec) -> dict | None:
        return asdict(spec.guard) if self.stroke_guard else None


IDEAL = Device(stroke_guard=False, end_stops=False, actuator="ideal")


class StrokeGuard:
    """The force cap of the module docstring, in plain floats (it runs every control period)."""

    def __init__(self, spec: BuildingSpec, lag_s: float, rate_limit: float):
        t, g = spec.active, spec.guard
        self.m, self.k, self.c = t.mass_kg, t.stiffness_N_per_m, t.damping_Ns_per_m
        self.w2 = self.k / self.m
        self.F = spec.force_limit_N
        self.A = g.design_roof_acceleration_mps2
        self.L = spec.stroke_limit_m - g.margin_m
        self.decel = self.F / self.m - self.A
        self.h_zone = self.F / self.m * g.zone_m
        self.lag = lag_s
        limited = rate_limit < math.inf
        self.per_rate = 1.0 / rate_limit if limited else 0.0  # T = (u_a + F) / rate: the slew to -F
        self.jerk = rate_limit / self.m if limited else 0.0    # the ramp's jerk on the stroke

    def predict(self, s, v, u_a, a0):
        """The stroke and its rate through the reaction (the force held for the lag, then ramping from u_a to -F at
        the rate limit), from the stroke s, its rate v and acceleration a0 now: (s1, s_p, v_p), s1 at the lag's
        end. Plain arithmetic: floats here, arrays in the whole-record LP's guard cuts (atmd_mujoco/bound.py)."""
        tau = self.lag
        T = (u_a + self.F) * self.per_rate
        j = self.jerk
        s1 = s + v * tau + 0.5 * a0 * tau * tau
        v1 = v + a0 * tau
        s_p = s1 + v1 * T + 0.5 * a0 * T * T - j * T * T * T / 6.0
        v_p = v1 + a0 * T - 0.5 * j * T * T
        return s1, s_p, v_p

    def headroom(self, s_p, v_p):
        """h = W(s_p) - v_p |v_p| / 2: the stopping capacity left after the reaction, less the kinetic energy of an
        outward motion (per unit of damper mass). Floats or arrays, like predict."""
        L = self.L
        return self.decel * (L - s_p) + 0.5 * self.w2 * (L * L - s_p * s_p) - 0.5 * v_p * abs(v_p)

    def cut(self, sigma: float, s, v, u_a, a0, u, margin: float = 0.0):
        """The guard's cap on side sigma (+-1) as a convex constraint g <= 0 on arrays of (s, v, u_a, a0, u) (the
        stroke, its rate, the actuator's force, the stroke's acceleration, the command), and g's gradient G (n, 4)
        in (s, v, a0, u) with the reaction time T held at its value (a linearisation: g(q) + G (q' - q) <= 0):

            g = h_zone ((1 + sigma u / F) / 2 + margin) - W(sigma s_p) + max(sigma v_p, 0)^2 / 2

        g <= 0 is u <= the cap with `margin` h_zone to spare (an inward motion counted as none: stricter). Where
        the guard predicts the mass back inside L it passes any force (not convex): g = -h_zone there. Used by the
        plans that keep clear of the guard (GuardCuts in atmd_mujoco/bound.py, mpc's QP)."""
        s1, s_p, v_p = self.predict(sigma * s, sigma * v, sigma * u_a, sigma * a0)
        theta = self.lag + (sigma * u_a + self.F) * self.per_rate
        vp = np.maximum(v_p, 0.0)
        g = self.h_zone * ((1.0 + sigma * u / self.F) / 2.0 + margin) - self.headroom(s_p, vp)
        g[(v_p <= 0.0) & (s_p <= self.L) & (s1 <= self.L)] = -self.h_zone
        g_sp = self.decel + self.w2 * s_p  # dg/ds_p; dg/dv_p = vp; through s_p = s + v T + a0 T^2 / 2 - ...
        G = sigma * np.column_stack([g_sp, g_sp * theta + vp, 0.5 * g_sp * theta * theta + vp * theta,
                                     np.full(len(g), self.h_zone / (2.0 * self.F))])
        return g, G

    def ceiling(self, s: float, v: float, u_a: float, a_roof: float) -> float:
        """The largest force allowed towards +L (call with -s, -v, -u_a, -a_roof for the mirror side, and negate)."""
        F = self.F
        a0 = (u_a - self.k * s - self.c * v) / self.m - a_roof  # the stroke's acceleration now
        s1, s_p, v_p = self.predict(s, v, u_a, a0)
        L = self.L
        if v_p <= 0.0 and s_p <= L and s1 <= L:
            return F
        if s >= L and v >= 0.0:  # at the guard's limit and still moving out: brake (no spring may do it for us)
            return -F
        r = self.headroom(s_p, v_p) / self.h_zone
        return F if r >= 1.0 else (-F if r <= 0.0 else F * (2.0 * r - 1.0))

    def limit(self, u: float, s: float, v: float, u_a: float, a_roof: float) -> float:
        """u within [lo, hi]. Where the two sides conflict (lo > hi: near +L the -L side may already fear the swing
        back, its stopping capacity being negative there at the design roof acceleration), the side the mass moves
        towards now wins: its end stop is the nearer threat, the other one's comes after the reversal."""
        hi = self.ceiling(s, v, u_a, a_roof)
        lo = -self.ceiling(-s, -v, -u_a, -a_roof)
        if lo > hi:
            return hi if v >= 0.0 else lo
        return hi if u > hi else lo if u < lo else u



class DeviceForce:
    """The device's force path after the controller: clip, stroke guard, actuator; one call per control period.

    `shape(u, stroke, stroke_rate, roof_acc)` returns the force the actuator applies over the coming period.
    `active_updates` counts the periods in which the guard changed the force, `correction` is its last change (N).
    """

    def __init__(self, spec: BuildingSpec, device: Device, control_dt: float):
        lag, rate = device.lag(spec), device.rate_limit(spec)
        self.alpha = actuator_alpha(control_dt, lag)
        self.step = rate * control_dt
        self.u_max = spec.force_limit_N
        self.guard = StrokeGuard(spec, lag, rate) if device.stroke_guard else None
        self.u_a = 0.0
        self.correction = 0.0
        self.active_updates = 0

    def shape(self, u: float, stroke: float, stroke_rate: float, roof_acc: float) -> float:
        u_max = self.u_max
        u = u_max if u > u_max else (-u_max if u < -u_max else u)
        if self.guard is not None:
            u_g = self.guard.limit(u, stroke, stroke_rate, self.u_a, roof_acc)
            self.correction = u_g - u
            if u_g != u:
                self.active_updates += 1
            u = u_g
        du = self.alpha * (u - self.u_a)
        step = self.step
        self.u_a += step if du > step else (-step if du < -step else du)
        return self.u_a


class ForcePath(Controller):
    """A controller on its device: the force path of the module docstring, one ordered pipeline per control period,

        readings -> sensor models -> controller -> clip to +-u_max -> stroke guard -> actuator -> delay -> failure

    all configured by the one `Device` (its imperfections: the sensor models, the delay and the failure). The
    controller reads its own sensors, the guard the three after them (guard_sensors); the sensor models act on all.
    `replay`: the controller's force already is the device's (the bound's LP history): only the clip and the
    faults. `sensor_peaks`: each sensor's peak in the run without imperfections (a noise_fraction's scale)."""

    def __init__(self, controller, spec: BuildingSpec, device: Device = Device(), preview=None,
                 sensor_peaks: np.ndarray | None = None, replay: bool = False):
        self.controller = as_controller(controller)
        self.spec, self.device, self.preview, self.sensor_peaks, self.replay = spec, device, preview, sensor_peaks, replay
        self.name = self.controller.name
        self.preview_s = self.controller.preview_s
        self.guarded = device.stroke_guard and not replay
        self.force: DeviceForce | None = None

    def sensors_for(self, nominal: BuildingSpec) -> tuple[str, ...]:
        return tuple(self.controller.sensors_for(nominal)) + (guard_sensors(self.spec) if self.guarded else ())

    @property
    def sensors(self) -> tuple[str, ...]:
        return tuple(self.controller.sensors) + (guard_sensors(self.spec) if self.guarded else ())

    def reset(self, context) -> None:
        # the controller's designer knows the actuator it commands (a model-based design may include it)
        self.controller.reset(replace(context, actuator_lag_s=self.device.lag(self.spec),
                                      actuator_rate_limit_N_per_s=self.device.rate_limit(self.spec),
                                      ground_preview=self.preview, stroke_guard=self.device.stroke_guard))
        self.n_own = len(self.controller.sensors)
        self.force = None if self.replay else DeviceForce(self.spec, self.device, context.control_dt)
        self.u_max = context.force_limit_N
        self.dt, self.k = context.control_dt, 0
        imp = self.device.imperfections
        rng = np.random.default_rng(context.seed + imp.seed)  # the run's seed, offset by the file's
        self.readings = self.faults = None
        s = imp.sensors
        if s is not None:
            n = len(self.sensors)
            std = np.full(n, s.noise_std)
            if s.noise_fraction > 0 and n:
                if self.sensor_peaks is None or len(self.sensor_peaks) != n:
                    raise UserError(f"imperfections: noise_fraction needs the peak of each of {self.name}'s {n} "
                                    f"sensors in the run without imperfections (name them in sensors_for)")
                std = std + s.noise_fraction * self.sensor_peaks
            self.readings = SensorReadings(s, std, rng)
        if imp.actuator is not None:
            self.faults = ActuatorFaults(imp.actuator, self.dt)

    @property
    def active_updates(self) -> int:
        return self.force.active_updates if self.force is not None else 0

    def update(self, y) -> float:
        t = self.k * self.dt
        self.k += 1
        if self.readings is not None:
            y = self.readings.read(np.asarray(y, dtype=float), t)
        n = self.n_own
        u = float(self.controller.update(y[:n]))
        if not math.isfinite(u):
            return u  # the loop falls back to the passive TMD
        if self.force is None:  # a replay: the clip alone
            u_max = self.u_max
            u = u_max if u > u_max else (-u_max if u < -u_max else u)
        elif self.guarded:
            s, v, a = y[n:].tolist()  # plain floats: numpy scalars would slow the guard's arithmetic
            u = self.force.shape(u, s, v, a)
        else:
            u = self.force.shape(u, 0.0, 0.0, 0.0)
        return u if self.faults is None else self.faults.apply(u, t)

    def open_loop_force(self, n: int) -> np.ndarray | None:
        """A replay's forces when no fault or sensor model acts on them (the loop then runs open loop)."""
        if not self.replay or self.device.imperfections.any_signal_model:
            return None
        return self.controller.open_loop_force(n)

    def linear_law(self):
        """The controller's linear law when the path is the device alone (the C loop runs clip, guard, actuator)."""
        if self.replay or self.device.imperfections.any_signal_model:
            return None
        return self.controller.linear_law()

    def signals(self) -> dict:
        out = dict(self.controller.signals())
        if self.guarded:
            out["guard_correction_N"] = self.force.correction
        return out

    def stats(self) -> dict | None:
        return self.controller.stats()

    def report(self) -> LinkReport | None:
        return self.controller.report()

    def close(self) -> None:
        """The end of the run, passed on (a remote controller says bye and closes its link)."""
        self.controller.close()
