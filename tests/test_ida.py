"""Incremental dynamic analysis: the hunt-and-fill sequence, capacities from IDA curves, and small IDAs end to end
(stripes on the yielding building, hunt-and-fill to a drift limit on the elastic one, where the answer is known)."""
import csv
import json
import math

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.incremental import IdaPlan, Point, capacity, load_ida, next_intensity, run_ida, write_outputs
from atmd_mujoco.records import packaged_records_dir

SHARED_RECORDS = packaged_records_dir()  # the package's records


def sequence(plan, capacity_g):
    """The intensities hunt-and-fill runs on a record that collapses at capacity_g."""
    pts = []
    while (sa := next_intensity(pts, plan)) is not None:
        pts.append((sa, sa >= capacity_g))
    return pts


def test_hunt_grows_its_step_then_bisects_the_bracket_then_fills():
    plan = IdaPlan(first_g=0.1, step_g=0.2, step_growth_g=0.1, budget=9, capacity_tolerance=0.1)
    pts = sequence(plan, 1.0)
    sa = [round(s, 6) for s, _ in pts]
    assert sa[:5] == [0.1, 0.3, 0.6, 1.0, 0.8]  # hunt: +0.2, +0.3, +0.4 to the first collapse; then bisect
    assert sa[5] == 0.9  # to within 10 % of the bracket's top: [0.9, 1.0]
    assert len(pts) == 9  # the budget; the rest fills the widest gaps below, the widest first
    assert sa[6:] == [0.45, 0.2, 0.7]


def test_hunt_stops_at_max_and_fills_without_a_collapse():
    plan = IdaPlan(first_g=0.5, step_g=1.0, step_growth_g=0.0, max_g=2.0, budget=5)
    sa = [s for s, _ in sequence(plan, math.inf)]
    assert sa == [0.5, 1.5, 2.0, 1.0, 0.25]


def pt(sa, drift, collapsed=False, residual=0.0):
    return Point("r", "c", sa, 1.0, drift, residual, collapsed)


def test_capacity_interpolates_the_ida_curve_and_brackets_collapse():
    pts = [pt(0.2, 0.004), pt(0.4, 0.012, residual=0.002), pt(0.6, 0.05, residual=0.008), pt(0.8, 0.1, True)]
    assert capacity(pts, "peak", 0.005, 0.1) == (pytest.approx(0.2 + 0.2 * 1 / 8), True)
    assert capacity(pts, "peak", 0.02, 0.1) == (pytest.approx(0.4 + 0.2 * 8 / 38), True)
    assert capacity(pts, "collapse", None, 0.1) == (pytest.approx(0.7), True)
    assert capacity(pts, "residual", 0.005, 0.1) == (pytest.approx(0.4 + 0.2 * 3 / 6), True)
    assert capacity(pts[:2], "collapse", None, 0.1) == (0.4, False)  # censored at the highest run


def write_study(tmp_path, text):
    (tmp_path / "i.yaml").write_text(text)
    return load_ida(str(tmp_path / "i.yaml"))


@pytest.mark.slow  # a small IDA end to end
def test_stripes_on_the_yielding_building(tmp_path):
    study, plan = write_study(tmp_path, """name: ida-tiny
building: pourzeynali_11story_inelastic
records: [elcentro, northridge]
controllers: [passive]
plants: [nominal]
histories: none
settings: {duration: 3.0}
ida: {method: stripes, stripes_g: [0.05, 0.1, 0.2]}
""")
    res = run_ida(study, plan, tmp_path / "out", str(SHARED_RECORDS), workers=1, scheduler=None)
    assert len(res.points) == 12 and res.computed == 12
    write_outputs(res, study, plan, tmp_path / "out")
    for name in ("ida_runs.csv", "ida_fractiles.csv", "fragility.csv", "fragility.md", "device_stripes.csv",
                 "figures/ida_passive.png", "figures/fragility_collapse.png", "ida.json"):
        assert (tmp_path / "out" / name).is_file(), name
    rows = list(csv.DictReader(open(tmp_path / "out" / "ida_runs.csv")))
    assert len(rows) == 12
    stored = [json.loads(f.read_text()) for f in (tmp_path / "out" / "runs").glob("*.json")]
    assert sorted(round(s["scaling"]["sa_t1_after_g"], 9) for s in stored) == [0.05] * 4 + [0.1] * 4 + [0.2] * 4
    from atmd_mujoco.scaling import first_period, record_sa_g
    from atmd_mujoco.spec import load_spec
    t1 = first_period(load_spec("pourzeynali_11story_inelastic"))
    for s in stored:  # each run's record scaled to its stripe: its Sa(T1) measured again on the record as scaled
        from atmd_mujoco.records import load_record
        rec = load_record(s["quake"], SHARED_RECORDS).scaled(s["scaling"]["scale_factor"])
        assert record_sa_g(rec, t1) == pytest.approx(s["scaling"]["sa_t1_after_g"], rel=1e-9)
    by = {(p.record, p.controller, p.sa_g): p for p in res.points}
    for rec in ("elcentro", "northridge"):
        for c in ("uncontrolled", "passive"):
            d = [by[(rec, c, s)].peak_drift_ratio for s in (0.05, 0.1, 0.2)]
            assert d[0] < d[1] < d[2]
            # far below yield at 0.05 and 0.1 g: drift nearly in proportion to Sa (Bouc-Wen is smooth, never exactly
            # linear; the elastic building's proportionality is exact, test_hunt_fill_finds_the_drift_limit...)
            assert d[1] / d[0] == pytest.approx(2.0, rel=0.01)
    again = run_ida(study, plan, tmp_path / "out", str(SHARED_RECORDS), workers=1, scheduler=None)
    assert again.computed == 0 and again.reused == 12 and again.points == res.points
    from atmd_mujoco.pages import publish_study  # ida --docs: the IDA's own fragility report as a docs page
    page = publish_study(tmp_path / "out", tmp_path / "docs", "ida --docs").read_text()
    assert "12 runs" in page and (tmp_path / "out" / "fragility.md").read_text().rstrip() in page
    assert "![fragility_collapse](ida-tiny/fragility_collapse.png)" in page and "ida_passive.png" in page
    # ida --report-only: the same report again from ida.json alone (its runs gone), with no run
    from atmd_mujoco.incremental import stored_result
    written = {n: (tmp_path / "out" / n).read_text() for n in ("fragility.md", "fragility.csv", "ida_fractiles.csv")}
    for f in (tmp_path / "out" / "runs").glob("*.json"):
        f.unlink()
    kept = stored_result(study, plan, tmp_path / "out")
    assert kept.points == res.points and kept.fragility == json.loads(json.dumps(res.fragility))
    write_outputs(kept, study, plan, tmp_path / "out")
    assert {n: (tmp_path / "out" / n).read_text() for n in written} == written


