"""The front door, end to end, as a user runs it: outputs, JSON on stdout, one-line errors."""
import json
import subprocess
import sys

import pytest

from atmd_mujoco.records import packaged_records_dir
from tests.conftest import ROOT


def run_cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "atmd_mujoco.run", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


@pytest.fixture
def run_main(capsys):
    """The command's main() in this process, its exit code and output as run_cli gives them (what
    `python -m atmd_mujoco.run` runs, without a new interpreter's 2.5 s; the tests that need the command itself
    call run_cli)."""
    from atmd_mujoco.run import main

    def call(*args):
        capsys.readouterr()
        try:
            code = main(list(args))
        except SystemExit as exc:  # argparse's usage errors
            code = exc.code
        out = capsys.readouterr()
        return subprocess.CompletedProcess(args, code, out.out, out.err)
    return call


@pytest.mark.slow  # the command in a process of its own
def test_run_writes_summary_histories_and_recording(tmp_path):
    out = tmp_path / "run"
    p = run_cli("--quake", "elcentro", "--duration", "3", "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)  # only JSON on stdout with --json
    assert (out / "summary.json").is_file() and (out / "histories.npz").is_file()
    assert (out / "recording.rrd").is_file()
    assert json.loads((out / "summary.json").read_text())["runs"] == summary["runs"]
    names = [r["controller"] for r in summary["runs"]]
    assert names[:2] == ["uncontrolled", "passive"]
    keys = {"quake", "controller", "plant", "plant_params", "record", "peak_displacement_m", "peak_drift_m",
            "peak_abs_acceleration_mps2", "peak_base_shear_N", "rms_roof_displacement_m", "peak_control_force_N",
            "peak_tmd_stroke_m", "stroke_exceeded", "crossval_max_abs_error_m", "crossval_max_rel_error"}
    for r in summary["runs"]:
        assert keys <= set(r)
        assert len(r["peak_displacement_m"]) == 11
        assert r["crossval_max_rel_error"] <= 1e-4
    unc = summary["runs"][0]
    assert unc["peak_tmd_stroke_m"] is None and unc["reduction"]["displacement_mean"] == 0.0
    assert "rerun " in p.stderr and "controller" in p.stderr


@pytest.mark.slow  # the command in a process of its own
def test_run_options(tmp_path):
    p = run_cli("--quake", "hachinohe", "--records-dir", str(packaged_records_dir()), "--duration", "2", "--plant", "model1",
                "--dC", "0.1", "--controller", "passive", "--pga", "0.3", "--out", str(tmp_path / "o"),
                "--no-rerun", "--json")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert [r["controller"] for r in s["runs"]] == ["uncontrolled", "passive"]
    r = s["runs"][1]
    assert r["plant_params"] == {"dM": 0.15, "dK": 0.25, "dC": 0.1}
    assert r["record"]["pga_g"] == pytest.approx(0.3)
    assert not (tmp_path / "o" / "recording.rrd").exists()


@pytest.mark.parametrize("args, message", [
    (["--quake", "nowhere"], "unknown record 'nowhere'"),
    (["--quake", "kobe", "--records-dir", "/nonexistent"], "kobe_1995_jma.txt not found"),
    (["--controller", "magic"], "unknown controller 'magic'"),
    (["--plant", "model7"], "unknown plant 'model7'"),
    (["--story-dK=-0.3,0.1"], "story_dK has 2 values, the building pourzeynali_11story has 11 stories"),
    (["--story-dK=-1" + ",0" * 10], "story_dK value -1.0 must be a finite number above -1"),
    (["--story-dK", "0.1,x"], "argument --story-dK: 'x' is not a number"),
    (["--seed", "-1"], "argument --seed: -1: a seed is 0 or more"),
    (["--story-dK", "12:0.1"], "--story-dK: story_dK story 12 must be a story number from 1 (the first story) to 11"),
    (["--story-dK", "1:0.1,1:0.2"], "'1:0.2': give each story once, as STORY:K"),
    (["--story-dK", "a:0.1"], "'a:0.1' is not STORY:K"),
    (["--story-dK", "1:-0.3,0.1"], "'0.1' is not STORY:K"),
    (["--story-dK", "1:-1.2"], "story_dK value -1.2 must be a finite number above -1"),
    (["--physics-dt", "nan"], "not a finite number"),
    (["--physics-dt", "0.0003"], "must divide"),
    (["--physics-dt", "0"], "--physics-dt 0.0: must be a positive time step"),
    (["--control-dt", "0"], "--control-dt 0.0: must be a positive time step"),
    (["--duration", "1e12"], "at most 600"),
    (["--workers", "0"], "give 1 or more processes"),
    (["--quake", "elcentro", "--time-scale", "0.001"], "finer than the physics step 0.001 s"),
    (["--controller", "mpc-preview:30"], "more than the 1000 the QP is built for"),
    (["--building", "BROKEN"], "not valid YAML"),
    (["--quake", "BADREC"], "line 2"),
    (["--quake", "elcentro", "--units", "furlongs"], "unknown units"),
    (["--quake", "elcentro", "--units", "g"], "--units applies to a record file"),
    (["--controller", "mpc-preview:soon"], "mpc-preview:soon"),
    (["--controller", "policy:nowhere/missing.py:f"], "no such file"),
    (["--controller", "policy:nomodule_xyz:f"], "cannot import nomodule_xyz"),
])
def test_bad_input_is_one_line_and_nonzero(tmp_path, run_main, args, message):
    """In this process (test_an_output_folder_that_cannot_be_made_is_one_line runs the command itself): an
    exception other than the command's own errors would fail the test here."""
    (tmp_path / "broken.yaml").write_text("floor_mass_kg: [1, 2\n")
    (tmp_path / "bad.txt").write_text("0.1\n0.x2\n")
    if "BADREC" in " ".join(args) or "nowhere" in args:
        args = args + ["--record-dt", "0.01", "--units", "g"]
    args = [a.replace("BROKEN", str(tmp_path / "broken.yaml")).replace("BADREC", str(tmp_path / "bad.txt"))
            for a in args]
    p = run_main(*args, "--out", str(tmp_path / "out"))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), p.stderr
    assert message in lines[0]
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "out" / "summary.json").exists()


