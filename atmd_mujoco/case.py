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
from .sim import Histories, SimSettings, building_model, simulate
from .spec import BuildingSpec, Plant


@dataclass
class CaseResult:
    summary: dict
    hist: Histories


def run_case(spec: BuildingSpec, record: Record, controller: str, plant: Plant, settings: SimSettings,
             seed: int = 0) -> CaseResult:
    entry = lookup(controller)
    bm = building_model(spec, plant, entry.with_tmd, settings)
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
        **extra,
    }
    return CaseResult(summary, hist)
