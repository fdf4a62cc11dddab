"""OSAC and AT2NF, part by part, on small known cases, and closed loop."""
import dataclasses
import math

import numpy as np
import pytest

from atmd_mujoco.case import run_case
from atmd_mujoco.device import IDEAL, Device
from atmd_mujoco.imperfections import Imperfections
from atmd_mujoco.sim import SimSettings, building_model, simulate
from atmd_mujoco.spec import Plant
from atmd_mujoco.statespace import discretise, state_space
from atmd_mujoco.structure import structural_matrices
from controllers.at2nf import PARAMS as AT2NF_PARAMS
from controllers.at2nf import AT2NF, MLPIdentifier, ekf_step, mirror_tying, nie_tan
from controllers.base import ControlContext
from controllers.osac import PARAMS as OSAC_PARAMS
from controllers.osac import OSAC
from controllers.params import load_params


def test_mlp_learns_a_linear_map():
    rng = np.random.default_rng(0)
    mlp = MLPIdentifier(3, 8, eta=0.05, rng=np.random.default_rng(1), scale=0.3)
    a = np.array([0.3, -0.2, 0.1])
    for _ in range(20000):
        U = np.append(rng.uniform(-1, 1, 2), 1.0)
        mlp.train(U, float(a @ U))
    test = [np.append(rng.uniform(-1, 1, 2), 1.0) for _ in range(200)]
    err = max(abs(mlp.predict(U) - a @ U) for U in test)
    assert err < 0.02


def test_mlp_jacobian_equals_finite_difference():
    mlp = MLPIdentifier(4, 6, eta=0.1, rng=np.random.default_rng(2), scale=0.8)
    U = np.array([0.3, -0.5, 0.2, 1.0])
    h = 1e-6
    for j in range(3):
        Up, Um = U.copy(), U.copy()
        Up[j] += h
        Um[j] -= h
        fd = (mlp.predict(Up) - mlp.predict(Um)) / (2 * h)
        assert mlp.jacobian(U, j) == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_mlp_gradient_step_matches_the_rule():
    mlp = MLPIdentifier(2, 2, eta=0.5, rng=np.random.default_rng(3))
    W1, w2 = mlp.W1.copy(), mlp.w2.copy()
    U, y = np.array([0.4, 1.0]), 0.7
    net = W1 @ U
    o = (1 - np.exp(-net)) / (1 + np.exp(-net))
    e = y - w2 @ o
    gp = 0.5 * (1 - o**2)
    assert mlp.train(U, y) == pytest.approx(e)
    np.testing.assert_allclose(mlp.w2, w2 + 0.5 * e * o)
    np.testing.assert_allclose(mlp.W1, W1 + 0.5 * e * np.outer(gp * w2, U))


def test_mlp_step_uses_the_clipped_error_and_reports_the_true_one():
    a, b = (MLPIdentifier(2, 3, eta=0.5, rng=np.random.default_rng(4)) for _ in range(2))
    U = np.array([0.4, 1.0])
    y0 = a.predict(U)
    assert a.train(U, y0 + 10.0, e_clip=1.0) == pytest.approx(10.0)  # the error reported is the true one
    b.train(U, y0 + 1.0)  # the step taken is the one for an error of exactly the clip
    np.testing.assert_allclose(a.W1, b.W1)
    np.testing.assert_allclose(a.w2, b.w2)


def test_mirror_tying_makes_the_fuzzy_output_odd():
    grid = np.array([-1.0, 0.0, 1.0])
    centres = np.array([(p, q) for p in grid for q in grid])
    S = mirror_tying(centres)
    assert S.shape == (9, 4)  # four mirror pairs, the centre rule tied to nothing
    np.testing.assert_array_equal(S[4], 0.0)
    w = S @ np.random.default_rng(5).normal(size=4)
    for X in ([0.3, -0.7], [1.2, 0.4], [0.0, 0.0]):
        X = np.array(X)
        assert w @ nie_tan(X, centres, 0.5, 1.1) == pytest.approx(-(w @ nie_tan(-X, centres, 0.5, 1.1)), abs=1e-15)


def test_nie_tan_hand_computed():
    centres = np.array([[0.0, 0.0], [1.0, 0.0]])
    X = np.array([0.5, 0.0])
    # |X - c|^2 = 0.25 for both rules: equal firing, z = (0.5, 0.5)
    np.testing.assert_allclose(nie_tan(X, centres, 0.5, 1.0), [0.5, 0.5])
    X = np.array([0.0, 0.0])
    fu = np.array([1.0, math.exp(-1.0)])
    fl = np.array([1.0, math.exp(-1.0 / 0.25)])
    np.testing.assert_allclose(nie_tan(X, centres, 0.5, 1.0), (fu + fl) / (fu + fl).sum())


