"""The dm_control environment: dm_env conformance, and the same roof displacement as the testbed's own runs."""
import unittest

import numpy as np
import pytest
from dm_env import test_utils

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.env import load
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant
from controllers.base import ControlContext
from controllers.policy import MLPPolicy, lqg_policy


class TestConformance(test_utils.EnvironmentTestMixin, unittest.TestCase):
    """dm_env's own checks: reset, step, specs, discounts, random valid actions."""

    def make_object_under_test(self):
        return load("elcentro", seed=0)


def rollout(env, policy):
    ts = env.reset()
    roof = [ts.observation["roof_displacement"][0]]
    while not ts.last():
        ts = env.step(policy(ts.observation))
        roof.append(ts.observation["roof_displacement"][0])
    return np.array(roof), ts


@pytest.mark.slow  # a whole record through dm_env's step
def test_zero_action_equals_the_passive_run(spec, records):
    roof, ts = rollout(load("elcentro", seed=0), lambda obs: np.zeros(1))
    assert ts.discount == 1.0
    hist = run_case(spec, records["elcentro"], "passive", Plant(), SimSettings()).hist
    np.testing.assert_allclose(roof, hist.disp[:, 10], atol=1e-12)


@pytest.mark.slow  # a whole record through dm_env's step
def test_lqg_as_a_policy_equals_the_testbed_lqg(spec, records):
    policy = lqg_policy(ControlContext(1e-3, spec.force_limit_N, spec, actuator_lag_s=spec.actuator_lag_s))
    roof, _ = rollout(load("elcentro", seed=0), policy)
    hist = run_case(spec, records["elcentro"], "lqg", Plant(), SimSettings()).hist
    np.testing.assert_allclose(roof, hist.disp[:, 10], atol=1e-9 * np.abs(hist.disp[:, 10]).max())


def test_policy_controller_from_a_file_and_a_function(tmp_path, spec, records):
    pol = MLPPolicy([(np.array([[1.0, 0.0, 0.0, 0.0]]), np.zeros(1))], np.array([0.1, 1, 1, 1]))
    pol.save(tmp_path / "p.npz")
    st = SimSettings(duration=5.0)
    s = run_case(spec, records["elcentro"], f"policy:{tmp_path / 'p.npz'}", Plant(), st).summary
    assert s["crossval_max_rel_error"] < 1e-6 and s["peak_control_force_N"] > 0
    s2 = run_case(spec, records["elcentro"], "policy:controllers.policy:lqg_policy", Plant(), st).summary
    s3 = run_case(spec, records["elcentro"], "lqg", Plant(), st).summary
    assert s2["peak_displacement_m"] == pytest.approx(s3["peak_displacement_m"], rel=1e-9)


def test_early_termination_past_the_physical_bound(spec):
    env = load("kobe", seed=0, scale_range=(20.0, 20.0), records_dir=None)
    ts = env.reset()
    while not ts.last():
        ts = env.step(np.zeros(1))
    assert ts.discount == 0.0
    assert np.abs(env.physics.floor_displacements()).max() > 0.05 * spec.height_m


def test_random_records_and_plants_are_seeded():
    def draws(seed):
        env = load(["elcentro", "hachinohe"], plant={"dM": (-0.1, 0.1), "dK": (-0.2, 0.2)}, seed=seed,
                   scale_range=(0.5, 1.5))
        out = []
        for _ in range(3):
            env.reset()
            out.append((env.task.record.name, env.task.record.scale, env.task.plant.dM, env.task.plant.dK))
        return out
    assert draws(3) == draws(3)
    assert draws(3) != draws(4)
    assert len({d[0] for d in draws(3) + draws(5)}) == 2


def test_random_plants_may_differ_in_damping_and_story_by_story(spec):
    from atmd_mujoco.structure import plant_properties
    env = load("elcentro", plant={"dM": (-0.1, 0.1), "dK": (-0.2, 0.2), "dC": (-0.3, 0.3), "story_dK": (-0.2, 0.1)},
               seed=3)
    plain = load("elcentro", plant={"dM": (-0.1, 0.1), "dK": (-0.2, 0.2)}, seed=3)
    env.reset(), plain.reset()
    p = env.task.plant
    assert (p.dM, p.dK) == (plain.task.plant.dM, plain.task.plant.dK)  # drawn first, as without the new keys
    assert -0.3 <= p.dC <= 0.3 and len(p.story_dK) == 11 and -0.2 <= min(p.story_dK) < max(p.story_dK) <= 0.1
    m = env.physics.model
    k = [m.tendon_stiffness[m.name2id(f"story_{i + 1}", "tendon")] for i in range(11)]
    np.testing.assert_allclose(k, plant_properties(spec, p).story_stiffness_N_per_m, rtol=1e-12)  # the model rebuilt


@pytest.mark.parametrize("plant, message", [
    ({"dm": (0.0, 0.1)}, "env.load: plant: unknown key(s) ['dm']"),
    ({"story_dK": (-1.5, 0.1)}, "env.load: plant: story_dK must be a range [low, high] of finite numbers above -1"),
    ({"dC": 0.1}, "dC must be a range [low, high]"),
])
def test_a_bad_plant_distribution_is_refused_at_load(plant, message):
    with pytest.raises(UserError) as e:
        load("elcentro", plant=plant)
    assert message in str(e.value)


def test_observation_and_action_specs():
    env = load("elcentro")
    assert set(env.observation_spec()) == {"roof_displacement", "roof_velocity", "stroke", "stroke_rate"}
    a = env.action_spec()
    assert a.shape == (1,) and a.minimum == -1.0 and a.maximum == 1.0


@pytest.mark.parametrize("action", [np.array([np.nan]), np.array([0.5, 0.5]), np.array([])])
def test_a_bad_action_is_refused_in_one_line(action):
    env = load("elcentro")
    env.reset()
    with pytest.raises(UserError, match="one finite number, the normalised force"):
        env.step(action)
    env.step(np.array([3.0]))  # out of range is clipped, as the spec says; the episode goes on
