"""One case (record x controller x plant): simulate, cross-validate, measure. The unit that `run` and the study
repeat."""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from controllers.base import lookup
from .bound import Replay, clairvoyant_bound
from .crossval import cross_validate
from .metrics import response_metrics
from .records import Record
from .imperfections import Imperfections, ImperfectController
from .sim import Histories, SimSettings, building_model, controller_context, simulate
from .spec import BuildingSpec, Plant


@dataclass
class CaseResult:
    summary: dict
    hist: Histories


def channel(hist: Histories, name: str, n_floors: int) -> np.ndarray:
    """The history of one sensor channel (as controllers name them) from a run's histories."""
    kind, _, which = name.partition("_")
    col = n_floors if which == "tmd" else (int(which) - 1 if which.isdigit() else None)
    table = {"disp": hist.disp, "vel": hist.vel, "acc": hist.abs_acc}
    if kind in table and col is not None:
        return table[kind][:, col]
    return {"stroke": hist.stroke, "stroke_rate": hist.stroke_rate, "table_pos": hist.table_pos,
            "table_vel": hist.table_vel, "table_acc": hist.table_acc}[name]


def run_case(spec: BuildingSpec, record: Record, controller: str, plant: Plant, settings: SimSettings,
             seed: int = 0, imperfections: Imperfections | None = None) -> CaseResult:
    entry = lookup(controller)
    imp = imperfections or Imperfections()
    bm = building_model(spec, plant, entry.with_tmd, settings, end_stops=imp.end_stops)
    ctl = entry.factory() if entry.factory is not None else None
    extra = {}
    t0 = time.perf_counter()
    if entry.clairvoyant:
        b = clairvoyant_bound(spec, plant, record, settings.physics_dt, settings.n_steps(record))
        ctl = Replay(b.force, b.grid_s)
        extra["bound"] = {"grid_s": b.grid_s, "lp_peak_roof_displacement_m": b.peak_roof_m,
                          "solve_s": b.solve_s, "cached": b.cached}
    elif ctl is not None and hasattr(ctl, "seed"):
        ctl.seed = seed
    if ctl is not None and imp.any_signal_model:
        peaks = None
        if imp.sensors is not None and imp.sensors.noise_fraction > 0:  # sigma relative to the ideal run's peaks
            ideal = run_case(spec, record, controller, plant, settings, seed).hist
            ctl.reset(controller_context(spec, settings))
            peaks = np.array([np.max(np.abs(channel(ideal, s, spec.n_floors))) for s in ctl.sensors])
            ctl = entry.factory() if not entry.clairvoyant else ctl
            if hasattr(ctl, "seed"):
                ctl.seed = seed
        ctl = ImperfectController(ctl, imp, peaks)
    hist = simulate(bm, record, settings, ctl)
    wall = time.perf_counter() - t0
    masses = np.asarray(spec.floor_mass_kg) * (1 + plant.dM)
    if entry.with_tmd:
        masses = np.append(masses, spec.tmd.mass_kg)
    summary = {
        "quake": record.name,
        "controller": controller,
        "plant": plant.name,
        "plant_params": plant.params(),
        "record": record.provenance(),
        **response_metrics(hist, masses, spec.n_floors, spec.story_height_m, spec.stroke_limit_m),
        "stroke_limit_m": spec.stroke_limit_m,
        "force_limit_N": spec.force_limit_N,
        **cross_validate(hist, spec, plant, entry.with_tmd, settings.physics_dt),
        "fallback": hist.fallback,
        "settings": {"physics_dt": settings.physics_dt, "control_dt": settings.control_dt,
                     "integrator": settings.integrator, "duration_s": float(hist.t[-1]), "seed": seed},
        "sim_wall_s": wall,
        "imperfections": imp.to_dict() if imp != Imperfections() else None,
        "partial": hist.partial is not None,
        **({"partial_reason": hist.partial["reason"], "stopped_at_s": hist.partial["time_s"]} if hist.partial else {}),
        **end_stop_metrics(hist),
        **extra,
    }
    return CaseResult(summary, hist)


def end_stop_metrics(hist: Histories) -> dict:
    """Impacts (engagements of the bumper) and the peak bumper force, when the end stops are modelled."""
    if hist.bumper_force is None:
        return {}
    engaged = np.abs(hist.bumper_force) > 0.0
    impacts = int(np.count_nonzero(engaged[1:] & ~engaged[:-1]) + int(engaged[0]))
    out = {"stroke_impacts": impacts, "peak_bumper_force_N": float(np.max(np.abs(hist.bumper_force)))}
    if impacts:
        out["crossval_note"] = ("the end stops engaged: the analytic model has no stops, so the cross-validation "
                                "deviation during and after the impacts is expected")
    return out
