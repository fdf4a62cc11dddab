"""`python -m atmd_mujoco.study [STUDY]`: every controller x every record x every plant, as tables, figures,
recordings and one summary.json.

A study YAML (models/studies/<name>.yaml, or a path) names `records` (named records, files, `fema:<set>:<id>:<c>`
or the whole FEMA P695 sets `farfield` / `nearfield`), `controllers` (`all`: the default comparison, the bound
included), `plants` (names or {name, dM, dK, dC, story_dK}: story_dK, one stiffness factor per story, the first
story first, or {story number: factor} for some stories), optional `settings` (physics_dt, control_dt,
integrator, duration), `monte_carlo` ({n, seed, dM: [low, high], dK: [low, high], and optional dC: [low, high] and
story_dK: [low, high], one factor per story}: n random plants drawn uniformly, seeded) and
`histories` (`nominal`: keep time histories of the nominal plant's runs for figures and recordings), the device
(`stroke_guard: false`, `end_stops: false`, `actuator: ideal` change the device as built part by part) and
`ideal_device: nominal` (every nominal run again on the ideal device, variant "ideal-device", for the price of the
device).

Every run is independent and stored atomically in <out>/runs/<key>.json, keyed by a hash of everything that
determines it (building, record data, controller, plant, stepping, imperfections, and the code and parameter
files of the testbed and its controllers): a study
that is interrupted resumes where it stopped, and a finished run is never repeated. Runs go to local processes
(default; the control callback is process-global, never threads) or to a Dask cluster: `--scheduler local` starts
a local Dask cluster of worker processes, `--scheduler tcp://host:8786` uses a running one (Dask: its scheduler
runs plain Python functions in worker processes with no extra packaging, and `LocalCluster` lets tests run the
same path on one machine).
"""
from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

from . import UserError
from .io import read_yaml
from .studies import load_study, run_study, study_estimate
from .workspace import models_dir


def list_studies(records_dir: str | None, workers: int) -> str:
    """The shipped studies, one line each: name, runs, expected time with `workers` workers, description."""
    from .inputs import ASSUMED_RECORD_S, WIDTH, hours_minutes
    expected = f"expected, {workers} worker" + ("s" if workers > 1 else "")
    lines = [f"{'study':<22} {'runs':>6} {expected:>20}  about"]
    unread: set[str] = set()
    for path in sorted((models_dir() / "studies").glob("*.yaml")):
        raw = read_yaml(path, "study") or {}
        first = next((ln.lstrip("# ").strip() for ln in path.read_text().splitlines() if ln.startswith("#")), "")
        about = " ".join(str(raw.get("description") or first).split()) if isinstance(raw, dict) else first
        try:
            n, seconds, assumed = study_estimate(load_study(str(path)), records_dir)
            size, when = str(n), hours_minutes(seconds / workers) + ("*" if assumed else "")
            unread.update(assumed)
        except UserError as exc:  # a study that does not load here: said, and the others still listed
            size, when = "?", "?"
            about = (f"an IDA, run with python -m atmd_mujoco.ida {path.stem}: {about}" if "ida" in raw else
                     f"cannot plan it here: {exc}")
        lines.append(f"{path.stem:<22} {size:>6} {when:>20}  {about}"[:WIDTH].rstrip())
    lines.append(textwrap.fill(
        "Expected times: the sum of each run's cost (CPU seconds per simulated second of its controller, measured "
        "on a 2-core machine: atmd_mujoco/inputs.py) over its record, divided by the workers; a rough guide."
        + (f" *: {', '.join(sorted(unread))} not found here (--records-dir), {ASSUMED_RECORD_S:g} s assumed."
           if unread else ""), WIDTH))
    lines.append("Run one with:  python -m atmd_mujoco.study NAME")
    return "\n".join(lines)


def main(argv=None) -> int:
    from .cli import OneLineParser, workers
    p = OneLineParser(prog="python -m atmd_mujoco.study", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", nargs="?", help="a shipped study name or a YAML path (none: list the shipped studies, "
                                            "their run counts and expected times)")
    p.add_argument("--out", help="output folder (default a new folder under logs/); rerun with it to resume")
    p.add_argument("--overwrite", action="store_true", help="write into an --out folder that is not a study's (a "
                                                            "study's own folder is resumed)")
    p.add_argument("--records-dir", help="folder with the Kobe and Hachinohe records (as for run)")
    p.add_argument("--workers", type=workers, help="processes (default: all cores, and at most that)")
    p.add_argument("--scheduler", help="Dask: 'local' for a local cluster, or a scheduler address tcp://host:port")
    p.add_argument("--no-rerun", action="store_true", help="do not write the Rerun recordings")
    p.add_argument("--paper-dir", help="folder of the reference study's sabetahd2022_results.json (default "
                                       "$ATMD_PAPER_DIR, ./paper or ../shared/paper)")
    p.add_argument("--docs", metavar="DIR", help="also write the study's report and figures as a page of the docs "
                                                 "site: DIR/<study>.md and DIR/<study>/ (e.g. docs/results)")
    args = p.parse_args(argv)
    from .cli import default_out_dir, guarded
    where: dict = {}  # the folder, once known: the resume line names it
    return guarded(lambda: _main(args, default_out_dir, where), lambda: resume_line(args, where.get("out")))


def resume_line(args, out: Path | None) -> str:
    if out is None:
        return "interrupted before any run started"
    return (f"interrupted: finished runs are stored in {out}/runs; resume with:  python -m atmd_mujoco.study "
            f"{args.study} --out {out}")


def _main(args, default_out_dir, where: dict) -> int:
    from .inputs import cap_workers
    if args.study is None:
        print(list_studies(args.records_dir, cap_workers(args.workers)))
        return 0
    study = load_study(args.study)
    out = Path(args.out) if args.out else default_out_dir("study", study.name)
    if out.is_dir() and any(out.iterdir()) and not (out / "runs").is_dir() and not args.overwrite:
        raise UserError(f"--out {out}: holds files but no study's runs/ (not a study folder to resume); give a new "
                        f"folder, or add --overwrite to write into it")
    where["out"] = out
    res = run_study(study, out, args.records_dir, cap_workers(args.workers), args.scheduler, not args.no_rerun,
                    args.paper_dir)
    s = res["summary"]
    print(res["tables"])
    from .checks import crosscheck_warnings
    for w in crosscheck_warnings(res["runs"], res["spec"], study.settings,
                                 lambda r: f"{r.controller} on {r.record['name']}, {r.plant}"):
        print(f"warning: {w}", file=sys.stderr)
    print(f"\nstudy {study.name}: {len(s['runs'])} runs ({s['computed']} computed, {s['reused']} reused) in "
          f"{s['wall_s']:.1f} s; wrote {out}/tables.md, tables/*.csv, figures/*.png, summary.json"
          + ("" if args.no_rerun else ", recordings/*.rrd") + (", paper_comparison.md" if study.compare_with else ""))
    if args.docs:
        from .pages import publish_study
        page = publish_study(out, Path(args.docs), f"python -m atmd_mujoco.study {args.study} --docs {args.docs}")
        print(f"wrote the docs page {page} and its figures in {Path(args.docs) / study.name}/")
    return 0


if __name__ == "__main__":
    from atmd_mujoco.faults import program
    program(main)
