"""Plants that change during the record: MuJoCo changed in place and the analytic model switched at the same step
agree to 1e-6; a drift-triggered event fires at the first crossing; bad events are refused."""
import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.crossval import cross_validate
from atmd_mujoco.events import PlantEvent, event_from_dict, parse_event
from atmd_mujoco.records import load_record
from atmd_mujoco.sim import SimSettings, building_model, simulate
from atmd_mujoco.spec import NAMED_PLANTS, load_spec

NOMINAL = NAMED_PLANTS["nominal"]


@pytest.fixture(scope="module")
def short():
    spec = load_spec(None)
    return spec, load_record("elcentro"), SimSettings.for_building(spec, duration=3.0)


@pytest.mark.parametrize("controller", ["passive", "osac"])
def test_stiffness_loss_at_a_time_agrees_with_the_switched_analytic_model(short, controller):
    spec, rec, settings = short
    event = PlantEvent(story=1, loss=0.3, time_s=2.0)
    res = run_case(spec, rec, controller, NOMINAL, settings, event=event)
    ev = res.summary["plant_event"]
    assert ev["fired"] and ev["step"] == 2000 and ev["time_s_fired"] == pytest.approx(2.0)
    assert res.summary["crossval_max_rel_error"] < 1e-6
    # the damaged building is not the intact one: the intact model alone misses by far more than 1e-6
    intact = cross_validate(res.hist, spec, NOMINAL, True, settings.physics_dt)
    assert intact.crossval_max_rel_error > 1e-4
    # and the model is restored for the next run of this process
    again = run_case(spec, rec, controller, NOMINAL, settings)
    assert again.summary["crossval_max_rel_error"] < 1e-6
    bm = building_model(spec, NOMINAL, True, settings)
    assert bm.mj_model.tendon_stiffness[0] == pytest.approx(spec.story_stiffness_N_per_m[0])


def test_every_story_at_a_time(short):
    spec, rec, settings = short
    res = run_case(spec, rec, "passive", NOMINAL, settings, event=parse_event("all:0.2@t=1.5"))
    assert res.summary["plant_event"]["step"] == 1500 and res.summary["crossval_max_rel_error"] < 1e-6


@pytest.mark.parametrize("controller", ["uncontrolled", "lqr"])
def test_drift_triggered_event_fires_at_the_first_crossing(short, controller):
    spec, rec, settings = short
    event = PlantEvent(story=1, loss=0.3, drift_ratio=0.001)
    res = run_case(spec, rec, controller, NOMINAL, settings, event=event)
    ev = res.summary["plant_event"]
    ratio = np.abs(res.hist.disp[:, 0]) / spec.story_height_m[0]
    first = int(np.flatnonzero(ratio > 0.001)[0])
    assert ev["fired"] and ev["step"] == first and 0 < first < len(ratio) - 1
    assert res.summary["crossval_max_rel_error"] < 1e-6


def test_an_event_that_never_fires(short):
    spec, rec, settings = short
    res = run_case(spec, rec, "passive", NOMINAL, settings, event=PlantEvent(1, 0.3, drift_ratio=0.5))
    assert res.summary["plant_event"]["fired"] is False
    assert res.summary["crossval_max_rel_error"] < 1e-6


@pytest.mark.parametrize("text, message", [
    ("1:0.3@t=-1", "0 or more"), ("1:1.2@t=1", "(0, 1)"), ("1:0@t=1", "(0, 1)"), ("1:0.3@drift=0", "positive"),
    ("1:0.3@drift=-0.01", "positive"), ("1:0.3", "STORY:LOSS@t=SECONDS"), ("x:0.3@t=1", "a number or all"),
    ("1:0.3@drift=nan", "positive"),
])
def test_bad_events_are_refused(text, message):
    with pytest.raises(UserError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_event(text)


def test_event_beyond_the_record_or_the_building(short):
    spec, rec, settings = short
    with pytest.raises(UserError, match="beyond the record"):
        run_case(spec, rec, "passive", NOMINAL, settings, event=PlantEvent(1, 0.3, time_s=3.5))
    with pytest.raises(UserError, match="not a story"):
        run_case(spec, rec, "passive", NOMINAL, settings, event=PlantEvent(12, 0.3, time_s=1.0))
    with pytest.raises(UserError, match="event"):
        event_from_dict({"story": 1, "loss": 1.5, "time_s": 1}, "study x")
