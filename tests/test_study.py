"""The study: tables agree with the per-run summaries, J criteria by hand, resume after a kill, Dask."""
import csv
import json
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.metrics import benchmark_criteria
from atmd_mujoco.studies import load_study, run_study
from atmd_mujoco.records import packaged_records_dir
from tests.conftest import ROOT

STUDY = """name: tiny
records: [elcentro, hachinohe]
controllers: [passive, lqr]
plants: [nominal, {name: soft, dM: 0.0, dK: -0.2}]
monte_carlo: {n: 2, seed: 3}
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    d = tmp_path_factory.mktemp("study")
    (d / "tiny.yaml").write_text(STUDY + "settings: {duration: 5.0}\n")  # the tables' arithmetic, not the records'
    out = d / "out"
    res = run_study(load_study(str(d / "tiny.yaml")), out, str(packaged_records_dir()), workers=2, scheduler=None)
    return d, out, res


@pytest.mark.slow  # the tiny study: 24 runs, its figures and recordings
def test_study_outputs(tiny):
    d, out, res = tiny
    s = res["summary"]
    assert len(s["runs"]) == 2 * (2 + 2) * 3  # records x (plants + MC draws) x (uncontrolled, passive, lqr)
    for name in ("elcentro_profiles.png", "elcentro_histories.png", "reductions.png", "deviation.png"):
        assert (out / "figures" / name).stat().st_size > 10_000
    assert (out / "recordings" / "elcentro.rrd").is_file()
    assert json.loads((out / "summary.json").read_text())["runs"] == json.loads(json.dumps(s["runs"]))
    md = (out / "tables.md").read_text()
    assert "| story | uncontrolled (cm) | red. % | passive (cm)" in md
    for j in ("J1", "J2", "J3", "J4", "J5", "J6", "J11", "J12", "J13", "J14"):  # the legend defines every criterion
        assert f"- {j}: " in md
    assert "Monte Carlo: 2 random plants (dM in [-0.15, 0.15], dK in [-0.25, 0.25]; seed 3)" in md  # what was drawn


@pytest.mark.slow  # the tiny study: 24 runs, its figures and recordings
def test_tables_match_the_run_summaries(tiny):
    d, out, res = tiny
    runs = {(r["quake"], r["plant"], r["controller"]): r for r in res["summary"]["runs"]}
    with open(out / "tables" / "elcentro_displacement.csv") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    col = header.index("lqr (cm)")
    for i in range(11):
        assert float(rows[1 + i][col]) == pytest.approx(100 * runs[("elcentro", "nominal", "lqr")]["peak_displacement_m"][i])
        assert float(rows[1 + i][col + 1]) == pytest.approx(runs[("elcentro", "nominal", "lqr")]["reduction"]["displacement"][i])
    with open(out / "tables" / "hachinohe_deviation.csv") as f:
        rows = list(csv.reader(f))
    lqr = next(r for r in rows if r[0] == "lqr")
    nom, soft = runs[("hachinohe", "nominal", "lqr")], runs[("hachinohe", "soft", "lqr")]
    assert float(lqr[1]) == pytest.approx(100 * (soft["peak_displacement_m"][-1] / nom["peak_displacement_m"][-1] - 1))
    with open(out / "tables" / "elcentro_criteria.csv") as f:
        rows = {r[0]: r for r in csv.reader(f)}
    assert float(rows["lqr"][1]) == pytest.approx(runs[("elcentro", "nominal", "lqr")]["criteria"]["J1"])
    mc = list(csv.reader(open(out / "tables" / "monte_carlo.csv")))
    assert len(mc) == 1 + 2 * 3


def test_criteria_by_hand():
    from summaries import run_of
    unc = run_of(peak_drift_m=[0.02, 0.03], peak_abs_acceleration_mps2=[2.0, 4.0], peak_base_shear_N=100.0,
                 rms_drift_m=[0.01, 0.012], rms_abs_acceleration_mps2=[1.0, 2.0], rms_base_shear_N=50.0,
                 peak_roof_velocity_mps=0.5, peak_displacement_m=[0.1, 0.2])
    run = run_of(peak_drift_m=[0.01, 0.015], peak_abs_acceleration_mps2=[3.0, 1.0], peak_base_shear_N=80.0,
                 rms_drift_m=[0.006, 0.004], rms_abs_acceleration_mps2=[0.5, 1.5], rms_base_shear_N=25.0,
                 peak_control_force_N=10.0, peak_tmd_stroke_m=0.3, peak_power_W=4.0, mean_power_W=1.0)
    J = vars(benchmark_criteria(run, unc, story_height_m=(4.0, 3.0), weight_N=1000.0))
    assert J["J1"] == pytest.approx((0.015 / 3) / (0.03 / 3))
    assert J["J2"] == pytest.approx(3.0 / 4.0)
    assert J["J3"] == pytest.approx(0.8)
    assert J["J4"] == pytest.approx((0.006 / 4) / (0.012 / 3))
    assert J["J5"] == pytest.approx(1.5 / 2.0)
    assert J["J6"] == pytest.approx(0.5)
    assert J["J11"] == pytest.approx(0.01)
    assert J["J12"] == pytest.approx(1.5)
    assert J["J13"] == pytest.approx(4.0 / (0.5 * 1000))
    assert J["J14"] == pytest.approx(1.0 / (0.5 * 1000))


def test_criteria_of_a_short_run_by_hand(spec, records):
    """J4 and J13 from the stored histories of a 3 s run, computed here independently."""
    from atmd_mujoco.case import run_case
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import Plant
    st = SimSettings(duration=3.0)
    u = run_case(spec, records["elcentro"], "uncontrolled", Plant(), st)
    c = run_case(spec, records["elcentro"], "lqr", Plant(), st)
    J = vars(benchmark_criteria(c.run, u.run, spec.story_height_m, spec.weight_N))
    drift = lambda x: np.diff(x[:, :11], axis=1, prepend=0.0)  # noqa: E731
    rms = lambda a: np.sqrt(np.mean(a**2, axis=0))  # noqa: E731
    assert J["J4"] == pytest.approx(np.max(rms(drift(c.hist.disp)) / 3.0) / np.max(rms(drift(u.hist.disp)) / 3.0))
    v_max = np.abs(u.hist.vel[:, 10]).max()
    assert J["J13"] == pytest.approx(np.abs(c.hist.force * c.hist.stroke_rate).max() / (v_max * spec.weight_N))


@pytest.mark.slow
def test_killed_study_resumes_without_recomputing(tmp_path):
    # 8 s of each record: runs long enough to be killed among, short enough for the suite
    (tmp_path / "tiny.yaml").write_text(STUDY.replace("monte_carlo: {n: 2, seed: 3}\n", "settings: {duration: 8.0}\n"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "tiny.yaml"), "--out", str(out),
           "--records-dir", str(packaged_records_dir()), "--workers", "1", "--no-rerun"]
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 240
    while time.time() < deadline and len(list((out / "runs").glob("*.json"))) < 3:
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    done = {f.name: f.stat().st_mtime_ns for f in (out / "runs").glob("*.json")}
    assert 3 <= len(done) < 12
    assert not list((out / "runs").glob("*.partial"))
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert f"({12 - len(done)} computed, {len(done)} reused)" in r.stdout
    for name, mtime in done.items():
        assert (out / "runs" / name).stat().st_mtime_ns == mtime


@pytest.mark.slow
def test_dask_local_cluster(tmp_path):
    (tmp_path / "d.yaml").write_text("records: [elcentro]\ncontrollers: [passive]\nplants: [nominal]\n")
    res = run_study(load_study(str(tmp_path / "d.yaml")), tmp_path / "out", str(packaged_records_dir()), workers=2,
                    scheduler="local", recordings=False)
    assert res["summary"]["computed"] == 2
    runs = {r["controller"]: r for r in res["summary"]["runs"]}
    assert runs["passive"]["crossval_max_rel_error"] < 1e-6


def test_bad_study_is_one_line(tmp_path):
    (tmp_path / "bad.yaml").write_text("records: [elcentro]\ncontrollers: [nosuch]\n")
    r = subprocess.run([sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "bad.yaml"), "--out",
                        str(tmp_path / "o")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "unknown controller 'nosuch'" in r.stderr


@pytest.mark.parametrize("text, message", [
    ("records: []\n", "records is an empty list"),
    ("records: [elcentro]\ncontrollers: []\n", "controllers is an empty list"),
    ("records: [elcentro]\nsettings: {physics_dt: -1}\n", "settings physics_dt -1.0: must be a positive time step"),
    ("records: [elcentro]\nsettings: {control_dt: .inf}\n", "settings control_dt inf: must be a positive"),
    ("records: [elcentro]\nmonte_carlo: {n: 100000000}\n", "monte_carlo n 100000000 is more than 10000"),
    ("records: [elcentro]\nduration: 5\n", "unknown key(s) ['duration']; a study's keys are name, description"),
    ("records: [elcentro]\nsettings: {physics_dt: 0.001, control_step: 0.005}\n",
     "unknown settings key 'control_step'; the settings are physics_dt, control_dt, integrator"),
    ("records: [elcentro]\nsettings: {durations: 5}\n", "unknown settings key 'durations'"),
    ("records: [elcentro]\nplants: [model1, {name: model1, dM: 0.1}]\n", "plants must have distinct names"),
    ("records: [elcentro]\nplants: [{name: s, story_dK: 0.1}]\n", "plant 's': story_dK must be a list"),
    ("records: [elcentro]\nplants: [{name: s, story_dK: [0.1, x]}]\n", "story_dK value 'x' must be a finite"),
    ("records: [elcentro]\nplants: [{name: s, dk: 0.1}]\n", "plant 's': unknown key(s) ['dk']"),
    ("records: [elcentro]\nplants: [{name: s, dM: x}]\n", "plant s: dM='x' must be a finite number above -1"),
    ("records: [elcentro]\nplants: [{name: s, dC: true}]\n", "plant s: dC=True must be a finite number above -1"),
    ("records: [elcentro]\nmonte_carlo: {n: 2, dk: [0, 0.1]}\n", "monte_carlo: unknown key(s) ['dk']"),
    ("records: [elcentro]\nmonte_carlo: {n: 2, story_dK: [0.1]}\n", "story_dK must be a range [low, high]"),
    ("records: [elcentro]\nmonte_carlo: {n: 2, story_dK: [-1.5, 0.1]}\n", "of finite numbers above -1"),
    ("records: [elcentro]\nmonte_carlo: {n: 2, dC: x}\n", "monte_carlo: dC must be a range [low, high]"),
    ("records: [elcentro]\nmonte_carlo: {seed: 2}\n", "monte_carlo needs n, a number of plants"),
    ("records: [elcentro]\nmonte_carlo: {n: 2, seed: -1}\n", "monte_carlo n and seed must not be negative"),
])
def test_bad_study_yaml_is_refused_at_load(tmp_path, text, message):
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(UserError) as e:
        load_study(str(tmp_path / "s.yaml"))
    assert message in str(e.value)


def test_names_given_twice_count_once(tmp_path):
    (tmp_path / "s.yaml").write_text("records: [elcentro, elcentro]\ncontrollers: [lqr, passive, lqr]\n")
    study = load_study(str(tmp_path / "s.yaml"))
    assert study.records == ["elcentro"] and study.controllers == ["uncontrolled", "lqr", "passive"]


def test_named_imperfection_scenarios(tmp_path):
    (tmp_path / "r.yaml").write_text(
        "records: [elcentro]\ncontrollers: [lqr]\nplants: [nominal]\nhistories: none\nsettings: {duration: 4.0}\n"
        "imperfections:\n"
        "  lag: {actuator: {lag_s: 0.01}}\n  stops: {end_stops: true}\n")
    res = run_study(load_study(str(tmp_path / "r.yaml")), tmp_path / "out", str(packaged_records_dir()), workers=2,
                    scheduler=None, recordings=False)
    variants = sorted(r["variant"] for r in res["summary"]["runs"] if r["controller"] == "lqr")
    assert variants == ["ideal", "lag", "stops"]
    for name in ("lag", "stops"):
        rows = list(csv.reader(open(tmp_path / "out" / "tables" / f"degradation_{name}.csv")))
        assert len(rows) == 2 and rows[1][1] == "lqr"
    lag = next(r for r in res["summary"]["runs"] if r["variant"] == "lag")
    assert lag["imperfections"]["actuator"]["lag_s"] == 0.01


def test_plant_wrong_story_by_story(tmp_path, capsys):
    """A plant given story by story runs like any other, cross-checked; one that does not fit the building is
    refused before any run."""
    story = "[-0.3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.2]"
    (tmp_path / "s.yaml").write_text(f"records: [elcentro]\ncontrollers: [passive]\nhistories: none\n"
                                     f"settings: {{duration: 4.0}}\n"
                                     f"plants: [{{name: soft-first-story, story_dK: {story}}}]\n")
    res = run_study(load_study(str(tmp_path / "s.yaml")), tmp_path / "out", str(packaged_records_dir()), workers=1,
                    scheduler=None, recordings=False)
    runs = {(r["plant"], r["controller"]): r for r in res["summary"]["runs"]}
    soft = runs[("soft-first-story", "passive")]
    assert soft["plant_params"]["story_dK"][0] == -0.3 and soft["crossval_max_rel_error"] < 1e-6
    assert soft["peak_displacement_m"][-1] != runs[("nominal", "passive")]["peak_displacement_m"][-1]
    (tmp_path / "bad.yaml").write_text("records: [elcentro]\ncontrollers: [passive]\n"
                                       "plants: [{name: short, story_dK: [0.1, 0.2]}]\n")
    from atmd_mujoco.study import main  # the command in this process (test_bad_study_is_one_line: in its own)
    capsys.readouterr()
    assert main([str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "story_dK has 2 values, the building pourzeynali_11story has 11 stories" in err
    assert not (tmp_path / "o" / "runs").exists() or not any((tmp_path / "o" / "runs").iterdir())


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "models" / "studies").glob("*.yaml")))
def test_every_shipped_study_loads_and_its_plants_fit_its_building(name):
    from atmd_mujoco.spec import load_spec
    from atmd_mujoco.incremental import load_ida
    ida = re.search(r"^ida:", (ROOT / "models" / "studies" / f"{name}.yaml").read_text(), re.M)
    study = load_ida(name)[0] if ida else load_study(name)  # refuses a plant that does not fit the building
    spec = load_spec(study.building)
    assert all(len(p.story_dK) in (0, spec.n_floors) for p in study.plants + study.mc_plants)
    assert study.records and study.controllers[0] == "uncontrolled"


def test_monte_carlo_story_factors_leave_the_other_draws_as_they_were():
    from atmd_mujoco.studies import monte_carlo_plants
    plain = monte_carlo_plants({"n": 4, "seed": 7}, "t", 11)
    story = monte_carlo_plants({"n": 4, "seed": 7, "dC": [-0.2, 0.2], "story_dK": [-0.1, 0.3]}, "t", 11)
    assert [(p.dM, p.dK) for p in story] == [(p.dM, p.dK) for p in plain]  # the same seed, the same buildings
    assert all(p.dC == 0.0 and p.story_dK == () for p in plain)
    factors = np.array([p.story_dK for p in story])
    assert factors.shape == (4, 11) and factors.min() >= -0.1 and factors.max() <= 0.3
    assert len({round(v, 12) for v in factors.ravel()}) == 44  # each story drawn on its own
    assert all(-0.2 <= p.dC <= 0.2 for p in story) and len({p.dC for p in story}) == 4
    again = monte_carlo_plants({"n": 4, "seed": 7, "dC": [-0.2, 0.2], "story_dK": [-0.1, 0.3]}, "t", 11)
    assert again == story  # seeded: reproducible



def test_a_study_plant_may_name_some_stories_only(tmp_path):
    (tmp_path / "s.yaml").write_text("records: [elcentro]\nplants: [{name: soft, story_dK: {1: -0.3}}]\n")
    soft = next(p for p in load_study(str(tmp_path / "s.yaml")).plants if p.name == "soft")
    assert soft.story_dK == (-0.3,) + (0.0,) * 10


def test_monte_carlo_story_plants_load_for_the_building(tmp_path):
    (tmp_path / "s.yaml").write_text("records: [elcentro]\nmonte_carlo: {n: 3, seed: 1, story_dK: [-0.2, 0.2]}\n")
    study = load_study(str(tmp_path / "s.yaml"))
    assert [len(p.story_dK) for p in study.mc_plants] == [11, 11, 11]
    assert "story_dK" in study.mc_plants[0].params()


def test_against_the_best_by_hand():
    from atmd_mujoco.report import against_the_best
    peaks = {("a", "x"): 1.0, ("a", "y"): 2.0, ("b", "x"): 3.0, ("b", "y"): 2.0, ("c", "x"): 1.0, ("c", "y"): 1.0}
    assert against_the_best(peaks, "x") == [2, 1.0, 1.5]  # best on a and c (a tie counts), 3/2 on b
    assert against_the_best(peaks, "y") == [2, 1.0, 2.0]  # best on b and c, 2/1 on a; median of 2, 2/3, 1
    assert against_the_best({("a", "x"): 1.0}, "x") == ["", "", ""]  # nobody to compare with
