"""The device as built: the stroke guard's guarantee and its force, the actuator, the default device in every run,
and controllers that do not shake the building after the quake."""
import math

import numpy as np
import pytest

from atmd_mujoco.case import run_case
from atmd_mujoco.device import IDEAL, Device, DeviceForce, StrokeGuard
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant


def test_guard_and_actuator_stay_within_the_force_and_rate_limits(spec):
    dev = DeviceForce(spec, Device(), 1e-3)
    F, step = spec.force_limit_N, spec.actuator_rate_limit_N_per_s * 1e-3
    rng = np.random.default_rng(0)
    u_prev = 0.0
    for _ in range(20000):
        s, v = rng.uniform(-2, 2), rng.uniform(-5, 5)
        u = dev.shape(rng.uniform(-3, 3) * F, s, v, rng.uniform(-30, 30))
        assert abs(u) <= F * (1 + 1e-12)
        assert abs(u - u_prev) <= step * (1 + 1e-9)
        u_prev = u


@pytest.mark.parametrize("sigma", [1.0, -1.0])
def test_where_the_two_caps_conflict_the_nearer_end_stop_wins(spec, sigma):
    """At 1.46 m moving out at 1.1 m/s the near side brakes, while the far side, fearing the swing back at the
    design roof acceleration, asks for the opposite full force: the guard used to give the far side's, a push into
    the nearer end stop."""
    g = StrokeGuard(spec, spec.actuator_lag_s, spec.actuator_rate_limit_N_per_s)
    F = spec.force_limit_N
    s, v, u_a, a_roof = sigma * 1.46, sigma * 1.12, sigma * 0.75 * F, -sigma * 9.8
    assert (g.ceiling(s, v, u_a, a_roof), -g.ceiling(-s, -v, -u_a, -a_roof)) == (-F, F)  # hi < lo: the conflict
    for u in (-F, 0.0, F):
        assert g.limit(u, s, v, u_a, a_roof) == -sigma * F  # brake the outward motion


def test_actuator_is_a_first_order_lag_with_a_rate_limit(spec):
    dev = DeviceForce(spec, Device(stroke_guard=False), 1e-3)
    F = spec.force_limit_N
    u = [dev.shape(0.1 * F, 0.0, 0.0, 0.0) for _ in range(200)]
    alpha = 1 - math.exp(-1e-3 / spec.actuator_lag_s)
    np.testing.assert_allclose(u, 0.1 * F * (1 - (1 - alpha) ** np.arange(1, 201)), rtol=1e-12)  # below the rate
    dev = DeviceForce(spec, Device(stroke_guard=False), 1e-3)
    u = [dev.shape(F, 0.0, 0.0, 0.0) for _ in range(5)]
    np.testing.assert_allclose(np.diff([0.0] + u), spec.actuator_rate_limit_N_per_s * 1e-3, rtol=1e-12)


@pytest.mark.parametrize("a_roof_sign", [+1, -1])
def test_guard_stops_the_mass_before_the_end_stop(spec, a_roof_sign):
    """The damper mass alone, a controller that always pushes it outwards with the full force, and the roof
    accelerating against the braking at the design value: the stroke stays within s_max."""
    t, F = spec.tmd, spec.force_limit_N
    A = spec.guard.design_roof_acceleration_mps2
    for side in (+1, -1):
        dev = DeviceForce(spec, Device(), 1e-3)
        s, v, peak = 0.0, 0.0, 0.0
        a_roof = -side * A * a_roof_sign
        h = 1e-4
        for k in range(20000):  # 2 s, force updated every 1 ms
            if k % 10 == 0:
                u = dev.shape(side * F, s, v, a_roof)
            acc = (u - t.stiffness_N_per_m * s - t.damping_Ns_per_m * v) / t.mass_kg - a_roof
            v += acc * h
            s += v * h
            peak = max(peak, side * s)
        assert peak <= spec.stroke_limit_m, (side, a_roof_sign, peak)
        if a_roof_sign == 1:  # with the roof pushing outwards the guard still lets the mass use its stroke
            assert peak > 0.5 * spec.stroke_limit_m


