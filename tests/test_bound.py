"""The clairvoyant bounds: the LP optimum holds when replayed through MuJoCo, the certificate lies below it, and no
controller beats the certified value on its device (no tolerance: the certificate covers forces free at every
control period; the sweep over seven records is bound_sweep.py's, run by CI through `bench --sweep`). The replayed
history peaks above the LP's grid optimum between grid points, by at most 1/cos(w_max Delta / 2) - 1; its stroke
may pass s_max between grid points by at most STROKE_OVERSHOOT.
"""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from atmd_mujoco.bound import clairvoyant_bound
from atmd_mujoco.lp import real_modal_basis
from atmd_mujoco.case import run_case
from atmd_mujoco.device import Device
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant

STROKE_OVERSHOOT = 0.01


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
    res = run_case(small_spec, rec, "bound-ideal", Plant(), st)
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


@pytest.mark.slow
def test_certificate_below_the_optimum_below_the_replay(spec, records, tmp_path):
    """certified <= LP optimum <= the replay's peak, on both devices; the device's bound is the larger; the replay of
    the device's LP force keeps its stroke within s_max (1 + STROKE_OVERSHOOT) and is a force the actuator can
    produce (rate limit)."""
    rec = records["elcentro"]
    st = SimSettings(duration=12.0)
    out = {}
    for name in ("bound-ideal", "bound"):
        res = run_case(spec, rec, name, Plant(), st)
        s = res.summary
        b = s["bound"]
        assert b["certified_peak_roof_displacement_m"] <= b["lp_peak_roof_displacement_m"] <= s["peak_displacement_m"][-1]
        assert b["gap"] < 0.05
        assert s["crossval_max_rel_error"] < 1e-6
        out[name] = (b["certified_peak_roof_displacement_m"], s, res.hist)
    assert out["bound"][0] >= out["bound-ideal"][0]
    _, built, hist = out["bound"]
    assert built["peak_tmd_stroke_m"] <= spec.stroke_limit_m * (1 + STROKE_OVERSHOOT)
    dF = np.abs(np.diff(hist.force[:-1]))
    assert dF.max() <= spec.actuator_rate_limit_N_per_s * 1e-3 * (1 + 1e-9)


@pytest.mark.slow
def test_certificate_is_the_lagrangian_of_every_force_history(spec, records):
    """The certificate's pieces, checked by an independent route: its affine part g (one backward pass at the
    control period) against the forced response simulated forwards (statespace.simulate, the eigenbasis filters)
    for random forces; at the LP's own force the combination equals the LP optimum (complementary slackness: the
    constant is right); the stroke rows carry weight (Kobe's first 12 s use the whole stroke); and the least force
    term lies below g @ a for forces the actuator produces, here the command -sign(g) through its lag and rate
    limit."""
    from atmd_mujoco.bound import _least_force_term, solve_bound
    from atmd_mujoco.statespace import simulate, state_space
    from atmd_mujoco.structure import structural_matrices
    rec, dev = records["kobe"], Device()
    h = dt = 1e-3
    m_c, n = 20, 12000
    u_max = spec.force_limit_N
    alpha, r_step = 1.0 - math.exp(-dt / dev.lag(spec)), dev.rate_limit(spec) * dt / u_max
    sol = solve_bound(spec, Plant(), rec, h, n, dt, m_c, True, r_step, alpha, True)
    cert = sol.certificate
    assert np.abs(cert.w_roof).sum() <= 1 + 1e-12 and np.abs(cert.w_stroke).sum() > 1e-3
    ss, out = state_space(structural_matrices(spec, Plant(), with_tmd=True)), spec.outputs()
    ag, K, J = rec.ground_acceleration(h, n), len(cert.g), len(sol.roof_free)

    def on_grid(a):
        r = simulate(ss, h, ag[:K + 1], u=a)
        z = np.hstack([r.x, r.v])[m_c::m_c][:J]
        return z @ out.row("roof_displacement"), z @ out.row("stroke")
    rng = np.random.default_rng(0)
    for _ in range(3):
        a = rng.uniform(-u_max, u_max, K)
        roof, stroke = on_grid(a)
        forced = cert.w_roof @ (roof - sol.roof_free) + cert.w_stroke @ (stroke - sol.stroke_free)
        assert cert.g @ a == pytest.approx(forced, rel=1e-9, abs=1e-12 * np.abs(cert.g).sum() * u_max)
    roof, stroke = on_grid(sol.force)
    assert np.abs(stroke).max() <= spec.stroke_limit_m * (1 + 1e-9)
    assert cert.lagrangian(sol.force) == pytest.approx(sol.peak_m, rel=1e-6)
    assert cert.lagrangian(sol.force) <= np.abs(roof).max() * (1 + 1e-9)
    least = _least_force_term(cert.g, r_step, alpha)
    a, f = np.zeros(K), 0.0
    for k, c in enumerate(-np.sign(cert.g)):
        f += min(max(alpha * (c - f), -r_step), r_step)
        a[k] = f
    assert least <= cert.g @ a < 0
    assert sol.certified_m == pytest.approx(cert.const + u_max * least, rel=1e-12)
    assert sol.certified_m <= sol.peak_m


