"""A finished study's report as a page of the docs site, so that the results in the docs are the ones a study
wrote, never tables copied by hand:

    python -m atmd_mujoco.study NAME --docs docs/results       # run the study, then publish it
    python -m atmd_mujoco.publish STUDY_OUT --docs docs/results  # publish a finished study's folder

Both write DIR/<study>.md (how it was made, the summary figures, the study's own report) and DIR/<study>/*.png.
The report is the most specific one the study wrote: `suites.md` for a record-set study, `paper_comparison.md`
for the reference-study comparison, else `tables.md`. The figures are the report's summary figures (a set study's forest and strip plots; never the per-record profiles).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .pages import publish_study


def main(argv=None) -> int:
    from .cli import OneLineParser, guarded
    p = OneLineParser(prog="python -m atmd_mujoco.publish", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study_out", help="a finished study's output folder")
    p.add_argument("--docs", required=True, metavar="DIR", help="the docs folder for the page (e.g. docs/results)")
    args = p.parse_args(argv)

    def body() -> int:
        page = publish_study(Path(args.study_out), Path(args.docs),
                             f"python -m atmd_mujoco.publish {args.study_out} --docs {args.docs}")
        print(f"wrote {page} and its figures")
        return 0
    return guarded(body)


if __name__ == "__main__":
    sys.exit(main())
