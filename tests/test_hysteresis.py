"""Yielding stories: the Bouc-Wen law alone against its closed form, and the rig (MuJoCo's RK4 on the activations,
the compiled callback) against the elastic building and the independent reference integration."""
import dataclasses

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.hysteresis import bouc_wen_rate, native_library, story_restoring_force
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import BuildingSpec, HysteresisSpec, Plant, load_spec

K, ALPHA, X_Y = 4.0e8, 0.1, 0.02


def imposed_cycle(amplitude: float, cycles: int = 2, steps_per_cycle: int = 40000):
    """z and the force under a slow imposed drift x = amplitude sin(t) (RK4 on z with x, v known exactly)."""
    h = 2 * np.pi / steps_per_cycle
    t = np.arange(cycles * steps_per_cycle + 1) * h
    x, v = amplitude * np.sin(t), amplitude * np.cos(t)
    z = np.zeros_like(t)
    rate = lambda zz, tt: bouc_wen_rate(zz, amplitude * np.cos(tt), X_Y, 0.5, 0.5, 2.0)  # noqa: E731
    for k in range(len(t) - 1):
        k1 = rate(z[k], t[k])
        k2 = rate(z[k] + 0.5 * h * k1, t[k] + 0.5 * h)
        k3 = rate(z[k] + 0.5 * h * k2, t[k] + 0.5 * h)
        k4 = rate(z[k] + h * k3, t[k] + h)
        z[k + 1] = z[k] + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x, v, z, story_restoring_force(x, z, K, ALPHA, X_Y)


def test_story_law_against_its_closed_form():
    x, v, z, F = imposed_cycle(4 * X_Y)
    # virgin loading with beta = gamma = 1/2, n = 2: dz/dx = (1 - z^2) / x_y, so z = tanh(x / x_y)
    first = slice(0, 10000)  # x from 0 to the amplitude
    np.testing.assert_allclose(z[first], np.tanh(x[first] / X_Y), atol=1e-9)
    assert F[1] / x[1] == pytest.approx(K, rel=1e-6)  # the initial stiffness
    # yielded: |z| saturates at (A / (beta + gamma))^(1/n) = 1, the yield force is the closed form's
    assert np.max(np.abs(z)) == pytest.approx(1.0, abs=1e-3) and np.max(np.abs(z)) <= 1.0 + 1e-12
    cycle2 = np.arange(len(x)) >= 40000
    loading = cycle2 & (v > 0) & (x > 3 * X_Y)  # the second cycle's yielded loading branch (z = tanh(6) there)
    np.testing.assert_allclose(F[loading], ALPHA * K * x[loading] + (1 - ALPHA) * K * X_Y, rtol=1e-3)
    slope = np.polyfit(x[loading], F[loading], 1)[0]
    assert slope == pytest.approx(ALPHA * K, rel=0.02)  # the post-yield slope
    # the loop closes and dissipates: the work of one steady cycle is positive
    second = slice(40000, None)
    assert np.trapezoid(F[second], x[second]) > 0.5 * (1 - ALPHA) * K * X_Y * 4 * X_Y


def test_yielding_section_is_checked():
    base = {"floor_mass_kg": [1e5, 1e5], "story_stiffness_N_per_m": [1e8, 1e8]}
    for bad, message in (({"n": 1}, "n must be"), ({"post_yield_ratio": 1.2}, "below 1"),
                         ({"yield_drift_m": [0.01]}, "2 values"), ({"beta": 0.1, "gamma": 0.5}, "beta >= gamma"),
                         ({"rule": "magic"}, "rule must be")):
        raw = {**base, "yielding": {"yield_drift_m": [0.01, 0.01], **bad}}
        with pytest.raises(UserError, match=message):
            BuildingSpec.from_dict(raw)


def test_shipped_inelastic_variant():
    spec = load_spec("pourzeynali_11story_inelastic")
    assert spec.extends == "pourzeynali_11story" and spec.hysteresis.base_shear_coefficient == 0.55
    elastic = load_spec()
    assert spec.floor_mass_kg == elastic.floor_mass_kg and spec.dampers == elastic.dampers
    x_y = np.array(spec.hysteresis.yield_drift_m)
    assert np.all(np.diff(x_y) < 0) and 0.02 < x_y[0] < 0.03  # strongest at the base
    # a perturbed plant keeps the yield drifts (so its yield force scales with dK)
    assert spec.perturbed(Plant("soft", 0.0, -0.2, 0.0)).hysteresis == spec.hysteresis


