"""The shipped buildings other than the 11-story: the laboratory AMD model and the 20-story tower with two dampers.
Each is checked from its description: MuJoCo's own linearisation against the analytic matrices, its frequencies,
the cross-check of runs, the bound, the environment, and the passive TMD's tuning rule."""
import dataclasses

import mujoco
import numpy as np
import pytest

from atmd_mujoco import env
from atmd_mujoco.case import run_case
from atmd_mujoco.mjcf import mjcf_xml
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant, load_spec
from atmd_mujoco.statespace import state_space
from atmd_mujoco.structure import structural_matrices

BUILDINGS = ("spencer_amd_3story", "tower_20story_2dampers")


def mujoco_transition(spec, h: float, with_dampers: bool = True) -> np.ndarray:
    """MuJoCo's discrete transition (mjd_transitionFD, which has no RK4: the semi-implicit Euler step, its
    implicit joint damping off) restricted to the building's DOFs: z_k+1 = A z_k on z = [x; x'] relative to the
    table (the table's DOF and the drive's activation left out)."""
    m = mujoco.MjModel.from_xml_string(mjcf_xml(spec, None, with_dampers, h, "Euler"))
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    nx = 2 * m.nv + m.na
    A = np.zeros((nx, nx))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, A, None, None, None)
    names = spec.outputs(with_dampers).dof_names
    q = [m.jnt_qposadr[m.joint(n).id] for n in names]
    v = [m.nv + m.jnt_dofadr[m.joint(n).id] for n in names]  # qvel block follows the nv positions' tangent
    idx = q + v
    return A[np.ix_(idx, idx)]


def euler_transition(A: np.ndarray, h: float) -> np.ndarray:
    """The semi-implicit Euler map of x'' = A21 x + A22 x':  v1 = v + h (A21 x + A22 v),  x1 = x + h v1."""
    n = len(A) // 2
    A21, A22, I = A[n:, :n], A[n:, n:], np.eye(n)
    return np.block([[I + h * h * A21, h * I + h * h * A22], [h * A21, I + h * A22]])


