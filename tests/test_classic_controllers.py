"""LQR, LQG, OSMC, FOPID and FLC pinned down on small known cases."""
import math

import numpy as np
import pytest
import scipy.special

from atmd_mujoco.case import run_case
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant, load_spec
from atmd_mujoco.statespace import state_space
from atmd_mujoco.structure import structural_matrices
from controllers.base import ControlContext
from controllers.flc import FLC, infer, input_memberships, output_centroids
from controllers.fopid import GrunwaldLetnikov, gl_weights
from controllers.lqg import LQG
from controllers.lqr import LQR, lqr_gain, nominal_design
from controllers.osmc import OSMC, sliding_surface


def test_lqr_gain_scalar_riccati():
    a, b, q, r = 1.1, 0.5, 2.0, 3.0
    # P = q + a^2 P - a^2 b^2 P^2 / (r + b^2 P)  <=>  b^2 P^2 + (r (1 - a^2) - q b^2) P - q r = 0
    B = r * (1 - a**2) - q * b**2
    P = (-B + math.sqrt(B**2 + 4 * b**2 * q * r)) / (2 * b**2)
    K, Pn = lqr_gain(np.array([[a]]), np.array([b]), np.array([[q]]), r)
    assert Pn[0, 0] == pytest.approx(P, rel=1e-12)
    assert K[0] == pytest.approx(a * b * P / (r + b**2 * P), rel=1e-12)


def test_lqr_reads_the_full_state_and_stabilises(spec):
    c = LQR()
    c.reset(ControlContext(1e-3, spec.force_limit_N, spec))
    assert c.sensors == tuple(f"{k}_{s}" for k in ("disp", "vel") for s in [*range(1, 12), "tmd"])
    from controllers.lqr import nominal_design
    d = nominal_design(ControlContext(1e-3, spec.force_limit_N, spec)).disc
    closed = d.Phi - np.outer(d.Gu, c.K)
    assert np.abs(np.linalg.eigvals(closed)).max() < np.abs(np.linalg.eigvals(d.Phi)).max()


def test_lqg_estimate_converges_to_the_state(spec, records):
    """Driven by the same measurements, the Kalman estimate tracks the true state of a passive run: within 2 % of the
    peak after 4 s (1.46 % measured; the filter is slowed for robustness, test_lqg_loop_is_stable_over_the_uncertainty_box:
    with 1 mm, 1 cm/s, 1 mm of design noise it was within 1 %)."""
    st = SimSettings(duration=8.0)
    hist = run_case(spec, records["elcentro"], "passive", Plant(), st).hist
    c = LQG()
    c.reset(ControlContext(1e-3, spec.force_limit_N, spec))
    c.K = np.zeros_like(c.K)  # estimate only: no force, as in the passive run
    errs = []
    for k in range(len(hist.t) - 1):
        y = np.array([hist.disp[k, 10], hist.vel[k, 10], hist.disp[k, 11] - hist.disp[k, 10]])
        c.update(y)
        errs.append(abs(c.z_hat[10] - hist.disp[k, 10]))
    peak = np.abs(hist.disp[:, 10]).max()
    assert max(errs[4000:]) < 0.02 * peak


@pytest.mark.parametrize("dM, dK", [(0.0, 0.0), (0.15, 0.25), (0.15, -0.25), (-0.15, 0.25), (-0.15, -0.25),
                                     (0.0, -0.20)])
def test_lqg_loop_is_stable_over_the_uncertainty_box(spec, dM, dK):
    """The linear closed loop of the plant (M, K perturbed, the actuator's lag) and lqg's filter and gain (nominal)
    has every eigenvalue inside the unit circle: the study's five perturbed plants are the box's corners and the
    softer building. With the filter's first noise values (1 mm, 1 cm/s, 1 mm) it was 1.00049 on model 3."""
    lag = 0.02
    ctx = ControlContext(1e-3, spec.force_limit_N, spec, actuator_lag_s=lag)
    c = LQG()
    c.reset(ctx)
    plant = nominal_design(ControlContext(1e-3, spec.force_limit_N, spec.perturbed(Plant("p", dM, dK)),
                                          actuator_lag_s=lag))
    # x' = Phi_p x + G_p u,  y = C x;  z_hat = (I - L C) z_pred + L y,  u = -K z_hat,  z_pred' = Phi z_hat + G u
    n = len(c.z_pred)
    E = np.eye(n) - c.L @ c.C
    u_x, u_z = -c.K @ c.L @ c.C, -c.K @ E
    A = np.block([[plant.Phi + np.outer(plant.Gu, u_x), np.outer(plant.Gu, u_z)],
                  [c.Phi @ c.L @ c.C + np.outer(c.Gu, u_x), c.Phi @ E + np.outer(c.Gu, u_z)]])
    assert np.abs(np.linalg.eigvals(A)).max() < 1.0 - 1e-4  # per 1 ms period: decays faster than e^(-t / 10 s)


def test_lqg_estimates_a_yielding_buildings_residual_drift(spec):
    """A roof at rest 1 cm from zero: on a building whose stories can yield lqg's filter reads it as the residual
    drift and its command dies out (measured: 14.6 kN at 10 s, 0.55 kN at 20 s, 7 N at 40 s); the elastic
    building's filter has no such state and keeps pushing (82.8 kN)."""
    commands = {}
    for name, s in (("yielding", load_spec("pourzeynali_11story_inelastic")), ("elastic", spec)):
        c = LQG()
        c.reset(ControlContext(1e-3, s.force_limit_N, s, actuator_lag_s=0.02))
        commands[name] = np.array([c.update([-0.01, 0.0, 0.0]) for _ in range(40000)])  # 40 s
        if name == "yielding":
            assert c.d_hat == pytest.approx(-0.01, rel=0.01)
        else:
            assert c.L_drift is None and c.d_hat == 0.0
    assert np.abs(commands["yielding"][-1000:]).max() < 1e-4 * spec.force_limit_N
    assert np.abs(commands["elastic"][-1000:]).min() > 0.05 * spec.force_limit_N


