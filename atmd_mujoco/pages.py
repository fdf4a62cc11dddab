"""A finished study's report as a page of the docs site (publish_study), so that the results in the docs are the ones
a study wrote, never tables copied by hand. The commands: `python -m atmd_mujoco.study NAME --docs DIR` and
`python -m atmd_mujoco.publish STUDY_OUT --docs DIR` (publish.py).

The page is DIR/<study>.md (how it was made, the summary figures, the study's own report) and its figures
DIR/<study>/*.png (an IDA's tables too, DIR/<study>/*.csv). The report is the most specific one the study wrote:
`fragility.md` for an IDA (incremental.py), `suites.md` for a record-set study, `paper_comparison.md` for the
reference-study comparison, else `tables.md`.
The figures are the report's summary figures (an IDA's fragility curves and IDA fractiles, a set study's forest and
strip plots; never the per-record profiles).
"""
from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

from . import UserError
from .io import atomic_write_path, atomic_write_text

# each report, the most specific first, and its figures (a set study's per-record figures are a hundred records
# wide: its forest and strip plots are its summary)
REPORTS = {"fragility.md": ("fragility_*.png", "ida_*.png"), "suites.md": ("forest.png", "strip_*.png"),
           "paper_comparison.md": ("paper_*.png",), "tables.md": ("*.png",)}
# the tables a report's page carries beside its figures (an IDA's: small; a study's tables/ stay in its folder)
REPORT_TABLES = {"fragility.md": ("fragility.csv", "device_stripes.csv", "ida_fractiles.csv")}


def study_report(out: Path) -> Path:
    """The report of the study in `out` that its docs page shows."""
    for name in REPORTS:
        if (out / name).is_file():
            return out / name
    raise UserError(f"{out}: no study report ({', '.join(REPORTS)}) in it; give a finished study's --out folder")


def summary_figures(out: Path, report: Path) -> list[Path]:
    found = {p for pattern in REPORTS[report.name] for p in (out / "figures").glob(pattern)}
    return sorted(p for p in found if not p.stem.endswith("_profiles"))


def publish_study(out: Path, docs: Path, command: str) -> Path:
    """Write docs/<study>.md (a title, how and when it was made, the figures, the report) and docs/<study>/*.png,
    from the finished study in `out` (its summary.json, or an IDA's ida.json, names the study). Each file is written
    atomically, the page last, so a page never names a figure that is not there."""
    try:
        ida = (out / "ida.json").is_file() and not (out / "summary.json").is_file()
        s = json.loads((out / ("ida.json" if ida else "summary.json")).read_text(encoding="utf-8"))
        name, runs, execution = s["study"], len(s["points" if ida else "runs"]), s.get("execution") or {}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UserError(f"{out}: no finished study's summary.json or IDA's ida.json ({exc}); give a finished "
                        f"study's --out folder") from None
    report = study_report(out)
    figures = summary_figures(out, report)
    folder = Path(docs) / name
    folder.mkdir(parents=True, exist_ok=True)
    tables = [out / t for t in REPORT_TABLES.get(report.name, ()) if (out / t).is_file()]
    for src in figures + tables:
        atomic_write_path(folder / src.name, lambda tmp, src=src: shutil.copyfile(src, tmp))
    cost = (f"; its runs took {execution['wall_s']:.0f} s of wall time on {execution['slots']} worker slot(s) in "
            f"the last invocation" if execution.get("wall_s") else "")
    lines = [f"# Results of the study `{name}`", "",
             f"Written by `{command}` on {time.strftime('%Y-%m-%d', time.gmtime())} from the study's {runs} runs"
             f"{cost}. The study's own report (`{report.name}`) follows its summary figures; every run's numbers "
             f"are in the study's folder ("
             + ("`ida.json`, `ida_runs.csv`, `fragility.csv`, `device_stripes.csv`" if ida else
                "`summary.json`, `tables/*.csv`") + ")"
             + (", and beside this page: " + ", ".join(f"[{t.name}]({name}/{t.name})" for t in tables)
                if tables else "") + ".", ""]
    for fig in figures:
        lines += [f"![{fig.stem}]({name}/{fig.name})", ""]
    lines += [report.read_text(encoding="utf-8").rstrip(), ""]
    return atomic_write_text(Path(docs) / f"{name}.md", "\n".join(lines))
