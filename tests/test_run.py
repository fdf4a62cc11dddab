"""The front door, end to end, as a user runs it: outputs, JSON on stdout, one-line errors."""
import json
import subprocess
import sys

import pytest

from tests.conftest import ROOT, SHARED_RECORDS


def run_cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "atmd_mujoco.run", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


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
    assert "rerun " in p.stderr and "floor" in p.stderr


def test_run_options(tmp_path):
    p = run_cli("--quake", "hachinohe", "--records-dir", str(SHARED_RECORDS), "--duration", "2", "--plant", "model1",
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
    (["--physics-dt", "nan"], "not a finite number"),
    (["--physics-dt", "0.0003"], "must divide"),
    (["--building", "BROKEN"], "not valid YAML"),
    (["--quake", "BADREC"], "line 2"),
])
def test_bad_input_is_one_line_and_nonzero(tmp_path, args, message):
    (tmp_path / "broken.yaml").write_text("floor_mass_kg: [1, 2\n")
    (tmp_path / "bad.txt").write_text("0.1\n0.x2\n")
    args = [a.replace("BROKEN", str(tmp_path / "broken.yaml")).replace("BADREC", str(tmp_path / "bad.txt"))
            for a in args]
    p = run_cli(*args, "--out", str(tmp_path / "out"), "--record-dt", "0.01", "--units", "g")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), p.stderr
    assert message in lines[0]
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "out" / "summary.json").exists()
