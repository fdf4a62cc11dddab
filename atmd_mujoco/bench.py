"""`python -m atmd_mujoco.bench`: where the testbed stands against MuJoCo's own limit and against OpenSeesPy.

A run's ratio to the engine's limit ("x engine") is the median over repetitions of its wall over the limit's
timed just before it (median_ratio), so a load that drifts on a shared machine cancels; a linear controller's run
(native loop, atmd_mujoco/native.py) is also timed in the Python loop ("Python loop x"): before and after.

All in one process and one run, on the 11-story building and the Kobe record (or --quake), each figure the median
of --repeat repetitions after a warm-up:
1. engine limit: the same MJCF and excitation stepped entirely inside MuJoCo (`mujoco.rollout`, the inputs
   precomputed, the control callback cleared), with and without the TMD;
2. the testbed's runs (`sim.simulate`): uncontrolled, passive, every registered controller; for controllers the
   time spent inside `update` per control step, and the dispatch cost of the callback itself (a controller that
   returns 0, minus the passive open-loop run);
3. the analytic model's exact simulation of the same case;
4. OpenSeesPy on the same building, record and step (zero-length shear springs, Rayleigh damping by region, the
   TMD spring and dashpot, Newmark average acceleration), its accuracy against the analytic model, and a sweep of
   the time step of both engines to compare wall times at the same peak-roof error (1e-4 relative, interpolated);
5. the default study's wall time (skip with --skip-study; its bounds are computed first and not counted);
6. the bound sweep (bound_sweep.py; only it with --sweep, skip it with --skip-sweep): every causal controller on
   seven records, as built and on the ideal device, against each device's certified bound: its gap to the bound,
   and the checks (no bound beaten, the stroke, the end stops, the cross-check, the building at rest after the
   record); a failed check makes the command exit 1. CI runs `--sweep`.
Prints a table and writes bench.json to --out (default logs/bench/).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
from mujoco import rollout

from controllers.base import Controller, as_controller

from . import UserError
from .bound_sweep import sweep_table
from .device import Device, ForcePath
from .io import atomic_write_text
from .records import load_record
from .native import python_loop
from .sim import SimSettings, building_model, control_callback, open_loop_inputs, simulate, simulate_open_loop
from .spec import Plant, load_spec
from .statespace import simulate as exact_simulate, state_space
from .structure import structural_matrices

TARGET_ERROR = 1e-4
QUICK_SECONDS = 1.0  # --quick: the record's head, enough for every section to run once


def median_time(fn, repeat: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def median_ratio(fn, ref, repeat: int) -> tuple[float, float]:
    """(median wall of fn, median of its wall over ref's measured just before it): each repetition times the
    engine's limit (ref) and the case back to back, so a load that drifts over the benchmark (a shared machine)
    moves both alike."""
    fn(), ref()  # warm-up
    walls, ratios = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        ref()
        t1 = time.perf_counter()
        fn()
        t2 = time.perf_counter()
        walls.append(t2 - t1)
        ratios.append((t2 - t1) / (t1 - t0))
    return statistics.median(walls), statistics.median(ratios)


def peak_memory_mb(fn) -> float:
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def engine_limit(bm, record, settings: SimSettings):
    """A closure that rolls the same excitation out inside MuJoCo, no Python per step."""
    m, d = bm.mj_model, bm.mj_data
    N = settings.n_steps(record)
    state0, ctrl = open_loop_inputs(bm, record.ground_acceleration(settings.physics_dt, N), settings.physics_dt)
    state = np.empty((1, N, state0.size))
    sens = np.empty((1, N, m.nsensordata))

    def run() -> np.ndarray:
        """One rollout; its sensor readings at steps 0..N-1 (row k after step k, as in `sim.simulate`)."""
        with control_callback(None):
            rollout.rollout(m, d, state0, ctrl, state=state, sensordata=sens)
        return sens[0]
    return run, N


class Timed:
    """Wraps a controller and accumulates the time spent in its update."""

    def __init__(self, inner):
        self.inner, self.name, self.total, self.calls = inner, inner.name, 0.0, 0

    @property
    def sensors(self):
        return self.inner.sensors

    def reset(self, context):
        self.inner.reset(context)
        self.total, self.calls = 0.0, 0

    def update(self, y):
        t0 = time.perf_counter()
        u = self.inner.update(y)
        self.total += time.perf_counter() - t0
        self.calls += 1
        return u


def timer_overhead_us(calls: int = 200_000) -> float:
    """What a `Timed` wrapper adds to one update (its two clock reads), measured on a controller that does nothing."""
    y = np.zeros(2)
    bare, timed = Zero(), Timed(Zero())
    t0 = time.perf_counter()
    for _ in range(calls):
        bare.update(y)
    t1 = time.perf_counter()
    for _ in range(calls):
        timed.update(y)
    t2 = time.perf_counter()
    return 1e6 * ((t2 - t1) - (t1 - t0)) / calls


class Zero:
    name, sensors = "zero", ()

    def reset(self, context):
        pass

    def update(self, y):
        return 0.0


def crossval_peak_error(hist, spec, with_tmd: bool, h: float) -> float:
    ss = state_space(structural_matrices(spec, Plant(), with_tmd))
    ref = exact_simulate(ss, h, hist.ground_acc, hist.force).x[:, spec.n_floors - 1]
    return peak_rel_error(hist.disp[:, spec.n_floors - 1], ref)


def peak_rel_error(x_roof: np.ndarray, ref_roof: np.ndarray) -> float:
    ref = np.abs(ref_roof).max()
    return abs(np.abs(x_roof).max() - ref) / ref


# --- OpenSeesPy -------------------------------------------------------------------------------------------------

def opensees_run(spec, record, h: float, n_steps: int) -> tuple[np.ndarray, float]:
    """The building in OpenSees (opensees.py: the model the exported script holds): roof displacement relative to
    the ground at t_k, and the analysis' wall time."""
    import openseespy.opensees as ops
    from .opensees_model import analysis_commands, apply, excitation, model_commands
    n = spec.n_floors
    apply(ops, model_commands(spec))
    apply(ops, analysis_commands(spec, record.dt, excitation(record)))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "roof.txt"
        ops.recorder("Node", "-file", str(out), "-precision", 16, "-node", n, "-dof", 1, "disp")
        t0 = time.perf_counter()
        status = ops.analyze(n_steps, h)
        wall = time.perf_counter() - t0
        ops.remove("recorders")
        if status != 0:
            raise UserError(f"OpenSees analysis failed at h = {h}")
        roof = np.concatenate([[0.0], np.loadtxt(out).reshape(-1)])
    ops.wipe()
    return roof[:n_steps + 1], wall


def inelastic_bench(quake: str, records_dir: str | None, repeat: int, skip_opensees: bool, quick: bool = False) -> dict:
    """The yielding building (models/pourzeynali_11story_inelastic.yaml), passive TMD, the record only (no tail):
    its cost against the elastic passive run (target <= 3x), the Python-callback fallback's cost, the cross-check,
    MuJoCo's h-convergence (RK4's order drops at the |v| kink), and OpenSeesPy's Bouc-Wen on the same building."""
    from . import hysteresis
    elastic, yielding = load_spec(), load_spec("pourzeynali_11story_inelastic")
    record = load_record(quake, records_dir)
    if quick:
        record = head(record, QUICK_SECONDS)
    st = SimSettings(duration=record.npts * record.dt)
    out: dict = {"quake": record.name, "native_callback": hysteresis.native_library() is not None}
    walls = {}
    for name, spec in (("elastic", elastic), ("inelastic", yielding)):
        bm = building_model(spec, Plant(), True, st, end_stops=True)
        simulate(bm, record, st)
        walls[name] = median_time(lambda: simulate(bm, record, st), repeat)
    out["passive_wall_s"] = walls
    out["cost_ratio"] = walls["inelastic"] / walls["elastic"]
    short = SimSettings(duration=min(5.0, st.duration))
    bm = building_model(yielding, Plant(), True, short, end_stops=True)
    t0 = time.perf_counter()
    simulate(bm, record, short)
    native_5s = time.perf_counter() - t0
    import mujoco
    mujoco.set_mjcb_act_dyn(hysteresis._python_act_dyn)
    try:
        t0 = time.perf_counter()
        simulate(bm, record, short)
        python_5s = time.perf_counter() - t0
    finally:
        hysteresis.install_act_dyn()
    out["python_callback_over_native"] = python_5s / native_5s
    from .case import run_case
    s = run_case(yielding, record, "passive", Plant(), st).run
    out["crossval_max_rel_error"] = s.crosscheck.crossval_max_rel_error
    out["peak_ductility"] = max(s.damage.peak_ductility)
    # h-convergence of MuJoCo's RK4 on the passive run (no end stops, so the step alone changes), against h / 16
    steps = [2e-3, 1e-3] if quick else [2e-3, 1e-3, 5e-4, 2.5e-4]
    ref_h = 2.5e-4 if quick else 6.25e-5
    duration = QUICK_SECONDS if quick else 20.0

    def roof(h):
        s2 = SimSettings(physics_dt=h, control_dt=h, duration=duration)
        hist = simulate(building_model(yielding, Plant(), True, s2), record, s2)
        return hist.disp[:, yielding.n_floors - 1]
    ref = roof(ref_h)
    conv = []
    for h in steps:
        x = roof(h)
        stride = int(round(h / ref_h))
        conv.append({"h": h, "max_rel_error": float(np.max(np.abs(x - ref[::stride][:len(x)])) / np.max(np.abs(ref)))})
    for a, b in zip(conv, conv[1:]):
        b["observed_order"] = math.log(a["max_rel_error"] / b["max_rel_error"]) / math.log(a["h"] / b["h"])
    out["h_convergence"] = conv
    out["h_convergence_reference_h"] = ref_h
    if not skip_opensees:
        try:
            import openseespy.opensees  # noqa: F401
            N = st.n_steps(record)
            os_roof, os_wall = opensees_run(yielding, record, 1e-3, N)
            s1 = SimSettings(physics_dt=1e-3, control_dt=1e-3, duration=record.npts * record.dt)
            mj = simulate(building_model(yielding, Plant(), True, s1), record, s1).disp[:, yielding.n_floors - 1]
            m = min(len(os_roof), len(mj))
            out["opensees"] = {"h": 1e-3, "wall_s": os_wall,
                               "peak_roof_rel_diff": abs(np.abs(os_roof).max() - np.abs(mj).max()) / np.abs(mj).max(),
                               "max_rel_diff": float(np.max(np.abs(os_roof[:m] - mj[:m])) / np.abs(mj).max())}
        except Exception as exc:  # noqa: BLE001  (an ImportError, a missing BLAS library, a failed analysis)
            out["opensees"] = {"error": f"OpenSeesPy Bouc-Wen comparison unavailable ({exc})"}
    return out


def inelastic_table(r: dict) -> str:
    w = r["passive_wall_s"]
    lines = [f"yielding building, {r['quake']}, passive: {w['inelastic']:.3f} s against the elastic {w['elastic']:.3f} s "
             f"(x {r['cost_ratio']:.2f}; target <= 3); {'compiled' if r['native_callback'] else 'Python'} act_dyn "
             f"callback; the Python callback costs x {r['python_callback_over_native']:.1f} the compiled one",
             f"  cross-check {r['crossval_max_rel_error']:.1e}, peak ductility {r['peak_ductility']:.2f}",
             f"  h-convergence (roof, max error / peak, against h = {r['h_convergence_reference_h'] * 1e3:g} ms): " + ", ".join(
                 f"h={c['h'] * 1e3:g}ms {c['max_rel_error']:.1e}" + (f" (order {c['observed_order']:.1f})"
                                                                     if "observed_order" in c else "")
                 for c in r["h_convergence"])]
    o = r.get("opensees")
    if o and "error" not in o:
        lines.append(f"  OpenSeesPy Bouc-Wen at 1 ms (Newmark, Newton): peak roof differs by {o['peak_roof_rel_diff']:.1e}, "
                     f"the history by at most {o['max_rel_diff']:.1e} of the peak; {o['wall_s']:.2f} s")
    elif o:
        lines.append("  " + o["error"])
    return "\n".join(lines)


def _wall_at_error(points: list[tuple[float, float]], target: float) -> float | None:
    """Wall time at the target error from (error, wall) points: log-log interpolation where the sweep brackets the
    target; where every point is more accurate than the target, the cheapest of them (an upper bound: a coarser
    step would be cheaper still); None if no point reaches the target."""
    pts = sorted((e, w) for e, w in points if e > 0)
    for (e1, w1), (e2, w2) in zip(pts, pts[1:]):
        if e1 <= target <= e2:
            f = (math.log(target) - math.log(e1)) / (math.log(e2) - math.log(e1))
            return math.exp(math.log(w1) + f * (math.log(w2) - math.log(w1)))
    meeting = [w for e, w in pts if e <= target]
    return min(meeting) if meeting else None


def sweep_steps(record_dt: float, quick: bool = False) -> list[float]:
    """The matched-accuracy sweep's time steps: the record's step divided by k, and two and four times it (so that
    the testbed's RK4, already accurate at the record's step, brackets the target error); --quick keeps four."""
    fine = (1, 2, 5) if quick else (1, 2, 4, 5, 10, 20, 50)
    coarse = (2,) if quick else (2, 4)
    return sorted({record_dt / k for k in fine} | {c * record_dt for c in coarse})


def sampled_at(record, h: float):
    """The record at a coarser step h: its samples at t = k h, read off its linear interpolation (the excitation
    the physics would see at step h). A record is never sampled coarser than its own step inside a run (records.py
    refuses it, as samples would be skipped); the sweep does it on purpose, and gives the same resampled record to
    both engines and to the exact reference, so each engine's error is its integrator's alone."""
    if h <= record.dt * (1.0 + 1e-9):
        return record
    t = np.arange(int(math.floor(record.duration / h + 1e-9)) + 1) * h
    accel = np.interp(t, np.arange(record.npts) * record.dt, record.accel)
    return dataclasses.replace(record, accel=accel, dt=h)


def head(record, seconds: float):
    """The record's first `seconds` (the benchmark's --quick mode)."""
    return dataclasses.replace(record.first(seconds), name=f"{record.name} (first {seconds:g} s)")


def opensees_comparison(spec, record, repeat: int, quick: bool = False) -> dict:
    try:
        import openseespy.opensees  # noqa: F401
    except Exception as exc:  # noqa: BLE001  (an ImportError or a missing BLAS library)
        return {"error": f"OpenSeesPy unavailable ({exc}); pip install openseespy and apt-get install libblas3 liblapack3"}
    ss = state_space(structural_matrices(spec))
    n = spec.n_floors
    duration = record.npts * record.dt
    rows = {"testbed": [], "opensees": []}
    # steps that divide the record's step or are a few of them; RK4 is stable up to w_max h = 2.8, here h < 30 ms
    for h in sweep_steps(record.dt, quick):
        rec_h = sampled_at(record, h)  # both engines and the reference see the same excitation
        N = int(round(duration / h))
        ref = exact_simulate(ss, h, rec_h.ground_acceleration(h, N)).x[:, n - 1]
        if h <= 0.0205:
            st = SimSettings(physics_dt=h, control_dt=h)
            bm = building_model(spec, Plant(), True, st)
            hist = simulate(bm, rec_h, st)
            wall = median_time(lambda: simulate(bm, rec_h, st), repeat)
            rows["testbed"].append({"h": h, "wall_s": wall, "peak_roof_rel_error": peak_rel_error(hist.disp[:, n - 1], ref)})
        if h >= 0.0002:
            roof, _ = opensees_run(spec, rec_h, h, N)
            walls = [opensees_run(spec, rec_h, h, N)[1] for _ in range(repeat)]
            rows["opensees"].append({"h": h, "wall_s": statistics.median(walls),
                                     "peak_roof_rel_error": peak_rel_error(roof, ref)})
    at = {k: _wall_at_error([(r["peak_roof_rel_error"], r["wall_s"]) for r in v], TARGET_ERROR) for k, v in rows.items()}
    default = next(r for r in rows["opensees"] if abs(r["h"] - 1e-3) < 1e-12) if any(
        abs(r["h"] - 1e-3) < 1e-12 for r in rows["opensees"]) else rows["opensees"][0]
    return {"sweep": rows, "wall_s": default["wall_s"], "h": default["h"],
            "peak_roof_rel_error": default["peak_roof_rel_error"],
            "wall_at_matched_accuracy_s": at, "target_error": TARGET_ERROR,
            "testbed_over_opensees_at_matched_accuracy":
                (at["testbed"] / at["opensees"]) if at["testbed"] and at["opensees"] else None}


# --- the benchmark ----------------------------------------------------------------------------------------------

def bench(quake: str, records_dir: str | None, repeat: int, skip_study: bool, skip_opensees: bool,
          save=lambda res: None, quick: bool = False, controllers: tuple[str, ...] | None = None) -> dict:
    from controllers.base import registered
    spec = load_spec()
    record = load_record(quake, records_dir)
    if quick:
        record = head(record, QUICK_SECONDS)
    st = SimSettings()
    N = st.n_steps(record)
    out: dict = {"quake": record.name, "steps": N, "physics_dt": st.physics_dt, "integrator": st.integrator,
                 "repeat": repeat, "simulated_s": N * st.physics_dt}
    device = Device()  # the device as built: end stops in the model, guard and actuator around every controller
    bm_tmd = building_model(spec, Plant(), True, st, end_stops=device.end_stops)
    bm_free = building_model(spec, Plant(), True, st, end_stops=False)
    bm_bare = building_model(spec, Plant(), False, st)
    limit_tmd, _ = engine_limit(bm_free, record, st)
    limit_stops, _ = engine_limit(bm_tmd, record, st)
    limit_bare, _ = engine_limit(bm_bare, record, st)
    out["engine_limit_s"] = median_time(limit_tmd, repeat)
    out["engine_limit_with_end_stops_s"] = median_time(limit_stops, repeat)
    out["engine_limit_bare_s"] = median_time(limit_bare, repeat)
    ss = state_space(structural_matrices(spec))
    ag = record.ground_acceleration(st.physics_dt, N)
    out["analytic_s"] = median_time(lambda: exact_simulate(ss, st.physics_dt, ag), repeat)

    cases = {}
    overhead_us = out["timer_overhead_us"] = timer_overhead_us()
    for name, entry in registered().items():
        if entry.clairvoyant or (controllers is not None and not entry.is_reference and name not in controllers):
            continue
        bm = bm_tmd if entry.with_tmd else bm_bare
        engine = limit_tmd if entry.with_tmd else limit_bare  # timed next to each repetition (median_ratio)
        make = None if entry.is_reference else entry.factory
        if not entry.is_reference and entry.variant is not None:
            continue  # a parametrised family (mpc-preview needs the record ahead): timed in its study, not here
        try:
            inner = Timed(make()) if make else None
        except UserError as exc:
            cases[name] = {"error": str(exc)}
            continue
        timed = Timed(ForcePath(inner, spec, device)) if inner is not None else None
        hist = simulate(bm, record, st, timed)  # the Python loop (a Timed wrapper declares no linear law)
        row = {}
        if timed is not None:  # before and after: the Python loop, and the native one where the law is linear
            plain = ForcePath(make(), spec, device)
            with python_loop():
                python_wall, python_ratio = median_ratio(lambda: simulate(bm, record, st, plain), engine, repeat)
            row |= {"python_loop_wall_s": python_wall, "python_loop_ratio_to_engine": python_ratio}
            row["loop"], wall, ratio = "python", python_wall, python_ratio
            if type(plain.controller).linear_law is not Controller.linear_law:  # it declares its law linear
                native = simulate(bm, record, st, plain)
                row["loop"] = native.loop
                if native.loop == "native":  # (no compiler: the Python loop again)
                    hist = native
                    wall, ratio = median_ratio(lambda: simulate(bm, record, st, plain), engine, repeat)
        else:
            wall, ratio = median_ratio(lambda: simulate(bm, record, st, timed), engine, repeat)
        row |= {"wall_s": wall, "ratio_to_engine": ratio, "steps_per_s": N / wall,
               "real_time_factor": N * st.physics_dt / wall,
               "peak_memory_MB": peak_memory_mb(lambda: simulate(bm, record, st, ForcePath(make(), spec, device)
                                                                 if make else None)),
               # against the analytic model driven by the force this run applied (the cross-validation)
               "peak_roof_rel_error": crossval_peak_error(hist, spec, entry.with_tmd, st.physics_dt)}
        if timed is not None:
            row["controller_us_per_step"] = 1e6 * inner.total / max(1, inner.calls)
            solver = as_controller(inner.inner).stats()
            if solver is not None:  # an optimising controller: its solves (mpc)
                row["solver"] = solver
            # guard + actuator: the outer time less the controller's and less the inner timer's own cost
            row["device_us_per_step"] = (1e6 * (timed.total - inner.total) / max(1, timed.calls)
                                         - overhead_us)
        cases[name] = row
    zero = Zero()
    dispatch, zero_ratio = median_ratio(lambda: simulate(bm_tmd, record, st, zero), limit_tmd, repeat)
    # both against the engine timed next to them: (ratio of the zero controller - the passive run's) x the limit
    out["callback_dispatch_us_per_step"] = (1e6 * (zero_ratio - cases["passive"]["ratio_to_engine"])
                                            * out["engine_limit_s"] / N)
    out["python_loop_with_zero_controller_s"] = dispatch
    for name, row in cases.items():
        if "controller_us_per_step" in row and "wall_s" in row:
            # controlled runs against the target: engine x 1.6 + the controller's own time
            own = row["controller_us_per_step"] + row["device_us_per_step"]
            row["ratio_to_engine_without_controller"] = (row["wall_s"] - own * 1e-6 * N) / out["engine_limit_s"]
    out["cases"] = cases
    out["open_loop_batch"] = open_loop_batch_bench(bm_tmd, record, st, repeat)
    save(out)
    if not skip_opensees:
        out["opensees"] = opensees_comparison(spec, record, max(1, repeat // 2), quick)
        save(out)
    if not skip_study:
        try:
            out["study"] = study_wall(records_dir)
        except UserError as exc:  # keep what was measured
            out["study"] = {"error": str(exc)}
    return out


BATCH_SCALES = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)  # an IDA stripe set of one record


def open_loop_batch_bench(bm, record, st: SimSettings, repeat: int) -> dict:
    """The passive open-loop runs of the record at BATCH_SCALES: one `simulate` each, against all of them in one
    multi-threaded rollout (`simulate_open_loop`, one thread per core), the histories compared."""
    records = [record.scaled(a) for a in BATCH_SCALES]
    one = [simulate(bm, r, st) for r in records]
    many = simulate_open_loop(bm, records, st)
    identical = all(np.array_equal(a.disp, b.disp) and np.array_equal(a.force, b.force) for a, b in zip(one, many))
    sequential = median_time(lambda: [simulate(bm, r, st) for r in records], repeat)
    batched = median_time(lambda: simulate_open_loop(bm, records, st), repeat)
    return {"records": len(records), "threads": min(len(records), os.cpu_count() or 1), "sequential_s": sequential,
            "batched_s": batched, "speedup": sequential / batched, "identical": identical}


def study_wall(records_dir: str | None) -> dict:
    from controllers.base import lookup
    from .studies import execute, load_study, plan, run_study
    # its runs and reports, without the reference study's comparison (its data may not be on this machine)
    study = dataclasses.replace(load_study("paper"), compare_with=None)
    with tempfile.TemporaryDirectory() as tmp:
        tasks = plan(study, records_dir)
        bounds = [t for t in tasks if lookup(t.controller).clairvoyant]
        t0 = time.perf_counter()
        execute(bounds, Path(tmp) / "warm", study, records_dir, os.cpu_count() or 1, None)  # fills the LP cache
        bound_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        run_study(study, Path(tmp) / "study", records_dir, os.cpu_count() or 1, None, recordings=True)
        wall = time.perf_counter() - t0
    return {"runs": len(tasks), "wall_s": wall, "bound_first_computation_s": bound_s, "workers": os.cpu_count()}


def table(res: dict) -> str:
    lim = res["engine_limit_s"]
    lines = [f"{res['quake']}: {res['steps']} steps of {res['physics_dt'] * 1e3:g} ms ({res['integrator']}), "
             f"median of {res['repeat']}",
             f"{'case':<22}{'wall s':>9}{'steps/s':>11}{'RTF':>8}{'x engine':>10}{'ctl us/step':>12}{'peak err':>10}{'MB':>8}"
             f"{'loop':>8}{'Python loop x':>15}",
             f"{'engine limit (TMD)':<22}{lim:>9.3f}{res['steps'] / lim:>11.0f}{res['simulated_s'] / lim:>8.0f}{1.0:>10.2f}"]
    lines.append(f"{'analytic exact':<22}{res['analytic_s']:>9.3f}{res['steps'] / res['analytic_s']:>11.0f}"
                 f"{res['simulated_s'] / res['analytic_s']:>8.0f}{res['analytic_s'] / lim:>10.2f}")
    for name, r in res["cases"].items():
        if "error" in r:
            lines.append(f"{name:<22}{r['error']}")
            continue
        us = r.get("controller_us_per_step")
        err = r.get("peak_roof_rel_error")
        before = r.get("python_loop_ratio_to_engine")  # the same controller in the Python loop
        lines.append(f"{name:<22}{r['wall_s']:>9.3f}{r['steps_per_s']:>11.0f}{r['real_time_factor']:>8.0f}"
                     f"{r['ratio_to_engine']:>10.2f}{'' if us is None else f'{us:.1f}':>12}"
                     f"{'' if err is None else f'{err:.1e}':>10}{r['peak_memory_MB']:>8.1f}{r.get('loop', 'rollout'):>8}"
                     f"{'' if before is None else f'{before:.2f}':>15}")
    dispatch = res["callback_dispatch_us_per_step"]  # a difference of two ratios: below zero only by noise
    lines.append(f"callback dispatch (Python loop): {dispatch:.2f} us per physics step"
                 + (" (below the timing noise: the machine was loaded; run again on an idle one)" if dispatch < 0
                    else ""))
    b = res.get("open_loop_batch")
    if b:
        lines.append(f"open-loop references, {b['records']} records (the record scaled): one run each "
                     f"{b['sequential_s']:.2f} s, one rollout on {b['threads']} threads {b['batched_s']:.2f} s "
                     f"(x {b['speedup']:.2f}; histories {'identical' if b['identical'] else 'DIFFER'})")
    for name, r in res["cases"].items():
        if "solver" in r:
            sv = r["solver"]
            lines.append(f"{name}: {sv['solves']} solves, {1e3 * sv['solve_s'] / max(1, sv['solves']):.2f} ms per solve "
                         f"(max {1e3 * sv['max_solve_s']:.2f}), {sv['mean_iterations']:.1f} active-set iterations; "
                         f"the run {r['wall_s']:.2f} s for {res['simulated_s']:.0f} s of record")
    if "engine_limit_with_end_stops_s" in res:
        lines.append(f"end stops in the model: engine limit x {res['engine_limit_with_end_stops_s'] / lim:.2f}; passive run "
                     f"(with them) x {res['cases']['passive']['wall_s'] / lim:.2f} of the engine limit without them")
    dev = [r["device_us_per_step"] for r in res["cases"].values() if "device_us_per_step" in r]
    if dev:
        lines.append(f"stroke guard + actuator: median {float(np.median(dev)):.2f} us per control step "
                     f"(max {max(dev):.2f})")
    o = res.get("opensees")
    if o and "error" not in o:
        lines.append(f"OpenSeesPy at h = {o['h'] * 1e3:g} ms: {o['wall_s']:.3f} s, peak roof rel. error "
                     f"{o['peak_roof_rel_error']:.1e}")
        for eng, rows in o["sweep"].items():
            lines.append(f"  {eng:<9}" + "  ".join(f"h={r['h'] * 1e3:g}ms {r['wall_s']:.3f}s err {r['peak_roof_rel_error']:.1e}"
                                                   for r in rows))
        ratio = o["testbed_over_opensees_at_matched_accuracy"]
        lines.append(f"  wall at {o['target_error']:g} error: testbed {o['wall_at_matched_accuracy_s']['testbed']}, "
                     f"OpenSees {o['wall_at_matched_accuracy_s']['opensees']}; testbed/OpenSees = {ratio}")
    elif o:
        lines.append(o["error"])
    if "study" in res and "error" in res["study"]:
        lines.append(f"default study: {res['study']['error']}")
    elif "study" in res:
        s = res["study"]
        lines.append(f"default study: {s['runs']} runs in {s['wall_s']:.1f} s on {s['workers']} processes "
                     f"(bounds first computed in {s['bound_first_computation_s']:.1f} s, not counted)")
    return "\n".join(lines)


def main(argv=None) -> int:
    from .cli import OneLineParser, count
    from .workspace import OUTPUT_ROOT
    p = OneLineParser(prog="python -m atmd_mujoco.bench", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quake", default="kobe")
    p.add_argument("--records-dir")
    p.add_argument("--repeat", type=count, default=5)
    p.add_argument("--out", default=str(OUTPUT_ROOT / "bench"))
    p.add_argument("--skip-study", action="store_true")
    p.add_argument("--skip-opensees", action="store_true")
    p.add_argument("--controllers", help="comma-separated controllers to time (default: every registered one; "
                   "the references uncontrolled and passive always)")
    p.add_argument("--skip-inelastic", action="store_true", help="leave out the yielding building's section")
    p.add_argument("--inelastic", action="store_true", help="only the yielding building's section (cost, "
                   "cross-check, h-convergence, OpenSeesPy's Bouc-Wen)")
    p.add_argument("--sweep", action="store_true", help="only the bound sweep (section 6): exit 1 if a check fails")
    p.add_argument("--skip-sweep", action="store_true", help="leave out the bound sweep")
    p.add_argument("--quick", action="store_true", help=f"every section once, cheaply (CI): the record's first "
                   f"{QUICK_SECONDS:g} s, one repetition, a four-step sweep, no study; its times are not the "
                   f"benchmark's figures")
    args = p.parse_args(argv)
    if args.sweep and (args.inelastic or args.skip_sweep):
        other = "--inelastic" if args.inelastic else "--skip-sweep"
        p.error(f"--sweep and {other} ask for different sections only: give one of them")
    if args.quick:
        args.repeat, args.skip_study = 1, True
    from .cli import guarded
    return guarded(lambda: _main(args))


def _main(args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    save = lambda res: atomic_write_text(out / "bench.json", json.dumps(res, indent=1))  # noqa: E731
    if args.sweep:
        rows, sweep = sweep_section(args.records_dir, args.quick)
        save({"bound_sweep": sweep})
        return _report_sweep(rows, sweep, out)
    if args.inelastic:
        res = {"inelastic": inelastic_bench(args.quake, args.records_dir, max(1, args.repeat), args.skip_opensees,
                                            args.quick)}
        save(res)
        print(inelastic_table(res["inelastic"]))
        print(f"wrote {out}/bench.json")
        return 0
    controllers = None
    if args.controllers:
        from controllers.base import lookup
        controllers = tuple(c.strip() for c in args.controllers.split(",") if c.strip())
        for c in controllers:
            lookup(c)  # an unknown name: the registry's one-line error
    res = bench(args.quake, args.records_dir, max(1, args.repeat), args.skip_study, args.skip_opensees, save,
                args.quick, controllers)
    if not args.skip_inelastic:
        res["inelastic"] = inelastic_bench(args.quake, args.records_dir, max(1, args.repeat), args.skip_opensees,
                                           args.quick)
    rows = None
    if not args.skip_sweep:
        rows, res["bound_sweep"] = sweep_section(args.records_dir, args.quick)
    save(res)
    print(table(res))
    if "inelastic" in res:
        print(inelastic_table(res["inelastic"]))
    if rows is not None:
        return _report_sweep(rows, res["bound_sweep"], out)
    print(f"wrote {out}/bench.json")
    return 0


QUICK_SWEEP = (("elcentro", 3.0, 2.0),)  # El Centro's first 3 s (its peak ground acceleration, 2.1 s in) and 2 more


def sweep_section(records_dir: str | None, quick: bool) -> tuple[list, dict]:
    """Section 6: the bound sweep on every core (bound_sweep.SWEEP; quick: QUICK_SWEEP):
    its rows, and what bench.json keeps of them (each row's numbers and gap, the wall time)."""
    from .bound_sweep import SWEEP, bound_sweep
    t0, workers = time.perf_counter(), os.cpu_count() or 1
    rows = bound_sweep(load_spec(), QUICK_SWEEP if quick else SWEEP, workers=workers, records_dir=records_dir)
    return rows, {"wall_s": time.perf_counter() - t0, "workers": workers,
                  "rows": [dataclasses.asdict(r) | {"gap": r.gap} for r in rows]}


def _report_sweep(rows: list, sweep: dict, out: Path) -> int:
    """The sweep's table, the folder written, and exit 1 with one line when a check failed."""
    print(sweep_table(rows))
    print(f"bound sweep: {sweep['wall_s']:.1f} s on {sweep['workers']} processes; wrote {out}/bench.json")
    failed = [r for r in rows if r.failures]
    if failed:
        print(f"error: the bound sweep failed {len(failed)} of {len(rows)} runs (first: {failed[0].controller} "
              f"on {failed[0].record}, {failed[0].device}: {failed[0].failures[0]})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