def test_one_ekf_step_by_hand():
    w = np.array([0.1, -0.2])
    P = np.array([[2.0, 0.5], [0.5, 1.0]])
    phi = np.array([0.3, -0.1])
    y, R, Q = 0.4, 0.05, np.eye(2) * 0.01
    Pphi = np.array([2 * 0.3 - 0.5 * 0.1, 0.5 * 0.3 - 0.1])  # [0.55, 0.05]
    K = Pphi / (R + 0.3 * 0.55 - 0.1 * 0.05)
    w1, P1 = ekf_step(w, P, phi, y, R, Q)
    np.testing.assert_allclose(w1, w - K * y)
    np.testing.assert_allclose(P1, P - np.outer(K, phi @ P) + Q)


def osac_params(**kw):
    p = dict(load_params("osac", OSAC_PARAMS))
    p.update(kw)
    return p


def test_sac_gain_updates_for_a_known_error(spec):
    """Constant output y_p = -e: K_I integrates gamma_I e^2 - sigma K_I, u = u_max (K_I + gamma_p e^2) e."""
    c = OSAC(osac_params(sensors=["disp_roof"], refs=[1.0], blend=[1.0], gamma_I=2.0, gamma_p=0.5, sigma=0.1),
             ekf=False)
    c.reset(ControlContext(1e-3, 1e9, spec))  # a huge force limit: no saturation
    e, dt, K_I = 0.3, 1e-3, 0.0
    for k in range(100):
        u = c.update(np.array([-e]))  # x = -e, so y_p = -blend x = e and e_y = y_m - y_p = -e
        assert u == pytest.approx(1e9 * (K_I + 0.5 * (-e) ** 2) * (-e), rel=1e-12)
        K_I += dt * (2.0 * e**2 - 0.1 * K_I)
    assert c.K_I[0] == pytest.approx(K_I, rel=1e-12)


def test_osac_ekf_really_tunes(spec, records):
    st = SimSettings(duration=15.0)
    res = run_case(spec, records["elcentro"], "osac", Plant(), st)
    sig = res.hist.signals
    for name in ("gamma_I", "gamma_p", "sigma"):
        assert sig[name].max() > 1.2 * sig[name].min(), name
    fixed = run_case(spec, records["elcentro"], "sac-fixed", Plant(), st).hist.signals
    assert np.ptp(fixed["gamma_I"]) == 0.0


@pytest.mark.slow  # 25 s of Kobe (AT2NF's closed loop stays in the quick subset on the small plant)
def test_at2nf_jacobian_learns_the_physical_sign(spec, records):
    """After the strong motion the identifier's Jacobian says what physics says: a positive force (TMD pushed +x,
    roof pulled -x) lowers the roof displacement."""
    st = SimSettings(duration=25.0)
    res = run_case(spec, records["kobe"], "at2nf", Plant(), st)
    sig = res.hist.signals
    late = res.hist.signal_t > 15.0
    assert np.median(sig["jacobian_m_per_N"][late]) < 0
    # and its size: against the exact response of the roof to a force held over one identification period (the
    # nominal model, discretised), the identifier, trained on noisy closed-loop data, finds 25 to 90 % of it
    T_id = load_params("at2nf", AT2NF_PARAMS)["T_id"]
    exact = discretise(state_space(structural_matrices(spec, Plant(), True)), T_id).Gu[spec.n_floors - 1]
    after = res.hist.signal_t > 3.0
    assert 0.15 < np.median(sig["jacobian_smoothed_m_per_N"][after]) / exact < 1.5
    peak = np.abs(res.hist.disp[:, 10]).max()
    assert np.sqrt(np.mean(sig["identifier_error_m"][late] ** 2)) < 0.05 * peak


def test_adaptive_controllers_are_reproducible_and_start_fresh(spec, records):
    st = SimSettings(duration=5.0)
    bm = building_model(spec, Plant(), True, st)
    c = AT2NF()
    a = simulate(bm, records["kobe"], st, c).force
    b = simulate(bm, records["kobe"], st, c).force  # the same object, reset by the loop
    np.testing.assert_array_equal(a, b)


def _runs(spec, records, names, device):
    """Each record's first 15 s: every floor's peak of every run here is in its first 10.2 s (the same peaks as over
    the whole record)."""
    out = {}
    for quake, rec in records.items():
        for name in names:
            s = run_case(spec, rec, name, Plant(), SimSettings(duration=15.0), device=device).summary
            d = np.asarray(s["peak_displacement_m"][:spec.n_floors])
            out[quake, name] = (d[-1], d.mean(), s)
    return out


@pytest.fixture(scope="module")
def nominal_runs(spec, records):
    """Peak roof displacement and floor-average peak displacement of every record under the adaptive controllers
    and the passive TMD, on the device as built."""
    return _runs(spec, records, ("passive", "osac", "at2nf"), Device())


@pytest.fixture(scope="module")
def ideal_device_runs(spec, records):
    """AT2NF and its PID alone on the ideal device, where the ablation of issue #3 was measured. On the device as
    built the actuator's 20 ms lag equals the identifier's period and the network's gain over its PID shrinks
    (roof ratio 0.87 / 1.00 / 1.00 / 0.99 on the four records): reported, not pinned."""
    return _runs(spec, records, ("at2nf", "at2nf-pid"), IDEAL)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["osac", "at2nf"])
