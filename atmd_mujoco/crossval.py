"""Cross-validation: the force history MuJoCo applied, replayed through the exact analytic model of the same plant."""
from __future__ import annotations

import numpy as np

from .sim import Histories
from .spec import BuildingSpec, Plant
from .statespace import simulate, state_space
from .structure import structural_matrices


def cross_validate(hist: Histories, spec: BuildingSpec, plant: Plant, with_tmd: bool, h: float) -> dict:
    """Largest deviation of any floor's displacement over the run, absolute (m) and relative to the analytic
    peak roof displacement."""
    ss = state_space(structural_matrices(spec, plant, with_tmd))
    lin = simulate(ss, h, hist.ground_acc, hist.force)
    n = spec.n_floors
    err = float(np.max(np.abs(lin.x[:, :n] - hist.disp[:, :n])))
    peak_roof = float(np.max(np.abs(lin.x[:, n - 1])))
    return {"crossval_max_abs_error_m": err,
            "crossval_max_rel_error": err / peak_roof if peak_roof > 0 else 0.0,
            "analytic_peak_roof_displacement_m": peak_roof}
