"""The warnings of a comparison: runs whose cross-check says the run is wrong, and controllers whose force most
likely has the wrong sign.

The sign check. A controller more than 5 % worse than the passive TMD on the peak roof is not by that alone
wrong-signed: a controller may simply be poor at this record (a 2 Hz sine far from the TMD's tuning). Such a
controller is run once more, the same controller with its force negated (closed loop, same record, plant, device
and seed: `negated_roof_m`). A sign convention read the wrong way round is the likely cause when the negated
controller's peak roof is more than 5 % below the controller's as given (a sound but poor controller gets much
worse negated: the shipped osac on a 2 Hz sine of 0.2 g, 5.16 cm, negated 49.3 cm): then, and only then, the
warning, with both numbers. (Replaying the force history negated, open loop, does not
decide it: a wrong-signed feedback that drives the building into resonance has a force whose negation drives it just
as hard the other way.)
"""
from __future__ import annotations

import math
from typing import Callable

from controllers.base import Controller, as_controller

from .results import RunSummary

WORSE_THAN_PASSIVE = 0.05  # a controller 5 % worse than the passive TMD on the peak roof is examined
CROSSCHECK_FLOOR_M = 1e-10  # a deviation below 0.1 nm is rounding on a near-still run (a 1 ms run: 5e-14 m of 5e-10)


class Negated(Controller):
    """A controller with its force negated (its sensors, preview, signals and stats its own; no linear law declared:
    the declared one would be the controller's, not negated)."""

    def __init__(self, inner):
        self.inner = as_controller(inner)
        self.name = f"{self.inner.name} (negated)"
        self.preview_s = self.inner.preview_s

    @property
    def sensors(self) -> tuple[str, ...]:
        return self.inner.sensors

    def sensors_for(self, nominal) -> tuple[str, ...]:
        return self.inner.sensors_for(nominal)

    def reset(self, context) -> None:
        self.inner.reset(context)

    def update(self, y) -> float:
        return -float(self.inner.update(y))

    def signals(self) -> dict:
        return self.inner.signals()

    def stats(self) -> dict | None:
        return self.inner.stats()

    def close(self) -> None:
        self.inner.close()


def negated_roof_m(job: tuple) -> float:
    """Peak roof of run_case(*job) with the job's controller (job[2]) negated: run_case's arguments in its order,
    the controller object (the 9th) replaced (inf when that run became unstable)."""
    from controllers.base import lookup
    from .case import run_case
    args = list(job) + [None] * max(0, 9 - len(job))
    args[8] = Negated(lookup(job[2]).factory())
    res = run_case(*args)
    return math.inf if res.run.partial else float(res.run.roof_m)


def examined(runs: list[RunSummary], passive: RunSummary) -> list[RunSummary]:
    """The active controllers more than 5 % worse than the passive TMD on the peak roof, those the sign check runs
    again negated (a bound, an unstable run, or a partial passive run: none)."""
    ref = passive.roof_m
    return [r for r in runs if r.controller not in ("uncontrolled", "passive") and not r.bound
            and not r.partial and not passive.partial and r.roof_m > (1 + WORSE_THAN_PASSIVE) * ref]


def negated_roofs(jobs: list[tuple], workers: int) -> list[float]:
    """negated_roof_m of each job, in worker processes when there are several (each builds its controller by
    name, so nothing but the job is sent)."""
    if workers <= 1 or len(jobs) <= 1:
        return [negated_roof_m(job) for job in jobs]
    from .faults import worker_pool
    with worker_pool(min(workers, len(jobs))) as pool:
        return list(pool.map(negated_roof_m, jobs))


def worse_than_passive(runs: list[RunSummary], passive: RunSummary,
                       negated_roof: Callable[[RunSummary], float]) -> list[str]:
    """One line per active controller more than 5 % worse than the passive TMD on the peak roof that does more
    than 5 % better negated (module docstring). `negated_roof(run)`: the negated
    controller's peak roof (negated_roof_m), asked only of the runs examined."""
    ref = passive.roof_m
    out = []
    for r in examined(runs, passive):  # (an unstable run has its own warning)
        roof = r.roof_m
        flipped = negated_roof(r)
        if flipped < roof / (1 + WORSE_THAN_PASSIVE):
            out.append(f"{r.controller} makes the peak roof displacement {100 * (roof / ref - 1):.0f} % worse than "
                       f"the passive TMD ({100 * roof:.2f} cm against {100 * ref:.2f}), and with its force negated "
                       f"{100 * flipped:.2f} cm: check its sign (a positive force pushes the damper towards +x and the "
                       f"roof towards -x)")
    return out


def crosscheck_warnings(runs: list[RunSummary], spec, settings, label=lambda r: r.controller) -> list[str]:
    """One line naming the runs whose cross-check exceeds the testbed's tolerance (1e-6 of the peak roof, 1e-5 for
    yielding stories, and more than CROSSCHECK_FLOOR_M; runs with end-stop impacts have their own note): at RK4
    and the building's step that means the run is wrong; with another integrator or a coarser step, it is that
    integration's error."""
    tol = 1e-5 if spec.hysteresis is not None else 1e-6
    over = [f"{label(r)} ({r.crosscheck.crossval_max_rel_error:.1e})" for r in runs
            if not (r.end_stops and r.end_stops.stroke_impacts) and not r.crosscheck.crossval_max_rel_error <= tol
            and not r.crosscheck.crossval_max_abs_error_m <= CROSSCHECK_FLOOR_M]
    if not over:
        return []
    defaults = settings.integrator == "RK4" and settings.physics_dt == spec.physics_dt_s
    if defaults:
        why = "at the default stepping this means the run is wrong (please report it, with the command that made it)"
    else:
        why = (f"expected of {settings.integrator} at {settings.physics_dt * 1e3:g} ms (the check holds at RK4 and "
               f"the building's {spec.physics_dt_s * 1e3:g} ms)")
    return [f"MuJoCo and the analytic model differ by more than {tol:g} of the peak roof for {', '.join(over)}: "
            f"{why}"]
