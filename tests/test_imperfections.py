"""Each imperfection pinned down on a small case; unstable runs stop as partial; bad configurations are refused."""
import math

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.device import IDEAL, Device, ForcePath
from atmd_mujoco.imperfections import Imperfections
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant
from controllers.base import ControlContext, Controller


class Constant(Controller):
    """Asks for a fixed force from t = 0 (a step), and records what it read."""
    name = "constant"

    def __init__(self, u=1e5):
        self.u, self.sensors, self.seen = u, ("disp_11", "vel_11"), []

    def reset(self, context):
        self.seen = []

    def update(self, y):
        self.seen.append(np.array(y, dtype=float))
        return self.u


def wrapped(spec, raw, inner=None, peaks=None):
    """The imperfections alone: the controller on the ideal device that has them."""
    c = ForcePath(inner or Constant(), spec, IDEAL.with_imperfections(Imperfections.from_dict(raw)), sensor_peaks=peaks)
    c.reset(ControlContext(1e-3, spec.force_limit_N, spec))
    return c


def test_actuator_lag_and_rate_replace_the_devices(spec, records):
    """The lag and rate limit are the device's (test_device.py); in an imperfections mapping they replace its
    values, and the run records the device it had."""
    imp = Imperfections.from_dict({"actuator": {"lag_s": 0.05, "rate_limit_N_per_s": 1e6}})
    s = run_case(spec, records["elcentro"], "lqr", Plant(), SimSettings(duration=2.0), imperfections=imp).summary
    assert s["device"]["actuator_lag_s"] == 0.05 and s["device"]["actuator_rate_limit_N_per_s"] == 1e6
    assert s["device"]["label"] == "custom device"


def test_actuator_delay_shifts_the_force(spec):
    c = wrapped(spec, {"actuator": {"delay_s": 0.005}})
    u = [c.update([0.0, 0.0]) for _ in range(8)]
    assert u == [0.0] * 5 + [1e5] * 3


def test_actuator_failure(spec):
    c = wrapped(spec, {"actuator": {"failure": {"t1": 0.005, "mode": "hold"}}})
    u = [c.update([0.0, 0.0]) for _ in range(8)]
    np.testing.assert_allclose(u, [1e5] * 8)
    c = wrapped(spec, {"actuator": {"failure": {"t1": 0.002, "mode": "zero"}}})
    assert [c.update([0.0, 0.0]) for _ in range(4)] == [1e5, 1e5, 0.0, 0.0]


def test_sensor_delay_bias_quantisation_and_dropout(spec):
    inner = Constant()
    c = wrapped(spec, {"sensors": {"delay_periods": 2, "bias": 0.5, "quantum": 0.25,
                                   "dropout": {"t1": 0.004, "t2": 0.006, "mode": "hold"}}}, inner)
    for k in range(8):
        c.update([0.1 * k, 0.0])
    seen = [s[0] for s in inner.seen]
    # reading k: q(0.1 k + 0.5) two periods late; held at the last good value during [4 ms, 6 ms)
    q = lambda x: 0.25 * round(x / 0.25)  # noqa: E731
    expected = [q(0.5), q(0.5), q(0.5), q(0.6), q(0.6), q(0.6), q(0.9), q(1.0)]
    np.testing.assert_allclose(seen, expected)


def test_noise_is_seeded_and_scaled_by_the_ideal_peak(spec):
    a = wrapped(spec, {"sensors": {"noise_fraction": 0.1}, "seed": 3}, peaks=np.array([2.0, 0.0]))
    b = wrapped(spec, {"sensors": {"noise_fraction": 0.1}, "seed": 3}, peaks=np.array([2.0, 0.0]))
    for _ in range(2000):
        a.update([0.0, 0.0])
        b.update([0.0, 0.0])
    sa = np.array(a.controller.seen)
    np.testing.assert_array_equal(sa, np.array(b.controller.seen))
    assert np.std(sa[:, 0]) == pytest.approx(0.2, rel=0.1)
    assert np.all(sa[:, 1] == 0.0)


@pytest.mark.slow
def test_end_stops_impact(spec, settings, records):
    """Without the stroke guard a strong drive hits the stops: the stroke stays near s_max, impacts are counted, the
    bumper pushes back; `end_stops: true` adds the stops to a device without them."""
    imp = Imperfections.from_dict({"end_stops": True})
    bare = Device(stroke_guard=False, end_stops=False)
    s = run_case(spec, records["kobe"], "lqr", Plant(), settings, imperfections=imp, device=bare).summary
    free = run_case(spec, records["kobe"], "lqr", Plant(), settings, device=bare).summary
    assert free["peak_tmd_stroke_m"] > 1.6 * 1.0 and free["peak_tmd_stroke_m"] > spec.stroke_limit_m
    assert s["stroke_impacts"] >= 1 and s["peak_bumper_force_N"] > 1e6
    assert s["peak_tmd_stroke_m"] < spec.stroke_limit_m * 1.1
    assert "crossval_note" in s
    # never engaged: still the analytic model
    p = run_case(spec, records["elcentro"], "passive", Plant(), settings, imperfections=imp, device=bare).summary
    assert p["stroke_impacts"] == 0 and p["crossval_max_rel_error"] < 1e-6


