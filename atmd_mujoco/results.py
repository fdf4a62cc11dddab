"""Typed results of one run: what run_case measures, as dataclasses, read by every writer (tables, reports,
figures) by attribute. `RunSummary.to_dict()` is the on-disk form (`summary.json`, a study's runs/<key>.json),
flat, its keys in this order; `RunSummary.from_dict` reads it back. The histories are `sim.Histories`, stored in
the one layout of histories.py.

The building's response metrics are declared once, in METRICS: each one's name (the summary's key and the
attribute of ResponseMetrics, which is made from the declarations), SI unit, what it is per (floor, story, damper
or the run), how its history reduces to it, its reduction against the uncontrolled building (the summary's
`reduction`, Reductions) and its column in the tables. metrics.response_metrics computes them (a metric declared
and not computed fails at construction); docs/results.md lists them (tests/test_metrics.py checks the list is
field_list()). A new metric: one Metric here, its line in metrics.response_metrics, `field_list()` in the docs.
"""
from __future__ import annotations

import textwrap
from dataclasses import MISSING, asdict, dataclass, fields, make_dataclass


UNITS = {"m": 1.0, "cm": 100.0, "m/s2": 1.0, "N": 1.0, "kN": 1e3, "MN": 1e6}


def in_unit(value: float, unit: str) -> float:
    """A value in SI (m, m/s2, N) in the unit shown: lengths multiplied (100 x for cm), forces divided (/ 1e3 for
    kN), as every table has always computed them (the same floating-point numbers)."""
    factor = UNITS[unit]
    return value * factor if unit == "cm" else value / factor if unit in ("kN", "MN") else value


@dataclass(frozen=True)
class Column:
    """How a metric shows in the tables: headed `head` in the printed comparison (table.py), `label (unit)` in a
    study's (report.py); a profile (per floor or story) shows its largest value; in the printed comparison with
    `digits` decimals in `width` characters (the space before included), a force in MN, kN or N by the size of
    the building's `size` ("weight": 10 x its weight, "force_limit": its force limit; table.force_unit)."""
    head: str
    label: str
    unit: str
    digits: int = 2
    width: int = 7
    size: str | None = None


@dataclass(frozen=True)
class Metric:
    name: str                 # the summary's key and ResponseMetrics' attribute
    unit: str                 # SI ("1" for a ratio, "bool" for a yes or no)
    per: str                  # "floor", "story" (lists, floor or story 1 first), "damper" ({name: value}), "run"
    over_time: str            # how the history reduces to it
    description: str
    reduced_as: str | None = None   # its key in `reduction`: 100 (1 - controlled / uncontrolled), a profile's mean too
    column: Column | None = None

    @property
    def profile(self) -> bool:
        return self.per in ("floor", "story")

    def of(self, response: "ResponseMetrics") -> float | None:
        """Its value in a table's cell, in SI: a profile's largest."""
        v = getattr(response, self.name)
        return None if v is None else max(v) if self.profile else v


