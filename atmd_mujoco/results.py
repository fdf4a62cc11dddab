"""Typed results of one run: what run_case measures, as dataclasses. `RunSummary.to_dict()` is the on-disk form
(`summary.json`, a study's runs/<key>.json): its keys are the ones users and the tests read, flat, in this order.
The histories are `sim.Histories`, stored in the one layout of histories.py."""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields


@dataclass(frozen=True)
class ResponseMetrics:
    """The response of the building (metrics.py has the definitions); lists are per floor or story, floor 1 first."""
    peak_displacement_m: list
    peak_drift_m: list
    peak_drift_ratio: list
    peak_abs_acceleration_mps2: list
    peak_base_shear_N: float
    rms_roof_displacement_m: float
    peak_roof_velocity_mps: float
    peak_control_force_N: float
    peak_tmd_stroke_m: float | None          # the active damper's
    peak_damper_strokes_m: dict | None       # every damper's, {name: peak}
    stroke_exceeded: bool | None
    rms_drift_m: list
    rms_abs_acceleration_mps2: list
    rms_base_shear_N: float
    peak_power_W: float
    mean_power_W: float


@dataclass(frozen=True)
class CrossCheck:
    """MuJoCo against the exact analytic model (crossval.py)."""
    crossval_max_abs_error_m: float
    crossval_max_rel_error: float
    analytic_peak_roof_displacement_m: float
    crossval_note: str | None = None


@dataclass(frozen=True)
class EndStops:
    """The damper's end stops, when modelled: impacts (engagements of the bumper) and the peak bumper force."""
    stroke_impacts: int
    peak_bumper_force_N: float


@dataclass(frozen=True)
class Damage:
    """A yielding building's damage (hysteresis.py), per story: peak ductility demand max|drift| / x_y, residual
    drift (the mean drift over the run's last second, after the free-vibration tail), hysteretic energy (the
    Bouc-Wen force's work, J), and how many stories yielded (ductility > 1)."""
    peak_ductility: list
    residual_drift_m: list
    hysteretic_energy_J: list
    stories_yielded: int


@dataclass(frozen=True)
class RunSummary:
    quake: str
    controller: str
    plant: str
    plant_params: dict
    record: dict
    response: ResponseMetrics
    stroke_limit_m: float
    force_limit_N: float
    crosscheck: CrossCheck
    fallback: dict | None
    settings: dict
    sim_wall_s: float
    device: dict | None
    stroke_guard: dict | None
    stroke_guard_active_s: float
    imperfections: dict | None
    partial_reason: str | None = None
    stopped_at_s: float | None = None
    end_stops: EndStops | None = None
    bound: dict | None = None     # the clairvoyant bound's numbers (bound.py), for the bound's rows
    damage: Damage | None = None  # a yielding building's
    solver: dict | None = None    # the controller's own counters when it keeps them (mpc: solves, solve time)
    remote: dict | None = None    # a remote controller's link: counters, round trip, events (remote.py)
    realtime: dict | None = None  # a paced run's timing (realtime.py, PacingReport)

    @property
    def partial(self) -> bool:
        return self.partial_reason is not None

    def to_dict(self) -> dict:
        """The flat layout of summary.json (optional keys only when they apply, as before this type existed)."""
        out: dict = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("response", "crosscheck", "end_stops", "damage"):
                if value is not None:
                    out.update({k: v for k, v in asdict(value).items()
                                if not (k == "crossval_note" and v is None)})
            elif f.name in ("partial_reason", "stopped_at_s", "bound", "solver", "remote", "realtime"):
                if value is not None:
                    out[f.name] = value
            else:
                out[f.name] = value
            if f.name == "imperfections":
                out["partial"] = self.partial
        return out