@pytest.mark.slow
def test_every_controller_survives_imperfections(spec, records):
    from controllers.base import default_comparison
    imp = Imperfections.from_dict({"sensors": {"noise_fraction": 0.01, "dropout": {"t1": 1.0, "t2": 2.0}},
                                   "actuator": {"lag_s": 0.01, "delay_s": 0.005}, "end_stops": True})
    st = SimSettings(duration=6.0)
    for c in default_comparison():
        if c in ("bound",):
            continue
        s = run_case(spec, records["northridge"], c, Plant(), st, imperfections=imp).summary
        assert all(math.isfinite(v) for v in s["peak_displacement_m"]), c
        assert s["peak_control_force_N"] <= spec.force_limit_N * (1 + 1e-12), c


def test_unstable_run_stops_as_partial(spec, records):
    s = run_case(spec, records["kobe"].scaled(10.0), "lqr", Plant(), SimSettings()).summary
    assert s["partial"] is True and s["stopped_at_s"] < 30
    assert "physical bound" in s["partial_reason"]
    assert all(math.isfinite(v) for v in s["peak_displacement_m"])
    p = run_case(spec, records["kobe"].scaled(10.0), "passive", Plant(), SimSettings()).summary
    assert p["partial"] is True


@pytest.mark.parametrize("raw, message", [
    ({"sensors": {"noise_std": -1}}, "at least 0"),
    ({"sensors": {"delay_periods": 1.5}}, "whole number"),
    ({"actuator": {"lag_s": float("nan")}}, "finite"),
    ({"actuator": {"delay_s": 1e9}}, "delay_s 1e[+]09 is more than 10 s"),
    ({"actuator": {"failure": {"t1": 1, "mode": "explode"}}}, "zero or hold"),
    ({"sensor": {}}, "unknown key"),
    ({"end_stops": "yes"}, "true or false"),
    ({"seed": -1}, "seed must be a finite number at least 0"),  # numpy's generators take none below 0
    ([1, 2], "mapping"),
])
def test_bad_imperfections(raw, message):
    with pytest.raises(UserError, match=message):
        Imperfections.from_dict(raw)


SCENARIOS = {
    "noise": {"sensors": {"noise_fraction": 0.01}},
    "bias": {"sensors": {"bias": 0.01}},
    "quantisation": {"sensors": {"quantum": 0.005}},
    "sensor delay": {"sensors": {"delay_periods": 5}},
    "dropout": {"sensors": {"dropout": {"t1": 1.0, "t2": 2.0, "mode": "hold"}}},
    "lag": {"actuator": {"lag_s": 0.01}},
    "actuator delay": {"actuator": {"delay_s": 0.005}},
    "rate limit": {"actuator": {"rate_limit_N_per_s": 1e7}},
    "failure": {"actuator": {"failure": {"t1": 1.5, "mode": "hold"}}},
    "end stops": {"end_stops": True},
}


QUAKES = ("elcentro", "northridge", "kobe", "hachinohe")


@pytest.mark.slow
@pytest.mark.parametrize("quake", QUAKES)
def test_each_imperfection_on_every_record(spec, records, quake):
    """Every controller of the default comparison under each imperfection alone, each pair once, on one of the four
    records in turn (pair i, j on record (i + j) mod 4: every controller and every imperfection meets every record;
    the first 3 s of each record, the strong motion of the near-fault ones): finite, within the force limit, never
    a non-finite force."""
    from controllers.base import default_comparison, lookup
    st = SimSettings(duration=3.0 if quake != "kobe" else 9.0)
    # no controller in a reference: nothing for a sensor or an actuator to corrupt
    controllers = [c for c in default_comparison() if not lookup(c).is_reference]
    for i, (label, raw) in enumerate(SCENARIOS.items()):
        imp = Imperfections.from_dict(raw)
        for j, c in enumerate(controllers):
            if (i + j) % len(QUAKES) != QUAKES.index(quake):
                continue
            s = run_case(spec, records[quake], c, Plant(), st, imperfections=imp).summary
            assert all(math.isfinite(v) for v in s["peak_displacement_m"]), (label, c)
            assert s["peak_control_force_N"] <= spec.force_limit_N * (1 + 1e-12), (label, c)
            assert s["imperfections"] is not None