@pytest.mark.slow  # a small IDA end to end, twice
def test_hunt_fill_finds_the_drift_limit_of_an_elastic_building(tmp_path):
    """Elastic: drift is in proportion to Sa, so the capacity to a drift limit is limit / (drift per g), exactly."""
    study, plan = write_study(tmp_path, """name: ida-elastic
records: [elcentro]
controllers: [passive]
plants: [nominal]
histories: none
settings: {duration: 3.0}
ida: {method: hunt-fill, first_g: 0.1, step_g: 0.2, step_growth_g: 0.1, budget: 8, capacity_tolerance: 0.05,
      collapse_drift_ratio: 0.004}
""")
    res = run_ida(study, plan, tmp_path / "out", str(SHARED_RECORDS), workers=1, scheduler=None)
    for c in ("uncontrolled", "passive"):
        pts = [p for p in res.points if p.controller == c]
        assert len(pts) == 8
        per_g = pts[0].peak_drift_ratio / pts[0].sa_g
        exact = 0.004 / per_g
        cap, reached = capacity(pts, "collapse", None, 0.004)
        lo = max(p.sa_g for p in pts if not p.collapsed)
        hi = min(p.sa_g for p in pts if p.collapsed)
        assert reached and lo < exact <= hi and (hi - lo) <= 0.05 * hi
        assert cap == pytest.approx(0.5 * (lo + hi))
    pool = run_ida(study, plan, tmp_path / "pool", str(SHARED_RECORDS), workers=2, scheduler=None)
    assert pool.points == res.points  # each trace advanced as its runs finish, in two processes: the same runs
    f = res.fragility["states"]["collapse"]
    assert f["passive"]["theta"] == pytest.approx(
        capacity([p for p in res.points if p.controller == "passive"], "collapse", None, 0.004)[0])


def test_bad_ida_block_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="ida method must be hunt-fill or stripes"):
        write_study(tmp_path, "records: [elcentro]\nplants: [nominal]\nida: {method: up}\n")
    with pytest.raises(UserError, match="collapse_drift_ratio 5 is a ratio"):
        write_study(tmp_path, "records: [elcentro]\nplants: [nominal]\nida: {collapse_drift_ratio: 5}\n")
    with pytest.raises(UserError, match="nominal plant only"):
        write_study(tmp_path, "records: [elcentro]\nplants: [nominal, stiffness-20]\nida: {}\n")


def test_fractiles_count_a_collapse_as_an_infinite_drift():
    """np.quantile's linear fractiles where no record collapsed; with collapses (inf) the fractile is inf once it
    lies past the last finite drift, that drift when it falls on it, and no warning."""
    import warnings
    from atmd_mujoco.incremental import fractile
    x = np.array([0.03, 0.01, 0.02, 0.04])
    for q in (0.0, 0.16, 0.5, 0.84, 1.0):
        assert fractile(x, q) == np.quantile(x, q)
    collapsed = np.array([0.01, 0.02, np.inf, np.inf, 0.03])  # sorted: 0.01 0.02 0.03 inf inf; h = 4 q
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert fractile(collapsed, 0.5) == 0.03  # h = 2: on the last finite drift
        assert fractile(collapsed, 0.16) == pytest.approx(0.01 + 0.64 * 0.01)
        assert fractile(collapsed, 0.6) == math.inf and fractile(collapsed, 0.84) == math.inf
        assert fractile(np.array([np.inf, np.inf]), 0.16) == math.inf


def test_report_only_needs_the_folder_of_this_studys_finished_ida(tmp_path, capsys):
    from atmd_mujoco.ida import main
    assert main(["ida_subset", "--report-only"]) == 2
    assert capsys.readouterr().err.strip() == ("error: --report-only writes the report of a finished IDA again: give "
                                               "its folder with --out")
    assert main(["ida_subset", "--report-only", "--out", str(tmp_path)]) == 2
    line, = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"error: {tmp_path}: no finished IDA's ida.json") and "run the IDA into it first" in line