def test_a_short_sweep_passes_every_check_on_both_devices(spec):
    """The bound sweep (bound_sweep.py; CI runs it whole with `bench --sweep`) on El Centro's first 4 s and 11 s of
    free vibration: both bounds certified below every controller's peak, and every as-built check measured."""
    from atmd_mujoco.bound_sweep import bound_sweep, sweep_table
    rows = bound_sweep(spec, (("elcentro", 4.0, 11.0),), controllers=["lqr"], workers=2)
    assert [(r.device, r.controller) for r in rows] == [("as built", "lqr"), ("ideal device", "lqr")]
    assert all(not r.failures and r.gap >= 0 for r in rows), sweep_table(rows)
    built, ideal = rows
    assert ideal.bound_m < built.bound_m < built.peak_roof_m  # the ideal device can do more than the one built
    assert built.stroke_m <= spec.stroke_limit_m and built.impacts == 0 and built.crossval_rel <= 1e-6
    assert 0 < built.tail_rms_m <= built.tail_rms_limit_m and 0 < built.roof_acc_mps2 <= built.roof_acc_limit_mps2
    assert ideal.tail_rms_m is None and ideal.stroke_m is None  # the ideal device's runs: the bound only
    assert "every check passed" in sweep_table(rows)


def test_the_sweep_names_every_check_a_run_fails(spec, monkeypatch):
    """Each check of the sweep fails when its number is past its limit, and says which (the runs faked)."""
    import atmd_mujoco.bound_sweep as sweep
    numbers = {"bound": {"roof": 0.1, "bound": 0.1}, "bound-ideal": {"roof": 0.09, "bound": 0.09},
               "passive": {"tail_rms": 0.004, "roof_acc": 5.0}, "uncontrolled": {"tail_rms": 0.02, "roof_acc": 4.0},
               "lqr": {"roof": 0.095, "stroke": 1.6, "impacts": 2, "crossval": 3e-6, "end_stops": True,
                       "tail_rms": 0.009, "roof_acc": 4.5}}

    def fake(spec, record, name, device, duration_s):
        return {"bound": None, "stroke": 0.0, "impacts": 0, "crossval": 0.0, "end_stops": True, "tail_rms": 0.0,
                "roof_acc": 0.0, "roof": 0.2} | numbers[name]
    monkeypatch.setattr(sweep, "_case", fake)
    built, ideal = sweep.bound_sweep(spec, (("elcentro", 2.0, 5.0),), controllers=["lqr"])
    assert len(built.failures) == 6, built.failures
    for words in ("below the certified bound 10.000 cm", "beyond s_max", "2 end-stop impacts", "cross-check 3.0e-06",
                  "still moves 0.90 cm RMS 5 s after the record (limit 0.80)", "4.50 m/s2 above 4.40"):
        assert any(words in f for f in built.failures), (words, built.failures)
    assert ideal.failures == ()  # 0.095 m above the ideal device's 0.09
    assert "1 FAILED" in sweep.sweep_table([built, ideal])