METRICS = (
    Metric("peak_displacement_m", "m", "floor", "peak |x|", "peak displacement of each floor relative to the ground",
           "displacement"),
    Metric("peak_drift_m", "m", "story", "peak |d|", "peak inter-story drift d_i = x_i - x_{i-1}", "drift",
           Column("drift", "max drift", "cm")),
    Metric("peak_drift_ratio", "1", "story", "peak |d| / h", "peak drift over the story's height"),
    Metric("peak_abs_acceleration_mps2", "m/s2", "floor", "peak |a|",
           "peak absolute acceleration of each floor (relative to the ground, plus the ground's)", "abs_acceleration",
           Column("acc", "peak abs. acc.", "m/s2", 1, 6)),
    Metric("peak_base_shear_N", "N", "run", "peak |V_b|",
           "peak base shear V_b = sum of every mass (floors and dampers) x its absolute acceleration", "base_shear",
           Column("V_b", "peak base shear", "MN", 2, 7, "weight")),
    Metric("rms_roof_displacement_m", "m", "run", "RMS", "RMS of the roof displacement", "rms_roof_displacement",
           Column("RMS roof", "RMS roof disp.", "cm")),
    Metric("peak_roof_velocity_mps", "m/s", "run", "peak |v|", "peak roof velocity relative to the ground"),
    Metric("peak_control_force_N", "N", "run", "peak |f|", "peak actuator force", None,
           Column("force", "peak force", "kN", 0, 6, "force_limit")),
    Metric("peak_tmd_stroke_m", "m", "run", "peak |y|",
           "peak stroke y = x_damper - x_floor of the active damper (null without a damper)", None,
           Column("stroke", "peak stroke", "m", 3, 7)),
    Metric("peak_damper_strokes_m", "m", "damper", "peak |y|", "every damper's peak stroke, {name: peak}"),
    Metric("stroke_exceeded", "bool", "run", "peak |y| > s_max", "whether the active damper's stroke passed s_max"),
    Metric("rms_drift_m", "m", "story", "RMS", "RMS of each story's drift"),
    Metric("rms_abs_acceleration_mps2", "m/s2", "floor", "RMS", "RMS of each floor's absolute acceleration"),
    Metric("rms_base_shear_N", "N", "run", "RMS", "RMS of the base shear"),
    Metric("peak_power_W", "W", "run", "peak |f v|", "peak mechanical power of the actuator (v the stroke rate)"),
    Metric("mean_power_W", "W", "run", "mean |f v|", "mean mechanical power of the actuator"),
)
METRIC = {m.name: m for m in METRICS}
_TYPES = {"floor": list, "story": list, "damper": "dict | None", "run": float}


def _made(name: str, doc: str, names_types) -> type:
    """A frozen dataclass of this module from (name, type) pairs (pickled by workers: it is a module attribute)."""
    cls = make_dataclass(name, list(names_types), frozen=True)
    cls.__module__, cls.__doc__ = __name__, doc
    return cls


ResponseMetrics = _made(
    "ResponseMetrics", "The response of the building, one attribute per Metric of METRICS (metrics.py computes it).",
    [(m.name, _TYPES[m.per]) for m in METRICS])
Reductions = _made(
    "Reductions", "Reductions (%) = 100 (1 - controlled / uncontrolled) of the metrics declared reduced_as; a "
                  "profile per floor or story, and its mean (<reduced_as>_mean).",
    [(n, t) for m in METRICS if m.reduced_as for n, t in
     (((m.reduced_as, list), (f"{m.reduced_as}_mean", float)) if m.profile else ((m.reduced_as, float),))])


def field_list() -> str:
    """The Markdown list of the response fields that docs/results.md shows (tests/test_metrics.py checks it)."""
    def line(m: Metric) -> str:
        per = {"floor": ", per floor", "story": ", per story", "damper": ", per damper", "run": ""}[m.per]
        red = f"; its reduction `reduction.{m.reduced_as}`" if m.reduced_as else ""
        return textwrap.fill(f"- `{m.name}` ({m.unit}{per}; {m.over_time}): {m.description}{red}", 120,
                             subsequent_indent="  ", break_on_hyphens=False)
    return "\n".join(line(m) for m in METRICS)


@dataclass(frozen=True)
class Criteria:
    """The benchmark evaluation criteria (Ohtori et al. 2004; metrics.benchmark_criteria has the formulas)."""
    J1: float
    J2: float
    J3: float
    J4: float
    J5: float
    J6: float
    J11: float
    J12: float | None   # None without a damper stroke
    J13: float
    J14: float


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


class Part:
    """A part of a run with a layout of its own in summary.json (RunSummary.PARTS): its fields as a dict, and back."""

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict):
        return cls(**d)


@dataclass(frozen=True)
class BoundNumbers(Part):
    """The clairvoyant bound's numbers (bound.py) on a bound's row: the LP's grid and device, its optimum on the grid
    and the weak-duality certificate below it (`certified_peak_roof_displacement_m`: no force history on that
    device does better), the relative gap (lp - certified) / lp, the solve time, whether the LP came from the cache.
    On a yielding building the LP is the elastic building's: `elastic_reference`, and then it bounds nothing."""
    grid_s: float
    device: str
    stroke_limited: bool
    lp_peak_roof_displacement_m: float
    certified_peak_roof_displacement_m: float
    gap: float
    solve_s: float
    cached: bool
    elastic_reference: bool = False
    label: str | None = None  # "elastic reference, not a bound" when it is one

    def to_dict(self) -> dict:
        d = asdict(self)
        return d if self.elastic_reference else {k: v for k, v in d.items() if k not in ("elastic_reference", "label")}

    @classmethod
    def from_dict(cls, d: dict) -> "BoundNumbers":
        return cls(**{f.name: d[f.name] for f in fields(cls) if f.name in d})


