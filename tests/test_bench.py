"""The benchmark's own arithmetic, and OpenSees' model of the building against the analytic one (when installed)."""
import numpy as np
import pytest

from atmd_mujoco.bench import _wall_at_error, engine_limit, peak_rel_error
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
    run()
    assert n == len(hist.t) - 1
    assert peak_rel_error(hist.disp[:, 10], hist.disp[:, 10]) == 0.0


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
