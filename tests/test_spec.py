import math
import re

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.spec import NAMED_PLANTS, Plant, load_spec, make_plant
from atmd_mujoco.structure import modal_analysis, plant_properties, structural_matrices


def test_bare_building_frequencies(spec):
    w = modal_analysis(structural_matrices(spec, with_tmd=False)).frequencies_rad_s
    assert w[0] == pytest.approx(6.573, rel=1e-3)
    assert w[1] == pytest.approx(19.355, rel=1e-3)


def test_rayleigh_gives_five_percent_in_modes_1_and_2(spec):
    zeta = modal_analysis(structural_matrices(spec, with_tmd=False)).damping_ratios
    np.testing.assert_allclose(zeta[:2], 0.05, rtol=1e-12)
    assert zeta[2] > 0.05  # stiffness-proportional damping grows with frequency


def test_tmd_and_force_limit(spec):
    assert spec.building_mass_kg == pytest.approx(2205e3)
    assert spec.tmd.mass_kg == pytest.approx(0.03 * 2205e3)
    w1 = modal_analysis(structural_matrices(spec, with_tmd=False)).frequencies_rad_s[0]
    assert spec.tmd.stiffness_N_per_m == pytest.approx(spec.tmd.mass_kg * w1**2, rel=1e-12)
    assert spec.tmd.damping_Ns_per_m == pytest.approx(2 * 0.07 * spec.tmd.mass_kg * w1, rel=1e-12)
    assert spec.force_limit_N == pytest.approx(1.114e6, rel=1e-3)
    assert spec.stroke_limit_m == 1.5


def test_matrices_with_tmd(spec):
    mats = structural_matrices(spec)
    assert mats.n_dof == 12
    np.testing.assert_array_equal(mats.D, [0] * 10 + [-1, 1])
    assert mats.K[11, 11] == spec.tmd.stiffness_N_per_m
    assert mats.K[10, 11] == -spec.tmd.stiffness_N_per_m
    # the mass-proportional part acts towards the ground: C 1 = a0 m (plus the TMD dashpot's zero net pull)
    np.testing.assert_allclose(mats.C[:11, :].sum(axis=1), spec.rayleigh_a0 * np.array(spec.floor_mass_kg) +
                               spec.rayleigh_a1 * np.array([spec.story_stiffness_N_per_m[0]] + [0] * 10), rtol=1e-12)


def test_plant_scales_building_not_tmd(spec):
    nom = structural_matrices(spec)
    p = structural_matrices(spec, make_plant("model1"))
    assert p.M[0, 0] == pytest.approx(1.15 * nom.M[0, 0])
    assert p.K[0, 0] == pytest.approx(1.25 * nom.K[0, 0])
    assert p.M[11, 11] == nom.M[11, 11]
    assert p.K[11, 11] - 1.25 * (nom.K[11, 11] - spec.tmd.stiffness_N_per_m) == pytest.approx(spec.tmd.stiffness_N_per_m)


def test_story_factors_change_each_story_and_not_the_damping(spec):
    story = (-0.3,) + (0.0,) * 9 + (0.2,)  # a soft first story and a stiffer top one
    p = Plant("stories", dK=0.1, story_dK=story)
    k = np.array(spec.story_stiffness_N_per_m)
    np.testing.assert_allclose(plant_properties(spec, p).story_stiffness_N_per_m, 1.1 * (1 + np.array(story)) * k,
                               rtol=1e-15)
    nom, mats = structural_matrices(spec), structural_matrices(spec, p)
    assert mats.K[0, 0] == pytest.approx(1.1 * (0.7 * k[0] + k[1]), rel=1e-14)
    assert mats.K[10, 10] - spec.tmd.stiffness_N_per_m == pytest.approx(1.1 * 1.2 * k[10], rel=1e-14)
    np.testing.assert_array_equal(mats.C, nom.C)  # the damping is the nominal building's (dC = 0)
    assert p.params()["story_dK"] == list(story) and "story_dK" not in NAMED_PLANTS["model1"].params()
    # no story factors: the plant's matrices to the bit (every shipped number depends on it)
    np.testing.assert_array_equal(structural_matrices(spec, Plant("m1", 0.15, 0.25, story_dK=(0.0,) * 11)).K,
                                  structural_matrices(spec, NAMED_PLANTS["model1"]).K)
    with pytest.raises(UserError, match="story_dK has 3 values, the building pourzeynali_11story has 11 stories"):
        spec.perturbed(Plant("short", story_dK=(0.1, 0.1, 0.1)))
    with pytest.raises(UserError, match="story_dK value -1.0 must be a finite number above -1"):
        Plant("broken", story_dK=(-1.0,) + (0.0,) * 10)
    with pytest.raises(UserError, match="story_dK value nan"):
        Plant("nan", story_dK=(math.nan,) * 11)


