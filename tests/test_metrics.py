import dataclasses

import numpy as np
import pytest

from atmd_mujoco.metrics import base_shear, drifts, reductions, response_metrics
from atmd_mujoco.sim import Histories
from atmd_mujoco.spec import BuildingSpec


def small_history():
    t = np.arange(4) * 0.1
    disp = np.array([[0, 0, 0], [0.01, 0.03, 0.1], [-0.02, -0.01, -0.2], [0.0, 0.02, 0.05]])  # 2 floors + TMD
    acc = np.array([[0, 0, 0], [1.0, 2.0, 5.0], [-3.0, 1.0, -4.0], [0.5, 0.5, 0.5]])
    return Histories(t=t, ground_acc=np.zeros(4), table_pos=np.zeros(4), table_vel=np.zeros(4),
                     table_acc=np.zeros(4), disp=disp, vel=disp * 10, abs_acc=acc,
                     force=np.array([0, 1e3, -2e3, 0]), stroke=disp[:, 2] - disp[:, 1],
                     stroke_rate=np.zeros(4))


def test_hand_computed_metrics():
    h = small_history()
    masses = np.array([100.0, 50.0, 10.0])
    spec = BuildingSpec.from_dict({"floor_mass_kg": [100.0, 50.0], "story_stiffness_N_per_m": [1e4, 1e4],
                                   "dampers": [{"name": "tmd", "active": True, "mass_kg": 10.0}],
                                   "actuator": {"stroke_limit_m": 0.15}})
    m = dataclasses.asdict(response_metrics(h, masses, spec))
    assert m["peak_displacement_m"] == [0.02, 0.03]
    np.testing.assert_allclose(m["peak_drift_m"], [0.02, 0.02])  # story 2: 0.03-0.01 and -0.01+0.02
    np.testing.assert_allclose(m["peak_drift_ratio"], [0.02 / 3, 0.02 / 3])
    assert m["peak_abs_acceleration_mps2"] == [3.0, 2.0]
    # V_b = 100 a1 + 50 a2 + 10 a_tmd: 0, 250, -290, 80
    assert m["peak_base_shear_N"] == pytest.approx(290.0)
    assert m["rms_roof_displacement_m"] == pytest.approx(np.sqrt((0.03**2 + 0.01**2 + 0.02**2) / 4))
    assert m["peak_control_force_N"] == 2e3
    assert m["peak_tmd_stroke_m"] == pytest.approx(0.19)
    assert m["stroke_exceeded"] is True
    assert m["peak_damper_strokes_m"] == {"tmd": pytest.approx(0.19)}


def test_drifts_and_base_shear():
    x = np.array([[1.0, 3.0, 6.0]])
    np.testing.assert_array_equal(drifts(x), [[1.0, 2.0, 3.0]])
    h = small_history()
    np.testing.assert_allclose(base_shear(h, np.array([100.0, 50.0, 10.0])), [0, 250, -290, 80])


def test_reductions():
    from summaries import run_of
    unc = run_of(peak_displacement_m=[0.1, 0.2], peak_drift_m=[0.1, 0.1], peak_abs_acceleration_mps2=[1, 2],
                 peak_base_shear_N=100.0, rms_roof_displacement_m=0.05)
    run = run_of(peak_displacement_m=[0.05, 0.15], peak_drift_m=[0.1, 0.12], peak_abs_acceleration_mps2=[1, 1],
                 peak_base_shear_N=80.0, rms_roof_displacement_m=0.04)
    r = reductions(run, unc)
    np.testing.assert_allclose(r.displacement, [50.0, 25.0])
    assert r.displacement_mean == pytest.approx(37.5)
    np.testing.assert_allclose(r.drift, [0.0, -20.0])
    np.testing.assert_allclose(r.abs_acceleration, [0.0, 50.0])
    assert r.base_shear == pytest.approx(20.0)
    assert r.rms_roof_displacement == pytest.approx(20.0)


