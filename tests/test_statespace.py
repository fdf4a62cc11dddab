import numpy as np

import scipy.linalg

from atmd_mujoco.statespace import discretise, simulate, state_space
from atmd_mujoco.structure import structural_matrices


def test_matrices_shape(spec):
    ss = state_space(structural_matrices(spec))
    n = 12
    assert ss.A.shape == (2 * n, 2 * n)
    np.testing.assert_array_equal(ss.A[:n, n:], np.eye(n))
    np.testing.assert_array_equal(ss.H, np.r_[np.zeros(n), -np.ones(n)])
    Minv = np.diag(1 / np.diag(structural_matrices(spec).M))
    np.testing.assert_allclose(ss.B[n:], Minv @ np.r_[np.zeros(10), -1, 1])


def test_simulate_equals_direct_recursion(spec):
    """The modal lfilter recursion equals z_{k+1} = Phi z_k + forcing, step by step."""
    ss = state_space(structural_matrices(spec))
    h = 1e-3
    rng = np.random.default_rng(1)
    ag = rng.normal(size=301)
    u = rng.normal(size=300) * 1e5
    d = discretise(ss, h)
    z = np.zeros(24)
    zs = [z]
    for k in range(300):
        z = d.Phi @ z + d.Gu * u[k] + d.Ga * ag[k] + d.Gr * (ag[k + 1] - ag[k]) / h
        zs.append(z)
    lin = simulate(ss, h, ag, u)
    np.testing.assert_allclose(lin.x, np.array(zs)[:, :12], atol=1e-12 * np.abs(zs).max())


def test_sdof_step_of_ground_acceleration_is_exact():
    """A damped oscillator under a ground-acceleration ramp, against the closed form."""
    from atmd_mujoco.statespace import StateSpace
    w, zeta = 5.0, 0.05
    A = np.array([[0, 1], [-w**2, -2 * zeta * w]])
    ss = StateSpace(A, np.zeros(2), np.array([0.0, -1.0]), 1)
    h, N = 0.01, 500
    t = np.arange(N + 1) * h
    ag = 0.3 * t  # ramp: particular solution x_p = -0.3 (t - 2 zeta / w) / w^2
    lin = simulate(ss, h, ag)
    xp = -0.3 * (t - 2 * zeta / w) / w**2
    wd = w * np.sqrt(1 - zeta**2)
    c1 = -xp[0]
    c2 = (-(-0.3 / w**2) + zeta * w * c1) / wd
    x = xp + np.exp(-zeta * w * t) * (c1 * np.cos(wd * t) + c2 * np.sin(wd * t))
    np.testing.assert_allclose(lin.x[:, 0], x, atol=1e-14)


def test_discretisation_is_matrix_exponential(spec):
    ss = state_space(structural_matrices(spec, with_tmd=False))
    d = discretise(ss, 0.002)
    np.testing.assert_allclose(d.Phi, scipy.linalg.expm(ss.A * 0.002), atol=1e-13)
