"""`python -m atmd_mujoco.run`: run controllers on one earthquake record, compare them, record everything.

Writes a run folder (default logs/run-<time>-<quake>/) with summary.json, summary.png (roof history, peak
profile), histories.npz and recording.rrd (and --export's files), and
prints a header (the record, the plant, the building's first three periods and its damper's tuning, the device)
and one comparison table: the references first (uncontrolled, passive, the bounds' certified peak roof), then the
controllers sorted by peak roof displacement, the best marked *; per row the peak roof and its reduction against
the uncontrolled building, drift, base shear, acceleration, force, stroke, the stroke guard's time and the
cross-check against the analytic model (docs/results.md says how to read it). --floors adds every floor's peak.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import textwrap
import time
from dataclasses import replace
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from . import UserError
from .case import run_cases
from .checks import crosscheck_warnings, examined, negated_roofs, worse_than_passive
from .cli import (OneLineParser, add_building_options, add_device_options, add_imperfection_options, add_output_options,
                  add_record_options, add_stepping_options, default_out_dir, device_from_args, guarded,
                  imperfections_from_args, positive_float)
from .exports import export_histories, formats as export_formats
from .faults import RunFolder, program
from .header import building_lines
from .histories import history_arrays
from .inputs import cap_workers, duration_note
from .io import atomic_write_text, atomic_savez
from .metrics import reductions
from .results import RunSummary
from .records import FEMA_SETS, NAMED_RECORDS, load_record
from .sim import SimSettings
from .spec import load_spec, make_plant, story_factors
from .table import WIDTH, comparison_table, floors_table, force_unit, wrapped_at_commas


def parser() -> argparse.ArgumentParser:
    from controllers.base import default_comparison, registered
    ctl_help = "; ".join(f"{e.name}: {e.description}" for e in registered().values())
    p = OneLineParser(prog="python -m atmd_mujoco.run", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    g = p.add_argument_group("the controllers")
    g.add_argument("--controller", action="append",
                   help=f"controller to run (repeatable; default the comparison: {', '.join(default_comparison())}; "
                        f"uncontrolled is always run, passive too for the comparison). policy:<module:function>, "
                        f"policy:<file.py>:<function> or policy:<file.npz> runs your own (README, 'Your own "
                        f"controller'). {ctl_help}")
    g.add_argument("--realtime", nargs="?", const=True, type=positive_float, metavar="HZ",
                   help="pace every closed-loop run against the wall clock, one control period per period (default "
                        "the control rate, 1000 Hz; HZ sets the control period to 1/HZ: 1024); runs one at a time; "
                        "the summary reports jitter and deadline misses (docs/bridge.md)")
    g = add_record_options(p)
    g.add_argument("--quake", default="northridge",
                   help=f"record name ({', '.join(NAMED_RECORDS)}), fema:<set>:<id>:<a|b>, a record file, or a whole "
                        f"FEMA P695 set ({', '.join(FEMA_SETS)}: every record, one table of medians; default "
                        f"northridge)")
    g.add_argument("--scaling", default="as-recorded",
                   help="scaling rule of the record: as-recorded (default), p695 (FEMA P695's published "
                        "normalisation), p695:G (then one factor for the set so that its median Sa(T1, 5 %%) is G g), "
                        "sa_t1:G (each record to Sa(T1, 5 %%) = G g); T1: the bare building's first period")
    g = add_building_options(p)
    g.add_argument("--event", metavar="STORY:LOSS@t=T or STORY:LOSS@drift=R",
                   help="the building damaged during the record: the story (a number, or all) loses the fraction LOSS "
                        "of its stiffness at time T, or when its drift ratio first passes R (e.g. 1:0.3@drift=0.005)")
    add_device_options(p)
    add_imperfection_options(p)
    add_stepping_options(p)
    g = add_output_options(p)
    g.add_argument("--floors", action="store_true", help="also print the per-floor table (peak displacement and "
                                                          "reduction of every floor)")
    g.add_argument("--full-histories", action="store_true", help="keep every physics step of the histories in "
                   "float64 (default: 20 ms envelopes, min and max per bin, float32: the peaks kept)")
    g.add_argument("--export", type=export_formats, default=(), metavar="csv,mat,h5",
                   help="also write every run's full histories (every physics step, SI units in the names) as CSV "
                        "(one file per run), MATLAB .mat and/or HDF5 (docs/exports.md)")
    return p


def record_line(record) -> str:
    rp = record.provenance()
    known = [x for x in (rp["station"], rp["component"]) if x and x != "unknown"]
    where = f": {', '.join(known)}" if known else f" ({rp['source']})"
    scale = f", scaled x{rp['scale']:.3g}" if rp["scale"] != 1.0 else ""
    return f"{record.name}{where}; dt {rp['dt']:g} s, {rp['npts']} points, PGA {rp['pga_g']:.3f} g{scale}"


def plant_label(plant) -> str:
    """plant nominal, or plant model1 (mass +15 %, stiffness +25 %): only the changed parts."""
    parts = [f"{label} {100 * v:+.0f} %" for label, v in (("mass", plant.dM), ("stiffness", plant.dK),
                                                           ("damping", plant.dC)) if v != 0]
    if any(plant.story_dK):
        parts.append("stories' stiffness " + " ".join(f"{100 * v:+.0f}" for v in plant.story_dK) + " %")
    return f"plant {plant.name}" + (f" ({', '.join(parts)})" if parts else "")


def event_line(event, runs: list[RunSummary]) -> str:
    """plant event: what it does, and when it fired in each run."""
    fired = [f"{r.controller} {r.plant_event.time_s_fired:.3f} s" if r.plant_event.fired else
             f"{r.controller} never" for r in runs if r.plant_event]
    return f"plant event: {event.label()}; fired at: {', '.join(fired)}"


def device_line(device, spec) -> str:
    d = device.to_dict(spec)
    unit, scale = force_unit(spec.force_limit_N)
    parts = [f"force limit {spec.force_limit_N / scale:.0f} {unit}"]
    if d["stroke_guard"]:
        parts.append(f"stroke guard to {spec.stroke_limit_m - spec.guard.margin_m:g} m")
    parts.append(f"end stops at +-{spec.stroke_limit_m:g} m" if d["end_stops"] else "no end stops")
    lag, rate = d["actuator_lag_s"], d["actuator_rate_limit_N_per_s"]
    parts.append("ideal actuator" if lag == 0 and rate == math.inf else
                 f"actuator lag {lag * 1e3:g} ms, rate limit {rate / force_unit(rate)[1]:.1f} {force_unit(rate)[0]}/s")
    return f"device: {d['label']} ({', '.join(parts)})"


def _import_recording() -> None:
    from . import recording  # noqa: F401, PLC0415


def run(args: argparse.Namespace, quiet: bool = False) -> dict:
    """One record (or, quiet, one record of a set: suites.run_set prints the set's table). On a failure or a Ctrl-C
    its folder keeps no part of the run (faults.RunFolder)."""
    folder: list = []
    try:
        return _run(args, quiet, folder)
    except BaseException:
        if folder:
            folder[0].abandon()
        raise


def _run(args: argparse.Namespace, quiet: bool, folder: list) -> dict:
    from controllers.base import default_comparison, lookup
    from .suites import run_scaling
    out_stream = sys.stderr if args.json else sys.stdout
    spec = load_spec(args.building)
    story = story_factors(args.story_dK, spec.n_floors, "--story-dK")
    plant = make_plant(args.plant, args.dM, args.dK, args.dC, story)
    spec.perturbed(plant)  # a plant that does not fit the building: refused before any run
    settings = SimSettings.for_building(spec, args.physics_dt, args.control_dt, args.integrator, args.duration)
    if args.realtime is not None:
        from .realtime import paced_settings
        settings = paced_settings(settings, spec, args.realtime, args.control_dt, args.physics_dt)
    record = load_record(args.quake, args.records_dir, record_dt=args.record_dt, units=args.units)
    if record.note:
        print(f"note: {record.note}", file=sys.stderr)
    record = record.scaled(args.scale, args.pga).time_scaled(
        spec.record_time_scale if args.time_scale is None else args.time_scale)
    scaled = run_scaling(args, record, spec)  # --scaling (as-recorded: the record as it is)
    record = scaled.record
    event = None
    if getattr(args, "event", None):
        from .events import parse_event
        event = parse_event(args.event)
        event.check(spec.n_floors, settings.n_steps(record) * settings.physics_dt)
    imp = imperfections_from_args(args)
    device = device_from_args(args)
    names = list(dict.fromkeys(args.controller or default_comparison(spec)))  # a name given twice runs once
    if event is not None:  # the bound's LP is of an unchanging plant
        if args.controller and any(lookup(n).clairvoyant for n in names):
            raise UserError("--event: the bound's LP is of an unchanging plant and would bound nothing; leave the "
                            "bound out")
        names = [n for n in names if not lookup(n).clairvoyant]
    for name in names:
        lookup(name).require(spec)
    asked = list(names)
    if "uncontrolled" not in names:
        names = ["uncontrolled"] + names  # the reference of every reduction
    if "passive" not in names:
        names.insert(1, "passive")  # the reference of the worse-than-passive warning
    out = Path(args.out) if args.out else default_out_dir("run", record.name)
    n_workers = cap_workers(args.workers)
    folder.append(RunFolder(out, args.overwrite).open())  # refused if it holds an earlier run

    t0 = time.perf_counter()
    # the longest first keeps both workers busy to the end: the bounds (an LP not yet cached is the longest run),
    # the optimising controller, the other controllers, and the open-loop references (the shortest) last
    def rank(name: str) -> int:
        entry = lookup(name)
        return 0 if entry.clairvoyant else 1 if name.startswith("mpc") else 3 if entry.is_reference else 2
    order = sorted(range(len(names)), key=lambda i: rank(names[i]))
    jobs = [(spec, record, names[i], plant, settings, args.seed, imp, device, None, event) for i in order]
    background = ThreadPoolExecutor(max_workers=1)  # work of this process while its workers run or it writes
    if not args.no_rerun:  # the recording's imports (rerun) while the workers run, not after them
        background.submit(_import_recording)
    n_workers = 1 if settings.realtime else n_workers  # paced: one run at a time
    done = run_cases(jobs, n_workers, f"{record.name} ({plant.name})", quiet=args.json or quiet)
    results = [None] * len(names)
    for i, res in zip(order, done):
        results[i] = res
    unc = next(r.run for r in results if r.run.controller == "uncontrolled")  # wherever it was asked
    # the set, the record, its factor, Sa(T1) before and after; the reductions against the uncontrolled run
    scaling = scaled.report()
    runs = [replace(res.run, scaling=scaling, reduction=reductions(res.run, unc)) for res in results]
    passive = next(r for r in runs if r.controller == "passive")
    job_of = {job[2]: job for job in jobs}  # the sign check's second runs, negated, side by side
    again = [r.controller for r in examined(runs, passive)]
    negated = dict(zip(again, negated_roofs([job_of[c] for c in again], n_workers)))
    warnings = worse_than_passive(runs, passive, lambda r: negated[r.controller]) + \
        crosscheck_warnings(runs, spec, settings) + ([scaling.warning] if scaling.warning else [])
    if "passive" not in asked:  # run for the comparison only: not reported as a run
        i = next(i for i, r in enumerate(runs) if r is passive)
        del runs[i], results[i]
    summary = {"runs": [r.to_dict() for r in runs], "building": spec.name, "device": device.to_dict(spec),
               "out_dir": str(out), "partial": any(r.partial for r in runs), "warnings": warnings,
               "scaling": scaling.to_dict()}
    if event is not None:
        summary["plant_event"] = event.to_dict()
    arrays = {}
    for i, res in enumerate(results):  # one layout with the study's (atmd_mujoco/histories.py)
        arrays.update(history_arrays(res.hist, f"{res.run.controller}/", args.full_histories,
                                     with_time=i == 0))
        if res.hist.realtime is not None:  # the paced run's per-period lateness, work, misses, overruns
            arrays.update({f"{res.run.controller}/{k}": v for k, v in res.hist.realtime.arrays().items()})
    folder[0].begin_writing()
    # the histories' compression (zlib lets go of the GIL) beside the recording
    saving = background.submit(atomic_savez, out / "histories.npz", arrays)
    try:
        if not args.no_rerun:
            from .recording import write_recording
            write_recording(out / "recording.rrd", spec, [(r.run.controller, r.hist) for r in results],
                            title=f"{record.name}-{plant.name}")
    finally:
        saving.result()  # its error, if any, raised here
        background.shutdown()
    from .run_figure import write_run_figure
    write_run_figure(out / "summary.png", [(r.run, r.hist) for r in results], f"{record.name}, {plant.name} "
                     f"plant, {spec.name}", spec.n_floors)
    exported = export_histories(out, spec, [(r.run.controller, r.hist) for r in results], args.export)
    wall = time.perf_counter() - t0
    summary["wall_s"] = wall
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))

    if quiet:
        return summary
    p = lambda *a: print(*a, file=out_stream)  # noqa: E731
    p(record_line(record))
    p(scaled.line())
    if event is not None:
        p(textwrap.fill(event_line(event, runs), WIDTH, subsequent_indent="  "))
    p(f"{plant_label(plant)}; {settings.integrator} at {settings.physics_dt * 1e3:g} ms, control every "
      f"{settings.control_dt * 1e3:g} ms{duration_note(settings, record)}")
    for line in building_lines(spec, plant):
        p(wrapped_at_commas(line))
    p(wrapped_at_commas(device_line(device, spec)))
    from controllers.base import registered
    absent = [e.name for e in registered().values() if e.in_default and not e.available_on(spec)]
    if absent and not args.controller:
        p(textwrap.fill(f"not in this comparison: {', '.join(absent)} (no parameter file for this building in "
                        f"controllers/params/{spec.name}/: theirs are in the 11-story building's units)", WIDTH,
                        subsequent_indent="  "))
    p("Peak response relative to the ground, reductions against the uncontrolled building:")
    p(comparison_table(runs, spec))
    if args.floors:
        p("\nPeak floor displacement (cm) and its reduction (%) against the uncontrolled building:")
        p(floors_table(runs))
    for w in summary["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    for r in runs:
        if r.partial:
            p(f"warning: {r.controller} stopped at t = {r.stopped_at_s:.3f} s: {r.partial_reason}; its "
              f"summary is marked partial")
        if r.end_stops and r.end_stops.stroke_impacts:
            p(f"note: {r.controller} hit the end stops {r.end_stops.stroke_impacts} times (peak bumper force "
              f"{r.end_stops.peak_bumper_force_N / 1e6:.1f} MN); its cross-validation deviation is expected")
        if r.remote:
            from .bridge_report import remote_lines
            p("\n".join(remote_lines(r.controller, r.remote)))
        if r.realtime:
            from .bridge_report import paced_lines
            p("\n".join(paced_lines(r.controller, r.realtime)))
        if r.fallback:
            p(f"note: {r.controller} fell back to passive at t = {r.fallback.time_s:.3f} s: "
              f"{r.fallback.reason}")
    stale = out / "recording.rrd"
    if args.no_rerun and stale.exists():  # an earlier run's, in this folder: it would pass for this run's
        stale.unlink()
        p(f"note: removed {stale}, an earlier run's recording (this run wrote none: --no-rerun)")
    # the folder on a line of its own: the file names stay within the table's 120 columns whatever the path
    p("\nwrote summary.json, summary.png, histories.npz" + ("" if args.no_rerun else ", recording.rrd") +
      "".join(f", {e.name}" for e in exported[:3]) + (f" (and {len(exported) - 3} more)" if len(exported) > 3 else "")
      + f" in {wall:.1f} s to\n  {out}/")
    if not args.no_rerun:
        p(f"open the recording with:  rerun {out}/recording.rrd\n"
          f"  (no display: rerun --web-viewer {out}/recording.rrd; docs/recording.md)")
    if args.json:
        print(json.dumps(summary, indent=2))
    return summary


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.quake in FEMA_SETS:
        from .suites import run_set
        return guarded(lambda: 4 if run_set(args, run, default_out_dir)["partial"] else 0)
    return guarded(lambda: 4 if run(args)["partial"] else 0,  # 4: a run became unstable and was stopped
                   "interrupted: nothing of this run was kept (a folder it made is removed)")


if __name__ == "__main__":
    program(main)