@pytest.mark.parametrize("name", BUILDINGS)
def test_mujoco_linearisation_is_the_descriptions_model(name):
    spec = load_spec(name)
    h = spec.physics_dt_s
    ss = state_space(structural_matrices(spec))
    A_mj = mujoco_transition(spec, h)
    A_an = euler_transition(ss.A, h)
    assert np.max(np.abs(A_mj - A_an)) <= 1e-6 * np.max(np.abs(A_an))
    # and its undamped frequencies are the description's (the dampers' modes included): from MuJoCo's K and M,
    # recovered from its transition (the x1-block's h^2 A21 = -h^2 M^-1 K)
    A21 = (A_mj[:len(A_mj) // 2, :len(A_mj) // 2] - np.eye(len(A_mj) // 2)) / h**2
    w_mj = np.sort(np.sqrt(np.maximum(np.linalg.eigvals(-A21).real, 0.0)))
    w_an = np.sort(np.sqrt(np.maximum(np.linalg.eigvals(-ss.A[len(A_mj) // 2:, :len(A_mj) // 2]).real, 0.0)))
    keep = w_an > 1.0  # an active mass driver's rigid-body mode (w = 0) is not a frequency
    np.testing.assert_allclose(w_mj[keep], w_an[keep], rtol=1e-6)
    # the bare building's (no damper), from MuJoCo's model of it, are the description's frequencies_rad_s
    A_bare = mujoco_transition(spec, h, with_dampers=False)
    n = len(A_bare) // 2
    w_bare = np.sort(np.sqrt(np.linalg.eigvals(-(A_bare[:n, :n] - np.eye(n)) / h**2).real))
    assert n == spec.n_floors
    np.testing.assert_allclose(w_bare, spec.frequencies_rad_s, rtol=1e-6)


def test_laboratory_model_has_the_benchmarks_frequencies():
    spec = load_spec("spencer_amd_3story")
    np.testing.assert_allclose(spec.frequencies_rad_s / (2 * np.pi), [5.81, 17.68, 28.53], rtol=1e-3)
    amd = spec.active
    assert amd.stiffness_N_per_m == 0.0 and amd.floor == 3 and amd.mass_kg == 5.2
    assert spec.record_time_scale == 0.2 and spec.force_limit_N == 306.0 and spec.stroke_limit_m == 0.03


def frf_peak(spec, out_row: np.ndarray, w: np.ndarray) -> float:
    """max over w of |y / a_g| of the passive building (the actuator idle)."""
    ss = state_space(structural_matrices(spec))
    I = np.eye(len(ss.A))
    return max(abs(out_row @ np.linalg.solve(1j * wk * I - ss.A, ss.H)) for wk in w)


def test_second_mode_tmd_lowers_its_modes_peak():
    spec = load_spec("tower_20story_2dampers")
    tmd2 = next(d for d in spec.dampers if not d.active)
    assert tmd2.rule == "den_hartog" and tmd2.mode == 2 and tmd2.floor == 17
    w2 = spec.frequencies_rad_s[1]
    w = np.linspace(0.7 * w2, 1.3 * w2, 400)
    without = dataclasses.replace(spec, dampers=(spec.active,))
    for floor in (17, 20):
        row_with = spec.outputs().row(f"disp_{floor}")
        row_without = without.outputs().row(f"disp_{floor}")
        assert frf_peak(spec, row_with, w) < 0.6 * frf_peak(without, row_without, w)


@pytest.mark.parametrize("name", BUILDINGS)
@pytest.mark.slow
def test_runs_cross_check_and_respect_the_bound(name, records, tmp_path, monkeypatch):
    monkeypatch.setenv("ATMD_CACHE_DIR", str(tmp_path))
    spec = load_spec(name)
    rec = records["elcentro"].time_scaled(spec.record_time_scale)
    # the strong motion, where every run's peak roof is (on the tower, 8 s: each peak as over 12 s)
    st = SimSettings(spec.physics_dt_s, spec.control_dt_s, duration=(4.0 if spec.record_time_scale < 1 else 8.0))
    out = {}
    for c in ("uncontrolled", "passive", "lqr", "lqg", "osmc", "mpc", "bound"):
        s = run_case(spec, rec, c, Plant(), st).summary
        out[c] = s
        if not s.get("stroke_impacts"):
            assert s["crossval_max_rel_error"] <= 1e-6, (c, s["crossval_max_rel_error"])
    assert set(out["passive"]["peak_damper_strokes_m"]) == {d.name for d in spec.dampers}
    assert out["passive"]["peak_tmd_stroke_m"] == out["passive"]["peak_damper_strokes_m"][spec.active.name]
    bound = out["bound"]["bound"]["certified_peak_roof_displacement_m"]
    for c in ("lqr", "lqg", "osmc", "mpc"):
        assert out[c]["peak_displacement_m"][-1] >= bound
    # the full-state design improves on the passive damper (on the tower the stroke binds: lqg, whose estimate lags,
    # ends worse than the bare building on El Centro, a measured fact reported in the README)
    assert out["lqr"]["peak_displacement_m"][-1] < out["passive"]["peak_displacement_m"][-1]


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["lqr", "osmc"])
def test_the_guard_keeps_the_towers_damper_off_its_end_stops(records, controller):
    """Kobe's first 14 s on the tower, the device as built: the two controllers that hit the stop hardest with the
    11-story's 5 cm guard margin (7.7 and 7.9 MN on the bumper at 12.2 s) stay clear with the tower's 10 cm."""
    spec = load_spec("tower_20story_2dampers")
    s = run_case(spec, records["kobe"], controller, Plant(), SimSettings(duration=14.0)).summary
    assert s["stroke_impacts"] == 0 and s["peak_tmd_stroke_m"] < spec.stroke_limit_m
    assert s["crossval_max_rel_error"] <= 1e-6


@pytest.mark.parametrize("name", BUILDINGS)
def test_environment_on_the_building(name):
    spec = load_spec(name)
    e = env.load(quake="elcentro", building=name, seed=1)
    ts = e.reset()
    for _ in range(200):
        ts = e.step(np.array([0.3]))
    assert np.isfinite(ts.reward) and abs(ts.observation["stroke"][0]) < spec.stroke_limit_m
    assert e.physics.spec.name == spec.name


@pytest.mark.slow
def test_a_study_on_the_laboratory_model(tmp_path, records_dir):
    """The study runs on another building, its records time-scaled, the bound included."""
    import json
    import subprocess
    import sys
    # 4 s: the runs of test_runs_cross_check_and_respect_the_bound, where lqr is below passive too
    (tmp_path / "lab.yaml").write_text("name: lab\nbuilding: spencer_amd_3story\nrecords: [elcentro]\n"
                                       "controllers: [passive, lqr, bound]\nplants: [nominal]\nhistories: none\n"
                                       "settings: {duration: 4.0}\n")
    res = subprocess.run([sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "lab.yaml"), "--out",
                          str(tmp_path / "out"), "--records-dir", str(records_dir)],
                         capture_output=True, text=True, timeout=600,
                         env={"PATH": "/usr/bin:/bin", "ATMD_CACHE_DIR": str(tmp_path / "cache")})
    assert res.returncode == 0, res.stderr
    runs = {r["controller"]: r for r in json.loads((tmp_path / "out" / "summary.json").read_text())["runs"]}
    assert set(runs) == {"uncontrolled", "passive", "lqr", "bound"}
    assert runs["lqr"]["record"]["time_scale"] == 0.2 and runs["lqr"]["settings"]["physics_dt"] == 2e-4
    assert runs["lqr"]["peak_displacement_m"][-1] < runs["passive"]["peak_displacement_m"][-1]


def test_a_tuned_controller_needs_its_buildings_parameter_file(tmp_path, records, monkeypatch):
    """flc's parameters are in the 11-story building's units: refused on the laboratory model until a parameter
    file for that building is given ($ATMD_PARAMS_DIR/<building>/flc.yaml), then run with it."""
    import yaml
    from atmd_mujoco import UserError
    from controllers.base import default_comparison, lookup
    from controllers.params import params_path
    spec = load_spec("spencer_amd_3story")
    monkeypatch.setenv("ATMD_PARAMS_DIR", str(tmp_path))
    assert "flc" not in default_comparison(spec) and "flc" in default_comparison(load_spec())
    with pytest.raises(UserError, match="no parameters for the building spencer_amd_3story"):
        lookup("flc").require(spec)
    raw = yaml.safe_load(params_path("flc").read_text())
    raw["parameters"]["S_d"] *= 0.04  # the 11-story's scales, shrunk to a roof of about a centimetre
    raw["parameters"]["S_v"] *= 0.2
    (tmp_path / spec.name).mkdir()
    (tmp_path / spec.name / "flc.yaml").write_text(yaml.safe_dump(raw))
    assert "flc" in default_comparison(spec)
    rec = records["elcentro"].time_scaled(spec.record_time_scale)
    st = SimSettings(spec.physics_dt_s, spec.control_dt_s, duration=4.0)
    s = run_case(spec, rec, "flc", Plant(), st).summary
    assert 0 < s["peak_control_force_N"] <= spec.force_limit_N and s["crossval_max_rel_error"] < 1e-6