def test_sliding_surface_reached_in_finite_time(small_spec):
    """No ground motion, no force limit: from an initial state the surface's boundary layer is reached before
    |s0| / (S B eta u_max), and the motion then stays in it."""
    mats = structural_matrices(small_spec)
    ss = state_space(mats)
    Q = np.block([[mats.K, np.zeros_like(mats.K)], [np.zeros_like(mats.M), mats.M]])
    S = sliding_surface(ss.A, ss.B, Q, 1e-9)
    c = OSMC(eta=0.5, layer_roof_m=0.001, eq_weight=1.0)  # the textbook law
    u_max = small_spec.force_limit_N
    c.configure(ss.A, ss.B, S, u_max, roof_index=2)
    z = np.zeros(8)
    z[:3] = [0.02, 0.04, 0.05]
    s0 = abs(S @ z)
    assert s0 > 10 * c.phi
    t_reach = s0 / (c.SB * c.u_sw)
    h, t, reached = 1e-5, 0.0, None
    while t < 1.5 * t_reach + 0.05:
        u = c.update(z)
        f = lambda zz: ss.A @ zz + ss.B * u  # noqa: E731
        k1 = f(z); k2 = f(z + h / 2 * k1); k3 = f(z + h / 2 * k2); k4 = f(z + h * k3)  # noqa: E702
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
        if reached is None and abs(S @ z) <= c.phi:
            reached = t
        if reached is not None:
            assert abs(S @ z) <= 1.01 * c.phi
    assert reached is not None and reached <= t_reach * 1.001


@pytest.mark.parametrize("alpha, p", [(0.5, 2.0), (0.7, 1.0), (-0.5, 1.0), (-0.3, 2.0)])
def test_grunwald_letnikov_of_a_power_function(alpha, p):
    """D^a t^p = Gamma(p + 1) / Gamma(p + 1 - a) t^(p - a), from t = 0 with the whole history in memory."""
    h, T = 1e-3, 1.0
    n = int(round(T / h)) + 1
    d = GrunwaldLetnikov(alpha, h, n)
    out = [d((k * h) ** p) for k in range(n)]
    exact = scipy.special.gamma(p + 1) / scipy.special.gamma(p + 1 - alpha) * T ** (p - alpha)
    assert out[-1] == pytest.approx(exact, rel=2e-3)


def test_gl_weights_are_binomials():
    np.testing.assert_allclose(gl_weights(1.0, 4), [1, -1, 0, 0])
    np.testing.assert_allclose(gl_weights(0.5, 3), [1, -0.5, -0.125])


def test_gl_bounded_memory_ring_buffer():
    d = GrunwaldLetnikov(1.0, 0.1, 2)  # first difference: (x_k - x_{k-1}) / h
    assert [round(d(x), 12) for x in (1.0, 3.0, 4.0, 4.0, 2.0)] == [10.0, 20.0, 10.0, 0.0, -20.0]


B = (0.1, 0.3, 0.5, 0.8)


@pytest.mark.parametrize("x, expected", [
    (0.0, [0, 0, 1, 0, 0]), (0.1, [0, 0, 1, 0, 0]), (0.2, [0, 0, 0.5, 0.5, 0]), (0.3, [0, 0, 0, 1, 0]),
    (0.5, [0, 0, 0, 1, 0]), (0.65, [0, 0, 0, 0.5, 0.5]), (0.8, [0, 0, 0, 0, 1]), (1.0, [0, 0, 0, 0, 1]),
    (-0.2, [0, 0.5, 0.5, 0, 0]), (-1.0, [1, 0, 0, 0, 0]),
])
def test_membership_functions_at_breakpoints(x, expected):
    np.testing.assert_allclose(input_memberships(x, B), expected, atol=1e-12)


def test_fuzzy_inference_hand_computed():
    cen = output_centroids(0.3, 0.6)
    assert cen[3] == 0.0 and cen[6] == pytest.approx(1.0) and cen[4] == pytest.approx(0.3)
    # d = 0.2: ZE 0.5, PS 0.5; v = 0.3: PS 1 -> rules (ZE,PS)->PS (0.5), (PS,PS)->PM (0.5)
    assert infer(0.2, 0.3, B, B, cen) == pytest.approx((0.5 * cen[4] + 0.5 * cen[5]) / 1.0)
    assert infer(0.0, 0.0, B, B, cen) == 0.0
    assert infer(-0.2, -0.3, B, B, cen) == pytest.approx(-infer(0.2, 0.3, B, B, cen))


def test_flc_scaling(spec):
    c = FLC({"S_d": 0.1, "S_v": 0.5, "S_u": 0.8, "b_d": list(B), "b_v": list(B), "c": [0.3, 0.6]})
    c.reset(ControlContext(1e-3, spec.force_limit_N, spec))
    assert c.sensors == ("roof_displacement", "roof_velocity")
    assert c.update(np.array([1.0, 5.0])) == pytest.approx(0.8 * spec.force_limit_N)  # clipped inputs, PB
