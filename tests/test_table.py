"""The printed comparison: its order, widths, the bound's certified value, the stroke marks, the header's building
lines, the sign warning's decision, and the bound's replay cross-check."""
import numpy as np
import pytest

from dataclasses import replace

from atmd_mujoco.results import Damage
from atmd_mujoco.table import WIDTH, comparison_table, fit, floors_table, wrapped_at_commas
from summaries import run_of

AS_BUILT = {"label": "as built", "stroke_guard": True, "end_stops": True}
IDEAL = {"label": "ideal device", "stroke_guard": False, "end_stops": False}


def row(name, roof, stroke=0.5, device=AS_BUILT, bound=None, partial=False, red=None, unc_roof=0.2):
    red = 100 * (1 - roof / unc_roof) if red is None else red
    return run_of(**{"controller": name, "peak_displacement_m": [roof / 2, roof], "reduction": {
        "displacement": [red, red], "displacement_mean": red}, "peak_drift_m": [roof / 2, roof / 2],
        "peak_base_shear_N": 5e6, "peak_abs_acceleration_mps2": [3.0, 4.0], "peak_control_force_N": 1.1e6,
        "peak_tmd_stroke_m": stroke, "stroke_exceeded": None if stroke is None else stroke > 1.5,
        "stroke_guard_active_s": 0.1, "crossval_max_rel_error": 1e-9, "partial": partial, "device": device,
        **({"bound": bound} if bound else {})})


def bound(certified, lp, device="as built", stroke_limited=True, elastic=False):
    return {"device": device, "certified_peak_roof_displacement_m": certified, "lp_peak_roof_displacement_m": lp,
            "gap": (lp - certified) / lp, "grid_s": 0.02, "stroke_limited": stroke_limited,
            **({"elastic_reference": True} if elastic else {})}


def comparison():
    return [row("uncontrolled", 0.2, stroke=None), row("lqr", 0.09), row("osac", 0.12),
            row("bound-ideal", 0.0134, stroke=6.884, device=IDEAL, bound=bound(0.0130, 0.0131, "ideal device", False)),
            row("passive", 0.15), row("bound", 0.0962, stroke=1.502, bound=bound(0.0956, 0.0958)),
            row("mpc", 0.08), row("unstable", 0.01, partial=True)]


def body(text):
    """The table's rows: name -> cells."""
    lines = text.splitlines()
    return {line[:22].strip(): line[22:].split() for line in lines[3:] if line[:1].strip() and line[23:24] == " "
            and "." in line[22:]}


def test_references_first_then_controllers_by_peak_roof_the_best_marked():
    lines = comparison_table(comparison()).splitlines()
    names = [line[:22].strip() for line in lines[3:11]]
    assert names == ["uncontrolled", "passive", "bound", "bound-ideal", "mpc *", "lqr", "osac", "unstable"]
    assert any(line.startswith("*: the least peak roof of the controllers (mpc)") for line in lines)


def test_bound_rows_show_the_certified_roof_and_the_replay_beside_it():
    table = comparison_table(comparison())
    head = table.splitlines()[0].split()
    cells = body(table)
    at = {h: i for i, h in enumerate(head[1:])}
    assert cells["bound"][at["roof"]] == "9.56" and cells["bound"][at["replay"]] == "9.62"
    assert cells["bound"][at["red."]] == "52.2"  # the certified value's reduction: 1 - 9.56 / 20
    assert cells["lqr"][at["roof"]] == "9.00" and cells["lqr"][at["replay"]] == "-"
    assert cells["bound"][at["stroke"]] == "1.502g"  # past s_max between the LP's grid points, said in its note
    assert cells["bound-ideal"][at["stroke"]] == "6.884u"  # the ideal device: unlimited, no violation
    flat = " ".join(table.split())  # the notes, unwrapped
    assert "between the LP's 20 ms grid points" in flat and "stroke is unlimited (u)" in flat


def test_stroke_beyond_s_max_on_a_real_device_is_a_violation():
    cells = body(comparison_table([row("uncontrolled", 0.2, stroke=None), row("lqr", 0.09, stroke=1.53)]))
    assert cells["lqr *"][-3] == "1.530!"
    free = row("lqr", 0.09, stroke=1.53, device=IDEAL)  # --ideal-device: no end stops, no guard
    assert body(comparison_table([row("uncontrolled", 0.2, stroke=None), free]))["lqr *"][-3] == "1.530u"


