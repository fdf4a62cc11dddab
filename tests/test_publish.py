"""A finished study's report as a docs page (atmd_mujoco/pages.py; the command publish.py): the study's own report
and summary figures, never a table copied by hand."""
import json
import subprocess
import sys

import pytest

from atmd_mujoco import UserError
from atmd_mujoco.pages import publish_study
from tests.conftest import ROOT


def finished_study(out, report="suites.md"):
    (out / "figures").mkdir(parents=True)
    (out / "summary.json").write_text(json.dumps({"study": "tiny", "runs": [{}, {}, {}], "computed": 3,
                                                  "execution": {"wall_s": 12.6, "slots": 2}}))
    (out / report).write_text("### Medians\n\n| a | b |\n|---|---|\n| 1 | 2 |\n")
    (out / "tables.md").write_text("the long tables\n")
    (out / "figures" / "forest.png").write_bytes(b"\x89PNG forest")
    (out / "figures" / "reductions.png").write_bytes(b"\x89PNG a hundred records wide")
    (out / "figures" / "fema-farfield-1a_profiles.png").write_bytes(b"\x89PNG profile")
    return out


def test_the_page_is_the_study_report_with_its_summary_figures(tmp_path):
    out = finished_study(tmp_path / "out")
    page = publish_study(out, tmp_path / "docs", "the command")
    text = page.read_text()
    assert page == tmp_path / "docs" / "tiny.md"
    assert text.startswith("# Results of the study `tiny`") and "`the command`" in text and "3 runs" in text
    assert "13 s of wall time on 2 worker slot(s)" in text
    assert "![forest](tiny/forest.png)" in text and "profiles" not in text and "reductions" not in text
    assert "| 1 | 2 |" in text and "the long tables" not in text  # the set report, not tables.md
    assert (tmp_path / "docs" / "tiny" / "forest.png").read_bytes() == b"\x89PNG forest"
    assert not (tmp_path / "docs" / "tiny" / "fema-farfield-1a_profiles.png").exists()


def test_a_plain_study_publishes_its_tables(tmp_path):
    out = finished_study(tmp_path / "out", report="tables.md")
    (out / "tables.md").write_text("plain tables\n")
    text = publish_study(out, tmp_path / "docs", "c").read_text()
    assert "plain tables" in text and "![reductions](tiny/reductions.png)" in text and "profiles" not in text


def test_an_ida_publishes_its_fragility_report_and_curves(tmp_path):
    out = tmp_path / "ida"
    (out / "figures").mkdir(parents=True)
    (out / "ida.json").write_text(json.dumps({"study": "ida_tiny", "points": [{}] * 12,
                                              "execution": {"wall_s": 40.2, "slots": 2}}))
    (out / "fragility.md").write_text("### collapse\n\n| controller | theta (g) |\n|---|---|\n| lqr | 4.2 |\n")
    for fig in ("fragility_collapse.png", "ida_lqr.png", "other.png"):
        (out / "figures" / fig).write_bytes(b"\x89PNG " + fig.encode())
    for table in ("fragility.csv", "ida_fractiles.csv", "ida_runs.csv"):
        (out / table).write_text(f"{table}\n")
    text = publish_study(out, tmp_path / "docs", "c").read_text()
    assert text.startswith("# Results of the study `ida_tiny`") and "12 runs" in text and "40 s of wall time" in text
    assert "| lqr | 4.2 |" in text and "![fragility_collapse](ida_tiny/fragility_collapse.png)" in text
    assert "![ida_lqr](ida_tiny/ida_lqr.png)" in text and "other" not in text
    # its small tables beside the page (device_stripes.csv not written here: not named), every run's left out
    assert "[fragility.csv](ida_tiny/fragility.csv), [ida_fractiles.csv](ida_tiny/ida_fractiles.csv)." in text
    assert (tmp_path / "docs" / "ida_tiny" / "ida_fractiles.csv").read_text() == "ida_fractiles.csv\n"
    assert not (tmp_path / "docs" / "ida_tiny" / "ida_runs.csv").exists()


def test_a_folder_that_is_not_a_finished_study_is_one_line(tmp_path):
    with pytest.raises(UserError, match="no finished study's summary.json"):
        publish_study(tmp_path, tmp_path / "docs", "c")
    r = subprocess.run([sys.executable, "-m", "atmd_mujoco.publish", str(tmp_path), "--docs", str(tmp_path / "d")],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "give a finished study's --out folder" in r.stderr
    assert not (tmp_path / "d").exists()
