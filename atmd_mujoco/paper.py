"""`python -m atmd_mujoco.paper STUDY_OUT`: the reference study side by side with a finished study's runs, written
again from its summary.json (paper_comparison.py: the verdicts, the tables and the figures)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from . import UserError
from .paper_comparison import load_reference, write_comparison
from .results import RunSummary


def main(argv=None) -> int:
    """`python -m atmd_mujoco.paper STUDY_OUT`: (re)write the comparison from a finished study's summary.json."""
    from .cli import OneLineParser, guarded
    p = OneLineParser(prog="python -m atmd_mujoco.paper", description=main.__doc__)
    p.add_argument("study_out", help="a study's output folder (with summary.json), e.g. of `study paper`")
    p.add_argument("--paper-dir", help="folder of sabetahd2022_results.json (default $ATMD_PAPER_DIR, ./paper or "
                                       "../shared/paper)")
    args = p.parse_args(argv)

    def body() -> int:
        out = Path(args.study_out)
        try:
            summaries = [RunSummary.from_dict(r) for r in json.loads((out / "summary.json").read_text())["runs"]]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise UserError(f"{out}/summary.json: not a finished study ({type(exc).__name__}); run "
                            f"python -m atmd_mujoco.study paper --out {out}") from None
        write_comparison(load_reference(args.paper_dir), summaries, out)
        print(f"wrote {out}/paper_comparison.md, paper_comparison.csv, figures/paper_*.png")
        return 0
    return guarded(body)


if __name__ == "__main__":
    sys.exit(main())