def test_long_names_and_negative_values_keep_every_column_in_place():
    name = "policy:/home/someone/experiments/2026/wrong_sign_policy.py:wrong_velocity_feedback"
    runs = comparison() + [row(name, 0.63, red=-214.1), row("mpc-preview-id:whole", 0.085, red=-12345.6)]
    table = comparison_table(runs)
    lines = table.splitlines()
    assert max(map(len, lines)) <= WIDTH
    head = lines[0]
    rows = lines[3:3 + len(runs)]
    assert all(len(r) == len(head) for r in rows)  # fixed widths: every row as long as the header
    ends = [i for i in range(22, len(head)) if head[i] != " " and (i + 1 == len(head) or head[i + 1] == " ")]
    for r in rows:  # every cell right-aligned on its header's last character
        assert all(r[i] != " " for i in ends), r
    shown = next(r for r in rows if r.startswith("policy:"))[:22].strip()
    assert len(shown) <= 20 and shown.endswith("feedback") and f"{shown} = {name}" in " ".join(table.split())
    assert "mpc-preview-id:whole" in [r[:22].strip() for r in rows]
    assert shown == "policy:...ity_feedback"[:len(shown)] or shown.startswith("policy:...")
    assert body(table)[shown][2:4] == ["-215.0", "-214.1"]
    assert body(table)["mpc-preview-id:whole"][3] == "-12346"  # floors: a decimal dropped, the column kept


def test_fit():
    assert fit(-214.1, 1, 6) == "-214.1" and fit(-214.1, 1, 5) == "-214" and fit(-12345.6, 1, 5) == "-1e4"
    assert fit(123456.0, 2, 6) == "123456" and fit(1.23e7, 2, 6) == "1.23e7" and fit(1.23e7, 2, 5) == "1.2e7"
    assert fit(-0.01, 1, 5) == "0.0"


def test_yielding_building_names_its_elastic_references_and_fits_120_columns():
    from atmd_mujoco.spec import load_spec
    spec = load_spec("pourzeynali_11story_inelastic")
    runs = [replace(r, damage=Damage([2.0, 5.1], [0.001, -0.0123], [0.0, 0.0], 11),
                    bound=r.bound and replace(r.bound, elastic_reference=True)) for r in comparison()]
    table = comparison_table(runs, spec)
    names = [line[:22].strip() for line in table.splitlines()[3:11]]
    assert names[:4] == ["uncontrolled", "passive", "elastic-ref", "elastic-ref-ideal"]
    assert "replay" not in table.splitlines()[0]  # no certified value on this building: the roof is the replay's
    assert body(table)["elastic-ref"][0] == "9.62"
    assert "elastic reference, not a bound" in " ".join(table.split()) and max(map(len, table.splitlines())) <= WIDTH


def test_floors_table_in_the_same_order_within_120_columns():
    runs = comparison() + [row("policy:/a/very/long/path/to/some_policy.py:act", 0.3)]
    text = floors_table(runs)
    assert max(map(len, text.splitlines())) <= WIDTH
    assert text.splitlines()[0].split()[1::2][:4] == ["uncontrolled", "passive", "bound", "bound-ideal"]


def test_device_line_breaks_between_parts_only():
    text = wrapped_at_commas("device: as built (force limit 1114 kN, stroke guard to 1.45 m, end stops at +-1.5 m, "
                             "actuator lag 20 ms, rate limit 11.1 MN/s, and a few more words to pass 120 columns)")
    assert "11.1 MN/s" in text and max(map(len, text.splitlines())) <= WIDTH and len(text.splitlines()) == 2


def test_header_prints_the_first_three_periods_and_the_tuning():
    from atmd_mujoco.header import building_lines
    from atmd_mujoco.spec import load_spec, make_plant
    periods, tuning = building_lines(load_spec(), make_plant("nominal"))
    assert periods == "periods of modes 1-3: 0.956 0.325 0.200 s without the TMD, 1.083 0.850 0.323 s with it"
    assert "mass ratio 3.00 %, frequency ratio 1.000 to mode 1 (1.046 Hz), damping ratio 7.00 %" in tuning
    lab = building_lines(load_spec("spencer_amd_3story"), make_plant("nominal"))
    assert lab[0].startswith("periods of modes 1-3: 0.172 0.057 0.035 s without the AMD") and len(lab[0]) <= 120
    assert "mass ratio 2.29 %, no spring" in lab[1]
    tower = building_lines(load_spec("tower_20story_2dampers"), make_plant("nominal"))
    assert "frequency ratio 0.991 to mode 2" in tower[2] and "(rule den_hartog)" in tower[2]


