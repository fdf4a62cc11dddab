"""The native closed loop (atmd_mujoco/native.py) against the Python loop it replaces: the same run, to rounding."""
import numpy as np
import pytest

from atmd_mujoco.case import run_case
from atmd_mujoco.native import loop_library, python_loop
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant, load_spec
from controllers.base import ControlContext
from controllers.lqg import LQG
from controllers.lqr import LQR

needs_cc = pytest.mark.skipif(loop_library() is None, reason="no C compiler for the native loop")


def _both(spec, record, name, settings):
    native = run_case(spec, record, name, Plant(), settings)
    with python_loop():
        python = run_case(spec, record, name, Plant(), settings)
    assert (native.hist.loop, python.hist.loop) == ("native", "python")  # else a loop compared with itself
    return native, python


def _assert_same(a, b, tol=1e-12):
    for key in ("disp", "vel", "abs_acc", "force", "stroke", "stroke_rate", "table_acc"):
        x, y = getattr(a.hist, key), getattr(b.hist, key)
        assert x.shape == y.shape
        assert np.max(np.abs(x - y)) <= tol * np.max(np.abs(y)), key
    assert a.hist.signals.keys() == b.hist.signals.keys()
    for key, y in b.hist.signals.items():
        assert np.max(np.abs(a.hist.signals[key] - y)) <= tol * max(np.max(np.abs(y)), 1.0), key
    np.testing.assert_array_equal(a.hist.signal_t, b.hist.signal_t)
    assert a.run.stroke_guard_active_s == b.run.stroke_guard_active_s
    assert a.run.fallback == b.run.fallback


@needs_cc
@pytest.mark.parametrize("name", ["velocity-feedback", "lqr", "lqg"])
def test_native_loop_matches_the_python_loop(records, name, spec):
    """Kobe's first 12 s on the device as built (guard, lag, rate limit, end stops): lqr and lqg saturate the force
    and the guard acts within them."""
    native, python = _both(spec, records["kobe"], name, SimSettings(duration=4.0 if name == "velocity-feedback" else 12.0))
    assert (native.hist.loop, python.hist.loop) == ("native", "python")
    _assert_same(native, python)
    if name != "velocity-feedback":
        assert python.run.stroke_guard_active_s > 1.0  # the guard's branches are exercised
        assert np.max(np.abs(python.hist.force)) >= 0.99 * spec.force_limit_N


@needs_cc
def test_native_loop_holds_the_force_over_a_longer_control_period(records, spec):
    native, python = _both(spec, records["elcentro"], "lqg", SimSettings(control_dt=5e-3, duration=3.0))
    _assert_same(native, python)


@needs_cc
def test_native_loop_on_the_yielding_building(records):
    spec = load_spec("pourzeynali_11story_inelastic")
    native, python = _both(spec, records["kobe"], "lqg", SimSettings(duration=3.0))
    _assert_same(native, python)


@pytest.mark.parametrize("make", [LQR, LQG])
def test_linear_law_is_the_controllers_update(spec, make):
    """The declared law (controllers/linear.py), evaluated in Python, gives the controller's own forces and signals."""
    ctx = ControlContext(1e-3, spec.force_limit_N, spec, actuator_lag_s=spec.actuator_lag_s)
    c = make()
    c.reset(ctx)
    law = c.linear_law()
    rng = np.random.default_rng(0)
    Y = rng.normal(size=(300, len(c.sensors))) * 0.5
    u_law, sig_law = law.evaluate(Y)
    u, sig = [], []
    for y in Y:
        u.append(c.update(y))
        sig.append(c.signals().get("roof_estimate_m", 0.0))  # (lqr has none)
    assert np.max(np.abs(np.clip(u_law, -spec.force_limit_N, spec.force_limit_N) - np.asarray(u))) <= (
        1e-12 * np.max(np.abs(u)))
    assert np.max(np.abs(u)) >= spec.force_limit_N  # the law's own clip is exercised
    if sig_law:
        assert np.max(np.abs(sig_law["roof_estimate_m"] - np.asarray(sig))) <= 1e-12 * np.max(np.abs(sig))


class _Diverging:
    """x <- 1e10 x + y: its force becomes infinite after some 30 periods (a diverging law), in Python and as
    the declared law."""
    name, sensors = "diverging", ("roof_velocity",)

    def reset(self, context):
        self.x = 1.0

    def update(self, y):
        v, self.x = self.x, 1e10 * self.x + float(y[0])  # (a Python float overflows to inf quietly)
        return v

    def linear_law(self):
        from controllers.linear import LinearLaw
        return LinearLaw(A=np.array([[1e10]]), B=np.array([[1.0]]), C=np.array([1.0]), D=np.array([0.0]),
                         E=np.array([0.0]), x0=np.array([self.x]))


@needs_cc
def test_native_loop_falls_back_to_passive_as_the_python_loop_does(spec, records):
    from atmd_mujoco.device import Device, ForcePath
    from atmd_mujoco.sim import building_model, simulate
    st = SimSettings(duration=0.5)
    bm = building_model(spec, Plant(), True, st, end_stops=True)
    native = simulate(bm, records["elcentro"], st, ForcePath(_Diverging(), spec, Device()))
    with python_loop():
        python = simulate(bm, records["elcentro"], st, ForcePath(_Diverging(), spec, Device()))
    assert native.loop == "native" and python.fallback is not None
    assert native.fallback.time_s == python.fallback.time_s
    np.testing.assert_array_equal(native.force, python.force)
    np.testing.assert_array_equal(native.disp, python.disp)


@pytest.mark.slow  # a new interpreter without a compiler
def test_without_a_compiler_the_python_loop_runs(tmp_path, records_dir):
    """No C compiler ($CC fails, an empty cache): the same command runs lqr in the Python loop."""
    import subprocess
    import sys
    code = ("from atmd_mujoco.case import run_case; from atmd_mujoco.records import load_record; "
            "from atmd_mujoco.sim import SimSettings; from atmd_mujoco.spec import Plant, load_spec; "
            f"r = run_case(load_spec(), load_record('elcentro', {str(records_dir)!r}), 'lqr', Plant(), "
            "SimSettings(duration=0.5)); print(r.hist.loop)")
    res = subprocess.run([sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, timeout=300,
                         env={"PATH": "/usr/bin:/bin", "CC": "/bin/false", "ATMD_CACHE_DIR": str(tmp_path)})
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["python"]
