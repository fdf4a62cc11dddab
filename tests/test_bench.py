"""The benchmark's own arithmetic, and OpenSees' model of the building against the analytic one (when installed)."""
import json

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.bench import _wall_at_error, engine_limit, peak_rel_error, sampled_at, sweep_steps
from atmd_mujoco.sim import SimSettings, building_model, simulate
from atmd_mujoco.spec import Plant


def test_wall_at_error_interpolates_log_log():
    pts = [(1e-3, 1.0), (1e-5, 4.0)]
    assert _wall_at_error(pts, 1e-4) == pytest.approx(2.0)
    assert _wall_at_error(pts, 1e-2) == 1.0  # all more accurate: the cheapest that meets it
    assert _wall_at_error(pts, 1e-6) is None


def test_engine_limit_is_the_same_run(spec, records):
    """The rollout the benchmark times produces the testbed's passive run, step for step."""
    st = SimSettings(duration=3.0)
    bm = building_model(spec, Plant(), True, st)
    run, n = engine_limit(bm, records["elcentro"], st)
    hist = simulate(bm, records["elcentro"], st)
    sens = run()
    assert n == len(hist.t) - 1
    roof = sens[:, bm.disp_idx[10]]
    assert np.abs(hist.disp[:n, 10]).max() > 1e-3  # the record moved the roof: the comparison is not of zeros
    np.testing.assert_array_equal(roof, hist.disp[:n, 10])
    assert peak_rel_error(roof, hist.disp[:n, 10]) == 0.0


def test_sweep_steps_bracket_the_record_step():
    """Kobe's 5 ms: the sweep reaches 10 and 20 ms (coarser than the record) as well as 0.1 ms."""
    steps = sweep_steps(0.005)
    assert steps[0] == pytest.approx(1e-4) and steps[-1] == pytest.approx(0.02)
    assert any(h == pytest.approx(0.01) for h in steps)
    assert [round(h * 1e3, 6) for h in sweep_steps(0.005, quick=True)] == [1.0, 2.5, 5.0, 10.0]


def test_sampled_at_a_coarser_step_reads_the_records_interpolation(records):
    rec = records["kobe"]
    coarse = sampled_at(rec, 0.01)
    assert coarse.dt == 0.01 and coarse.npts == 3000  # 6000 samples of 5 ms span 29.995 s: 3000 of 10 ms
    np.testing.assert_array_equal(coarse.accel, rec.accel[::2][:3000])  # 10 ms lands on every second sample
    half = sampled_at(rec, 0.0125)
    t = np.arange(half.npts) * 0.0125
    np.testing.assert_allclose(half.accel, np.interp(t, np.arange(rec.npts) * rec.dt, rec.accel), rtol=0, atol=1e-12)
    assert sampled_at(rec, 0.0025) is rec  # finer than the record: the record itself
    coarse.ground_acceleration(0.01, 100)  # runs at its own step (the full record is refused at 10 ms)
    with pytest.raises(UserError, match="finer than the physics step"):
        rec.ground_acceleration(0.01, 100)


@pytest.mark.slow
def test_quick_benchmark_runs_every_section(tmp_path, capsys):
    """`python -m atmd_mujoco.bench --quick`: every controller, the OpenSees sweep with steps coarser than Kobe's
    5 ms, the yielding building; it ends with exit 0 and writes bench.json (the bound sweep left out: CI runs it
    whole, `bench --sweep`, and test_bound.py pins it)."""
    pytest.importorskip("openseespy.opensees", reason="OpenSeesPy is a benchmark extra")
    from atmd_mujoco.bench import main
    assert main(["--quick", "--skip-sweep", "--out", str(tmp_path)]) == 0
    res = json.loads((tmp_path / "bench.json").read_text())
    o = res["opensees"]
    assert "error" not in o and "error" not in res["inelastic"].get("opensees", {})
    coarse = [r for r in o["sweep"]["testbed"] if r["h"] > 0.005 + 1e-12]
    assert coarse and coarse[0]["peak_roof_rel_error"] < 1e-4  # RK4 at 10 ms, on the resampled record
    assert all(r["peak_roof_rel_error"] < 1e-3 for r in o["sweep"]["opensees"])
    assert o["testbed_over_opensees_at_matched_accuracy"] > 0
    assert all("error" not in r and r["peak_roof_rel_error"] < 1e-6 for r in res["cases"].values())
    assert "wrote" in capsys.readouterr().out


def test_opensees_model_matches_the_analytic_model(spec, records):
    pytest.importorskip("openseespy.opensees", reason="OpenSeesPy is a benchmark extra")
    from atmd_mujoco.bench import opensees_run
    from atmd_mujoco.statespace import simulate as exact, state_space
    from atmd_mujoco.structure import structural_matrices
    rec = records["elcentro"]
    h, n = 5e-4, 8000
    roof, _ = opensees_run(spec, rec, h, n)
    ref = exact(state_space(structural_matrices(spec)), h, rec.ground_acceleration(h, n)).x[:, 10]
    assert np.abs(roof - ref).max() < 1e-4 * np.abs(ref).max() * 10
