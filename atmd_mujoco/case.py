"""One case (record x controller x plant): simulate, cross-validate, measure. The unit that `run` and the study
repeat."""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from controllers.base import Entry, GroundPreview, lookup
from .bound import GRID_S, clairvoyant_bound
from .replay import Replay
from .crossval import cross_validate
from .device import IDEAL, Device, DeviceController
from .metrics import damage_metrics, response_metrics
from .records import Record
from .results import EndStops, RunSummary
from .imperfections import Imperfections, ImperfectController
from .sim import Histories, SimSettings, building_model, controller_context, simulate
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
    """One run on the device given (default: as built). A controller's force passes the device's stroke guard and
    actuator (device.py), then the imperfections; references (uncontrolled, passive, the bounds) pass neither.
    `controller_object`: run this controller (named `controller`) instead of a registered one (the tuner's).
    `event`: a plant event (events.py), the building damaged during the record."""
    settings = replace(settings, seed=seed)  # the one seed, passed down through the control context
    if spec.hysteresis is not None and settings.duration is None:  # a yielding building's residual drift needs
        settings = replace(settings, duration=record.npts * record.dt + FREE_VIBRATION_TAIL_S)  # it to come to rest
    entry = lookup(controller) if controller_object is None else \
        Entry(controller, lambda: controller_object, True, "a controller object", in_default=False)
    entry.require(spec)
    if event is not None and entry.clairvoyant:
        raise UserError(f"{controller}: the bound's LP is of an unchanging plant; with a plant event it would bound "
                        f"nothing (leave the bound out)")
    imp = imperfections or Imperfections()
    if imp.actuator is not None:
        device = device.with_actuator(imp.actuator.lag_s, imp.actuator.rate_limit_N_per_s)
    if entry.clairvoyant:
        device = IDEAL if entry.name == "bound-ideal" else device
    end_stops = (device.end_stops or imp.end_stops) and not entry.clairvoyant  # the replay is checked bare
    bm = building_model(spec, plant, entry.with_tmd, settings, end_stops=end_stops)
    bound_numbers = None

    def device_controller():
        """A fresh controller inside the device's force path (seeded by its context at reset)."""
        inner = entry.factory()
        preview = None
        if getattr(inner, "preview_s", 0.0) > 0:  # an early-warning system's view of the record
            ag = record.ground_acceleration(settings.physics_dt, settings.n_steps(record))
            preview = GroundPreview(ag[::settings.steps_per_control], settings.control_dt, inner.preview_s)
        return DeviceController(inner, spec, device, preview)

    ctl = guarded = None
    t0 = time.perf_counter()
    if entry.clairvoyant:
        # a yielding building's reference is the elastic building's LP over the record (the force ends with it)
        lp_spec, lp_steps = (spec, settings.n_steps(record)) if spec.hysteresis is None else (
            replace(spec, hysteresis=None), replace(settings, duration=None).n_steps(record))
        b = clairvoyant_bound(lp_spec, plant, record, settings.physics_dt, lp_steps,
                              grid_s=GRID_S * spec.record_time_scale,  # a laboratory model's time scale
                              device=device, control_dt=settings.control_dt)
        ctl = Replay(b.force, settings.control_dt)
        bound_numbers = b.summary()
        if spec.hysteresis is not None:  # the LP is the elastic building's: on a yielding one it bounds nothing
            bound_numbers |= {"elastic_reference": True, "label": "elastic reference, not a bound"}
    elif not entry.is_reference:
        ctl = guarded = device_controller()
    if ctl is not None and imp.any_signal_model:
        peaks = None
        if imp.sensors is not None and imp.sensors.noise_fraction > 0:  # sigma relative to the ideal run's peaks
            ideal = run_case(spec, record, controller, plant, settings, seed, device=device,
                             controller_object=controller_object, event=event).hist
            ctl.reset(controller_context(spec, settings))
            peaks = np.array([np.max(np.abs(channel(ideal, s, spec.outputs()))) for s in ctl.sensors])
            if guarded is not None:
                ctl = guarded = device_controller()
        ctl = ImperfectController(ctl, imp, peaks)
    if entry.clairvoyant:  # its replay at a finer step (REPLAY_SUBSTEPS), cross-checked there (never an event)
        replay_settings = replace(settings, physics_dt=settings.physics_dt / REPLAY_SUBSTEPS,
                                  duration=settings.n_steps(record) * settings.physics_dt)
        fine = simulate(building_model(spec, plant, entry.with_tmd, replay_settings, end_stops=end_stops), record,
                        replay_settings, ctl)
        crosscheck = cross_validate(fine, spec, plant, entry.with_tmd, replay_settings.physics_dt)
        hist = every(fine, REPLAY_SUBSTEPS)
    else:
        hist = simulate(bm, record, settings, ctl, event)
        crosscheck = cross_validate(hist, spec, plant, entry.with_tmd, settings.physics_dt, event)
    wall = time.perf_counter() - t0
    remote = guarded.inner.report() if guarded is not None and hasattr(guarded.inner, "report") else None
    if remote is not None:  # the link's events beside the fallback, in the recording
        hist.events += [(e["time_s"], e["message"]) for e in remote["events"]]
    masses = np.diag(structural_matrices(spec, plant, entry.with_tmd).M)
    run = RunSummary(
        quake=record.name, controller=controller, plant=plant.name, plant_params=plant.params(),
        record=record.provenance(), response=response_metrics(hist, masses, spec, entry.with_tmd),
        stroke_limit_m=spec.stroke_limit_m, force_limit_N=spec.force_limit_N,
        crosscheck=crosscheck,
        fallback=hist.fallback,
        settings={"physics_dt": settings.physics_dt / (REPLAY_SUBSTEPS if entry.clairvoyant else 1),
                  "control_dt": settings.control_dt,
                  "integrator": settings.integrator, "duration_s": float(hist.t[-1]), "seed": seed},
        sim_wall_s=wall,
        device=device.to_dict(spec) | {"end_stops": end_stops} if entry.with_tmd else None,
        stroke_guard=({"on": guarded.device.stroke_guard, **(guarded.device.guard_params(spec) or {})}
                      if guarded is not None else None),
        stroke_guard_active_s=guarded.active_updates * settings.control_dt if guarded is not None else 0.0,
        imperfections=imp.to_dict() if imp != Imperfections() else None,
        partial_reason=hist.partial["reason"] if hist.partial else None,
        stopped_at_s=hist.partial["time_s"] if hist.partial else None,
        end_stops=end_stop_metrics(hist), bound=bound_numbers, damage=damage_metrics(hist, spec),
        solver=guarded.inner.stats() if guarded is not None and hasattr(guarded.inner, "stats") else None,
        remote=remote, realtime=hist.realtime.report().to_dict() if hist.realtime is not None else None,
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