def test_sign_warning_only_when_the_negated_controller_does_better():
    from atmd_mujoco.checks import worse_than_passive
    passive = row("passive", 0.10)
    runs = [passive, row("wrong", 0.30), row("poor", 0.12), row("fine", 0.09)]
    negated = {"wrong": 0.08, "poor": 0.50, "fine": 0.0}
    asked = []
    (w,) = worse_than_passive(runs, passive, lambda r: asked.append(r.controller) or negated[r.controller])
    assert w.startswith("wrong makes the peak roof displacement 200 % worse") and "negated 8.00 cm" in w
    assert asked == ["wrong", "poor"]  # only the runs more than 5 % worse than passive are re-run


def wrong_sign(obs):
    """Roof velocity feedback with the sign read the wrong way round (pushes the roof with its motion)."""
    return np.array([-2.0e6 * obs["roof_velocity"][0]])


@pytest.mark.slow
def test_a_wrong_signed_controller_warns_and_osac_on_a_2hz_sine_does_not():
    from atmd_mujoco.case import run_case
    from atmd_mujoco.checks import negated_roof_m, worse_than_passive
    from atmd_mujoco.device import Device
    from atmd_mujoco.records import Record, load_record
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import load_spec, make_plant
    spec, plant = load_spec(), make_plant("nominal")
    t = np.arange(0, 20, 0.01)
    cases = [(load_record("elcentro"), 3.0, "policy:tests.test_table:wrong_sign", 1),
             (Record("sine_2hz", 0.3 * 9.80665 * np.sin(2 * np.pi * 2 * t), 0.01, "synthetic", "-", "-", "0"), None,
              "osac", 0)]
    for record, duration, name, warned in cases:
        settings = SimSettings.for_building(spec, duration=duration)
        job = (spec, record, name, plant, settings, 0, None, Device())
        runs = [run_case(*job[:2], c, *job[3:]).run for c in ("passive", name)]
        assert runs[1].roof_m > 1.05 * runs[0].roof_m  # both are examined
        out = worse_than_passive(runs, runs[0], lambda r: negated_roof_m(job))
        assert len(out) == warned, out
    # osac on the sine: 9.61 cm against passive's 7.89, negated 50.1 cm: a poor controller there, not a wrong sign


def test_bound_replay_cross_check_on_the_lab_model(monkeypatch):
    """The ideal bound's bang-bang force rings the lab model's third mode: RK4's error falls as h^4, so the replay
    at a quarter of the step is 256 times closer to the exact model (the default command's Northridge: 7.1e-7 of
    the peak roof at the building's 0.2 ms, 2.7e-9 at 0.05 ms; these 2 s: 7.7e-7 and 3.0e-9)."""
    import atmd_mujoco.case as case
    from atmd_mujoco.records import load_record
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import load_spec, make_plant
    spec, plant = load_spec("spencer_amd_3story"), make_plant("nominal")
    record = load_record("northridge").time_scaled(spec.record_time_scale)
    settings = SimSettings.for_building(spec, duration=2.0)
    err = {}
    for substeps in (1, case.REPLAY_SUBSTEPS):
        monkeypatch.setattr(case, "REPLAY_SUBSTEPS", substeps)
        r = case.run_case(spec, record, "bound-ideal", plant, settings).summary
        err[substeps] = r["crossval_max_rel_error"]
        assert r["settings"]["physics_dt"] == pytest.approx(spec.physics_dt_s / substeps)
    assert err[4] < 1e-8 and err[1] / err[4] > 100, err


@pytest.mark.slow
def test_bound_replay_cross_check_on_the_yielding_building(monkeypatch):
    """On the yielding building the bang-bang force multiplies the stories' velocity reversals, where the Bouc-Wen
    law's |v| costs RK4 its order (about h^2): a quarter of the step brings the replay several times closer to the
    reference (these 10 s of El Centro: 2.1e-5 at the building's 1 ms, past the tolerance of 1e-5, and 9.0e-7 at
    0.25 ms)."""
    import atmd_mujoco.case as case
    from atmd_mujoco.records import load_record
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import load_spec, make_plant
    spec, plant = load_spec("pourzeynali_11story_inelastic"), make_plant("nominal")
    settings = SimSettings.for_building(spec, duration=10.0)
    err = {}
    for substeps in (1, case.REPLAY_SUBSTEPS):
        monkeypatch.setattr(case, "REPLAY_SUBSTEPS", substeps)
        err[substeps] = case.run_case(spec, load_record("elcentro"), "bound-ideal", plant, settings).summary[
            "crossval_max_rel_error"]
    assert err[4] < 1e-6 and err[1] / err[4] > 4, err