def _plan(spec, rec, seconds: float, with_cuts: bool = False, **options):
    """The follower's LP (peak_lp) on the first `seconds` of rec, from rest (device as built, stroke limit 1.44 m),
    with or without the guard cuts; options go to peak_lp. Returns the LP and what a replay of it needs (a
    namespace: lp, guard, ss, ag, dt, F, alpha and the outputs' rows c_roof, c_stroke, c_rate)."""
    from atmd_mujoco.lp import GuardCuts, GuardPoints, peak_lp
    from atmd_mujoco.device import StrokeGuard
    from atmd_mujoco.statespace import simulate, state_space
    from atmd_mujoco.structure import structural_matrices
    dt, m_c, F = 1e-3, 20, spec.force_limit_N
    ss = state_space(structural_matrices(spec, Plant(), with_tmd=True))
    out = spec.outputs()
    c_roof, c_stroke, c_rate = out.row("roof_displacement"), out.row("stroke"), out.row("stroke_rate")
    ag = rec.ground_acceleration(dt, int(round(seconds / dt)))
    free = simulate(ss, dt, ag)
    J = (len(ag) - 1) // m_c
    z = np.hstack([free.x[m_c::m_c], free.v[m_c::m_c]])[:J]
    dev = Device()
    lag, rate = dev.lag(spec), dev.rate_limit(spec)
    alpha = 1 - math.exp(-dt / lag)
    guard = StrokeGuard(spec, lag, rate)
    cuts = GuardCuts(guard, c_stroke, c_rate) if with_cuts else None
    lp = peak_lp(ss, dt, m_c, z @ c_roof, z @ c_stroke, F, 1.44, rate * dt / F, alpha, True, c_roof=c_roof,
                 c_stroke=c_stroke, guard=cuts, guard_at=GuardPoints(z, ag[m_c::m_c][:J], 0), **options)
    return SimpleNamespace(lp=lp, guard=guard, ss=ss, ag=ag, dt=dt, F=F, alpha=alpha, c_roof=c_roof,
                           c_stroke=c_stroke, c_rate=c_rate)


def _guard_cut_periods(spec, rec, seconds: float, with_cuts: bool):
    """The LP's plan (_plan) replayed through the analytic model: its grid peak, the number of control periods in
    which the stroke guard (StrokeGuard.limit, given the follower's command: the one whose lagged response is the
    plan) changes it, and its largest stroke."""
    from atmd_mujoco.statespace import simulate
    p = _plan(spec, rec, seconds, with_cuts)
    F, alpha, guard = p.F, p.alpha, p.guard
    f = p.lp.force
    r = simulate(p.ss, p.dt, p.ag[:len(f) + 1], f)
    zz = np.hstack([r.x, r.v])
    s, v, a_roof = zz @ p.c_stroke, zz @ p.c_rate, r.a_abs[:, int(np.argmax(p.c_roof))]
    cut = 0
    for k in range(1, len(f)):
        u = float(np.clip(f[k - 1] + (f[k] - f[k - 1]) / alpha, -F, F))
        cut += abs(guard.limit(u, s[k], v[k], f[k - 1], a_roof[k]) - u) > 1.0
    return p.lp.peak_m, cut, np.abs(s).max()


@pytest.mark.slow
def test_lp_iteration_limits_stop_or_solve_alike(spec, records):
    """The follower's LP is limited by iteration counts (LPIterations), not wall time, so that it fails or solves
    the same way on any machine: too few and every HiGHS attempt stops (ArithmeticError: the follower keeps its
    last plan); mpc.yaml's and the optimum is the unlimited one, to the last digit."""
    from atmd_mujoco.lp import LPIterations
    from controllers.mpc import PARAMS
    from controllers.params import load_params
    free = _plan(spec, records["kobe"], 6.0).lp
    shipped = LPIterations(*load_params("mpc", PARAMS)["lp_iterations"])
    limited = _plan(spec, records["kobe"], 6.0, iterations=shipped).lp
    assert limited.peak_m == free.peak_m and np.array_equal(limited.force, free.force)
    with pytest.raises(ArithmeticError, match="[Ii]teration limit"):
        _plan(spec, records["kobe"], 6.0, iterations=LPIterations(2, 2))