@pytest.mark.skipif(native_library() is None, reason="no C compiler for the compiled callback")
def test_huge_yield_drift_reproduces_the_elastic_building(spec, records):
    rec = records["kobe"]
    st = SimSettings(duration=10.0)  # past Kobe's peak ground acceleration (8.5 s)
    big = dataclasses.replace(spec, hysteresis=HysteresisSpec(tuple([1e3] * spec.n_floors)))  # x_y >= 1e5 x drift
    for c in ("uncontrolled", "lqr"):
        el = run_case(spec, rec, c, Plant(), st)
        ie = run_case(big, rec, c, Plant(), st)
        peak = np.max(np.abs(el.hist.disp[:, 10]))
        assert np.max(np.abs(ie.hist.disp - el.hist.disp)) <= 1e-5 * peak
        assert ie.summary["crossval_max_rel_error"] <= 1e-5
        assert ie.summary["stories_yielded"] == 0 and max(ie.summary["peak_ductility"]) < 1e-4


@pytest.mark.slow
@pytest.mark.skipif(native_library() is None, reason="no C compiler for the compiled callback")
def test_yielding_runs_cross_check_and_report_damage(records):
    spec = load_spec("pourzeynali_11story_inelastic")
    st = SimSettings(duration=20.0)
    for quake, yields in (("elcentro", False), ("kobe", True)):
        s = run_case(spec, records[quake], "uncontrolled", Plant(), st).summary
        assert s["crossval_max_rel_error"] <= 1e-5
        assert (max(s["peak_ductility"]) > 1) == yields and (s["stories_yielded"] > 0) == yields
        assert len(s["residual_drift_m"]) == len(s["hysteretic_energy_J"]) == spec.n_floors
        assert min(s["hysteretic_energy_J"]) >= 0.0
    # the default duration of a yielding building: the record and 20 s of free vibration
    s = run_case(spec, records["hachinohe"], "passive", Plant(), SimSettings()).summary
    assert s["settings"]["duration_s"] == pytest.approx(records["hachinohe"].npts * records["hachinohe"].dt + 20.0)
    # the bound's LP is the elastic building's over the whole record: on a yielding one, a reference, not a bound
    # (a record of El Centro's first 4 s is enough to say so)
    b = run_case(spec, records["elcentro"].first(4.0), "bound", Plant(), st).summary
    assert b["bound"]["label"] == "elastic reference, not a bound"


@pytest.mark.skipif(native_library() is None, reason="no C compiler for the compiled callback")
@pytest.mark.slow
def test_a_study_on_the_yielding_building_reports_damage(tmp_path, records_dir):
    import json
    import subprocess
    import sys
    # 15 s of El Centro: its strong motion, where the peaks are (lqr's ductility 1.329 as over the default 51.2 s)
    (tmp_path / "ie.yaml").write_text("name: ie\nbuilding: pourzeynali_11story_inelastic\nrecords: [elcentro]\n"
                                      "controllers: [passive, lqr]\nplants: [nominal]\nhistories: none\n"
                                      "settings: {duration: 15.0}\n")
    res = subprocess.run([sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "ie.yaml"), "--out",
                          str(tmp_path / "out"), "--records-dir", str(records_dir)], capture_output=True, text=True,
                         timeout=600, env={"PATH": "/usr/bin:/bin", "ATMD_CACHE_DIR": str(tmp_path / "cache")})
    assert res.returncode == 0, res.stderr
    tables = (tmp_path / "out" / "tables.md").read_text()
    assert "Yielding building, nominal plant" in tables and "keep the yielding building elastic" in tables
    runs = {r["controller"]: r for r in json.loads((tmp_path / "out" / "summary.json").read_text())["runs"]}
    assert runs["uncontrolled"]["stories_yielded"] == 0 and runs["lqr"]["stories_yielded"] >= 1  # the top story
    damage = tables.split("Yielding building, nominal plant")[1].split("###")[0]
    row = next(line for line in damage.splitlines() if line.startswith("| lqr |"))
    assert row.split("|")[3].strip() == "1.33"  # its ductility demand, as run_case measured it (El Centro, nominal)
