"""`python -m atmd_mujoco.ida [STUDY]`: incremental dynamic analysis (Vamvatsikos and Cornell 2002) and fragility
curves (fragility.py) of every controller on a record set.

Each record of the set, for each controller, is scaled to a rising Sa(T1, 5 %) (scaling.py: T1 of the nominal
building) and run on the building (the yielding one, with P-Delta when its description says so). A run gives its
peak inter-story drift ratio, its largest residual drift ratio (the mean drift over the last second of the run's
free-vibration tail, over the story height) and whether it collapsed: the run stopped unstable, or its peak drift
ratio reached the study's collapse limit (`collapse_drift_ratio`).

The intensities, per (record, controller), by the study's `ida.method`:
- `stripes`: the given grid `stripes_g` (Sa(T1) in g), every record at every stripe;
- `hunt-fill` (Vamvatsikos and Cornell 2002, section 5): hunt up from `first_g` with a step that grows by
  `step_growth_g` each run (first_g, first_g + step, first_g + 2 step + growth, ...) until the first collapse (or
  `max_g`); then bisect the bracket between the highest run that stood and the lowest that collapsed until it is
  narrower than `capacity_tolerance` of its top; then fill the widest gap between the runs that stood; `budget`
  runs per record in all. The next intensity depends only on the runs so far, so a resumed IDA repeats the same
  sequence and reuses every stored run.

A study YAML is a study's (studies.py: records, controllers, building, settings, device keys; one plant, nominal)
with an `ida` block: method, stripes_g or first_g / step_g / step_growth_g / max_g / budget /
capacity_tolerance, collapse_drift_ratio, reference_sa_g (`mce`: FEMA P695's SDC D_max MCE Sa(T1), or a number in
g: the collapse margin ratio's denominator). Runs are the study's (studies.run_task, stored in <out>/runs keyed by
what determines them), on the study's runners (cluster.py: local processes or a Dask cluster, `--scheduler`).

Outputs in <out>: ida_runs.csv (every run), ida_fractiles.csv and figures/ida_<controller>.png (each record's IDA
curve and the 16/50/84 % fractiles of the peak drift ratio given Sa, a collapse counting as infinite drift),
fragility.csv / fragility.md (theta, beta per damage state and controller, their intervals, theta over the passive
TMD's, the collapse margin ratio), figures/fragility_<state>.png (every controller), device_stripes.csv (per
intensity bin: the share of runs where the stroke guard acted, the force saturated, the end stops were hit), and
ida.json.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import UserError
from .incremental import fragility_table, load_ida, run_ida, stored_result, write_outputs

def main(argv=None) -> int:
    from .cli import OneLineParser, workers
    p = OneLineParser(prog="python -m atmd_mujoco.ida", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", nargs="?", default="ida", help="a shipped IDA study or a YAML path (default ida)")
    p.add_argument("--out", help="output folder (default a new folder under logs/); rerun with it to resume")
    p.add_argument("--records-dir", help="folder of the records (as for run)")
    p.add_argument("--workers", type=workers, default=os.cpu_count() or 1, help="processes (default: all cores)")
    p.add_argument("--scheduler", help="Dask: 'local' for a local cluster, or a scheduler address tcp://host:port")
    p.add_argument("--report-only", action="store_true", help="no runs: write the report, tables and figures of "
                   "the finished IDA in --out again from its ida.json (after a change to the report's code)")
    p.add_argument("--docs", metavar="DIR", help="also write the fragility report and its figures as a page of the "
                                                 "docs site: DIR/<study>.md and DIR/<study>/ (e.g. docs/results)")
    args = p.parse_args(argv)
    from .cli import default_out_dir, guarded

    def body() -> int:
        study, plan = load_ida(args.study)
        if args.report_only and not args.out:
            raise UserError("--report-only writes the report of a finished IDA again: give its folder with --out")
        out = Path(args.out) if args.out else default_out_dir("ida", study.name)
        res = stored_result(study, plan, out) if args.report_only else \
            run_ida(study, plan, out, args.records_dir, max(1, args.workers), args.scheduler,
                    log=lambda m: print(m, file=sys.stderr))
        write_outputs(res, study, plan, out)
        print(fragility_table(res.fragility))
        from .cluster import Usage, overhead_line
        if res.usage.get("runs"):
            print(overhead_line(Usage(res.usage["wall_s"], res.usage["sim_s"], res.usage["runs"],
                                      res.usage["slots"])))
        print(("the report written again from ida.json; " if args.report_only else "")
              + f"ida {study.name}: {len(res.points)} runs ({res.computed} computed, {res.reused} reused) in "
              f"{res.wall_s:.1f} s; wrote {out}/fragility.md, fragility.csv, ida_runs.csv, ida_fractiles.csv, "
              f"device_stripes.csv, figures/*.png, ida.json")
        if args.docs:
            from .pages import publish_study
            again = " --report-only" if args.report_only else ""
            page = publish_study(out, Path(args.docs),
                                 f"python -m atmd_mujoco.ida {args.study}{again} --docs {args.docs}")
            print(f"wrote the docs page {page} and its figures in {Path(args.docs) / study.name}/")
        return 0
    return guarded(body, "interrupted: finished runs are stored; rerun with the same --out to resume")


if __name__ == "__main__":
    from atmd_mujoco.faults import program
    from atmd_mujoco.ida import main as _main_of_the_module  # as atmd_mujoco.ida, never __main__ (cluster.py)
    program(_main_of_the_module)
