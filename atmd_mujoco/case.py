"""One case (record x controller x plant): simulate, cross-validate, measure. The unit that `run` and the study
repeat."""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from controllers.base import Entry, GroundPreview, Reference, as_controller, lookup
from .bound import GRID_S, clairvoyant_bound
from .replay import Replay
from .crossval import cross_validate
from .device import IDEAL, Device, ForcePath
from .metrics import damage_metrics, response_metrics
from .records import Record
from .results import BoundNumbers, EndStops, LinkReport, RunSummary
from .imperfections import Imperfections
from .sim import Histories, SimSettings, building_model, simulate
from . import UserError
from .spec import BuildingSpec, Plant
from .structure import structural_matrices


FREE_VIBRATION_TAIL_S = 20.0  # a yielding building runs this long after its record by default
# The bound's replay runs at the building's physics step / REPLAY_SUBSTEPS. Its LP force is bang-bang, switching
# between +-u_max at the LP's grid (Northridge on the lab model: 1173 sign changes in 8 s, 78 % of its energy above
# 40 Hz), unlike any controller's: it rings the high modes, where RK4's error grows as h^4 (the lab model's third
# mode, 28.5 Hz: 7.1e-7 of the peak roof at 0.2 ms, 4.4e-8 at 0.1 ms, 2.7e-9 at 0.05 ms), and multiplies the
# yielding stories' velocity reversals, where the Bouc-Wen law's |v| costs RK4 its order (about h^2: 3.4e-6 at 1 ms,
# 8.7e-7 at 0.5 ms, 2.6e-7 at 0.25 ms). The histories are kept at the building's step, like every other run's.
REPLAY_SUBSTEPS = 4


@dataclass
class CaseResult:
    run: RunSummary
    hist: Histories

    @property
    def summary(self) -> dict:
        """run.to_dict(): the on-disk form (the writers read `run`)."""
        return self.run.to_dict()


def channel(hist: Histories, name: str, outputs) -> np.ndarray:
    """The history of one named output (outputs.py) from a run's histories."""
    o = outputs[name]
    cols = {"disp": hist.disp, "vel": hist.vel, "acc": hist.abs_acc, "drift": hist.disp, "stroke": hist.disp,
            "stroke_rate": hist.vel}
    if o.kind in cols:
        x = cols[o.kind]
        return x[:, o.dof] - (x[:, o.ref] if o.ref >= 0 else 0.0)
    return {"table_pos": hist.table_pos, "table_vel": hist.table_vel, "table_acc": hist.table_acc,
            "damper_force": hist.force}[o.kind]


def run_case(spec: BuildingSpec, record: Record, controller: str, plant: Plant, settings: SimSettings,
             seed: int = 0, imperfections: Imperfections | None = None, device: Device = Device(),
             controller_object=None, event=None) -> CaseResult:
    """One case: the building `spec` as `plant`, the record, the device (default: as built; `imperfections`, given
    apart as the commands read them, become its own), the controller or reference named, the settings -> the
    result. A controller's force passes the device's force path (device.ForcePath); a reference passes none (a
    bound's replay only the device's faults). `controller_object`: run this controller (named `controller`) instead
    of a registered one (the tuner's). `event`: a plant event (events.py), the building damaged during the record.
    The case runs on one BLAS thread: see _blas."""
    with _blas().limit(limits=1, user_api="blas"):
        return _case(spec, record, controller, plant, settings, seed, imperfections, device, controller_object, event)


@lru_cache(maxsize=1)
def _blas():
    """The BLAS libraries loaded (NumPy's and SciPy's OpenBLAS), found once (threadpoolctl). A case runs on one
    thread of theirs, so that it gives the same numbers wherever it runs: OpenBLAS splits a product differently on
    two threads (mpc's force moved by 4e-6 N between a run in a worker process, one thread, and the same run in a
    command's own process, two), and the matrices are small enough that a second thread only costs (mpc on 15 s of
    El Centro: half the CPU time, and less wall time, on one)."""
    from threadpoolctl import ThreadpoolController
    return ThreadpoolController()


