"""Cross-validation: the force history MuJoCo applied, replayed through the exact analytic model of the same plant.

The actuator's force is held over each step, so its replay is exact (1e-9 at the defaults). When the damper hits an
end stop, the bumper's force (a soft constraint that MuJoCo recomputes in every RK4 stage) is known only at the
samples: it is replayed as the average of each step's two samples on top of the actuator's, and the deviation that
remains (about 1 % of the peak roof during an impact) is the sampling of the bumper, reported in `crossval_note`.
"""
from __future__ import annotations

import numpy as np

from .hysteresis import bouc_wen_system, reference_response
from .results import CrossCheck
from .histories import Histories
from .spec import BuildingSpec, Plant
from .statespace import simulate, state_space
from .structure import structural_matrices


def cross_validate(hist: Histories, spec: BuildingSpec, plant: Plant, with_tmd: bool, h: float,
                   event=None) -> CrossCheck:
    """Largest deviation of any floor's displacement over the run, absolute (m) and relative to the analytic
    peak roof displacement. A plant event that fired at step k_e (events.py): the plant's exact model up to t_k_e,
    then the damaged plant's from its own state there."""
    ss = state_space(structural_matrices(spec, plant, with_tmd))
    force = hist.force
    impacts = hist.bumper_force is not None and bool(np.any(hist.bumper_force != 0.0))
    if impacts:
        b = hist.bumper_force
        force = force + np.append(0.5 * (b[:-1] + b[1:]), b[-1])
    n = spec.n_floors
    fired = hist.plant_event.step if event is not None else None
    if spec.hysteresis is None and fired is not None and fired < len(hist.ground_acc) - 1:
        before = simulate(ss, h, hist.ground_acc[:fired + 1], force[:fired + 1])
        damaged = state_space(structural_matrices(spec, event.damaged_plant(plant, n), with_tmd))
        after = simulate(damaged, h, hist.ground_acc[fired:], force[fired:],
                         z0=np.concatenate([before.x[-1], before.v[-1]]))
        x = np.vstack([before.x[:-1], after.x])
    elif spec.hysteresis is None:
        x = simulate(ss, h, hist.ground_acc, force).x
    else:  # yielding stories: RK4 at half the step on the same equations (hysteresis.py)
        mats, stories = bouc_wen_system(spec, plant, with_tmd)
        x = reference_response(mats, stories, hist.ground_acc, force, h)
    err = float(np.max(np.abs(x[:, :n] - hist.disp[:, :n])))
    peak_roof = float(np.max(np.abs(x[:, n - 1])))
    note = ("the damper hit its end stops: the bumper's force, sampled every step, is replayed with the actuator's; "
            "the deviation is that sampling's (the actuator's own replay is exact)") if impacts else None
    return CrossCheck(err, err / peak_roof if peak_roof > 0 else 0.0, peak_roof, note)