def test_guard_cut_is_the_guards_cap_and_its_gradient(spec):
    """StrokeGuard.cut: g <= 0 exactly where the guard passes the command (inside L, the mass not predicted back
    inside), and G is g's gradient in (s, v, a0, u) with the reaction time held (central differences)."""
    g_ = StrokeGuard(spec, spec.actuator_lag_s, spec.actuator_rate_limit_N_per_s)
    rng = np.random.default_rng(4)
    n = 10000
    s, v = rng.uniform(0.3, g_.L, n), rng.uniform(-2.0, 8.0, n)
    u_a, u = rng.uniform(-1, 1, n) * g_.F, rng.uniform(-1, 1, n) * g_.F
    a_roof = rng.uniform(-20, 20, n)
    a0 = (u_a - g_.k * s - g_.c * v) / g_.m - a_roof
    g, G = g_.cut(1.0, s, v, u_a, a0, u)
    passes = np.array([u[i] <= g_.ceiling(s[i], v[i], u_a[i], a_roof[i]) for i in range(n)])
    ramp = g > -g_.h_zone  # the first branch (back inside: g = -h_zone) passes any force
    outward = g_.predict(s, v, u_a, a0)[2] >= 0.0
    assert (ramp & outward).sum() > 500 and (~ramp).sum() > 100 and (ramp & ~outward).sum() > 20
    assert np.array_equal(passes[ramp & outward], g[ramp & outward] <= 0.0)
    assert passes[~ramp].all() and passes[g <= 0.0].all()  # moving inwards the cut is stricter than the guard
    h = 1e-6
    for col, (x, scale) in enumerate(((s, 1.0), (v, 1.0), (a0, 1.0), (u, g_.F))):
        def g_at(dx):
            q = [s, v, a0, u]
            q[col] = x + dx * scale
            return g_.cut(1.0, q[0], q[1], u_a, q[2], q[3])[0]
        up, down = g_at(h), g_at(-h)
        smooth = ramp & (up > -g_.h_zone) & (down > -g_.h_zone)
        fd = (up - down) / (2 * h * scale)
        np.testing.assert_allclose(G[smooth, col], fd[smooth], rtol=1e-4, atol=1e-6 * np.abs(G[:, col]).max())


# every controller within the stroke on the device as built, on every record: tests/test_bound.py
# (_no_controller_beats runs the same cases)


def test_ideal_device_is_labelled_and_unguarded(spec, records):
    st = SimSettings(duration=3.0)
    s = run_case(spec, records["kobe"], "lqr", Plant(), st, device=IDEAL).summary
    assert s["device"]["label"] == "ideal device" and not s["device"]["end_stops"]
    assert s["stroke_guard"] == {"on": False} and s["stroke_guard_active_s"] == 0.0
    assert "stroke_impacts" not in s


def test_impact_cross_check_replays_the_bumper(spec, records):
    """Without the guard the damper hits its stops on Kobe; replaying the bumper's force with the actuator's keeps
    the analytic model within 2 % of the peak roof (without it: 76 %), and the note says why."""
    s = run_case(spec, records["kobe"], "lqr", Plant(), SimSettings(),
                 device=Device(stroke_guard=False, actuator="ideal")).summary
    assert s["stroke_impacts"] > 0 and s["peak_bumper_force_N"] > 1e6
    assert s["crossval_max_rel_error"] < 0.02
    assert "end stops" in s["crossval_note"]


# no controller shakes the building after the quake (30 s of free vibration): tests/test_bound.py, on the same
# runs as the bound, the stroke and the cross-check


def test_every_controller_names_its_sensors_before_its_reset(spec):
    """What sensors_for(nominal) says before the reset is what the controller reads after it (a relative sensor
    noise is scaled by those sensors' peaks before the run), and the force path adds the guard's three."""
    from atmd_mujoco.device import ForcePath, guard_sensors
    from controllers.base import ControlContext, Reference, registered
    checked = 0
    for name, entry in registered().items():
        if isinstance(entry, Reference) or entry.variant is not None or not entry.available_on(spec):
            continue
        path = ForcePath(entry.factory(), spec, Device())
        before = path.sensors_for(spec)
        path.reset(ControlContext(spec.control_dt_s, spec.force_limit_N, spec))
        assert path.sensors == before, name
        assert before[-3:] == guard_sensors(spec) and len(before) > 3, name
        checked += 1
    assert checked >= 10
