"""The simulation loop: the table follows the record, the building matches the analytic model, the callback."""
import math

import mujoco
import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.sim import ControllerError, SimSettings, building_model, simulate
from atmd_mujoco.spec import Plant, make_plant
from controllers.feedback import VelocityFeedback

QUAKES = ("elcentro", "northridge", "kobe", "hachinohe")


class Recorder:
    """A test controller: a constant-gain roof feedback that counts its updates and can misbehave on request."""
    name = "recorder"

    def __init__(self, gain=5e5, fail_at=None, nan_at=None, huge=False):
        self.gain, self.fail_at, self.nan_at, self.huge = gain, fail_at, nan_at, huge
        self.sensors = ("vel_11", "stroke")
        self.calls = 0
        self.seen = []

    def reset(self, context):
        self.calls = 0
        self.dt = context.control_dt

    def update(self, y):
        self.calls += 1
        self.seen.append(tuple(y))
        if self.fail_at is not None and self.calls == self.fail_at:
            raise RuntimeError("boom")
        if self.nan_at is not None and self.calls >= self.nan_at:
            return float("nan")
        return 1e9 if self.huge else self.gain * y[0]


def test_table_follows_the_record(spec, settings, records):
    rec = records["kobe"]
    hist = simulate(building_model(spec, Plant(), True, settings), rec, settings)
    h = settings.physics_dt
    step = int(round(rec.dt / h))
    np.testing.assert_array_equal(hist.ground_acc[::step][:rec.npts], rec.accel)  # samples are hit exactly
    scale = np.abs(rec.accel).max()
    np.testing.assert_allclose(hist.table_acc, hist.ground_acc, atol=1e-9 * scale)
    # velocity and position of the table: exact integrals of the piecewise-linear acceleration
    a = hist.ground_acc
    v = np.concatenate([[0], np.cumsum(h * (a[:-1] + a[1:]) / 2)])
    p = np.concatenate([[0], np.cumsum(h * v[:-1] + h**2 * (2 * a[:-1] + a[1:]) / 6)])
    np.testing.assert_allclose(hist.table_vel, v, atol=1e-9 * np.abs(v).max())
    np.testing.assert_allclose(hist.table_pos, p, atol=1e-9 * np.abs(p).max())
    # the table really moves in the world frame
    assert np.abs(hist.table_pos).max() > 0.1


# every case runs in the whole suite; the quick subset keeps El Centro's three
CROSSVAL_CASES = [pytest.param(c, q, marks=() if q == "elcentro" else pytest.mark.slow, id=f"{c}-{q}")
                  for q in QUAKES for c in ("uncontrolled", "passive", "velocity-feedback")]


@pytest.mark.parametrize("controller, quake", CROSSVAL_CASES)
def test_crossvalidation_rk4_1ms(spec, settings, records, quake, controller):
    """MuJoCo against the exact analytic model, with the force MuJoCo applied: 1e-6 at RK4, 1 ms (the defaults)."""
    assert (settings.integrator, settings.physics_dt) == ("RK4", 1e-3)
    s = run_case(spec, records[quake], controller, Plant(), settings).summary
    assert s["crossval_max_rel_error"] <= 1e-6
    if controller == "velocity-feedback":
        assert s["peak_control_force_N"] > 0.1 * spec.force_limit_N


def test_crossvalidation_on_a_perturbed_plant_and_slow_control(spec, records):
    st = SimSettings(physics_dt=5e-4, control_dt=5e-3, duration=10.0)
    s = run_case(spec, records["elcentro"], "velocity-feedback", make_plant("model4"), st).summary
    assert s["crossval_max_rel_error"] <= 1e-6


def test_absolute_acceleration_and_base_shear(spec, settings, records):
    from atmd_mujoco.statespace import simulate as lsim, state_space
    from atmd_mujoco.structure import structural_matrices
    res = run_case(spec, records["elcentro"], "passive", Plant(), settings)
    mats = structural_matrices(spec)
    lin = lsim(state_space(mats), settings.physics_dt, res.hist.ground_acc, res.hist.force)
    np.testing.assert_allclose(res.hist.abs_acc, lin.a_abs, atol=1e-6 * np.abs(lin.a_abs).max())
    vb = lin.a_abs @ np.diag(mats.M)
    assert res.summary["peak_base_shear_N"] == pytest.approx(np.abs(vb).max(), rel=1e-6)


def test_controller_updates_once_per_control_period_and_holds(spec, records):
    st = SimSettings(physics_dt=5e-4, control_dt=2e-3, duration=1.0)
    ctl = Recorder()
    hist = simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, ctl)
    n_steps = st.n_steps(records["elcentro"])
    assert ctl.calls == math.ceil(n_steps / 4)
    f = hist.force[:-1].reshape(-1, 4)
    np.testing.assert_array_equal(f, f[:, :1].repeat(4, axis=1))  # held over each period
    # it saw the state at the start of its period
    np.testing.assert_allclose([s[0] for s in ctl.seen], hist.vel[:-1:4, 10], rtol=0, atol=1e-12)
    np.testing.assert_allclose(f[:, 0], np.clip(5e5 * hist.vel[:-1:4, 10], -spec.force_limit_N, spec.force_limit_N))