def _case(spec: BuildingSpec, record: Record, controller: str, plant: Plant, settings: SimSettings, seed: int,
          imperfections: Imperfections | None, device: Device, controller_object, event) -> CaseResult:
    settings = replace(settings, seed=seed)  # the one seed, passed down through the control context
    if spec.hysteresis is not None and settings.duration is None:  # a yielding building's residual drift needs
        settings = replace(settings, duration=record.npts * record.dt + FREE_VIBRATION_TAIL_S)  # it to come to rest
    if imperfections is not None:
        device = device.with_imperfections(imperfections)
    what = lookup(controller) if controller_object is None else \
        Entry(controller, lambda: controller_object, "a controller object", in_default=False)
    what.require(spec)
    if not isinstance(what, Reference):
        return _controller_case(spec, record, what, plant, settings, device, event)
    if what.clairvoyant:
        return _bound_case(spec, record, what, plant, settings, device, event)
    bm = building_model(spec, plant, what.with_tmd, settings, end_stops=device.has_end_stops)
    t0 = time.perf_counter()
    hist = simulate(bm, record, settings, None, event)
    crosscheck = cross_validate(hist, spec, plant, what.with_tmd, settings.physics_dt, event)
    return _result(spec, record, what, plant, settings, hist, crosscheck, time.perf_counter() - t0,
                   device.to_dict(spec), device)


def force_path(entry: Entry, spec: BuildingSpec, record: Record, settings: SimSettings, device: Device,
               sensor_peaks: np.ndarray | None = None) -> ForcePath:
    """A fresh controller on the device's force path (seeded by its context at reset), told the record ahead when
    it asks for a preview (an early-warning system's view)."""
    controller = as_controller(entry.factory())
    preview = None
    if controller.preview_s > 0:
        ag = record.ground_acceleration(settings.physics_dt, settings.n_steps(record))
        preview = GroundPreview(ag[::settings.steps_per_control], settings.control_dt, controller.preview_s)
    return ForcePath(controller, spec, device, preview, sensor_peaks)


def ideal_sensor_peaks(spec: BuildingSpec, record: Record, entry: Entry, plant: Plant, settings: SimSettings,
                       device: Device, event=None) -> np.ndarray:
    """Each sensor's peak |y| (the controller's, then the guard's) in the same run without imperfections (the
    device's own parts, the file's actuator values kept): the scale of a relative sensor noise (noise_fraction)."""
    bare = device.parts
    path = force_path(entry, spec, record, settings, bare)
    hist = simulate(building_model(spec, plant, True, settings, end_stops=bare.end_stops), record, settings, path,
                    event)
    return np.array([np.max(np.abs(channel(hist, s, spec.outputs()))) for s in path.sensors])


def _controller_case(spec: BuildingSpec, record: Record, entry: Entry, plant: Plant, settings: SimSettings,
                     device: Device, event) -> CaseResult:
    sensors = device.imperfections.sensors
    peaks = (ideal_sensor_peaks(spec, record, entry, plant, settings, device, event)
             if sensors is not None and sensors.noise_fraction > 0 else None)  # (a separate run, before this one)
    path = force_path(entry, spec, record, settings, device, peaks)
    bm = building_model(spec, plant, True, settings, end_stops=device.has_end_stops)
    t0 = time.perf_counter()
    hist = simulate(bm, record, settings, path, event)
    crosscheck = cross_validate(hist, spec, plant, True, settings.physics_dt, event)
    wall = time.perf_counter() - t0
    remote = path.report()
    if remote is not None:  # the link's events beside the fallback, in the recording
        hist.events += [(e["time_s"], e["message"]) for e in remote.events]
    return _result(spec, record, entry, plant, settings, hist, crosscheck, wall, device.to_dict(spec), device,
                   path=path, remote=remote)


def _bound_case(spec: BuildingSpec, record: Record, ref: Reference, plant: Plant, settings: SimSettings,
                device: Device, event) -> CaseResult:
    """The bound's LP on its device (the run's, or the ideal one), its force history replayed through the run's
    faults at a finer step (REPLAY_SUBSTEPS) on the bare damper, and cross-checked there."""
    if event is not None:
        raise UserError(f"{ref.name}: the bound's LP is of an unchanging plant; with a plant event it would bound "
                        f"nothing (leave the bound out)")
    lp_device = IDEAL if ref.bound == "ideal" else device.parts
    # a yielding building's reference is the elastic building's LP over the record (the force ends with it)
    lp_spec, lp_steps = (spec, settings.n_steps(record)) if spec.hysteresis is None else (
        replace(spec, hysteresis=None), replace(settings, duration=None).n_steps(record))
    t0 = time.perf_counter()
    b = clairvoyant_bound(lp_spec, plant, record, settings.physics_dt, lp_steps,
                          grid_s=GRID_S * spec.record_time_scale,  # a laboratory model's time scale
                          device=lp_device, control_dt=settings.control_dt)
    bound_numbers = b.summary()
    if spec.hysteresis is not None:  # the LP is the elastic building's: on a yielding one it bounds nothing
        bound_numbers = replace(bound_numbers, elastic_reference=True, label="elastic reference, not a bound")
    replay = ForcePath(Replay(b.force, settings.control_dt), spec, lp_device.with_imperfections(device.imperfections),
                       replay=True)
    fine_settings = replace(settings, physics_dt=settings.physics_dt / REPLAY_SUBSTEPS,
                            duration=settings.n_steps(record) * settings.physics_dt)
    fine = simulate(building_model(spec, plant, True, fine_settings, end_stops=False), record, fine_settings, replay)
    crosscheck = cross_validate(fine, spec, plant, True, fine_settings.physics_dt)
    wall = time.perf_counter() - t0
    return _result(spec, record, ref, plant, fine_settings, every(fine, REPLAY_SUBSTEPS), crosscheck, wall,
                   lp_device.to_dict(spec) | {"end_stops": False}, device, bound=bound_numbers)