def test_the_docs_list_every_declared_response_field_and_the_summary_has_them():
    """docs/results.md's field list is the declarations' (results.field_list), and ResponseMetrics, the summary's
    keys and the reductions follow from METRICS."""
    from dataclasses import fields
    from pathlib import Path
    from atmd_mujoco.results import METRICS, Reductions, ResponseMetrics, field_list
    docs = (Path(__file__).resolve().parents[1] / "docs" / "results.md").read_text()
    section = docs.split("## The response fields\n", 1)[1]
    listed = "\n".join(line for line in section.splitlines() if line.startswith(("- ", "  ")))
    assert listed == field_list()
    assert [f.name for f in fields(ResponseMetrics)] == [m.name for m in METRICS]
    assert [f.name for f in fields(Reductions)] == ["displacement", "displacement_mean", "drift", "drift_mean",
                                                    "abs_acceleration", "abs_acceleration_mean", "base_shear",
                                                    "rms_roof_displacement"]


def test_a_stored_run_reads_back_into_the_typed_summary(spec, records):
    """A run's on-disk form (summary.json, a study's runs/<key>.json) reads back into the same RunSummary and
    writes the same JSON, key for key and in order."""
    import json
    from dataclasses import replace
    from atmd_mujoco.case import run_case
    from atmd_mujoco.metrics import benchmark_criteria
    from atmd_mujoco.results import RunSummary
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import Plant
    st = SimSettings(duration=0.5)
    u = run_case(spec, records["elcentro"], "uncontrolled", Plant(), st).run
    r = run_case(spec, records["elcentro"], "lqr", Plant(), st).run
    r = replace(r, key="k", variant="ideal", reduction=reductions(r, u),
                criteria=benchmark_criteria(r, u, spec.story_height_m, spec.weight_N))
    text = json.dumps(r.to_dict())
    back = RunSummary.from_dict(json.loads(text))
    assert back == r and json.dumps(back.to_dict()) == text
    assert back.reduction.displacement_mean == r.reduction.displacement_mean and back.criteria.J1 == r.criteria.J1


def test_every_typed_part_of_a_run_reads_back_from_its_stored_form():
    """The fallback, the remote link, the pacing, the plant event and the record's scaling are typed in the run and
    dicts only on disk: each reads back into the same part, and writes the same JSON in the same key order."""
    import json
    from dataclasses import replace
    from atmd_mujoco.results import (Fallback, LinkReport, PacingReport, PlantEventReport, RecordScaling,
                                     RunSummary)
    from summaries import run_of
    link = LinkReport(url="udp://127.0.0.1:9000", protocol_version=1, sensors=["vel_11"], deadline_s=0.004,
                      fallback_after=5, periods=10, replies=8, misses=2, late=1, malformed=0, foreign=0,
                      longest_miss_streak=2, first_miss_at_s=0.03, disconnected_at_s=None, fallback_at_s=None,
                      round_trip_p50_s=1e-4, round_trip_p99_s=3e-4, round_trip_max_s=4e-4,
                      events=[{"time_s": 0.03, "message": "2 periods missed"}])
    pacing = PacingReport(1000.0, 10, 0, 0, 1e-5, 2e-5, 3e-5, 1e-4, 2e-4, 0.0, None, None, 0)
    scaled = RecordScaling(set="farfield", record="farfield:1", rule="p695:0.63", scale_factor=1.2,
                           normalisation_factor=0.65, set_factor=1.85, t1_s=0.956, sa_t1_before_g=0.5,
                           sa_t1_after_g=0.6, out_of_range=False, warning=None)
    runs = [replace(run_of(), fallback=Fallback(0.5, "link lost; passive TMD from here on"), remote=link,
                    realtime=pacing, scaling=scaled,
                    plant_event=PlantEventReport(1, 0.3, None, 0.005, True, step=120, time_s_fired=1.2)),
            replace(run_of(), plant_event=PlantEventReport("all", 0.2, 3.0, None, False))]
    for r in runs:
        text = json.dumps(r.to_dict())
        back = RunSummary.from_dict(json.loads(text))
        assert back == r and json.dumps(back.to_dict()) == text
    stored = runs[0].to_dict()
    assert stored["fallback"] == {"time_s": 0.5, "reason": "link lost; passive TMD from here on"}
    assert list(stored["scaling"]) == ["set", "record", "rule", "scale_factor", "normalisation_factor",
                                       "set_factor", "t1_s", "sa_t1_before_g", "sa_t1_after_g", "out_of_range",
                                       "warning"]
    assert stored["plant_event"]["time_s_fired"] == 1.2 and "step" not in runs[1].to_dict()["plant_event"]
    assert runs[1].to_dict()["fallback"] is None and "remote" not in runs[1].to_dict()