def test_table_fits_120_columns_and_names_units(tmp_path, run_main):
    p = run_main("--quake", "elcentro", "--duration", "2", "--out", str(tmp_path / "o"), "--no-rerun")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert max(len(line) for line in lines) <= 120, max(lines, key=len)
    head = next(i for i, line in enumerate(lines) if line.startswith("controller"))
    assert lines[head + 1].split() == ["cm", "cm", "%", "mean", "%", "cm", "MN", "m/s2", "kN", "m", "s", "rel."]
    end = next(i for i in range(head, len(lines)) if lines[i].startswith("roof:"))
    rows = {line.split()[0] for line in lines[head + 3:end]}
    assert {"uncontrolled", "passive", "mpc", "lqr", "bound"} <= rows
    assert "-0.0" not in p.stdout and "{'dM'" not in p.stdout and "plant nominal" in p.stdout


def test_floors_table_on_request(tmp_path, run_main):
    p = run_main("--quake", "elcentro", "--duration", "2", "--out", str(tmp_path / "o"), "--no-rerun",
                 "--controller", "passive", "--floors")
    assert p.returncode == 0, p.stderr
    assert "Peak floor displacement" in p.stdout and max(len(x) for x in p.stdout.splitlines()) <= 120


@pytest.mark.parametrize("form", ["make"] + [pytest.param(f, marks=pytest.mark.slow)  # one form in the quick subset
                                             for f in ("make_plain", "policy", "make_context_flag")])
def test_policy_forms_from_a_file_anywhere(tmp_path, monkeypatch, run_main, form):
    """A policy file outside the checkout, run from another directory, in each form the README names."""
    f = tmp_path / "myctl.py"
    f.write_text("""
import numpy as np
def policy(obs):
    return np.array([20.0 * obs["roof_displacement"][0] + obs["roof_velocity"][0]])
def make(context):
    assert context.force_limit_N > 0
    return policy
def make_plain():
    return policy
def make_context_flag(ctx):
    return policy
make_context_flag.wants_context = True
""")
    monkeypatch.chdir(tmp_path)
    p = run_main("--quake", "elcentro", "--duration", "6", "--out", str(tmp_path / "o"), "--no-rerun", "--json",
                 "--controller", f"policy:{f}:{form}")
    assert p.returncode == 0, p.stderr
    runs = json.loads(p.stdout)["runs"]
    assert [r["controller"] for r in runs] == ["uncontrolled", f"policy:{f}:{form}"]  # passive ran, not reported
    assert runs[1]["peak_displacement_m"][-1] < 0.9 * runs[0]["peak_displacement_m"][-1]
    assert json.loads(p.stdout)["warnings"] == []


def test_wrong_sign_is_warned(tmp_path, run_main):
    p = run_main("--quake", "elcentro", "--duration", "6", "--out", str(tmp_path / "o"), "--no-rerun", "--json",
                 "--controller", f"policy:{ROOT / 'examples' / 'roof_pd.py'}:wrong_sign")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert len(s["warnings"]) == 1 and "worse than the passive TMD" in s["warnings"][0]
    assert "warning: policy:" in p.stderr and "check its sign" in p.stderr