def test_force_is_clipped_at_the_limit(spec, settings, records):
    st = SimSettings(duration=2.0)
    hist = simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, Recorder(huge=True))
    assert np.abs(hist.force).max() == pytest.approx(spec.force_limit_N)


def test_callback_restored_and_errors_surface(spec, records):
    st = SimSettings(duration=0.5)
    sentinel = lambda m, d: None  # noqa: E731
    mujoco.set_mjcb_control(sentinel)
    try:
        simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, Recorder())
        assert mujoco.get_mjcb_control() is sentinel
        with pytest.raises(ControllerError, match="boom"):
            simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, Recorder(fail_at=10))
        assert mujoco.get_mjcb_control() is sentinel
    finally:
        mujoco.set_mjcb_control(None)


def test_non_finite_force_falls_back_to_passive(spec, records):
    st = SimSettings(duration=1.0)
    hist = simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, Recorder(nan_at=100))
    assert hist.fallback.time_s == pytest.approx(0.099)
    assert np.all(np.isfinite(hist.disp))
    assert np.all(hist.force[100:] == 0.0)


def test_duration_extends_into_free_vibration(spec, records):
    rec = records["elcentro"]
    st = SimSettings(duration=rec.duration + 5.0)
    hist = simulate(building_model(spec, Plant(), False, st), rec, st)
    after = hist.t > rec.npts * rec.dt
    assert np.all(hist.ground_acc[after] == 0.0)
    assert np.abs(hist.disp[after, -1]).max() > 1e-3  # still swinging


def test_bad_settings():
    with pytest.raises(UserError, match="must divide"):
        SimSettings(physics_dt=3e-4, control_dt=1e-3)
    with pytest.raises(UserError, match="unknown integrator"):
        SimSettings(integrator="leapfrog")
    with pytest.raises(UserError, match="positive"):
        SimSettings(physics_dt=float("nan"))


def test_reproducible(spec, records):
    st = SimSettings(duration=10.0)
    a = run_case(spec, records["hachinohe"], "velocity-feedback", Plant(), st).summary
    b = run_case(spec, records["hachinohe"], "velocity-feedback", Plant(), st).summary
    assert a["peak_displacement_m"] == b["peak_displacement_m"]


def test_a_case_gives_the_same_numbers_whatever_its_process_blas_threads(spec, records):
    """A run in a worker process (one BLAS thread) and in a command's own process (as many as the cores): the same
    bits (mpc's force differed by 4e-6 N before each case ran on one thread)."""
    from threadpoolctl import threadpool_limits
    st = SimSettings(duration=3.0)
    force = {}
    for threads in (1, 2):
        with threadpool_limits(threads):
            force[threads] = run_case(spec, records["elcentro"], "mpc", Plant(), st).hist.force
    assert np.array_equal(force[1], force[2])


def test_velocity_feedback_reads_the_roof(spec):
    from controllers.base import ControlContext
    c = VelocityFeedback()
    c.reset(ControlContext(1e-3, spec.force_limit_N, spec))
    assert c.sensors == ("roof_velocity",)


@pytest.mark.parametrize("warning", ["BADQPOS", "BADQVEL", "BADQACC", "BADCTRL"])
def test_a_state_mujoco_reset_makes_the_run_partial(spec, settings, warning):
    from atmd_mujoco.sim import _first_violation
    bm = building_model(spec, Plant(), True, settings)
    m, d = bm.mj_model, mujoco.MjData(bm.mj_model)  # MuJoCo resets such a state and goes on: only the count says so
    sens = np.zeros((11, m.nsensordata))
    assert _first_violation(bm, settings, sens, None, m, d) == (None, None)
    d.warning[getattr(mujoco.mjtWarning, f"mjWARN_{warning}")].number = 1
    k, reason = _first_violation(bm, settings, sens, None, m, d)
    assert k == 0 and f"mjWARN_{warning}" in reason and "no sample of the run can be trusted" in reason


def test_open_loop_runs_of_many_records_in_one_rollout(spec, records):
    """simulate_open_loop: the same histories, bit for bit, as one simulate per record (passive with end stops;
    the bare building), for records of different lengths (their first 1.5 s and 2.5 s) on two threads."""
    from dataclasses import replace
    from atmd_mujoco.sim import simulate_open_loop
    st = SimSettings()
    recs = [replace(r, accel=r.accel[:int(t / r.dt)]) for r, t in ((records["elcentro"], 1.5),
                                                                   (records["kobe"].scaled(3.0), 2.5))]
    for with_tmd, stops in ((True, True), (False, False)):
        bm = building_model(spec, Plant(), with_tmd, st, end_stops=stops)
        many = simulate_open_loop(bm, recs, st, threads=2)
        for rec, hist in zip(recs, many):
            one = simulate(bm, rec, st)
            assert len(hist.t) == st.n_steps(rec) + 1
            for key in ("disp", "vel", "abs_acc", "table_acc", "force", "ground_acc"):
                np.testing.assert_array_equal(getattr(hist, key), getattr(one, key))