@pytest.mark.parametrize("quake", ["elcentro", "northridge", "kobe", "hachinohe"])
def test_adaptive_controllers_beat_the_passive_tmd(nominal_runs, spec, quake, name):
    roof, average, s = nominal_runs[quake, name]
    passive_roof, passive_average, _ = nominal_runs[quake, "passive"]
    assert roof < 0.95 * passive_roof
    assert average < 0.95 * passive_average
    assert s["peak_control_force_N"] <= spec.force_limit_N * (1 + 1e-12)
    assert s["fallback"] is None


@pytest.mark.slow
def test_at2nf_fuzzy_part_contributes(ideal_device_runs):
    """The ablation: AT2NF against its PID alone (same dither, same seed). The network must improve the peak roof
    displacement on most records (by 8 %) and cost no more than 5 % on any. Seed 0 gives 0.86, 0.97, 0.85, 0.80;
    the bounds hold for each of the seeds 0-7 (El Centro's worst is 0.87, Northridge's 1.03)."""
    ratios = {q: ideal_device_runs[q, "at2nf"][0] / ideal_device_runs[q, "at2nf-pid"][0]
              for q in ("elcentro", "northridge", "kobe", "hachinohe")}
    assert sum(r < 0.92 for r in ratios.values()) >= 3, ratios
    assert max(ratios.values()) < 1.05, ratios


@pytest.mark.slow
def test_at2nf_degrades_gracefully_with_noisy_sensors_and_a_slow_actuator(spec, records):
    """The robustness study's "realistic" hardware (1 % sensor noise, 10 ms actuator lag, 5 ms delay, end stops).
    The noise can fool the identifier about the Jacobian's sign; the EKF must then hold still rather than learn
    positive feedback (it did: 32.9 cm on El Centro, against 14.7 cm for the bare building). On the device as built
    (20 ms lag, rate limit, guard) the network holds still and AT2NF is its PID (8.532 against 8.531 cm)."""
    imp = Imperfections.from_dict({"sensors": {"noise_fraction": 0.01}, "actuator": {"lag_s": 0.01, "delay_s": 0.005},
                                   "end_stops": True, "seed": 1})
    roof = {name: run_case(spec, records["elcentro"], name, Plant(), SimSettings(), imperfections=imp)
            .summary["peak_displacement_m"][-1] for name in ("at2nf", "at2nf-pid")}
    assert roof["at2nf"] < 1.01 * roof["at2nf-pid"], roof


class PoisonedAT2NF(AT2NF):
    """AT2NF whose identifier weight turns non-finite at step `at` (a stand-in for an exploding weight)."""
    at = 2000

    def update(self, y):
        if self.k == self.at:
            self.mlp.W1[0, 0] = math.nan
        return super().update(y)


def test_at2nf_detects_non_finite_weights_and_falls_back(spec, records):
    st = SimSettings(duration=4.0)
    hist = simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, PoisonedAT2NF())
    # step 2000 begins an identification period (every 20 steps): the poisoned weight is used and caught at once
    assert hist.fallback.time_s == pytest.approx(2.0)
    assert "at2nf" in hist.fallback.reason and "passive" in hist.fallback.reason
    after = hist.t > 2.001
    assert np.all(hist.force[after] == 0.0)
    assert np.all(np.isfinite(hist.disp))


@pytest.mark.slow
def test_at2nf_stays_stable_when_it_learns_for_long(spec, records):
    """Three Hachinohe records in a row (108 s of learning), then 20 s of free vibration: the network's weights stay
    in their box, the peaks do not grow from one repetition to the next, and the building comes to rest (no limit
    cycle from a greedy, ever-stiffer network)."""
    rec = records["hachinohe"]
    long = dataclasses.replace(rec, name="hachinohe-x3", accel=np.concatenate([rec.accel] * 3))
    st = SimSettings(duration=long.duration + 20.0)
    c = AT2NF()
    hist = simulate(building_model(spec, Plant(), True, st), long, st, c)
    assert hist.fallback is None
    assert np.all(np.abs(c.theta) <= c.p["weight_max"])
    x, t = hist.disp[:, spec.n_floors - 1], hist.t
    peaks = [np.abs(x[(t >= a) & (t < a + rec.duration)]).max() for a in (0.0, rec.duration, 2 * rec.duration)]
    assert peaks[1] < 1.05 * peaks[0] and peaks[2] < 1.05 * peaks[0]
    assert np.sqrt(np.mean(x[t > t[-1] - 10.0] ** 2)) < 0.003  # m, against ~20 mm during the records


@pytest.mark.parametrize("name", ["osac", "at2nf"])
def test_closed_loop_on_a_small_plant(small_spec, records, name):
    rec = records["elcentro"].scaled(pga_g=0.3)
    st = SimSettings(duration=15.0)
    bare = run_case(small_spec, rec, "uncontrolled", Plant(), st).summary
    s = run_case(small_spec, rec, name, Plant(), st).summary
    assert s["fallback"] is None
    assert s["peak_control_force_N"] <= small_spec.force_limit_N * (1 + 1e-12)
    assert s["peak_displacement_m"][-1] < 0.9 * bare["peak_displacement_m"][-1]
    assert s["crossval_max_rel_error"] < 1e-6
