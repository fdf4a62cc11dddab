"""Inputs that are accepted but deserve a word (docs/interrupts.md): more workers than cores, a --duration that cuts
the record; and the list of shipped studies with their sizes and expected times, for `study` without a name."""
from __future__ import annotations

import os
import sys

WIDTH = 120


def usable_cores() -> int:
    """The cores this process may run on (its affinity, which a container or taskset narrows), else the machine's."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def cap_workers(asked: int | None, option: str = "--workers") -> int:
    """The worker processes to start: `asked`, at most one per usable core (more only share the cores and cost
    memory), saying so in one line on stderr; None: one per core."""
    cores = usable_cores()
    if asked is None:
        return cores
    if asked > cores:
        print(f"note: {option} {asked} is more than the {cores} cores this process may use; running {cores} workers",
              file=sys.stderr)
        return cores
    return asked


def duration_note(settings, record) -> str:
    """'' or, when --duration stops the simulation before the record ends, what is cut (for the header line)."""
    if settings.duration is None or settings.duration >= record.duration:
        return ""
    return (f"; --duration {settings.duration:g} s cuts the record at {settings.duration:g} of its "
            f"{record.duration:.1f} s")


# --- the shipped studies -------------------------------------------------------------------------------------------

# CPU seconds one run costs per simulated second at a 1 ms physics step (one core; the shipped 11-story building,
# 10 s of El Centro, the bounds' LP not cached), measured on the development machine (2 cores) with
#   python -m atmd_mujoco.inputs
# (measure_costs below). A controller not listed costs DEFAULT_COST (variants, mpc-preview: their family's). The
# estimate is the sum over a study's runs of cost x simulated time x (1 ms / physics step), divided by the workers:
# a machine whose cores are busy with other work takes longer (on the loaded development machine, wall times were
# 2.5-4x these), and a process's start and the study's figures add a minute or so.
COST_S_PER_SIMULATED_S = {
    "uncontrolled": 0.031, "passive": 0.042, "bound": 0.321, "bound-ideal": 0.147, "at2nf": 0.077, "flc": 0.060,
    "fopid": 0.066, "lqr": 0.060, "lqg": 0.085, "mpc": 0.183, "osac": 0.066, "osmc": 0.071,
    "mpc-id": 0.913, "mpc-preview": 0.364,  # (measured as mpc-preview:1)
    "mpc-preview:whole": 2.247,  # its LP re-solves grow with the record: 10 s understates a whole record's cost
}
DEFAULT_COST = 0.07


def run_cost_s(controller: str, simulated_s: float, physics_dt: float) -> float:
    base = controller.partition(":")[0]
    cost = COST_S_PER_SIMULATED_S.get(controller, COST_S_PER_SIMULATED_S.get(
        base, COST_S_PER_SIMULATED_S.get(base.split("-")[0], DEFAULT_COST)))
    return cost * simulated_s * (1e-3 / physics_dt)


ASSUMED_RECORD_S = 40.0  # the length taken for a record that cannot be read here (its folder not found)


def hours_minutes(seconds: float) -> str:
    if seconds < 60:
        return "under a minute"
    minutes = round(seconds / 60)
    return f"{minutes} min" if minutes < 60 else f"{minutes // 60} h {minutes % 60:02d} min"


MEASURED_VARIANTS = ("mpc-id", "mpc-preview:1", "mpc-preview:whole")  # costlier than their family


def measure_costs(duration_s: float = 10.0, quake: str = "elcentro") -> dict[str, float]:
    """CPU seconds per simulated second of each controller of the default comparison: one run each in this
    process, `duration_s` of `quake` on the shipped building, the bounds' LP uncached (a fresh cache folder).
    CPU time, not wall time, so that a loaded machine measures the same."""
    import tempfile
    import time
    from controllers.base import default_comparison
    from .case import run_case
    from .records import load_record
    from .sim import SimSettings
    from .spec import NAMED_PLANTS, load_spec
    from .workspace import CACHE_ENV
    spec, record = load_spec(), load_record(quake)
    settings = SimSettings.for_building(spec, None, None, "RK4", duration_s)
    costs = {}
    with tempfile.TemporaryDirectory() as cache:
        os.environ[CACHE_ENV] = cache
        for name in ["uncontrolled", "passive"] + [c for c in default_comparison(spec) if c != "passive"] \
                + list(MEASURED_VARIANTS):
            t0 = time.process_time()
            run_case(spec, record, name, NAMED_PLANTS["nominal"], settings)
            costs[name] = (time.process_time() - t0) / duration_s
    return costs


if __name__ == "__main__":  # python -m atmd_mujoco.inputs: the cost table COST_S_PER_SIMULATED_S comes from
    for name, cost in measure_costs().items():
        print(f"{name:<14} {cost:.3f} CPU s per simulated s")