@dataclass(frozen=True)
class Fallback(Part):
    """The controller gave up (a non-finite force, a diverged estimate, a lost link): at `time_s` the device fell
    back to the passive TMD (zero force) for the rest of the record, for `reason`."""
    time_s: float
    reason: str


@dataclass(frozen=True)
class PlantEventReport(Part):
    """A plant event of the run (events.py) and whether it fired: the story it hits ("all" for every story), the
    stiffness it takes away, its trigger (a time, or a drift ratio) and, when it fired, the step and time."""
    story: int | str
    loss: float
    time_s: float | None
    drift_ratio: float | None
    fired: bool
    step: int | None = None
    time_s_fired: float | None = None

    @property
    def where(self) -> str:
        return "every story" if self.story == "all" else f"story {self.story}"

    def to_dict(self) -> dict:
        d = asdict(self)
        return d if self.fired else {k: v for k, v in d.items() if k not in ("step", "time_s_fired")}


@dataclass(frozen=True, kw_only=True)
class RecordScaling(Part):
    """What a run's summary says of its record's scaling (scaling.py): its set, the rule, the total factor (the
    P695 normalisation and the set's factor included), T1 and Sa(T1, 5 %) before and after, and whether the factor
    lies outside the range a rule should scale by (then `warning` says so). An IDA's stripe (incremental.py) scales
    by its own rule, `ida sa_t1:G`, over a range no rule bounds: normalisation and set factor 1, never out of
    range."""
    set: str | None
    record: str
    rule: str
    scale_factor: float
    normalisation_factor: float = 1.0
    set_factor: float = 1.0
    t1_s: float
    sa_t1_before_g: float
    sa_t1_after_g: float
    out_of_range: bool = False
    warning: str | None = None


@dataclass(frozen=True)
class PacingReport(Part):
    """A paced run's timing (realtime.py), in wall-clock seconds (times of events in simulated seconds, `_at_s`)."""
    rate_hz: float
    periods: int
    misses: int                  # periods done after their deadline
    overruns: int                # periods whose own work took longer than a period
    jitter_p50_s: float          # release lateness s_i - r_i
    jitter_p99_s: float
    jitter_max_s: float
    work_p50_s: float            # the period's work e_i - s_i (control, round trip, physics)
    work_max_s: float
    longest_miss_s: float        # the largest e_i - (r_i + T); 0 with no miss
    longest_miss_at_s: float | None
    first_miss_at_s: float | None
    longest_miss_streak: int     # consecutive missed periods


@dataclass(frozen=True)
class LinkReport(Part):
    """A remote controller's link (remote.py) over the run: its endpoint and protocol, the periods, the replies
    and the ones missed (the force held), dropped late, malformed or from a foreign sender, the longest streak of
    misses, when the link first missed, was lost or fell back (simulated s), the round trip's p50, p99 and largest
    (wall s; None with no reply), and its events (`{"time_s", "message"}`, as the run prints them)."""
    url: str
    protocol_version: int
    sensors: list
    deadline_s: float
    fallback_after: int
    periods: int
    replies: int
    misses: int
    late: int
    malformed: int
    foreign: int
    longest_miss_streak: int
    first_miss_at_s: float | None
    disconnected_at_s: float | None
    fallback_at_s: float | None
    round_trip_p50_s: float | None
    round_trip_p99_s: float | None
    round_trip_max_s: float | None
    events: list


FLAT = {"response": ResponseMetrics, "crosscheck": CrossCheck, "end_stops": EndStops, "damage": Damage}
NESTED = {"reduction": Reductions, "criteria": Criteria}
# the parts with a layout of their own (to_dict / from_dict): a key each in summary.json
PARTS = {"fallback": Fallback, "bound": BoundNumbers, "remote": LinkReport, "realtime": PacingReport,
         "plant_event": PlantEventReport, "scaling": RecordScaling}


