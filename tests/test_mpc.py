"""mpc and mpc-preview: the QP is the LQR without constraints, the filter tracks the state, the limits hold, the
whole-record preview reaches the bound, and the preview is what the controller is told, no more."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.bound import clairvoyant_bound
from atmd_mujoco.case import run_case
from atmd_mujoco.device import Device
from atmd_mujoco.preview import preview_rows, preview_seconds
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import NAMED_PLANTS, Plant, load_spec, make_plant
from controllers.base import ControlContext, GroundPreview, lookup
from controllers.lqr import lqr_gain, nominal_design
from controllers.mpc import MPC, PARAMS, linearisation_plan, solve_due
from controllers.mpc_forecast import AutoRegressive, kanai_tajimi
from controllers.mpc_qp import block_model, shifted
from controllers.params import load_params


def _context(spec, lag=0.02):
    return ControlContext(1e-3, spec.force_limit_N, spec, actuator_lag_s=lag,
                          actuator_rate_limit_N_per_s=spec.actuator_rate_limit_N_per_s)


@pytest.mark.parametrize("stroke", [0.0, 10.0])
def test_unconstrained_qp_is_the_block_lqr(spec, stroke):
    """Without active constraints the first move of the QP is the LQR gain of the same weights on the block model
    (the terminal cost is its cost-to-go, its factor 1)."""
    p = load_params("mpc", PARAMS) | {"velocity_weight": 0.5, "stroke_weight": stroke, "terminal_weight": 1.0}
    m = MPC(p)
    m.reset(_context(spec))
    m = m.qp
    rng = np.random.default_rng(3)
    xi = np.concatenate([rng.normal(0, 0.01, 12), rng.normal(0, 0.05, 12), [0.0]])
    v = -np.linalg.solve(m.Hqp, m.F0 @ xi)
    q = p["roof_weight"] / 0.01**2
    Q = q * np.outer(m.c_roof, m.c_roof) + p["velocity_weight"] / 0.01**2 * np.outer(m.c_vel, m.c_vel) \
        + stroke * q * (0.01 / 1.5) ** 2 * np.outer(m.c_stroke, m.c_stroke)
    K, _ = lqr_gain(m.Phi_T, m.Gu_T, Q, p["force_weight"])
    assert v[0] == pytest.approx(-K @ xi, rel=1e-6, abs=1e-9)


def test_qp_is_the_cost_of_the_plan(spec):
    """The QP's cost, 1/2 v' H v + f' v, is the objective of the module docstring less its value at v = 0, for any
    plan v, start and forecast: the block model simulated with the forecast's ground terms, every stage weight on
    (the roof, its velocity, the stroke and the force) and the terminal cost."""
    p = load_params("mpc", PARAMS) | {"velocity_weight": 0.5, "stroke_weight": 10.0, "terminal_weight": 1.5}
    m = MPC(p)
    m.reset(_context(spec))
    m = m.qp
    rng = np.random.default_rng(5)
    xi0 = np.concatenate([rng.normal(0, 0.01, 12), rng.normal(0, 0.05, 12), [1e5]])
    a = rng.normal(0, 1.0, m.H * m.N)
    H, q = m.H, p["roof_weight"] / 0.01**2

    def cost(v):
        xi, J = xi0, 0.0
        for j in range(H):
            J += p["force_weight"] * v[j] ** 2
            xi = m.Phi_T @ xi + m.Gu_T * v[j] + m.Ga_cols @ a[j * m.N:(j + 1) * m.N]
            if j < H - 1:
                J += q * (m.c_roof @ xi) ** 2 + p["velocity_weight"] / 0.01**2 * (m.c_vel @ xi) ** 2 + xi @ m.Q_x @ xi
        return J + xi @ m.P @ xi

    f = m.F0 @ xi0 + m.ground_terms(a)[:H]
    for _ in range(3):
        v = rng.uniform(-1, 1, H)
        qp = 0.5 * v @ m.Hqp @ v + f @ v
        assert qp == pytest.approx(cost(v) - cost(np.zeros(H)), rel=1e-8)


def test_excess_rows_are_the_excess_term(spec):
    """The soft rows |x_roof,j| <= beta x_peak with excess_weight w_x give the plan of the objective's excess term:
    the same QP written out with explicit excesses e_j >= 0, w_x e_j^2 in the cost and hard rows |x_roof,j| <=
    beta x_peak + e_j (solved by DAQP, every row hard) has the same minimiser; and the term changes the plan."""
    import daqp

    w_x, beta, peak = 80.0, 0.9, 0.05
    plans = {}
    for w in (0.0, w_x):
        ctl = MPC(load_params("mpc", PARAMS) | {"excess_weight": w, "excess_fraction": beta, "disturbance": "zero"})
        ctl.reset(_context(spec))
        m = ctl.qp
        z = np.zeros(24)
        z[:12] = 0.08 * np.sin(np.linspace(0.3, 1.2, 12))  # floors up to 7.5 cm, the damper with its floor
        z[11] = z[10]
        z[12:] = 0.1
        xi0 = np.append(z, 0.0)  # the actuator at rest
        plans[w] = m.solve(xi0, None, peak, np.zeros(m.H)).v
    H, X = m.H, 0.01
    roof_free, stroke = m.Or @ xi0 / X, m.A[H:2 * H, :H] @ plans[w_x] + m.Os @ xi0
    assert np.abs(stroke).max() < m.s_lim  # the stroke's soft rows inactive: they are not written out below
    mr = m.A[2 * H:3 * H, :H]              # the excess rows: the roof at the blocks' ends, per X_REF
    I, Z = np.eye(H), np.zeros((H, H))
    Hx = np.block([[m.Hqp, Z], [Z, 2 * w_x * I]])
    f = np.concatenate([m.F0 @ xi0, np.zeros(H)])
    A = np.block([[m.A[:H, :H], Z], [mr, -I], [mr, I]])  # the rate rows, the roof's upper and lower
    force0 = m.Of @ xi0
    level = beta * peak / X
    bu = np.concatenate([np.ones(H), np.full(H, 1e30), force0 + m.rate_b, level - roof_free, np.full(H, 1e30)])
    bl = np.concatenate([-np.ones(H), np.zeros(H), force0 - m.rate_b, np.full(H, -1e30), -level - roof_free])
    x, _, flag, _ = daqp.solve(Hx, f, A, bu, bl, np.zeros(len(bu), dtype=np.int32))
    assert flag == 1
    assert x[H:].max() > 0.5                # the roof predicted over the peak by more than 5 mm: the term acts
    np.testing.assert_allclose(plans[w_x], x[:H], atol=1e-6)
    assert np.abs(plans[w_x] - plans[0.0]).max() > 0.01


def test_near_peak_solves_follow_the_plans_roof(spec):
    """near_peak_solve_every: after a solve, the next re-solve comes early exactly when the plan's roof over the next
    0.1 s comes within near_peak_fraction of the peak so far; 0 keeps one solve every solve_every periods."""
    p = load_params("mpc", PARAMS) | {"near_peak_solve_every": 5, "near_peak_fraction": 0.95, "disturbance": "zero"}
    m = MPC(p)
    m.reset(_context(spec))
    z = np.zeros(24)
    z[:12] = 0.08 * np.sin(np.linspace(0.3, 1.2, 12))  # the roof at 7.5 cm, moving
    z[11] = z[10]
    z[12:] = 0.1
    for peak, near in ((0.05, True), (1.0, False)):
        assert m.qp.solve(np.append(z, 0.0), None, peak, np.zeros(m.qp.H)).near is near
    m = MPC(p)
    m.reset(_context(spec))
    for _ in range(20):  # at rest: the plan's roof is 0, never within a fraction of the peak 0
        m.update(np.zeros(5))
    assert m.stats()["solves"] == 2 and not m.near
    # as after a solve near the peak: the next solve 5 periods on; else 10
    assert [k for k in range(20, 40) if solve_due(k, 10, 5, True)] == [20, 25, 30, 35]
    assert [k for k in range(20, 40) if solve_due(k, 10, 5, False)] == [20, 30]
    with pytest.raises(UserError, match="near_peak_solve_every"):
        MPC(p | {"near_peak_solve_every": 3}).reset(_context(spec))


def test_terminal_weight_scales_the_cost_to_go(spec):
    """terminal_weight w_T multiplies the terminal cost xi_H' P xi_H alone: the QP's Hessian and linear term are
    affine in w_T, and change with it."""
    parts = {}
    for w in (0.5, 1.0, 2.0):
        m = MPC(load_params("mpc", PARAMS) | {"terminal_weight": w})
        m.reset(_context(spec))
        parts[w] = (m.qp.Hqp, m.qp.F0)
    for i in range(2):
        step = parts[2.0][i] - parts[1.0][i]
        np.testing.assert_allclose(step, 2 * (parts[1.0][i] - parts[0.5][i]), rtol=1e-9,
                                   atol=1e-9 * np.abs(step).max())
        assert np.abs(step).max() > 1e-3 * np.abs(parts[1.0][i]).max()


def test_fixed_shape_forecasts_computed_once_equal_the_forecast_itself(spec):
    """A persistent forecast is the last ground acceleration read, fading; a Kanai-Tajimi one the free response of
    the filter's state; the QP's share of either, from the shares of its columns computed at reset, equals that of
    the explicit forecast over the horizon (the share is linear in the forecast)."""
    p = load_params("mpc", PARAMS)
    readings = [0.4, -0.9, 1.3]
    for kind in ("persistent", "kanai-tajimi"):
        m = MPC(p | {"disturbance": kind})
        m.reset(_context(spec))
        fc, qp = m.forecast, m.qp
        for k, a_g in enumerate(readings):
            fc.observe(a_g, k)
        t = np.arange(qp.H * qp.N) * m.dt
        if kind == "persistent":
            a = readings[-1] * np.exp(-t / p["persistence_s"])
        else:
            Af, cf, _ = kanai_tajimi(*p["kanai_tajimi"], m.dt)
            x, a = fc.weights(), []
            for _ in t:
                a.append(cf @ x)
                x = Af @ x
            a = np.array(a)
            assert np.abs(fc.weights()).max() > 1e-3  # the filter has seen the readings
        np.testing.assert_allclose(fc.series(), a, rtol=1e-9, atol=1e-12)
        g = qp.forecast_terms(fc.weights())
        assert np.allclose(g, qp.ground_terms(a), rtol=1e-9, atol=1e-9 * np.abs(g).max())


def test_autoregressive_forecast_terms_computed_once_equal_the_forecast_itself(spec):
    """The AR model fitted to a sampled sine (an AR(2) process exactly) forecasts it; the forecast fits one sample
    per block, the block's mean, and is its H block values, each held over its block and fading; its share of the
    QP from the matrix computed at reset equals that of the explicit forecast."""
    p = load_params("mpc", PARAMS) | {"disturbance": "autoregressive", "ar_order": 2, "ar_forgetting": 0.99}
    m = MPC(p)
    m.reset(_context(spec))
    fc, qp = m.forecast, m.qp
    w, dt = 2 * np.pi * 1.3, qp.N * m.dt
    ar = AutoRegressive(2, 0.99, window=qp.H)
    for j in range(1000):
        ar.add(np.sin(w * j * dt))
        for i in range(qp.N):  # the block's samples, whose mean is the sine's value
            fc.observe(np.sin(w * j * dt) + (0.1 if i % 2 else -0.1), j * qp.N + i)
    truth = np.sin(w * (1000 + np.arange(qp.H)) * dt)
    assert np.allclose(ar.forecast(qp.H), truth, atol=1e-3)  # over the whole horizon: not clipped near the zeros
    assert np.allclose(fc.weights(), truth, atol=1e-3)
    a = np.repeat(fc.weights(), qp.N) * np.exp(-np.arange(qp.H * qp.N) * m.dt / p["persistence_s"])
    np.testing.assert_allclose(fc.series(), a, rtol=1e-12, atol=1e-12)
    g = qp.forecast_terms(fc.weights())
    assert np.allclose(g, qp.ground_terms(a), rtol=1e-9, atol=1e-9 * np.abs(g).max())


def test_block_model_is_n_steps_of_the_period_model():
    rng = np.random.default_rng(0)
    Phi = 0.3 * rng.normal(size=(4, 4))
    Gu, Ga = rng.normal(size=4), rng.normal(size=4)
    PhiN, GuN, Ga_cols = block_model(Phi, Gu, Ga, 5)
    x0, u, a = rng.normal(size=4), 0.7, rng.normal(size=5)
    x = x0.copy()
    for i in range(5):
        x = Phi @ x + Gu * u + Ga * a[i]
    assert np.allclose(PhiN @ x0 + GuN * u + Ga_cols @ a, x, rtol=1e-12, atol=1e-12)


def test_mpc_within_the_device_limits_and_cross_checked(spec, records):
    """El Centro, the device as built: the force and the stroke within their limits, the stroke guard seldom acts,
    no end-stop impact, the filter follows the roof, the cross-check holds, and mpc beats the passive TMD (El
    Centro's first 8 s: each of these numbers as over 15 s)."""
    st = SimSettings(duration=8.0)
    res = run_case(spec, records["elcentro"], "mpc", Plant(), st)
    s, h = res.summary, res.hist
    passive = run_case(spec, records["elcentro"], "passive", Plant(), st).summary
    assert s["peak_control_force_N"] <= spec.force_limit_N * (1 + 1e-9)
    assert s["peak_tmd_stroke_m"] < spec.stroke_limit_m
    assert s["stroke_impacts"] == 0
    assert s["stroke_guard_active_s"] < 0.1
    assert s["crossval_max_rel_error"] < 1e-6
    assert s["peak_displacement_m"][-1] < 0.8 * passive["peak_displacement_m"][-1]
    est = np.asarray(h.signals["roof_estimate_m"])
    roof = np.interp(np.asarray(h.signal_t), h.t, h.disp[:, spec.n_floors - 1])
    assert np.abs(est - roof).max() < 0.02 * np.abs(roof).max()
    # the rate limit is a constraint of the QP: the actuator's per-period step stays within it
    steps = np.abs(np.diff(h.force[::st.steps_per_control]))
    assert steps.max() <= spec.actuator_rate_limit_N_per_s * st.control_dt * (1 + 1e-6)


def _assert_rows_are_the_cut(qp, rows, b, q_lin, v_lin):
    """Each used guard row (+ side) at its linearisation point (q_lin, v_lin) equals StrokeGuard.cut's g there;
    returns which rows are used."""
    g, _ = qp.guard.cut(1.0, *q_lin.T[[0, 1, 3, 2]], qp.u_max * v_lin[:qp.Hg])
    used = b[:qp.Hg] < 1e29
    np.testing.assert_allclose((rows @ v_lin - b)[:qp.Hg][used], g[used], rtol=1e-9, atol=1e-9)
    return used


def _guarded(spec):
    return ControlContext(1e-3, spec.force_limit_N, spec, actuator_lag_s=spec.actuator_lag_s,
                          actuator_rate_limit_N_per_s=spec.actuator_rate_limit_N_per_s, stroke_guard=True)


def test_guard_rows_predict_the_guards_readings(spec):
    """The QP's stroke-guard rows read, at each of the first guard_blocks blocks' starts, the stroke, its rate and
    acceleration and the actuator's force that the control-period model (with the lag) reaches under the held
    commands and the forecast; and each row, at its linearisation point, is StrokeGuard.cut's g."""
    p = load_params("mpc", PARAMS)
    ctx = _guarded(spec)
    ctl = MPC(p)
    ctl.reset(ctx)
    m = ctl.qp
    assert m.guard is not None and m.Hg == p["guard_blocks"] > 0
    out = spec.outputs()
    c_stroke, c_rate = out.row("stroke"), out.row("stroke_rate")
    rng = np.random.default_rng(5)
    n2 = len(c_stroke)
    xi0 = np.concatenate([rng.normal(0, 0.1, n2), [0.3 * m.u_max]])
    v, a = rng.uniform(-1, 1, m.H), rng.normal(0, 3.0, m.H * m.N)
    q = m.guard_O @ xi0 + m.guard_M @ v
    q[:, :3] += m.ground_terms(a)[4 * m.H:].reshape(m.Hg, 3)
    d = nominal_design(ctx)
    xi, seen = xi0.copy(), []
    for k in range(m.Hg * m.N):
        if k % m.N == 0:
            z, f = xi[:n2], xi[-1]
            seen.append([c_stroke @ z, c_rate @ z, c_rate @ (d.ss.A @ z + d.ss.B * f + d.ss.H * a[k]), f])
        xi = d.Phi @ xi + d.Gu * m.u_max * v[k // m.N] + d.Ga * a[k]
    seen = np.array(seen)
    assert np.all(np.abs(q - seen) <= 1e-9 * np.abs(seen).max(axis=0)), np.abs(q - seen).max(axis=0)
    # about a plan each row's excess is the cut's g there
    v_lin = shifted(v, 1)
    rows, b = m.guard_rows(xi0, m.ground_terms(a), v_lin)
    q_lin = m.guard_O @ xi0 + m.guard_M @ v_lin
    q_lin[:, :3] += m.ground_terms(a)[4 * m.H:].reshape(m.Hg, 3)
    assert _assert_rows_are_the_cut(m, rows, b, q_lin, v_lin).any()


def test_solves_between_block_boundaries(spec, records):
    """solve_every below block_periods: the plan keeps its 10 ms blocks and is re-optimised every 5 ms, the command
    held until the next solve; the guard rows are linearised about the last plan shifted by the block boundaries
    passed (none between them); a block length that solve_every does not divide is refused."""
    p = load_params("mpc", PARAMS) | {"solve_every": 5, "block_periods": 10, "near_peak_solve_every": 0}
    commands = []

    class Logged(MPC):
        def update(self, y):
            commands.append(super().update(y))
            return commands[-1]

    ctl = Logged(p)
    run_case(spec, records["kobe"], "mpc", Plant(), SimSettings(duration=2.0), controller_object=ctl)
    assert ctl.stats()["solves"] == 2000 // 5  # 2000 control periods
    u = np.reshape(commands, (-1, 5))
    assert np.all(u == u[:, :1]) and np.count_nonzero(np.diff(u[:, 0])) > 0.9 * len(u)  # held 5 ms, then new
    qp = ctl.qp
    assert qp.H == round(p["horizon_s"] / 0.01)
    v = np.random.default_rng(7).uniform(-1, 1, qp.H)
    planned = 3  # the plan made in block 3 (periods 30-39)
    assert np.array_equal(linearisation_plan(v, planned, 35, 10), v)  # between boundaries: as planned
    assert np.array_equal(linearisation_plan(v, planned, 40, 10), np.append(v[1:], v[-1]))  # a block on
    assert np.array_equal(linearisation_plan(v, planned, 60, 10), np.append(v[3:], [v[-1]] * 3))
    with pytest.raises(UserError, match="block_periods .10. must be a multiple of solve_every .3."):
        MPC(p | {"solve_every": 3}).reset(_context(spec))


@pytest.mark.slow
def test_mpc_keeps_clear_of_the_stroke_guard(spec, records):
    """Kobe's first 10 s (its peak at 8.8 s), the device as built: with the guard's rows in its QP the guard
    changes mpc's force for less than half as long as without them."""
    st = SimSettings(duration=10.0)
    acting = {}
    for blocks in (0, load_params("mpc", PARAMS)["guard_blocks"]):
        ctl = MPC(load_params("mpc", PARAMS) | {"guard_blocks": blocks})
        acting[blocks] = run_case(spec, records["kobe"], "mpc", Plant(), st,
                                  controller_object=ctl).summary["stroke_guard_active_s"]
    assert acting[0] > 0.5 and acting[blocks] < 0.5 * acting[0]


def test_mpc_is_reproducible(spec, records):
    st = SimSettings(duration=3.0)
    a = run_case(spec, records["kobe"], "mpc", Plant(), st).hist.force
    b = run_case(spec, records["kobe"], "mpc", Plant(), st).hist.force
    assert np.array_equal(a, b)


def test_preview_window_stops_at_the_horizon():
    pv = GroundPreview(np.arange(1.0, 11.0), 0.1, 0.3)
    assert pv.window(2, 5).tolist() == [3.0, 4.0, 5.0, 0.0, 0.0]
    assert pv.window(8, 4).tolist() == [9.0, 10.0, 0.0, 0.0]
    whole = GroundPreview(np.arange(1.0, 11.0), 0.1, math.inf)
    assert whole.window(7, 5).tolist() == [8.0, 9.0, 10.0, 0.0, 0.0]


def test_preview_helps_and_mpc_without_it_is_told_nothing(spec, records):
    """Half a second of preview lowers the peak roof of El Centro's first 4 s (to 0.60 of mpc's; 0.52 over 8 s);
    mpc (P = 0) gets no preview at all."""
    st = SimSettings(duration=4.0)
    plain = run_case(spec, records["elcentro"], "mpc", Plant(), st).summary["peak_displacement_m"][-1]
    told = run_case(spec, records["elcentro"], "mpc-preview:0.5", Plant(), st).summary["peak_displacement_m"][-1]
    assert told < 0.8 * plain
    m = MPC()
    assert m.preview_s == 0.0
    with pytest.raises(UserError, match="needs the ground acceleration ahead"):
        MPC(preview_s=0.5).reset(_context(spec))


@pytest.mark.parametrize("seconds", [10.01, 1e9])
def test_a_preview_longer_than_the_qp_is_built_for_is_refused(spec, seconds):
    """Refused at reset, before the QP's matrices (which grow with the square of the horizon) are built."""
    ctx = replace(_context(spec), ground_preview=GroundPreview(np.zeros(10), 0.01, seconds))
    with pytest.raises(UserError, match=r"more than the 1000 the QP is built for \(at most 10 s here\).*whole"):
        MPC(preview_s=seconds).reset(ctx)


@pytest.mark.parametrize("bad", ["x", "-1", "nan"])
def test_malformed_preview_is_refused(bad):
    with pytest.raises(UserError, match="mpc-preview"):
        lookup(f"mpc-preview:{bad}")


@pytest.mark.slow
def test_whole_record_preview_reaches_the_bound(spec, records, tmp_path):
    """mpc-preview:whole (the bound's LP, re-solved every second from the estimated state) within 5 % of the
    certified bound on the device as built, on 8 s of El Centro (its peak is in them: the same roof, 1.510 cm, and
    bound, 1.468 cm, as over 12 s), and never below it."""
    st = SimSettings(duration=8.0)
    rec = records["elcentro"]
    run = run_case(spec, rec, "mpc-preview:whole", Plant(), st).summary
    b = clairvoyant_bound(spec, Plant(), rec, st.physics_dt, st.n_steps(rec), device=Device(),
                          control_dt=st.control_dt, cache_dir=tmp_path)
    roof = run["peak_displacement_m"][-1]
    assert b.certified_m <= roof <= 1.05 * b.certified_m
    assert run["stroke_impacts"] == 0
    # its first plan (from rest, the same grid, a smaller stroke limit and the guard's cuts) is no better than the
    # bound's LP optimum, and the guard rarely acts on it
    assert run["solver"]["first_plan_peak_m"] >= b.peak_roof_m - 1e-9
    assert run["stroke_guard_active_s"] <= 0.05


def test_whole_record_preview_replans_when_the_force_leaves_the_plan(spec, monkeypatch):
    """The whole-record follower re-solves its LP as soon as the applied force (the load cell) leaves the plan by
    more than replan_off_plan_N (the stroke guard cut it), but not again within replan_min_s."""
    p = load_params("mpc", PARAMS) | {"replan_off_plan_N": 5000.0, "replan_min_s": 0.1}
    m = MPC(p, preview_s=math.inf)
    m.reset(replace(_context(spec), ground_preview=GroundPreview(np.zeros(3000), 1e-3, math.inf)))
    follower, starts = m.follower, []

    def replan(k, z_hat, f):  # a plan of zero force over the rest of the record
        starts.append(k)
        follower.plan_start, follower.plan = k, np.zeros(3000 - k)
    monkeypatch.setattr(follower, "replan", replan)
    for k in range(400):
        off = 1e4 if 100 <= k < 400 else 0.0  # the force held 10 kN off a zero plan from period 100 on
        m.update(np.array([0.0, 0.0, 0.0, 0.0, off]))
    assert starts == [0, 100, 200, 300]


def test_whole_record_follower_keeps_its_last_plan_when_the_lp_fails(spec, monkeypatch):
    """A re-solve that fails (HiGHS out of iterations or in error) keeps what the last plan has ahead, and counts it;
    before it, the plan from rest is the LP's force, within the force limit."""
    import controllers.mpc_follower
    accel = 2.0 * np.sin(2 * np.pi * 1.05 * np.arange(3000) * 1e-3)  # 3 s near the building's first mode
    m = MPC(preview_s=math.inf)
    m.reset(replace(_context(spec), ground_preview=GroundPreview(accel, 1e-3, math.inf)))
    follower, z = m.follower, np.zeros(len(spec.outputs().row("stroke")))
    follower.replan(0, z, 0.0)
    first = follower.plan.copy()
    assert follower.stats()["solve_failures"] == 0 and follower.first_plan_peak > 0
    assert 0 < np.abs(first).max() <= spec.force_limit_N * (1 + 1e-9)

    def fail(*args, **kwargs):
        raise ArithmeticError("iteration limit reached")
    monkeypatch.setattr(controllers.mpc_follower, "peak_lp", fail)
    follower.replan(100, z, 1e4)
    assert follower.stats()["solve_failures"] == 1 and follower.plan_start == 100
    assert np.array_equal(follower.plan, first[100:])  # not the present force held (1e4 N)


def _preview_runs():
    from summaries import run_of

    def summary(c, roof, **extra):
        return run_of(quake="q", plant="nominal", controller=c, peak_displacement_m=[roof],
                      stroke_guard_active_s=0.0, stroke_impacts=0, peak_bumper_force_N=0.0, **extra)
    return [summary("mpc", 0.04), summary("mpc-preview:0.5", 0.03),
            summary("mpc-preview:whole", 0.0105, solver={"first_plan_peak_m": 0.0103}),
            summary("bound", 0.0101, bound={"certified_peak_roof_displacement_m": 0.01})]


def test_preview_report_files(tmp_path):
    from atmd_mujoco.preview import write_preview
    text = write_preview(_preview_runs(), tmp_path)
    assert "| q | 4.00 | 3.00 | 1.05 | 1.03 | 1.00 | 4.00 | 1.05 | 0 | 0 |" in text
    assert (tmp_path / "preview.csv").read_text().splitlines()[1] == "q,4.0,3.0,1.05,1.03,1.0,4.0,1.05,0.0,0"
    assert (tmp_path / "figures" / "preview.png").stat().st_size > 10_000
    assert not (tmp_path / "preview_plants.csv").exists()


def test_preview_report_has_a_table_per_plant(tmp_path):
    """A perturbed plant gets its own table, with its own bound; preview.csv stays the nominal plant's."""
    from atmd_mujoco.preview import write_preview
    from dataclasses import replace
    model1 = [replace(s, plant="model1", response=replace(s.response, peak_displacement_m=[2 * s.roof_m]))
              for s in _preview_runs()]
    model1[-1] = replace(model1[-1], bound=replace(model1[-1].bound, certified_peak_roof_displacement_m=0.015))
    text = write_preview(_preview_runs() + model1, tmp_path)
    nominal, plant = text.split("## Plant model1")
    assert "| q | 4.00 | 3.00 | 1.05 | 1.03 | 1.00 | 4.00 | 1.05 | 0 | 0 |" in nominal
    assert "| q | 8.00 | 6.00 | 2.10 | 1.03 | 1.50 | 5.33 | 1.40 | 0 | 0 |" in plant
    assert len((tmp_path / "preview.csv").read_text().splitlines()) == 2
    rows = (tmp_path / "preview_plants.csv").read_text().splitlines()
    assert rows[0].startswith("plant,record,") and [r.split(",")[0] for r in rows[1:]] == ["nominal", "model1"]


def test_preview_table_rows():
    runs = _preview_runs()
    header, rows = preview_rows(runs)
    assert header[1:6] == ["P = 0 s (cm)", "P = 0.5 s (cm)", "P = whole (cm)", "whole-record plan (cm)",
                           "bound (cm)"]
    assert rows[0][1:6] == pytest.approx([4.0, 3.0, 1.05, 1.03, 1.0])
    assert rows[0][6:8] == pytest.approx([4.0, 1.05])
    assert preview_seconds("mpc-preview:whole") == math.inf and preview_seconds("lqr") is None


def test_search_point_of_mpc_yaml_decodes_to_it():
    """tune_mpc searches from mpc.yaml's configuration through encode, decode's inverse on the --stroke box (and
    on its first 10 and 9 coordinates, the --terminal and --guard boxes); a stroke weight 0 is kept 0."""
    from atmd_mujoco.tune_mpc import BOXES, NEAR_PEAK_EVERY, decode, encode
    for stroke in (0.0, 5.0):
        p = load_params("mpc", PARAMS) | {"stroke_weight": stroke}
        x = encode(p)
        assert len(x) == len(BOXES["stroke"][0])
        for n in (9, 10, 11):
            for key, value in decode(x[:n], guard=True).items():
                expected = pytest.approx(p[key], rel=1e-12) if isinstance(value, float) else p[key]
                assert value == expected, key
    # a faster fixed schedule (--solve-every 5) leaves the near-peak re-solve out: it must be faster still
    assert decode(x[:9], guard=True, solve_every=5)["near_peak_solve_every"] == 0
    assert NEAR_PEAK_EVERY == p["near_peak_solve_every"]  # decode's rule is mpc.yaml's near-peak period


def test_box_search_starts_from_mpc_yaml_inside_its_ranges():
    """tune_mpc --box: the parameters named, their ranges, mpc.yaml's values as the start (held inside the ranges);
    an integer parameter rounded; a range that is empty or unreadable, a name that is not a numeric parameter, or a
    range reaching out of a parameter's domain, refused with the item named."""
    from atmd_mujoco.tune_mpc import box_axes, box_point
    p = load_params("mpc", PARAMS)
    keys, bounds, x0, base = box_axes(["stroke_weight=7:12.5", "guard_blocks=10:30", "terminal_weight=0.9:1.2"])
    assert base == p
    assert keys == ["stroke_weight", "guard_blocks", "terminal_weight"]
    assert bounds == [(7.0, 12.5), (10.0, 30.0), (0.9, 1.2)]
    assert x0 == [p["stroke_weight"], p["guard_blocks"], 0.9]  # the YAML's 0.75 held inside its range
    assert box_point([8.2, 17.6, 1.0], keys, p) == {"stroke_weight": 8.2, "guard_blocks": 18, "terminal_weight": 1.0}
    for bad in ("stroke_weight=9:7", "stroke_weight=7", "stroke_weight=a:b", "stroke_weigth=1:2", "disturbance=0:1",
                "stroke_weight=-1:2"):
        with pytest.raises(UserError, match="stroke_wei|disturbance"):
            box_axes([bad])


def test_grid_points_are_every_combination_checked():
    """tune_mpc --grid: every combination of the values given, each checked as mpc.yaml's parameters; a name that
    is not one of them, or a value out of its range, refused with the parameter named."""
    from atmd_mujoco.tune_mpc import grid_points
    points = grid_points(["stroke_weight=3,5", "solve_every=10,5", "disturbance=zero"])
    off = {5: {"near_peak_solve_every": 0}, 10: {}}  # every 5 ms: mpc.yaml's near-peak re-solve (every 5) off
    assert points == [{"stroke_weight": s, "solve_every": n, "disturbance": "zero"} | off[n]
                      for s in (3, 5) for n in (10, 5)]
    assert grid_points(["solve_every=5", "near_peak_solve_every=1"]) == [{"solve_every": 5, "near_peak_solve_every": 1}]
    with pytest.raises(UserError, match="stroke_weigth"):
        grid_points(["stroke_weigth=3"])
    with pytest.raises(UserError, match="stroke_weight"):
        grid_points(["stroke_weight=-1"])


def test_residual_drift_is_estimated_on_a_yielding_building(spec):
    """On a building whose stories can yield the filter estimates the residual drift as an offset of the measured
    roof displacement (offset-free MPC): a roof at rest 1 cm from zero is read as that offset, and the command
    fades out; the elastic building's filter has no such state and keeps pushing against the offset."""
    at_rest = [-0.01, 0.0, 0.0, 0.0, 0.0]  # roof -1 cm, no velocity, stroke, ground motion or force
    commands = {}
    for name, s in (("yielding", load_spec("pourzeynali_11story_inelastic")), ("elastic", spec)):
        m = MPC()
        m.reset(_context(s))
        commands[name] = np.array([m.update(at_rest) for _ in range(10000)])  # 10 s
        if name == "yielding":
            assert m.filter.d_hat == pytest.approx(-0.01, rel=0.01)
            assert m.signals()["roof_estimate_m"] == pytest.approx(-0.01, rel=0.01)
        else:
            assert m.filter.L_drift is None and m.filter.d_hat == 0.0
    # measured: about 1 N against 7.1 kN (228 kN with the filter's first design noise, 1 mm, 1 cm/s, 1 mm)
    assert np.abs(commands["yielding"][-1000:]).max() < 1e-4 * spec.force_limit_N
    assert np.abs(commands["elastic"][-1000:]).min() > 5e-3 * spec.force_limit_N


@pytest.mark.slow
def test_no_limit_cycle_after_a_record_that_yields_the_building(records):
    """mpc on the yielding building after Kobe (30 s of record, 20 s of free vibration): the building comes to rest
    with its residual drift and the actuator with it (before the drift estimate: 1.07 MN rms at the force limit)."""
    res = run_case(load_spec("pourzeynali_11story_inelastic"), records["kobe"], "mpc", Plant(), SimSettings())
    h = res.hist
    tail = h.t >= h.t[-1] - 10.0
    assert max(np.abs(res.summary["residual_drift_m"])) > 1e-3  # it did yield
    assert np.sqrt(np.mean(h.force[tail] ** 2)) < 1e3  # N
    assert res.summary["stroke_impacts"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["mpc", "lqg"])
@pytest.mark.parametrize("quake, plant", [("elcentro", "model2"), ("hachinohe", "model3")])
def test_the_filtered_loops_come_to_rest_after_the_record_on_perturbed_plants(records, spec, controller, quake,
                                                                             plant):
    """The two designs that act on a Kalman filter's estimate of the nominal model, 30 s of free vibration after the
    record on the perturbed plants where a plant mode lands near 4 Hz: the force dies out (with the filter's first
    design noise, 1 mm, 1 cm/s, 1 mm: a 313-774 kN rms limit cycle, 20 s after the record as 60 s after it)."""
    rec = records[quake]
    res = run_case(spec, rec, controller, make_plant(plant), SimSettings(duration=rec.npts * rec.dt + 30.0))
    h = res.hist
    tail = h.t >= h.t[-1] - 10.0
    assert np.sqrt(np.mean(h.force[tail] ** 2)) < 10e3  # N
    assert res.summary["stroke_impacts"] == 0


@pytest.mark.slow  # five MPC runs (mpc-id's behaviour stays in the subset: the two tests below)
def test_model_update_fits_the_plants_factors_and_leaves_the_designers_building_alone(spec, records):
    """mpc-id on a perturbed plant fits its three factors from the sensors (the plant is in the fitted family and
    the sensors are noise-free: exact to 1e-6 after a second of record) and is redesigned on them; on the designer's
    own building no fit is taken and the run is mpc's to the last bit; a yielding building is not fitted."""
    rec, st = records["elcentro"], SimSettings(duration=3.0)
    s = run_case(spec, rec, "mpc-id", NAMED_PLANTS["model3"], st).summary
    solver = s["solver"]
    assert solver["model_updates"] >= 1 and solver["model_fits"][0]["taken"]
    np.testing.assert_allclose(solver["model_factors"], [-0.15, 0.25, 0.0], atol=1e-6)
    assert s["crossval_max_rel_error"] < 1e-6
    plain = run_case(spec, rec, "mpc", NAMED_PLANTS["model3"], st).summary
    assert s["peak_displacement_m"][-1] != plain["peak_displacement_m"][-1]  # the redesign changed the control
    nominal = run_case(spec, rec, "mpc-id", Plant(), st).summary
    assert nominal["solver"]["model_updates"] == 0 and len(nominal["solver"]["model_fits"]) == 2
    assert nominal["peak_displacement_m"] == run_case(spec, rec, "mpc", Plant(), st).summary["peak_displacement_m"]
    yielding = run_case(load_spec("pourzeynali_11story_inelastic"), rec, "mpc-id", Plant(), st).summary
    assert "model_factors" not in yielding["solver"]


def test_model_update_outside_its_family_finds_the_nearest_building(spec, records):
    """A first story 30 % softer is no three-factor building: mpc-id's first fit (El Centro, 0.96 s) finds the
    building of that family nearest it, one whose first frequency is within 0.5 % of the plant's (the plant's is
    3.5 % low; measured: the fit's 3.35 %), and takes it."""
    from atmd_mujoco.structure import modal_analysis, structural_matrices
    story = Plant("soft-first-story", story_dK=(-0.3,) + (0.0,) * 10)
    s = run_case(spec, records["elcentro"], "mpc-id", story, SimSettings(duration=1.5)).summary
    fit = s["solver"]["model_fits"][0]
    assert fit["taken"] and s["crossval_max_rel_error"] < 1e-6
    dM, dK, dC = fit["factors"]
    w1 = [modal_analysis(structural_matrices(spec, p, with_tmd=False)).frequencies_rad_s[0]
          for p in (Plant(), story, Plant("fit", dM, dK, dC))]
    assert w1[1] / w1[0] - 1 == pytest.approx(-0.0351, abs=5e-4)
    assert w1[2] / w1[1] == pytest.approx(1.0, abs=5e-3)


def test_redesign_carries_the_estimate_over(spec, records):
    """After a redesign the new filter, run over the record so far, tracks the plant: on model 3 mpc-id's filter
    roof estimate at the end of a short run is within 1 % of the roof's peak (measured 0.34 %; the filter's own error
    on the nominal plant is 0.9-1.9 % at its largest), where mpc's, on the nominal model, is off by more than 5 %
    (measured 34 %)."""
    rec, st = records["elcentro"], SimSettings(duration=2.5)
    errors = {}
    for name in ("mpc", "mpc-id"):
        ctl = lookup(name).factory()
        res = run_case(spec, rec, name, NAMED_PLANTS["model3"], st, controller_object=ctl)
        n = spec.n_floors
        true_roof = res.hist.disp[-2, n - 1]  # the estimate of the last update is the state at its step
        estimate = ctl.signals()["roof_estimate_m"]  # no offset on an elastic building
        errors[name] = abs(estimate - true_roof) / np.abs(res.hist.disp[:, n - 1]).max()
    assert errors["mpc-id"] < 0.01 and errors["mpc"] > 0.05, errors


@pytest.mark.slow
def test_whole_record_follower_with_an_updated_model(spec, records):
    """mpc-preview-id:whole on model 3 (El Centro's first 5 s, where both followers' peaks are): its model updated
    after a second of record, the follower comes far nearer the plant's bound than the one on the nominal model
    (measured 2.16 cm against 3.87, the bound 1.22), never below the bound, without an end-stop impact."""
    rec, st, plant = records["elcentro"], SimSettings(duration=5.0), NAMED_PLANTS["model3"]
    bound = run_case(spec, rec, "bound", plant, st).summary["bound"]["certified_peak_roof_displacement_m"]
    plain = run_case(spec, rec, "mpc-preview:whole", plant, st).summary
    updated = run_case(spec, rec, "mpc-preview-id:whole", plant, st).summary
    np.testing.assert_allclose(updated["solver"]["model_factors"], [-0.15, 0.25, 0.0], atol=1e-6)
    peak, peak_plain = updated["peak_displacement_m"][-1], plain["peak_displacement_m"][-1]
    assert bound <= peak < 0.7 * peak_plain and peak < 2.0 * bound, (bound, peak, peak_plain)
    assert updated["stroke_impacts"] == 0 and updated["crossval_max_rel_error"] < 1e-6
