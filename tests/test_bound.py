"""The clairvoyant bound: its LP optimum holds when replayed through MuJoCo, and no controller beats it.

Grid tolerance: the LP sees the roof only at its 20 ms grid points and holds the force over 20 ms, while a
controller acts every 1 ms and is measured every 1 ms. Halving the grid to 10 ms moves the optimum by under 0.1% on
all four records (measured: Kobe 0.07991 -> 0.07992 m, Northridge 0.08914 -> 0.08907 m, Hachinohe 0.00793 m both),
so a finer force barely helps; we allow 2%: a controller that beats the bound by more is a bug in one of them.
The replayed history peaks above the LP's grid optimum between grid points, by at most 1/cos(w_max Delta / 2) - 1.
"""
import math

import numpy as np
import pytest

from atmd_mujoco.bound import clairvoyant_bound, real_modal_basis
from atmd_mujoco.case import run_case
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant
from controllers.base import default_comparison

GRID_TOLERANCE = 0.02


def test_real_modal_basis_block_diagonalises(spec):
    from atmd_mujoco.statespace import state_space
    from atmd_mujoco.structure import structural_matrices
    A = state_space(structural_matrices(spec)).A
    T = real_modal_basis(A)
    D = np.linalg.solve(T, A @ T)
    mask = np.zeros_like(D, bool)
    for i in range(0, 24, 2):
        mask[i:i + 2, i:i + 2] = True
    assert np.abs(D[~mask]).max() < 1e-9 * np.abs(D).max()


def test_lp_optimum_verified_by_mujoco_replay(small_spec, records, tmp_path):
    rec = records["elcentro"].scaled(pga_g=0.2)
    st = SimSettings(duration=10.0)
    b = clairvoyant_bound(small_spec, Plant(), rec, st.physics_dt, st.n_steps(rec), cache_dir=tmp_path)
    assert not b.cached
    res = run_case(small_spec, rec, "bound", Plant(), st)
    assert res.summary["crossval_max_rel_error"] < 1e-6
    roof = res.hist.disp[:, small_spec.n_floors - 1]
    np.testing.assert_allclose(np.abs(roof[20::20]).max(), b.peak_roof_m, rtol=1e-6)  # on the grid: the optimum
    # between grid points a mode of frequency w sampled every Delta can exceed its sampled peak by 1/cos(w Delta/2)
    from atmd_mujoco.structure import modal_analysis, structural_matrices
    w_max = modal_analysis(structural_matrices(small_spec)).frequencies_rad_s.max()
    between = 1 / math.cos(w_max * b.grid_s / 2) - 1
    assert b.peak_roof_m <= np.abs(roof).max() <= (1 + between) * b.peak_roof_m
    assert np.abs(res.hist.force).max() <= small_spec.force_limit_N * (1 + 1e-12)
    unc = run_case(small_spec, rec, "passive", Plant(), st).summary
    assert b.peak_roof_m < unc["peak_displacement_m"][-1]
    again = clairvoyant_bound(small_spec, Plant(), rec, st.physics_dt, st.n_steps(rec), cache_dir=tmp_path)
    assert again.cached and again.peak_roof_m == b.peak_roof_m


def test_stroke_limited_bound(small_spec, records, tmp_path):
    rec = records["elcentro"].scaled(pga_g=0.2)
    st = SimSettings(duration=10.0)
    free = clairvoyant_bound(small_spec, Plant(), rec, 1e-3, st.n_steps(rec), cache_dir=tmp_path)
    tight = clairvoyant_bound(small_spec, Plant(), rec, 1e-3, st.n_steps(rec), stroke_limit=True, cache_dir=tmp_path)
    assert tight.peak_roof_m >= free.peak_roof_m - 1e-12


@pytest.mark.parametrize("quake", ["elcentro", "northridge", "kobe", "hachinohe"])
def test_no_controller_beats_the_bound(spec, settings, records, quake):
    bound = run_case(spec, records[quake], "bound", Plant(), settings).summary
    lp = bound["bound"]["lp_peak_roof_displacement_m"]
    for name in default_comparison():
        if name in ("bound", "uncontrolled"):
            continue
        s = run_case(spec, records[quake], name, Plant(), settings).summary
        assert s["peak_displacement_m"][-1] >= (1 - GRID_TOLERANCE) * lp, name