def _result(spec: BuildingSpec, record: Record, what: Entry | Reference, plant: Plant, settings: SimSettings,
            hist: Histories, crosscheck, wall: float, device_dict: dict, device: Device, path: ForcePath | None = None,
            remote: LinkReport | None = None, bound: BoundNumbers | None = None) -> CaseResult:
    """The measured run (`settings`: those of the histories' integration, a bound's finer replay's)."""
    masses = np.diag(structural_matrices(spec, plant, what.with_tmd).M)
    imp = device.imperfections
    run = RunSummary(
        quake=record.name, controller=what.name, plant=plant.name, plant_params=plant.params(),
        record=record.provenance(), response=response_metrics(hist, masses, spec, what.with_tmd),
        stroke_limit_m=spec.stroke_limit_m, force_limit_N=spec.force_limit_N,
        crosscheck=crosscheck,
        fallback=hist.fallback,
        settings={"physics_dt": settings.physics_dt,
                  "control_dt": settings.control_dt,
                  "integrator": settings.integrator, "duration_s": float(hist.t[-1]), "seed": settings.seed},
        sim_wall_s=wall,
        device=device_dict if what.with_tmd else None,
        stroke_guard=({"on": path.device.stroke_guard, **(path.device.guard_params(spec) or {})}
                      if path is not None else None),
        stroke_guard_active_s=path.active_updates * settings.control_dt if path is not None else 0.0,
        imperfections=imp.to_dict() if imp != Imperfections() else None,
        partial_reason=hist.partial["reason"] if hist.partial else None,
        stopped_at_s=hist.partial["time_s"] if hist.partial else None,
        end_stops=end_stop_metrics(hist), bound=bound, damage=damage_metrics(hist, spec),
        solver=path.stats() if path is not None else None,
        remote=remote, realtime=hist.realtime.report() if hist.realtime is not None else None,
        plant_event=hist.plant_event)
    return CaseResult(run, hist)


def every(hist: Histories, m: int) -> Histories:
    """The histories at every m-th step (the force, held over each fine step, is held over the coarse one too:
    m divides the control period's steps)."""
    arrays = {k: (v[::m] if isinstance(v, np.ndarray) else v) for k, v in vars(hist).items() if k != "signals"}
    return Histories(**arrays, signals=hist.signals)


def end_stop_metrics(hist: Histories) -> EndStops | None:
    """Impacts (engagements of the bumper) and the peak bumper force, when the end stops are modelled."""
    if hist.bumper_force is None:
        return None
    engaged = np.abs(hist.bumper_force) > 0.0
    impacts = int(np.count_nonzero(engaged[1:] & ~engaged[:-1]) + int(engaged[0]))
    return EndStops(impacts, float(np.max(np.abs(hist.bumper_force))))


def run_cases(jobs: list[tuple], workers: int, desc: str, quiet: bool = False) -> list[CaseResult]:
    """run_case(*job) for every job, in worker processes (MuJoCo's control callback is process-global: never
    threads), the results in the jobs' order and identical to a serial run. A progress bar on stderr (runs done and
    to do, elapsed and remaining time, the controllers running) unless quiet or stderr is not a terminal."""
    import sys
    from concurrent.futures import as_completed

    from tqdm import tqdm

    from .faults import worker_pool
    bar = tqdm(total=len(jobs), desc=desc, unit="run", file=sys.stderr, disable=quiet or not sys.stderr.isatty())
    try:
        if workers <= 1 or len(jobs) <= 1:
            out = []
            for job in jobs:
                bar.set_postfix_str(job[2])
                out.append(run_case(*job))
                bar.update()
            return out
        results: dict[int, CaseResult] = {}
        with worker_pool(min(workers, len(jobs))) as pool:  # a Ctrl-C or an error ends the workers at once
            futures = {pool.submit(run_case, *job): i for i, job in enumerate(jobs)}
            running = {i: jobs[i][2] for i in futures.values()}
            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                del running[i]
                bar.set_postfix_str(", ".join(list(running.values())[:workers]))
                bar.update()
        return [results[i] for i in range(len(jobs))]
    finally:
        bar.close()
