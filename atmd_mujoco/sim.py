"""One simulation: the building on the shaking table under one record, with one controller or none.

The loop is the only place that touches MuJoCo's control callback. Timing conventions:
- physics steps t_k = k h; the table drive's control over step k is the slope of the ground acceleration, so the
  table's acceleration is the record interpolated linearly inside every integrator stage (see mjcf.py);
- a controller is updated once per control period, at the first callback of the step that opens the period (the
  loop raises a flag; RK4's three further stage calls see it lowered), from the position and velocity sensors of
  the state at the start of that step, and its force is held until the next update;
- sensors recorded for t_k belong to the state at t_k: `mj_step` evaluates them (accelerations included, with the
  force held over step k) in the `mj_forward` at its start, so step k's readings are the state at t_k; one last
  `mj_forward` gives t_N. MuJoCo's qacc after an RK4 step comes from its last stage and is never read.
Runs without a controller (uncontrolled, passive) are open-loop and go through `mujoco.rollout` (no Python per step).
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np
from mujoco import rollout

from . import UserError
from .histories import Histories  # noqa: F401 (a run's result: sim.Histories, defined with its stored layout)
from .physics import BuildingPhysics, control_callback, table_drive_controls  # noqa: F401 (sim's API)
from .native import native_law, run_linear
from .realtime import Pacer
from .records import Record
from .results import Fallback, PlantEventReport
from .spec import BuildingSpec, Plant
from controllers.base import Diverged, as_controller

SIGNAL_DT = 0.01  # s between logged samples of a controller's internal signals

INTEGRATORS = {"Euler": mujoco.mjtIntegrator.mjINT_EULER, "RK4": mujoco.mjtIntegrator.mjINT_RK4,
               "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}


MAX_DURATION_S = 600.0  # ten minutes of simulated time: the records last under one, their free vibration less


def check_step(value, label: str) -> None:
    """A physics step or control period: a finite number of seconds in (0, 1]; `label` names where it was given."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 < value <= 1.0):
        raise UserError(f"{label} {value}: must be a positive time step in s (at most 1 s)")


@dataclass(frozen=True)
class SimSettings:
    """Time stepping: physics step h, control period (a whole number of steps), integrator, optional duration."""
    physics_dt: float = 1e-3
    control_dt: float = 1e-3
    integrator: str = "RK4"
    duration: float | None = None  # default: the record and its ramp to zero
    roof_bound_fraction: float = 0.05  # a run stops (partial) when the roof passes this fraction of the height
    seed: int = 0  # the one seed of a run: controllers (ControlContext.seed) and imperfections draw from it
    realtime: bool = False  # a closed-loop run paced against the wall clock, one control period each (realtime.py)

    def __post_init__(self):
        if self.integrator not in INTEGRATORS:
            raise UserError(f"unknown integrator {self.integrator!r}; choose one of {', '.join(INTEGRATORS)}")
        for key in ("physics_dt", "control_dt"):
            check_step(getattr(self, key), f"--{key.replace('_', '-')}")
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise UserError(f"--physics-dt {self.physics_dt} must divide --control-dt {self.control_dt} "
                            f"(a whole number of physics steps per control period)")
        if self.duration is not None and not (math.isfinite(self.duration) and 0 < self.duration <= MAX_DURATION_S):
            raise UserError(f"--duration {self.duration:g}: must be a positive number of seconds, at most "
                            f"{MAX_DURATION_S:g} (a run keeps its history in memory: about 4 MB per second)")

    @classmethod
    def for_building(cls, spec, physics_dt=None, control_dt=None, integrator="RK4", duration=None) -> "SimSettings":
        """The building's own steps (spec.physics_dt_s, spec.control_dt_s) where none is given (None, not 0: a
        zero step is refused)."""
        return cls(spec.physics_dt_s if physics_dt is None else physics_dt,
                   spec.control_dt_s if control_dt is None else control_dt, integrator, duration)

    def roof_bound_m(self, spec) -> float:
        """The physical bound on a floor's displacement (5 % of the height by default): past it a run is unstable
        and stops (sim: any floor; env: the roof)."""
        return self.roof_bound_fraction * spec.height_m

    @property
    def steps_per_control(self) -> int:
        return int(round(self.control_dt / self.physics_dt))

    def n_steps(self, record: Record) -> int:
        duration = self.duration if self.duration is not None else record.npts * record.dt
        return max(1, int(math.ceil(duration / self.physics_dt - 1e-9)))


