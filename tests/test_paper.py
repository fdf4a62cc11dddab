"""The reference study side by side: its figures read from $ATMD_PAPER_DIR or ../shared/paper (the tests that need
them skip without them: the study's figures are not shipped), the verdicts on hand-made cases (each verdict,
boundaries included), and the Northridge cells that no controller can reach."""
import os
from pathlib import Path

import pytest
from dataclasses import replace

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.metrics import reductions
from atmd_mujoco.paper_comparison import (COLUMNS, PAPER_FILE, RECORDS, bound_verdict, compare, decimals, deviation_verdict,
                               displacement_verdict,
                               inputs_differ, load_reference, reduction_verdict, suspect_cells)
from atmd_mujoco.spec import Plant

PAPER_DIR = Path(os.environ.get("ATMD_PAPER_DIR") or Path(__file__).resolve().parents[2] / "shared" / "paper")


@pytest.fixture(scope="module")
def ref():
    if not (PAPER_DIR / PAPER_FILE).is_file():  # the study's figures are not the project's to ship
        pytest.skip(f"the reference study's figures are not in {PAPER_DIR}; set $ATMD_PAPER_DIR to their folder")
    return load_reference(PAPER_DIR)


def test_every_cell_of_tables_3_to_6_is_read(ref):
    for q in RECORDS:
        for c in COLUMNS:
            assert len(ref["tables_3_to_6"][q]["peak_displacement_m"][c]) == 11


def test_decimals_as_printed():
    assert decimals(0.046) == 3 and decimals(0.23) == 2 and decimals(0.0014) == 4 and decimals(1.0) == 0


def test_displacement_verdicts_and_their_boundaries():
    # 5 % of 0.100 is 0.005, above half of the last printed digit (0.0005): the 5 % rules
    assert displacement_verdict(0.100, 0.105, 3) == "reproduced"
    assert displacement_verdict(0.100, 0.095, 3) == "reproduced"
    assert displacement_verdict(0.100, 0.1051, 3) == "testbed worse (x1.05)"
    assert displacement_verdict(0.100, 0.0949, 3) == "testbed better (x0.95)"
    # 0.005 printed with 3 decimals: half a digit (0.0005) is larger than 5 % (0.00025)
    assert displacement_verdict(0.005, 0.0055, 3) == "reproduced"
    assert displacement_verdict(0.005, 0.0056, 3) == "testbed worse (x1.12)"


def test_reduction_verdicts_and_their_boundaries():
    assert reduction_verdict(50.0, 53.0) == "reproduced"
    assert reduction_verdict(50.0, 47.0) == "reproduced"
    assert reduction_verdict(50.0, 53.1) == "testbed better (+3.1 pp)"
    assert reduction_verdict(50.0, 46.9) == "testbed worse (-3.1 pp)"
    assert deviation_verdict(11.0, 14.0) == "reproduced" and deviation_verdict(11.0, -2.0) == "differs (-13.0 pp)"


def test_bound_verdicts():
    assert bound_verdict(0.035, bound=0.0956, bound_ideal=0.0889).startswith("below the bound")
    assert bound_verdict(0.090, bound=0.0956, bound_ideal=0.0889) == "not reachable with the device as built"
    assert bound_verdict(0.0956, bound=0.0956, bound_ideal=0.0889) == ""
    assert bound_verdict(0.0889, bound=None, bound_ideal=0.0889) == ""


def test_data_check_and_suspect_cells(ref):
    assert inputs_differ([0.10, 0.20], [0.105, 0.2101]) == [2]
    assert inputs_differ([0.10, 0.20], [0.095, 0.19]) == []
    # the file's own misprint: El Centro FLC story 1 reads 0.090 where its 52.6 % reduction implies 0.009
    flagged = {(c, story) for c, story, _, _ in suspect_cells(ref["tables_3_to_6"]["elcentro"])}
    assert ("flc", 1) in flagged
    assert ("osmc", 2) in {(c, s) for c, s, _, _ in suspect_cells(ref["tables_3_to_6"]["kobe"])}


def test_missing_reference_is_a_one_line_error(tmp_path):
    with pytest.raises(UserError, match="paper-dir"):
        load_reference(tmp_path)
    (tmp_path / "sabetahd2022_results.json").write_text("{not json")
    with pytest.raises(UserError, match="not the reference study"):
        load_reference(tmp_path)


@pytest.mark.slow
def test_northridge_claims_below_the_force_only_bound(ref, spec, settings, records, tmp_path):
    """The study's Northridge OSAC (7.0 cm) and AT2NF (3.5 cm) roofs lie below the certified bound-ideal (8.9 cm):
    flagged; cells above it are not. (The bound as built, 9.56 cm, is above bound-ideal and changes no verdict
    here: test_bound_verdicts pins what it adds.)"""
    built = {}
    for c in ("uncontrolled", "passive", "bound-ideal"):
        s = run_case(spec, records["northridge"], c, Plant(), settings).run
        if c != "uncontrolled":
            s = replace(s, reduction=reductions(s, built[("northridge", "uncontrolled")]))
        built[("northridge", c)] = s
    cells, checks = compare(ref, built, {}, records=("northridge",))
    verdict = {c.controller: c.bound_verdict for c in cells}
    assert verdict["osac"].startswith("below the bound") and verdict["at2nf"].startswith("below the bound")
    assert verdict["passive"] == "" and verdict["lqr"] == ""
    assert checks["northridge"]["bound_ideal_m"] == pytest.approx(0.0889, abs=5e-4)



def test_study_key_compare_with_is_checked(tmp_path):
    from atmd_mujoco.studies import load_study
    path = tmp_path / "s.yaml"
    path.write_text("records: [elcentro]\ncontrollers: [lqr]\nplants: [nominal]\ncompare_with: someone2020\n")
    with pytest.raises(UserError, match="compare_with"):
        load_study(str(path))
    path.write_text("records: [elcentro]\ncontrollers: [lqr]\nplants: [nominal]\ncompare_with: sabetahd2022\n")
    assert load_study(str(path)).compare_with == "sabetahd2022"


def test_mpc_rows_against_the_bound():
    from atmd_mujoco.paper_comparison import mpc_rows

    from summaries import run_of

    def s(roof, **extra):
        return run_of(peak_displacement_m=[roof], **extra)
    built = {("kobe", "mpc"): s(0.30), ("kobe", "fopid"): s(0.2984), ("kobe", "lqr"): s(0.33),
             ("kobe", "passive"): s(0.42), ("kobe", "mpc-preview:1"): s(0.10),
             ("kobe", "bound"): s(0.099, bound={"certified_peak_roof_displacement_m": 0.0981})}
    rows = mpc_rows(built)
    assert len(rows) == 1
    q, mpc, name, best, bound, ratio = rows[0]
    assert (q, name) == ("kobe", "fopid") and mpc == pytest.approx(30.0) and best == pytest.approx(29.84)
    assert bound == pytest.approx(9.81) and ratio == pytest.approx(0.30 / 0.0981)
