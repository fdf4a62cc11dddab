"""Spectral acceleration and the scaling rules of record sets (FEMA P695 Appendix A).

Sa(T, zeta) is the pseudo-spectral acceleration w^2 max|u(t)| of a linear SDOF oscillator of period T = 2 pi / w
and damping ratio zeta under the record,

    u'' + 2 zeta w u' + w^2 u = -xg''(t),

with xg'' linear between the samples. It is integrated exactly (to round-off) by the project's one
piecewise-linear-excitation recurrence, statespace.simulate (the matrix exponential of the system augmented with
the input's slope: Nigam and Jennings' method in matrix form), on the record's own samples.

Scaling rules (`--scaling` of run, `scaling:` of a study):
- `as-recorded`: every record as recorded (factor 1);
- `p695` / `p695:G`: every FEMA P695 record times its published normalisation factor (the package's
  NormalizedAcceleration over its RecordedAcceleration, the same for both components; PEER's processed PGVs are
  not recomputed from the accelerations, which would differ by up to 20 %), then, with a target G, one factor for
  the whole set so that the median Sa(T1) of the set's normalised records is G g;
- `sa_t1:G`: every record scaled on its own to Sa(T1) = G g.
T1 is the first period of the nominal building without its dampers (BuildingSpec.frequencies_rad_s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import UserError
from .records import FEMA_SETS, G, Record, fema_normalisation_factor, fema_set, load_record
from .results import RecordScaling
from .statespace import StateSpace, simulate

DAMPING = 0.05              # the 5 % of the design spectra
SCALE_RANGE = (0.1, 10.0)   # FEMA P695 and ASCE 7 regard a factor outside this as distorting the record: warned
RULES = ("as-recorded", "p695", "sa_t1")


def sdof_displacement(accel: np.ndarray, dt: float, period_s: float, damping: float = DAMPING) -> np.ndarray:
    """u(t_k), k = 0..N-1, of u'' + 2 zeta w u' + w^2 u = -a(t) from rest, a linear between the samples (exact)."""
    if not (math.isfinite(period_s) and period_s > 0):
        raise UserError(f"spectral acceleration: the period {period_s} must be a positive number of seconds")
    w = 2 * math.pi / period_s
    ss = StateSpace(A=np.array([[0.0, 1.0], [-w * w, -2 * damping * w]]), B=np.zeros(2), H=np.array([0.0, -1.0]),
                    n_dof=1)
    return simulate(ss, dt, np.asarray(accel, dtype=float)).x[:, 0]


def spectral_acceleration(accel: np.ndarray, dt: float, period_s: float, damping: float = DAMPING) -> float:
    """Sa(T, zeta) = w^2 max_k |u(t_k)|, in the units of `accel`."""
    w = 2 * math.pi / period_s
    return float(w * w * np.max(np.abs(sdof_displacement(accel, dt, period_s, damping))))


def first_period(spec) -> float:
    """T1 (s) of the nominal building without its dampers, from its modal analysis."""
    return float(2 * math.pi / spec.frequencies_rad_s[0])


def record_sa_g(record: Record, period_s: float) -> float:
    """Sa(T, 5 %) of the record, in g."""
    return spectral_acceleration(record.accel, record.dt, period_s) / G


# --- rules ----------------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Scaling:
    """A scaling rule: `rule` one of RULES, `target_g` its Sa(T1) target (None: p695 normalised only)."""
    rule: str = "as-recorded"
    target_g: float | None = None

    def __str__(self) -> str:
        return self.rule if self.target_g is None else f"{self.rule}:{self.target_g:g}"


def parse_scaling(text, where: str = "--scaling") -> Scaling:
    """`as-recorded`, `p695`, `p695:G` or `sa_t1:G` (G in g, finite and above 0)."""
    rule, sep, target = str(text).strip().partition(":")
    if rule not in RULES:
        raise UserError(f"{where} {text!r}: unknown scaling rule; use as-recorded, p695, p695:G or sa_t1:G "
                        f"(G the target Sa(T1) in g)")
    if rule == "as-recorded":
        if sep:
            raise UserError(f"{where} {text!r}: as-recorded takes no target")
        return Scaling()
    if not sep:
        if rule == "sa_t1":
            raise UserError(f"{where} {text!r}: sa_t1 needs a target, e.g. sa_t1:0.5 (Sa(T1) = 0.5 g)")
        return Scaling("p695")
    try:
        g = float(target)
    except ValueError:
        raise UserError(f"{where} {text!r}: the target {target!r} is not a number (in g)") from None
    if not (math.isfinite(g) and g > 0):
        raise UserError(f"{where} {text!r}: the target Sa(T1) must be a positive finite number of g, got {target}")
    return Scaling(rule, g)