def test_named_plants():
    assert NAMED_PLANTS["model3"].params() == {"dM": -0.15, "dK": 0.25, "dC": 0.0}
    assert NAMED_PLANTS["stiffness-20"].dK == -0.20
    assert make_plant(None, dK=0.1).dK == 0.1
    with pytest.raises(UserError, match="unknown plant"):
        make_plant("model9")
    with pytest.raises(UserError, match="above -1"):
        make_plant(None, dM=-1.5)


@pytest.mark.parametrize("text, message", [
    ("floor_mass_kg: [1, 2\n", "not valid YAML at line"),
    ("- 1\n- 2\n", "expected a mapping"),
    ("floor_mass_kg: [1, 2]\nstory_stiffness_N_per_m: [1]\n", "one stiffness per story"),
    ("floor_mass_kg: [1, -2]\nstory_stiffness_N_per_m: [1, 1]\n", r"floor_mass_kg\[1\] must be a finite number > 0"),
    ("floor_mass_kg: [1, .nan]\nstory_stiffness_N_per_m: [1, 1]\n", "finite"),
    ("floor_mass_kg: [1, abc]\nstory_stiffness_N_per_m: [1, 1]\n", "must be a number"),
    ("floor_mass_kg: [1, 1]\nstory_stiffness_N_per_m: [1, 1]\ndamping: {ratio: 2}\n", "below 1"),
    ("floor_mass_kg: [1, 1]\nstory_stiffness_N_per_m: [1, 1]\nstorey: 3\n", "unknown key"),
    ("floor_mass_kg: [1]\nstory_stiffness_N_per_m: [1]\n", "damping.modes"),
])
def test_bad_specs_are_refused(tmp_path, text, message):
    path = tmp_path / "b.yaml"
    path.write_text(text)
    with pytest.raises(UserError, match=message):
        load_spec(path)


def test_missing_spec(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        load_spec(tmp_path / "nothing.yaml")


def test_other_building(tmp_path):
    path = tmp_path / "three.yaml"
    path.write_text("name: three\nfloor_mass_kg: [1.0e+5, 1.0e+5, 8.0e+4]\nstory_stiffness_N_per_m: [2.0e+8, 2.0e+8, 1.5e+8]\n"
                    "story_height_m: [4, 3, 3]\n")
    s = load_spec(path)
    assert s.n_floors == 3 and s.height_m == 10
    assert math.isclose(s.tmd.mass_kg, 0.03 * 2.8e5)


def test_story_factors_for_some_stories_only():
    from atmd_mujoco.spec import story_factors
    assert story_factors({1: -0.3, 11: 0.2}, 11, "t") == (-0.3,) + (0.0,) * 9 + (0.2,)
    assert story_factors([0.1, 0.2], 11, "t") == (0.1, 0.2)  # a list as given: its count is the plant's to check
    for bad, message in (({0: 0.1}, "story 0 must be a story number from 1"), ({"1": 0.1}, "story '1' must be"),
                         (0.3, "story_dK must be a list (one factor per story) or a mapping")):
        with pytest.raises(UserError, match=re.escape(message)):
            story_factors(bad, 11, "t")