@dataclass(frozen=True)
class RunSummary:
    """One run, typed: what it measured (response, crosscheck, end stops, damage, the bound's numbers) and what
    happened in it (fallback, remote link, pacing, plant event, the record's scaling), each a dataclass of this
    module. What it was given stays in the form its own configuration writes (plant_params, the record's
    provenance, settings, device, stroke_guard, imperfections: each the to_dict of Plant, Record, SimSettings,
    Device, Imperfections), and `solver` is a controller's own counters, a set each controller chooses (stats())."""
    quake: str
    controller: str
    plant: str
    plant_params: dict
    record: dict
    response: ResponseMetrics
    stroke_limit_m: float
    force_limit_N: float
    crosscheck: CrossCheck
    fallback: Fallback | None
    settings: dict
    sim_wall_s: float
    device: dict | None
    stroke_guard: dict | None
    stroke_guard_active_s: float
    imperfections: dict | None
    partial_reason: str | None = None
    stopped_at_s: float | None = None
    end_stops: EndStops | None = None
    bound: BoundNumbers | None = None  # the clairvoyant bound's numbers (bound.py), for the bound's rows
    damage: Damage | None = None  # a yielding building's
    solver: dict | None = None    # the controller's own counters when it keeps them (mpc: solves, solve time)
    remote: LinkReport | None = None  # a remote controller's link: counters, round trip, events (remote.py)
    realtime: PacingReport | None = None  # a paced run's timing (realtime.py)
    plant_event: PlantEventReport | None = None  # the plant event's (events.py): when it fired
    # what run and the study add (dataclasses.replace): the record's scaling (scaling.py), the study's run key and
    # scenario, and the reductions and criteria against the uncontrolled run of the same record and plant
    scaling: RecordScaling | None = None
    key: str | None = None
    variant: str | None = None
    reduction: Reductions | None = None
    criteria: Criteria | None = None

    @property
    def partial(self) -> bool:
        return self.partial_reason is not None

    @property
    def roof_m(self) -> float:
        """The peak roof displacement (the top floor's)."""
        return self.response.peak_displacement_m[-1]

    @property
    def scenario(self) -> str:
        """The study's scenario this run belongs to ("ideal" outside a study's scenarios)."""
        return self.variant or "ideal"

    def to_dict(self) -> dict:
        """The flat layout of summary.json: the response, cross-check, end stops and damage flattened into it,
        optional keys only when they apply."""
        out: dict = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in FLAT:
                if value is not None:
                    out.update({k: v for k, v in asdict(value).items()
                                if not (k == "crossval_note" and v is None)})
            elif f.name in NESTED:
                if value is not None:
                    out[f.name] = asdict(value)
            elif f.name in PARTS:  # a part with a layout of its own; an optional one only when it applies
                if value is not None:
                    out[f.name] = value.to_dict()
                elif f.default is MISSING:  # a required one (the fallback) says null
                    out[f.name] = None
            elif f.default is None:  # an optional key: only when it applies
                if value is not None:
                    out[f.name] = value
            else:
                out[f.name] = value
            if f.name == "imperfections":
                out["partial"] = self.partial
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "RunSummary":
        """The typed run from its on-disk form (to_dict's; a study's stored runs/<key>.json)."""
        def part(t):
            return t(**{f.name: d[f.name] for f in fields(t) if f.name in d})
        kw = {f.name: d.get(f.name) for f in fields(cls) if f.name not in FLAT and f.name not in NESTED}
        kw |= {"response": part(ResponseMetrics), "crosscheck": part(CrossCheck),
               "end_stops": part(EndStops) if "stroke_impacts" in d else None,
               "damage": part(Damage) if "stories_yielded" in d else None}
        kw |= {k: t(**d[k]) for k, t in NESTED.items() if d.get(k) is not None}
        kw |= {k: t.from_dict(d[k]) if d.get(k) is not None else None for k, t in PARTS.items()}
        return cls(**kw)
