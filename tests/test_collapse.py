"""P-Delta and collapse: gravity's geometric stiffness in MuJoCo and in the analytic cross-check alike, a run that
collapses stops there marked as such with its history kept, and the stories sized for the damper's reaction."""
import dataclasses

import numpy as np
import pytest

from atmd_mujoco.case import run_case
from atmd_mujoco.records import load_record
from atmd_mujoco.sim import SimSettings, building_model, simulate
from atmd_mujoco.spec import load_spec, make_plant
from atmd_mujoco.structure import geometric_stiffness, story_stiffness_matrix, structural_matrices
from atmd_mujoco.records import packaged_records_dir

SHARED_RECORDS = packaged_records_dir()  # the package's records

NOMINAL = make_plant("nominal")


@pytest.fixture(scope="module")
def ida_building():
    return load_spec("pourzeynali_11story_ida")


def test_geometric_stiffness_is_the_gravity_load_above_each_story_over_its_height(ida_building):
    s = ida_building
    kg = geometric_stiffness(s)
    m = np.array(s.floor_mass_kg, dtype=float)
    m[-1] += sum(d.mass_kg for d in s.dampers)  # the TMD on the roof
    assert kg[0] == pytest.approx(s.gravity_mps2 * m.sum() / s.story_height_m[0], rel=1e-12)
    assert kg[-1] == pytest.approx(s.gravity_mps2 * m[-1] / s.story_height_m[-1], rel=1e-12)
    bare = dataclasses.replace(s, p_delta=False)
    assert not geometric_stiffness(bare).any()
    K, K0 = structural_matrices(s, NOMINAL, False).K, structural_matrices(bare, NOMINAL, False).K
    np.testing.assert_allclose(K0 - K, story_stiffness_matrix(kg), rtol=0, atol=1e-6)
    # the stories' post-yield tangent alpha k - P / h is negative in the lower stories: a collapse is possible
    k = np.array(s.story_stiffness_N_per_m)
    assert (s.hysteresis.post_yield_ratio * k - kg)[0] < 0 < (s.hysteresis.post_yield_ratio * k - kg)[-1]


@pytest.mark.parametrize("building", ["pourzeynali_11story", "pourzeynali_11story_ida"])
def test_mujoco_with_p_delta_against_the_analytic_model(building):
    """1e-6 of the peak roof before any yielding (El Centro at 5 %), the elastic and the yielding building; the
    geometric stiffness moves the response by far more than that, so both sides must carry it."""
    spec = dataclasses.replace(load_spec(building), p_delta=True)
    rec = load_record("elcentro", SHARED_RECORDS).scaled(0.05)
    st = SimSettings(duration=4.0)
    with_pd = run_case(spec, rec, "passive", NOMINAL, st).summary
    assert with_pd["crossval_max_rel_error"] < 1e-6
    if spec.hysteresis is not None:
        assert with_pd["stories_yielded"] == 0
    without = run_case(dataclasses.replace(spec, p_delta=False), rec, "passive", NOMINAL, st).summary
    roof = with_pd["peak_displacement_m"][-1], without["peak_displacement_m"][-1]
    assert abs(roof[0] / roof[1] - 1) > 1e-4


def test_a_strong_record_collapses_the_bare_building_and_the_run_stops_there(ida_building):
    rec = load_record("northridge", SHARED_RECORDS).scaled(3.0)
    st = SimSettings(duration=15.0)
    res = run_case(ida_building, rec, "uncontrolled", NOMINAL, st)
    s = res.summary
    assert s["partial_reason"].startswith("collapse: story ")
    assert s["stopped_at_s"] < 15.0
    assert max(s["peak_drift_ratio"]) == pytest.approx(0.10, rel=0.02)  # stopped at the limit, not far past it
    assert s["crossval_max_rel_error"] < 1e-4  # the history up to the collapse is kept, and checked
    assert len(res.hist.t) == int(round(s["stopped_at_s"] / st.physics_dt))
    weak = run_case(ida_building, load_record("northridge", SHARED_RECORDS).scaled(0.3), "uncontrolled",
                    NOMINAL, st).summary
    assert "partial_reason" not in weak and max(weak["peak_drift_ratio"]) < 0.10


def test_the_chunked_rollout_of_a_building_that_can_collapse_changes_no_number(ida_building):
    rec = load_record("elcentro", SHARED_RECORDS)
    st = SimSettings(duration=2.5)
    h = [simulate(building_model(b, NOMINAL, False, st), rec, st) for b in
         (ida_building, dataclasses.replace(ida_building, collapse_drift_ratio=None))]
    assert np.array_equal(h[0].disp, h[1].disp) and np.array_equal(h[0].hysteretic_force, h[1].hysteretic_force)


def test_stories_sized_for_the_damper_reaction(ida_building):
    s = ida_building
    plain = load_spec("pourzeynali_11story_inelastic")
    k = np.array(s.story_stiffness_N_per_m)
    # V_y = k x_y; the pourzeynali_11story_ida's post-yield ratio does not enter the rule
    extra = k * (np.array(s.hysteresis.yield_drift_m) - np.array(plain.hysteresis.yield_drift_m))
    np.testing.assert_allclose(extra, s.force_limit_N, rtol=1e-9)