def building_model(spec: BuildingSpec, plant: Plant, with_tmd: bool, settings: SimSettings,
                   end_stops: bool = False) -> BuildingPhysics:
    """The compiled model for these settings (cached: only the step and the integrator change the model)."""
    return _compiled(spec, plant, with_tmd, settings.physics_dt, settings.integrator, end_stops)


@lru_cache(maxsize=32)
def _compiled(spec: BuildingSpec, plant: Plant, with_tmd: bool, physics_dt: float, integrator: str,
              end_stops: bool) -> BuildingPhysics:
    return BuildingPhysics.build(spec, plant, with_tmd, physics_dt, integrator, end_stops)


class _ControlCallback:
    """State of the control callback. `function(m, d)` returns the plain function given to mjcb_control: a closure
    over views of this run's MjData made once (MuJoCo calls it at every RK4 stage, so its idle path must cost
    next to nothing; attribute access on MjData would build a new array view at every call)."""

    def __init__(self, controller, obs_idx: np.ndarray, actuator: int, control_dt: float):
        self.controller, self.obs_idx, self.actuator = controller, obs_idx, actuator
        self.control_dt = control_dt
        self.pending = False
        self.error: BaseException | None = None
        self.fallback: Fallback | None = None
        self.n_updates = 0
        self.signal_every = max(1, int(round(SIGNAL_DT / control_dt)))
        self.signal_rows: list[dict] = []
        self.columns: dict[str, np.ndarray] | None = None  # the native loop's signals (take_native)

    def function(self, data):
        sensordata, ctrl = data.sensordata, data.ctrl
        obs_idx, actuator = self.obs_idx, self.actuator
        update, signals = self.controller.update, self.controller.signals

        def callback(m, d):
            if not self.pending:
                return
            self.pending = False
            if self.fallback is not None:
                return  # passive for the rest of the record: the force stays at zero
            try:
                u = float(update(sensordata[obs_idx]))
                if self.n_updates % self.signal_every == 0:
                    self.signal_rows.append(signals())
            except Diverged as exc:
                u, reason = math.nan, str(exc)
            except BaseException as exc:  # surfaces after mj_step returns; MuJoCo must not see a Python exception
                self.error = exc
                ctrl[actuator] = 0.0
                return
            else:
                reason = f"controller returned a non-finite force ({u})"
            if not math.isfinite(u):
                self.fallback = Fallback(self.n_updates * self.control_dt, f"{reason}; passive TMD from here on")
                u = 0.0
            ctrl[actuator] = u  # within +-u_max on the device's force path; the actuator's ctrlrange clamps any other
            self.n_updates += 1
        return callback

    def take_native(self, run) -> None:
        """What the native loop (native.py) did, as this callback would have recorded it."""
        self.n_updates = run.n_updates
        if run.fallback_at is not None:
            self.fallback = Fallback(run.fallback_at * self.control_dt,
                                     "controller returned a non-finite force (nan); passive TMD from here on")
        force = self.controller.force  # the ForcePath's device force, as the Python loop leaves it
        force.active_updates, force.u_a, force.correction = run.active_updates, run.u_a, run.correction
        columns = dict(run.signals)
        if force.guard is not None:
            columns["guard_correction_N"] = run.corrections
        if len(run.corrections):
            self.columns = {k: v[::self.signal_every] for k, v in columns.items()}

    def signal_columns(self) -> dict[str, np.ndarray]:
        """The logged signals, one array per name (every signal_every-th update)."""
        if self.columns is not None:
            return self.columns
        if not self.signal_rows:
            return {}
        return {k: np.array([row[k] for row in self.signal_rows]) for k in self.signal_rows[0].keys()}