@pytest.mark.slow
def test_interior_point_fallback_gives_the_optimum(spec, records, monkeypatch, tmp_path):
    """When both interior-point attempts with crossover fail (as on Hachinohe's first plan from rest, whose
    crossover clean-up runs past its limit, and its model 1 bound), the LP falls back to the presolved IPM without
    crossover before the simplex: the same optimum to HiGHS's tolerances and a plan within the force limit; the
    bound's certificate from its interior duals is still below the optimum and as tight."""
    import atmd_mujoco.bound as bound
    import atmd_mujoco.lp as lp
    from atmd_mujoco.lp import LPIterations
    limits = LPIterations(1000, 20000)
    vertex = _plan(spec, records["kobe"], 8.0, iterations=limits).lp
    real, methods = bound.linprog, []

    def ipm_fails(*args, method, **kwargs):
        methods.append(method)
        if method == "highs-ipm":
            return SimpleNamespace(status=4, message="HiGHS Status 4: Solve error")
        return real(*args, method=method, **kwargs)

    monkeypatch.setattr(lp, "linprog", ipm_fails)
    interior = _plan(spec, records["kobe"], 8.0, iterations=limits).lp
    assert methods == ["highs-ipm", "highs-ipm"]  # the simplex never ran: the interior point solved it
    assert vertex.peak_m > 0.02
    assert interior.peak_m == pytest.approx(vertex.peak_m, rel=1e-5)
    assert np.abs(interior.force).max() <= spec.force_limit_N * (1 + 1e-6)
    assert not np.array_equal(interior.force, vertex.force)  # it is the other solver's answer
    monkeypatch.setattr(lp, "linprog", real)
    st = SimSettings(duration=8.0)  # the strong motion begins near 6 s
    rec = records["kobe"]

    def kobe_bound(name):
        return clairvoyant_bound(spec, Plant(), rec, st.physics_dt, st.n_steps(rec), device=Device(),
                                 control_dt=st.control_dt, cache_dir=tmp_path / name)
    at_vertex = kobe_bound("vertex")
    monkeypatch.setattr(lp, "linprog", ipm_fails)  # the LP's attempts
    monkeypatch.setattr(bound, "linprog", ipm_fails)  # and the certificate's force term
    methods.clear()
    inside = kobe_bound("interior")  # no iteration limits (the bound's call): the same fallback
    assert methods == ["highs-ipm", "highs-ipm", "highs-ds"]  # that simplex is the certificate's force term
    assert at_vertex.peak_roof_m > 0.02
    assert inside.peak_roof_m == pytest.approx(at_vertex.peak_roof_m, rel=1e-5)
    assert inside.certified_m <= inside.peak_roof_m
    assert inside.certified_m == pytest.approx(at_vertex.certified_m, rel=1e-3)
    # and on an LP without equality rows, the optimum and the duals linprog reports
    A, b, c = np.random.default_rng(0).normal(size=(30, 10)), np.linspace(1, 2, 30), np.linspace(-1, 1, 10)
    ref = real(c, A_ub=A, b_ub=b, bounds=[(-1, 1)] * 10, method="highs-ds")
    got = lp._ipm_interior(c, A, b, None, None, [(-1, 1)] * 10, None)
    assert got.status == 0 and got.fun == pytest.approx(ref.fun, rel=1e-7)
    assert np.allclose(got.ineqlin.marginals, ref.ineqlin.marginals, atol=1e-6)


@pytest.mark.slow
def test_guard_cuts_make_a_plan_the_stroke_guard_passes(spec, records):
    """The LP with GuardCuts plans a force the stroke guard never changes, at every control period (not only at
    the grid points where the cuts stand), where the plain LP's plan would be cut; it costs peak roof (Kobe's
    first 8 s: 3.28 -> 4.35 cm, stroke 1.41 -> 1.18 m)."""
    plain_peak, plain_cut, plain_stroke = _guard_cut_periods(spec, records["kobe"], 8.0, False)
    peak, cut, stroke = _guard_cut_periods(spec, records["kobe"], 8.0, True)
    assert plain_cut > 100 and cut == 0
    assert peak > plain_peak and stroke < plain_stroke
