"""Inputs accepted before without a word, now refused or said in one line (docs/interrupts.md)."""
from pathlib import Path

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco import run as run_cmd
from atmd_mujoco import study as study_cmd
from atmd_mujoco.inputs import COST_S_PER_SIMULATED_S, usable_cores
from atmd_mujoco.records import MIN_DURATION_S, MIN_POINTS
from atmd_mujoco.spec import MAX_MASS_RATIO, BuildingSpec, load_spec
from atmd_mujoco.studies import load_study, plan, study_estimate


def record_file(folder: Path, n: int, dt: float = 0.01, name: str = "rec") -> Path:
    t = np.arange(n) * dt
    path = folder / f"{name}.txt"
    # a CSV whose header names the time column: the reader says nothing but the error under test
    np.savetxt(path, np.column_stack([t, 0.2 * np.sin(2 * np.pi * t)]), header="time (s),acceleration (g)",
               comments="", delimiter=",")
    return path


def one_line_error(capsys, code: int, expected: int = 2) -> str:
    err = capsys.readouterr().err
    assert code == expected, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    return lines[0]


def passive_run(*extra):
    return run_cmd.main(["--controller", "passive", "--no-rerun", "--workers", "1", *extra])


@pytest.mark.parametrize("n, dt, why", [(5, 0.01, "5 samples"), (60, 0.01, "60 samples at dt 0.01 s (0.59 s)")])
def test_a_record_shorter_than_the_minimum_is_refused(tmp_path, capsys, n, dt, why):
    rec = record_file(tmp_path, n, dt)
    line = one_line_error(capsys, passive_run("--quake", str(rec), "--out", str(tmp_path / "o")))
    assert why in line and f"at least {MIN_POINTS} samples and {MIN_DURATION_S:g} s" in line
    assert not (tmp_path / "o").exists()


def test_a_duration_that_cuts_the_record_is_said_and_workers_are_capped(tmp_path, capsys):
    rec = record_file(tmp_path, 301)  # 3 s
    cores = usable_cores()
    code = run_cmd.main(["--quake", str(rec), "--duration", "1", "--controller", "passive", "--no-rerun",
                         "--workers", str(cores + 1000), "--out", str(tmp_path / "o")])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    header = next(ln for ln in cap.out.splitlines() if ln.startswith("plant "))  # the plant and stepping line
    assert header.endswith("; --duration 1 s cuts the record at 1 of its 3.0 s"), header
    assert f"note: --workers {cores + 1000} is more than the {cores} cores this process may use; running {cores} " \
           f"workers" in cap.err
    code = run_cmd.main(["--quake", str(rec), "--duration", "5", "--controller", "passive", "--no-rerun",
                         "--workers", "1", "--out", str(tmp_path / "o2")])
    cap = capsys.readouterr()
    assert code == 0 and "cuts the record" not in cap.out and "note: --workers" not in cap.err


def test_an_existing_run_folder_is_refused_unless_overwrite(tmp_path, capsys):
    rec = record_file(tmp_path, 201)
    out = tmp_path / "o"
    assert passive_run("--quake", str(rec), "--out", str(out)) == 0
    first = (out / "summary.json").read_bytes()
    capsys.readouterr()
    line = one_line_error(capsys, passive_run("--quake", str(rec), "--out", str(out)))
    assert "holds an earlier run (summary.json)" in line and "--overwrite" in line
    assert (out / "summary.json").read_bytes() == first  # untouched
    assert passive_run("--quake", str(rec), "--out", str(out), "--overwrite") == 0
    assert (out / "summary.json").is_file()


def test_a_failing_controller_leaves_no_folder(tmp_path, capsys):
    rec = record_file(tmp_path, 201)
    bad = tmp_path / "bad.py"
    bad.write_text("def boom(obs):\n    raise RuntimeError('my bug')\n")
    out = tmp_path / "deep" / "o"
    code = run_cmd.main(["--quake", str(rec), "--controller", f"policy:{bad}:boom", "--no-rerun", "--workers", "1",
                         "--out", str(out)])
    line = one_line_error(capsys, code, expected=3)
    assert "my bug" in line
    assert not out.exists()


MASSIVE = {"floor_mass_kg": [1e5, 1e5], "story_stiffness_N_per_m": [1e8, 1e8]}


@pytest.mark.parametrize("tmd, message", [
    ({"mass_ratio": 3.0}, "mass_ratio 3.0, outside (0, 0.2] of the building's mass"),
    ({"mass_ratio": 0.25}, "mass_ratio 0.25, outside (0, 0.2]"),
])
def test_a_tmd_mass_ratio_outside_the_physical_range_is_refused(tmd, message):
    with pytest.raises(UserError, match=message.replace("(", r"\(").replace(")", r"\)").replace("]", r"\]")
                       .replace("[", r"\[")) as exc:
        BuildingSpec.from_dict({**MASSIVE, "tmd": tmd})
    assert "0.5-10 %" in str(exc.value)
    BuildingSpec.from_dict({**MASSIVE, "tmd": {"mass_ratio": MAX_MASS_RATIO}})  # the limit itself is allowed


def test_a_damper_mass_that_makes_an_impossible_ratio_is_refused():
    with pytest.raises(UserError, match=r"mass_kg 60000.0 is a mass ratio of 0.3"):
        BuildingSpec.from_dict({**MASSIVE, "dampers": [{"name": "tmd", "active": True, "mass_kg": 6e4}]})
    assert load_spec("spencer_amd_3story").dampers[0].mass_ratio < MAX_MASS_RATIO  # the shipped AMD, 2.3 %


def test_a_mass_ratio_from_the_command_line_is_one_line(tmp_path, capsys):
    b = tmp_path / "heavy.yaml"
    b.write_text("floor_mass_kg: [1.0e+5, 1.0e+5]\nstory_stiffness_N_per_m: [1.0e+8, 1.0e+8]\ntmd: {mass_ratio: 3.0}\n")
    line = one_line_error(capsys, passive_run("--quake", "elcentro", "--building", str(b),
                                              "--out", str(tmp_path / "o")))
    assert "mass_ratio 3.0" in line


def test_study_without_a_name_lists_the_studies(capsys):
    assert study_cmd.main([]) == 0
    out = capsys.readouterr().out
    rows = {ln.split()[0]: ln.split() for ln in out.splitlines()[1:] if ln and not ln.startswith(" ")}
    quick = load_study("quick")
    assert rows["quick"][1] == str(len(plan(quick, None, keyed=False)))  # its run count
    assert rows["paper"][1] == str(len(plan(load_study("paper"), None, keyed=False)))
    assert len([r for r in rows.values() if r[1].isdigit()]) >= 10
    assert "Expected times" in out and "Run one with:  python -m atmd_mujoco.study NAME" in out


def test_a_studys_expected_time_is_its_runs_costs(tmp_path):
    rec = record_file(tmp_path, 301, name="r3")  # 3 s
    (tmp_path / "s.yaml").write_text(f"records: [{rec}]\ncontrollers: [passive, lqr]\nplants: [nominal, model1]\n")
    n, seconds, assumed = study_estimate(load_study(str(tmp_path / "s.yaml")), None)
    assert n == 6 and not assumed  # 2 plants x (uncontrolled, passive, lqr)
    c = COST_S_PER_SIMULATED_S
    assert seconds == pytest.approx(2 * 3.0 * (c["uncontrolled"] + c["passive"] + c["lqr"]))


def test_a_study_out_into_a_run_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    line = one_line_error(capsys, study_cmd.main(["quick", "--out", str(out)]))
    assert "not a study folder to resume" in line and "--overwrite" in line
