"""The clairvoyant bound's disk cache: one .npz per record, plant, building, device, stepping and grid in the cache
root's bound/ (workspace.py: $ATMD_CACHE_DIR, else ~/.cache/atmd_mujoco), so that a table's bound is solved once (its
LP takes seconds to minutes) and read back, to the bit, by every later run."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import NamedTuple

import numpy as np

from . import workspace
from .io import atomic_savez
from .records import Record
from .spec import BuildingSpec, Plant

VERSION = 2  # in the key: a change to the LP or the certificate that moves their numbers bumps it


class CachedBound(NamedTuple):
    """What a solve leaves for the next run: the LP's force per control period, its optimum, the certified value
    and the time the solve took."""
    force: np.ndarray
    peak_m: float
    certified_m: float
    solve_s: float


class BoundCache(NamedTuple):
    """One bound's file: load() the solve cached there (None: not yet), save() it (atomically)."""
    path: Path

    def load(self) -> CachedBound | None:
        if not self.path.is_file():
            return None
        with np.load(self.path) as f:
            return CachedBound(f["force"], float(f["peak"]), float(f["certified"]), float(f["solve_s"]))

    def save(self, solved: CachedBound) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        atomic_savez(self.path, {"force": solved.force, "peak": np.array(solved.peak_m),
                                 "certified": np.array(solved.certified_m), "solve_s": np.array(solved.solve_s)})


def bound_cache(spec: BuildingSpec, plant: Plant, record: Record, h: float, n_steps: int, grid_s: float,
                control_dt: float, stroke_limit: bool, lag: float, rate: float,
                cache_dir: Path | None = None) -> BoundCache:
    """The file of the bound with these inputs: its name a hash of all of them (the record by its samples)."""
    blob = json.dumps({"spec": spec.to_dict(), "plant": plant.params(), "record": record.sha256,
                       "accel": hashlib.sha256(record.accel.tobytes()).hexdigest(), "dt": record.dt, "h": h,
                       "n": n_steps, "grid": grid_s, "control_dt": control_dt, "stroke": stroke_limit, "lag": lag,
                       "rate": rate, "v": VERSION}, sort_keys=True, default=str)
    key = hashlib.sha256(blob.encode()).hexdigest()[:24]
    root = Path(cache_dir) / "bound" if cache_dir else workspace.cache_dir("bound")
    return BoundCache(root / f"{key}.npz")
