"""A record-set study end to end: scaling and a plant event through the study's store, Dask, resume; its bad keys."""
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.studies import load_study, run_study

SET_STUDY = """name: set_tiny
records: [farfield]
set_subset: 1
scaling: p695:0.63
controllers: [passive]
plants: [nominal]
event: {story: 1, loss: 0.3, drift_ratio: 0.005}
histories: none
"""


@pytest.mark.slow
def test_set_study_on_dask_then_resumed_locally(tmp_path):
    (tmp_path / "s.yaml").write_text(SET_STUDY)
    study = load_study(str(tmp_path / "s.yaml"))
    assert study.records == ["fema:farfield:1:a"] and study.record_sets == {"fema:farfield:1:a": "farfield"}
    out = tmp_path / "out"
    res = run_study(study, out, None, workers=1, scheduler="local", recordings=False)
    assert res["summary"]["computed"] == 2
    for r in res["summary"]["runs"]:
        assert r["scaling"]["set"] == "farfield" and r["scaling"]["normalisation_factor"] == pytest.approx(0.65)
        assert r["scaling"]["sa_t1_after_g"] == pytest.approx(r["scaling"]["sa_t1_before_g"] *
                                                             r["scaling"]["scale_factor"])
        assert r["plant_event"]["drift_ratio"] == 0.005 and r["crossval_max_rel_error"] < 1e-6
    assert (out / "suites.md").is_file() and (out / "figures" / "strip_roof.png").is_file()  # (a forest needs a controller beside passive)
    again = run_study(load_study(str(tmp_path / "s.yaml")), out, None, workers=1, scheduler=None, recordings=False)
    assert (again["summary"]["computed"], again["summary"]["reused"]) == (0, 2)


@pytest.mark.parametrize("change, message", [
    (("scaling: p695:0.63", "scaling: sa_t1:-1"), "positive finite"),
    (("scaling: p695:0.63", "scaling: p695:0"), "positive finite"),
    (("loss: 0.3", "loss: 1.5"), r"\(0, 1\)"),
    (("drift_ratio: 0.005", "drift_ratio: 0"), "positive"),
    (("story: 1,", "story: 12,"), "not a story"),
    (("set_subset: 1", "set_subset: 0"), "set_subset"),
])
def test_bad_set_study_keys(tmp_path, change, message):
    (tmp_path / "s.yaml").write_text(SET_STUDY.replace(*change))
    with pytest.raises(UserError, match=message):
        load_study(str(tmp_path / "s.yaml"))