def open_loop_inputs(bm: BuildingPhysics, ag: np.ndarray, h: float,
                     force: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Reset the model to rest with the table drive at ag[0]; return the initial full state and the controls of
    every step (the drive's slope; the damper force given per step, or zero) for `mujoco.rollout`."""
    m, d = bm.mj_model, bm.mj_data
    mujoco.mj_resetData(m, d)
    d.act[m.actuator_actadr[bm.drive]] = ag[0]
    state0 = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ctrl = np.zeros((len(ag) - 1, m.nu))
    ctrl[:, bm.drive] = table_drive_controls(ag, h)
    if force is not None:
        ctrl[:, bm.damper] = force
    return state0, ctrl


def simulate(bm: BuildingPhysics, record: Record, settings: SimSettings, controller=None, event=None) -> Histories:
    """The run; with a plant event (events.py) the model's story stiffness changes in place at the event's step
    and is restored after the run (the compiled model is shared by the runs of this process)."""
    if event is None:
        return _simulate(bm, record, settings, controller)
    from .events import StoryStiffness
    if bm.spec.hysteresis is not None:
        raise UserError("a plant event applies to an elastic building; this one has yielding stories (their "
                        "hysteresis is its damage model)")
    event.check(bm.spec.n_floors, settings.n_steps(record) * settings.physics_dt)
    stiffness = StoryStiffness(bm.mj_model, event, bm.spec.n_floors)
    try:
        return _simulate(bm, record, settings, controller, event, stiffness)
    finally:
        stiffness.restore()


def _simulate(bm: BuildingPhysics, record: Record, settings: SimSettings, controller=None, event=None,
              stiffness=None) -> Histories:
    m, d = bm.mj_model, bm.mj_data
    N = settings.n_steps(record)
    h = settings.physics_dt
    ag = record.ground_acceleration(h, N)
    sens = np.empty((N + 1, m.nsensordata))
    stop = None  # the step after which the run was stopped, if it became unstable
    fired = None  # the plant event's step k_e: steps k >= k_e integrate the damaged building

    planned = None
    if controller is not None:
        controller = as_controller(controller)
        if not bm.with_tmd:
            raise UserError("a controller needs the model with its TMD and actuator")
        try:
            controller.reset(controller_context(bm.spec, settings))
        except (UserError, ControllerError):
            raise
        except Exception as exc:  # a design that fails on this building (e.g. a Riccati equation): one line
            raise ControllerError(controller, 0.0, exc) from exc
        planned = controller.open_loop_force(-(-N // settings.steps_per_control))
    replay = planned is not None
    if replay:  # a force history known in advance (the bound's): no callback needed, the same numbers
        u = np.repeat(planned, settings.steps_per_control)[:N]
        u_max = bm.spec.force_limit_N
        force = np.clip(u, -u_max, u_max)
    if controller is None or replay:
        state0, ctrl = open_loop_inputs(bm, ag, h, force if replay else None)
        with control_callback(None):  # rollout calls any callback that is set
            if bm.spec.collapse_drift_ratio is not None and event is None:
                # a building that can collapse runs in chunks and stops after the chunk where it did: past a
                # collapse its negative stiffness diverges, and MuJoCo would reset the state (no sample trusted)
                chunk = max(1, int(round(COLLAPSE_CHUNK_S / h)))
                for k0 in range(0, N, chunk):
                    k1 = min(N, k0 + chunk)
                    state, sensordata = rollout.rollout(m, d, state0, ctrl[k0:k1])
                    sens[k0:k1] = sensordata[0]
                    state0 = state[0, -1]
                    if k1 < N and _collapse(bm, sens[:k1]) is not None:
                        stop = k1 - 1
                        break
                mujoco.mj_setState(m, d, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
                if stop is None:
                    d.ctrl[:] = ctrl[-1]
                    mujoco.mj_forward(m, d)
                    sens[N] = d.sensordata
            else:
                state, sensordata = rollout.rollout(m, d, state0, ctrl)
                sens[:N] = sensordata[0]
                if event is not None:  # the intact run up to the event's step, then the damaged one from its state
                    fired = event.first_step(h) if event.time_s is not None else event.first_crossing(
                        _open_loop_floors(bm, sens, state[0, -1], N), bm.spec.story_height_m)
                    if fired is not None and fired < N:
                        stiffness.damage()
                        state2, sensordata2 = rollout.rollout(m, d, state[0, fired - 1], ctrl[fired:])
                        sens[fired:N] = sensordata2[0]
                        state = np.concatenate([state[:, :fired], state2], axis=1)
                    elif fired == N:
                        stiffness.damage()  # the last sample's accelerations are the damaged building's
                mujoco.mj_setState(m, d, state[0, -1], mujoco.mjtState.mjSTATE_FULLPHYSICS)
                d.ctrl[:] = ctrl[-1]
                mujoco.mj_forward(m, d)
                sens[N] = d.sensordata
        cb = None
    else:
        slope = table_drive_controls(ag, h)
        mujoco.mj_resetData(m, d)
        d.act[m.actuator_actadr[bm.drive]] = ag[0]
        obs_idx = bm.sensor_index(tuple(controller.sensors))
        cb = _ControlCallback(controller, obs_idx, bm.damper, settings.control_dt)
        spc = settings.steps_per_control
        ctrl, sensordata = d.ctrl, d.sensordata  # views made once: MjData attributes build a new view per access
        drive = bm.drive
        step = mujoco.mj_step
        qpos, roof_q, bound = d.qpos, m.jnt_qposadr[m.joint(f"floor_{bm.spec.n_floors}").id], settings.roof_bound_m(bm.spec)
        pacer = Pacer(settings.control_dt, -(-N // spc)) if settings.realtime else None
        timed = event.first_step(h) if event is not None and event.time_s is not None else None
        floor_q = bm._floor_q
        heights = np.asarray(bm.spec.story_height_m)
        watch = event is not None and timed is None  # a drift trigger, checked after every step
        law = native_law(controller, settings) if event is None else None
        if law is not None:  # a linear controller on the device: the same loop in C (native.py)
            with closing(controller):
                native = run_linear(bm, law, controller, obs_idx, slope, N, spc, int(roof_q), bound, sens)
                stop = native.stop
                if stop is None:
                    with control_callback(None):
                        mujoco.mj_forward(m, d)
                    sens[N] = sensordata
            cb.take_native(native)
        else:
            with control_callback(cb.function(d)), closing(controller):
                for k in range(N):
                    if k % spc == 0:
                        cb.pending = True
                        if pacer is not None:
                            pacer.tick()  # waits for this period's release on the wall clock
                    ctrl[drive] = slope[k]
                    step(m, d)
                    if cb.error is not None:
                        if isinstance(cb.error, KeyboardInterrupt):  # a Ctrl-C that arrived in the callback: the user's
                            raise cb.error
                        raise ControllerError(controller, k * h, cb.error) from cb.error
                    sens[k] = sensordata
                    if fired is None and event is not None:  # qpos is now the state at t_(k+1)
                        if (k + 1 == timed) if timed is not None else (
                                watch and event.passed(np.diff(qpos[floor_q], prepend=0.0) / heights)):
                            fired = k + 1
                            stiffness.damage()
                    if k % 10 == 0 and not abs(qpos[roof_q]) <= bound:  # (catches NaN too)
                        stop = k
                        break
                cb.pending = False
                if pacer is not None:
                    pacer.finish()
                if stop is None:
                    mujoco.mj_forward(m, d)
                    sens[N] = sensordata
    hist = _histories(bm, settings, sens, ag, stop, d)
    N = len(hist.t) - 1  # (the step it stopped at, if it became unstable)
    if event is not None:
        hit = fired is not None and fired <= N
        hist.plant_event = PlantEventReport(**event.to_dict(), fired=hit, step=fired if hit else None,
                                            time_s_fired=fired * h if hit else None)
    if cb is not None:
        hist.fallback = cb.fallback
        hist.realtime = pacer
        hist.loop = "python" if law is None else "native"
        columns = cb.signal_columns()
        if columns:
            hist.signals = columns
            hist.signal_t = np.arange(len(next(iter(columns.values())))) * settings.control_dt * cb.signal_every
    return hist


def _histories(bm: BuildingPhysics, settings: SimSettings, sens: np.ndarray, ag: np.ndarray, stop: int | None,
               d) -> Histories:
    """The run's histories from its sensor readings at t_0..t_N (cut at the first violation, marked partial)."""
    h = settings.physics_dt
    N = len(ag) - 1
    stop, reason = _first_violation(bm, settings, sens, stop, bm.mj_model, d)
    if stop is not None:
        sens, ag = sens[:stop + 1], ag[:stop + 1]
        N = stop
    ch = bm.channels
    hist = Histories(
        t=np.arange(N + 1) * h, ground_acc=ag,
        table_pos=sens[:, ch["table_pos"]], table_vel=sens[:, ch["table_vel"]], table_acc=sens[:, ch["table_acc"]],
        disp=sens[:, bm.disp_idx], vel=sens[:, bm.vel_idx], abs_acc=sens[:, bm.acc_idx],
        force=sens[:, ch["damper_force"]] if bm.with_tmd else np.zeros(N + 1),
        stroke=sens[:, ch["stroke"]] if bm.with_tmd else None,
        stroke_rate=sens[:, ch["stroke_rate"]] if bm.with_tmd else None)
    if stop is not None:
        hist.partial = {"time_s": (stop + 1) * h, "reason": reason}
    if bm.spec.hysteresis is not None:  # the sensor reads the force on the tendon: minus the restoring part
        hist.hysteretic_force = -sens[:, [ch[f"hysteretic_force_{i + 1}"] for i in range(bm.spec.n_floors)]]
    if bm.end_stops:  # the limit's force is >= 0; on the stroke tendon it pushes back towards the middle
        hist.bumper_force = -np.sign(hist.stroke) * np.abs(sens[:, ch["bumper_force"]])
    return hist


def simulate_open_loop(bm: BuildingPhysics, records: list[Record], settings: SimSettings,
                       threads: int | None = None) -> list[Histories]:
    """The open-loop runs (no controller: the bare building, the passive dampers) of many records in one
    multi-threaded `mujoco.rollout` call, each the same history as `simulate(bm, record, settings)`: a trajectory
    is stepped by one thread from its own initial state with its own controls, the shorter ones padded with zero
    controls past their end (never read). MuJoCo's warnings cannot be told apart between the trajectories a thread
    stepped, so if any thread saw a diverging state every record is run again on its own (each then says whether
    it was its own)."""
    import os
    m, d, h = bm.mj_model, bm.mj_data, settings.physics_dt
    ags = [r.ground_acceleration(h, settings.n_steps(r)) for r in records]
    inputs = [open_loop_inputs(bm, ag, h) for ag in ags]
    steps = [len(ag) - 1 for ag in ags]
    ctrl = np.zeros((len(records), max(steps), m.nu))
    for i, (_, c) in enumerate(inputs):
        ctrl[i, :steps[i]] = c
    datas = [mujoco.MjData(m) for _ in range(max(1, min(len(records), threads or os.cpu_count() or 1)))]
    with control_callback(None):
        state, sensordata = rollout.rollout(m, datas, np.array([s0 for s0, _ in inputs]), ctrl,
                                            initial_warmstart=np.zeros((len(records), m.nv)))  # as after a reset
        if any(w.number > 0 for dt in datas for w in (dt.warning[getattr(mujoco.mjtWarning, f"mjWARN_{k}")]
                                                       for k in ("BADQPOS", "BADQVEL", "BADQACC", "BADCTRL"))):
            return [simulate(bm, r, settings) for r in records]
        out = []
        for i, (ag, (_, c)) in enumerate(zip(ags, inputs)):
            N = steps[i]
            sens = np.empty((N + 1, m.nsensordata))
            sens[:N] = sensordata[i, :N]
            mujoco.mj_resetData(m, d)  # (its warnings cleared, as a single run's start clears them)
            mujoco.mj_setState(m, d, state[i, N - 1], mujoco.mjtState.mjSTATE_FULLPHYSICS)
            d.ctrl[:] = c[-1]
            mujoco.mj_forward(m, d)
            sens[N] = d.sensordata
            out.append(_histories(bm, settings, sens, ag, None, d))
    return out


@contextmanager
def closing(controller):
    """A controller holding a resource (remote.py's link) is closed when its run ends, however it ends."""
    try:
        yield
    finally:
        controller.close()


def _open_loop_floors(bm: BuildingPhysics, sens: np.ndarray, last_state: np.ndarray, N: int) -> np.ndarray:
    """Floor displacements at t_0..t_N of an open-loop rollout: its sensors give t_0..t_(N-1), its last state t_N."""
    qpos = last_state[1:1 + bm.mj_model.nq]  # the full physics state: time, qpos, qvel, ...
    return np.vstack([sens[:N, bm.disp_idx[:bm.spec.n_floors]], qpos[bm._floor_q][None, :]])


class ControllerError(Exception):
    def __init__(self, controller, t: float | None = None, exc: BaseException | None = None):
        if t is None:  # the message itself (as unpickled in the process that ran the comparison)
            super().__init__(str(controller))
            return
        super().__init__(f"controller {getattr(controller, 'name', controller)!r} failed at t = {t:.3f} s: "
                         f"{type(exc).__name__}: {exc}")

    def __reduce__(self):  # a worker process's error reaches the command as this one line
        return ControllerError, (str(self),)


def _first_violation(bm, settings, sens, stop, m, d):
    """(step index, reason) of the first sample past the physical bound or non-finite, or (None, None). Every
    floor is held to the roof's bound: an unstable high mode may diverge below a roof that stays small."""
    # MuJoCo resets a diverging state (or zeroes a bad control) and goes on: its warnings are the only trace, and
    # when it happened the samples do not say, so none of them is kept (a run that is merely too strong passes the
    # physical bound below with no such warning: MuJoCo warns at 1e10)
    bad_state = [w for w in ("BADQPOS", "BADQVEL", "BADQACC", "BADCTRL")
                 if d.warning[getattr(mujoco.mjtWarning, f"mjWARN_{w}")].number > 0]
    if bad_state:
        return 0, (f"MuJoCo reported a diverging state (mjWARN_{bad_state[0]}) and reset it, so no sample of the "
                   f"run can be trusted; use a smaller --physics-dt")
    bound = settings.roof_bound_m(bm.spec)
    finite = np.all(np.isfinite(sens[: (stop + 1) if stop is not None else None]), axis=1)
    floors = np.abs(sens[:len(finite), bm.disp_idx[:bm.spec.n_floors]]).max(axis=1)  # (the dampers after them)
    bad = np.flatnonzero(~finite | ~(floors <= bound))
    collapse = _collapse(bm, sens[:len(finite)])
    if collapse is not None and (len(bad) == 0 or collapse[0] < bad[0]):
        return collapse
    if stop is None and len(bad) == 0:
        return None, None
    k = int(bad[0]) if len(bad) else stop
    k = max(0, k - 1) if len(bad) and not finite[bad[0]] else k
    return k, (f"a floor passed the physical bound of {bound:.2f} m ({100 * settings.roof_bound_fraction:g}% of "
               f"the height) or the state became non-finite: the run is unstable and was stopped")


COLLAPSE_CHUNK_S = 1.0  # s: an open-loop run of a building that can collapse is checked this often


def _collapse(bm, sens: np.ndarray) -> tuple[int, str] | None:
    """(step, reason) of the first sample where a story's drift ratio |x_i - x_(i-1)| / h_i passes the building's
    collapse_drift_ratio, or None (never, or no limit). The run is kept up to that sample, marked collapsed."""
    limit = bm.spec.collapse_drift_ratio
    if limit is None or len(sens) == 0:
        return None
    x = sens[:, bm.disp_idx[:bm.spec.n_floors]]
    ratio = np.abs(np.diff(x, axis=1, prepend=0.0)) / np.asarray(bm.spec.story_height_m)
    over = np.flatnonzero(np.any(ratio > limit, axis=1))
    if len(over) == 0:
        return None
    k = int(over[0])
    story = int(np.argmax(ratio[k])) + 1
    return k, (f"collapse: story {story}'s drift ratio passed the building's collapse limit of {100 * limit:g} % "
               f"at t = {k * bm.mj_model.opt.timestep:.3f} s; the run was stopped there")


def controller_context(spec: BuildingSpec, settings: SimSettings):
    from controllers.base import ControlContext
    return ControlContext(control_dt=settings.control_dt, force_limit_N=spec.force_limit_N, nominal=spec,
                          seed=settings.seed)