@pytest.mark.slow  # the command in a process of its own
def test_named_records_found_from_any_directory(tmp_path, monkeypatch):
    """kobe from outside the checkout with no records folder configured: the package ships it."""
    env = {k: v for k, v in __import__("os").environ.items() if k != "ATMD_RECORDS_DIR"}
    p = subprocess.run([sys.executable, "-m", "atmd_mujoco.run", "--quake", "kobe", "--duration", "1",
                        "--controller", "passive", "--out", str(tmp_path / "o"), "--no-rerun"],
                       capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert p.returncode == 0, p.stderr


@pytest.mark.slow  # the command twice, with its worker processes
def test_a_controller_that_raises_is_one_line_from_a_worker_process(tmp_path):
    """The comparison runs in worker processes: a user's controller that raises still ends the command with one
    line and exit code 3, as in a serial run."""
    f = tmp_path / "bad.py"
    f.write_text("def boom(obs):\n    raise RuntimeError('my bug')\n")
    for workers in ("2", "1"):
        p = run_cli("--quake", "elcentro", "--duration", "1", "--controller", f"policy:{f}:boom", "--controller", "lqr",
                    "--out", str(tmp_path / f"o{workers}"), "--no-rerun", "--workers", workers)
        assert p.returncode == 3, p.stderr
        lines = p.stderr.strip().splitlines()
        assert lines[-1].startswith("error: controller 'policy:") and "RuntimeError: my bug" in lines[-1]
        assert "Traceback" not in p.stderr


@pytest.mark.slow  # the command in a process of its own, with its workers
def test_a_worker_process_killed_is_one_line(tmp_path):
    """A worker that dies (the system kills it, most often for its memory; here it ends itself) ends the command
    with one line and exit code 5, not the process pool's traceback."""
    f = tmp_path / "dies.py"
    f.write_text("import os\n\ndef die(obs):\n    os._exit(9)\n")
    p = run_cli("--quake", "elcentro", "--duration", "1", "--controller", f"policy:{f}:die", "--controller", "lqr",
                "--out", str(tmp_path / "o"), "--no-rerun", "--workers", "2")
    assert p.returncode == 5, p.stderr
    assert p.stderr.strip().splitlines()[-1].startswith("error: a run ran out of memory or its worker process was")
    assert "Traceback" not in p.stderr


def test_an_output_folder_that_cannot_be_made_is_one_line(tmp_path, run_main):
    (tmp_path / "a_file").write_text("")
    p = run_main("--quake", "elcentro", "--duration", "1", "--controller", "lqr", "--no-rerun",
                 "--out", str(tmp_path / "a_file" / "out"))
    assert p.returncode == 2, p.stderr
    line, = p.stderr.strip().splitlines()
    assert line.startswith("error: ") and "a_file" in line and "check the path" in line


@pytest.mark.parametrize("module, args, message", [
    ("tune", ["flc", "--budget-scale", "nan"], "'nan' is not a finite number"),
    ("tune", ["fopid", "--budget-scale", "0"], "--budget-scale: 0.0: must be above 0"),
    ("train", ["--iterations", "0"], "--iterations: 0: give 1 or more"),
    ("train", ["--episode-s", "-1"], "--episode-s: -1.0: must be above 0"),
    ("train", ["--elite", "5", "--population", "3"], "--elite 5 is more than --population 3"),
    ("train", ["--episode-s", "0.001"], "shorter than one control period"),
    ("tune_mpc", ["--generations", "0"], "--generations: 0: give 1 or more"),
    ("bench", ["--repeat", "0"], "--repeat: 0: give 1 or more"),
    ("bench", ["--sweep", "--skip-sweep"], "--sweep and --skip-sweep ask for different sections only"),
])
def test_other_front_doors_refuse_bad_counts_in_one_line(capsys, module, args, message):
    import importlib
    main = importlib.import_module(f"atmd_mujoco.{module}").main
    with pytest.raises(SystemExit) as e:
        main(args)
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.count("\n") == 1 and err.startswith("error: ") and message in err, err


def test_a_cross_check_beyond_its_tolerance_is_a_warning():
    from atmd_mujoco.run import crosscheck_warnings
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import load_spec
    spec = load_spec()
    from summaries import run_of
    runs = [run_of(controller="lqr", crossval_max_rel_error=3e-2, crossval_max_abs_error_m=1.0),
            run_of(controller="osac", crossval_max_rel_error=1e-9, crossval_max_abs_error_m=1.0),
            run_of(controller="hits", crossval_max_rel_error=1e-2, crossval_max_abs_error_m=1.0, stroke_impacts=3,
                   peak_bumper_force_N=1e5),
            run_of(controller="nan", crossval_max_rel_error=float("nan"), crossval_max_abs_error_m=1.0),
            run_of(controller="still", crossval_max_rel_error=1e-4, crossval_max_abs_error_m=5e-14)]
    (w,) = crosscheck_warnings(runs, spec, SimSettings())
    assert "for lqr (3.0e-02), nan (nan): at the default stepping this means the run is wrong" in w
    (w,) = crosscheck_warnings(runs[:1], spec, SimSettings(integrator="implicitfast"))
    assert "expected of implicitfast at 1 ms" in w
    assert crosscheck_warnings(runs[1:3] + runs[4:], spec, SimSettings()) == []


def test_table_keeps_overlong_values_apart():
    from atmd_mujoco.run import comparison_table
    from summaries import run_of
    r = run_of(controller="uncontrolled", peak_displacement_m=[1.6844], reduction={"displacement": [0.0],
               "displacement_mean": 0.0}, peak_drift_m=[0.6202], peak_base_shear_N=342.15e6,
               peak_abs_acceleration_mps2=[437.1], peak_control_force_N=0.0, peak_tmd_stroke_m=None,
               stroke_exceeded=False, crossval_max_rel_error=1e-8)
    row = comparison_table([r]).splitlines()[3]
    assert row.split() == ["uncontrolled", "168.44", "0.0", "0.0", "62.02", "342.15", "437.1", "0", "-", "0.00",
                           "1.0e-08"]


def test_a_controller_named_twice_runs_once(tmp_path, run_main):
    p = run_main("--quake", "elcentro", "--duration", "0.5", "--controller", "lqr", "--controller", "lqr",
                 "--out", str(tmp_path / "o"), "--no-rerun", "--json")
    assert p.returncode == 0, p.stderr
    assert [r["controller"] for r in json.loads(p.stdout)["runs"]] == ["uncontrolled", "lqr"]


def test_an_earlier_recording_does_not_pass_for_this_run(tmp_path, run_main):
    out = tmp_path / "o"
    out.mkdir()
    (out / "recording.rrd").write_bytes(b"an earlier run's")
    p = run_main("--quake", "elcentro", "--duration", "0.5", "--controller", "passive", "--out", str(out), "--no-rerun")
    assert p.returncode == 0, p.stderr
    assert not (out / "recording.rrd").exists() and "removed" in p.stdout


def test_the_sign_checks_second_runs_in_worker_processes_give_the_same_roofs():
    """negated_roofs with two workers (run's default on two cores, where the default comparison has controllers
    worse than passive) gives the numbers of the same runs one after another."""
    from atmd_mujoco.checks import negated_roofs
    from atmd_mujoco.device import Device
    from atmd_mujoco.records import load_record
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import load_spec, make_plant
    spec = load_spec()
    settings = SimSettings.for_building(spec, duration=0.5)
    jobs = [(spec, load_record("elcentro"), c, make_plant("nominal"), settings, 0, None, Device(), None, None)
            for c in ("lqr", "velocity-feedback")]
    one = negated_roofs(jobs, 1)
    assert negated_roofs(jobs, 2) == one and all(0 < r < 1 for r in one)


@pytest.mark.parametrize("flags, device, lag, end_stops", [
    ([], "as built", None, False),
    (["--stroke-guard", "off"], "custom device", None, False),
    (["--end-stops", "off"], "custom device", None, False),
    (["--actuator", "ideal"], "custom device", None, False),
    (["--actuator", "0.03"], "as built", 0.03, False),  # the lag goes through the imperfections, as it always did
    (["--ideal-device"], "ideal device", None, False),
    (["--ideal-device", "--end-stops", "on"], "ideal device", None, True),
    (["--ideal-device", "--actuator", "0.01"], "ideal device", 0.01, False),
])
def test_one_switch_per_device_part(flags, device, lag, end_stops):
    """--stroke-guard, --end-stops, --actuator: one switch each; --ideal-device all three, labelled."""
    from atmd_mujoco.cli import device_from_args, imperfections_from_args
    from atmd_mujoco.run import parser
    args = parser().parse_args(flags)
    imp = imperfections_from_args(args)
    assert device_from_args(args).label == device
    assert (imp.actuator.lag_s if imp.actuator else None) == lag and imp.end_stops == end_stops
    parts = device_from_args(args)
    assert parts.stroke_guard == ("--stroke-guard" not in flags and "--ideal-device" not in flags)
    assert parts.end_stops == (flags[:2] != ["--end-stops", "off"] and "--ideal-device" not in flags)


@pytest.mark.parametrize("flags, said", [(["--ideal-device", "--stroke-guard", "on"], "--stroke-guard on"),
                                         (["--ideal-device", "--actuator", "built"], "--actuator built"),
                                         (["--actuator", "slow"], "give built, ideal or a lag"),
                                         (["--end-stops"], "expected one argument"),
                                         (["--no-end-stops"], "unrecognized arguments: --no-end-stops")])
def test_a_device_switch_given_wrong_is_one_line_and_exit_2(flags, said, capsys):
    from atmd_mujoco.run import main
    try:
        code = main(["--quake", "elcentro", "--duration", "0.5", "--no-rerun", *flags])
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and said in err and err.count("\n") == 1, err