@dataclass(frozen=True)
class ScaledRecord:
    """A record as scaled by a rule, with what a summary reports of it."""
    record: Record
    set_name: str | None
    rule: str
    factor: float          # the record's total factor (the set factor included)
    t1_s: float
    sa_t1_before_g: float  # as recorded
    sa_t1_after_g: float
    set_factor: float = 1.0
    normalisation: float = 1.0

    @property
    def out_of_range(self) -> bool:
        return not SCALE_RANGE[0] <= self.factor <= SCALE_RANGE[1]

    def warning(self) -> str | None:
        if not self.out_of_range:
            return None
        return (f"record {self.record.name}: the rule {self.rule} scales it by {self.factor:.3g}, outside "
                f"[{SCALE_RANGE[0]:g}, {SCALE_RANGE[1]:g}]: its spectral shape is then far from the target's")

    def report(self) -> RecordScaling:
        """What a run's summary says of it (its `scaling`)."""
        return RecordScaling(set=self.set_name, record=self.record.name, rule=self.rule, scale_factor=self.factor,
                             normalisation_factor=self.normalisation, set_factor=self.set_factor, t1_s=self.t1_s,
                             sa_t1_before_g=self.sa_t1_before_g, sa_t1_after_g=self.sa_t1_after_g,
                             out_of_range=self.out_of_range, warning=self.warning())

    def line(self) -> str:
        where = f"set {self.set_name}, " if self.set_name else ""
        return (f"{where}record {self.record.name}: {self.rule} x{self.factor:.4g}; Sa(T1 = {self.t1_s:.3f} s, 5 %) "
                f"{self.sa_t1_before_g:.3f} g as recorded, {self.sa_t1_after_g:.3f} g scaled")


def fema_parts(name: str) -> tuple[str, str, str] | None:
    """(set, id, component) of a fema:<set>:<id>:<c> record name, else None."""
    parts = name.split(":")
    return (parts[1], parts[2], parts[3]) if len(parts) == 4 and parts[0] == "fema" else None


@lru_cache(maxsize=16)
def set_factor(set_name: str, period_s: float, target_g: float, time_scale: float = 1.0) -> float:
    """The one factor that brings the median Sa(T1) of the set's normalised records to target_g."""
    sa = []
    for name in fema_set(set_name):
        s, i, c = fema_parts(name)
        rec = load_record(name).time_scaled(time_scale)
        sa.append(fema_normalisation_factor(s, i) * record_sa_g(rec, period_s))
    return float(target_g / np.median(sa))


def scale_record(name: str, record: Record, scaling: Scaling, spec, set_name: str | None = None) -> ScaledRecord:
    """The record `name` (already loaded as `record`, at the building's time scale) scaled by the rule."""
    t1 = first_period(spec)
    before = record_sa_g(record, t1)
    parts = fema_parts(name)
    set_name = set_name or (parts[0] if parts else None)
    norm, sfac = 1.0, 1.0
    if scaling.rule == "p695":
        if parts is None:
            raise UserError(f"--scaling p695: record {name!r} is not a FEMA P695 record (fema:<set>:<id>:<a|b> or a "
                            f"set: {', '.join(FEMA_SETS)}); it has no published normalisation factor, use sa_t1:G")
        norm = fema_normalisation_factor(parts[0], parts[1])
        if scaling.target_g is not None:
            sfac = set_factor(set_name, t1, scaling.target_g, record.time_scale)
        factor = norm * sfac
    elif scaling.rule == "sa_t1":
        if before <= 0:
            raise UserError(f"--scaling {scaling}: record {name!r} has Sa(T1) = 0 and cannot be scaled to a target")
        factor = scaling.target_g / before
    else:
        factor = 1.0
    scaled = record if factor == 1.0 else record.scaled(factor)
    return ScaledRecord(scaled, set_name, str(scaling), factor, t1, before, before * factor, sfac, norm)
