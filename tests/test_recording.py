"""The Rerun recording holds the run's own arrays: read the .rrd back and compare one series numerically."""
import math

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk

from atmd_mujoco.case import run_case
from atmd_mujoco.recording import FRAME_DT, SERIES_BIN_S, blueprint, colour_of, drift_colours, envelope_line, write_recording
from atmd_mujoco.sim import SimSettings, building_model, simulate
from atmd_mujoco.spec import Plant


def read_series(path, entity):
    times, values = [], []
    for chunk in rerun.chunk.RrdReader(str(path)).stream():
        if str(chunk.entity_path) != entity or chunk.is_static:
            continue
        rb = chunk.to_record_batch()
        times.append(rb.column("time").cast(pa.int64()).to_numpy() * 1e-9)
        values.append(np.array([v[0] for v in rb.column("Scalars:scalars").to_pylist()]))
    t, v = np.concatenate(times), np.concatenate(values)
    order = np.argsort(t, kind="stable")
    return t[order], v[order]


def test_rrd_roundtrip(tmp_path, spec, records):
    st = SimSettings(duration=4.0)
    runs = [(name, run_case(spec, records["elcentro"], name, Plant(), st).hist)
            for name in ("uncontrolled", "passive")]
    path = write_recording(tmp_path / "recording.rrd", spec, runs, title="test")
    assert path.is_file() and not (tmp_path / "recording.rrd.partial").exists()
    t, v = read_series(path, "/series/roof_displacement/passive")
    hist = runs[1][1]
    t_env, v_env = envelope_line(hist.t, hist.disp[:, 10])  # each SERIES_BIN_S bin's minimum and maximum
    np.testing.assert_allclose(t, t_env, atol=1e-9)
    np.testing.assert_array_equal(v, v_env)
    assert np.abs(v).max() == np.abs(hist.disp[:, 10]).max()  # the peak is the run's
    lo, hi = v[0::2], v[1::2]
    m = round(SERIES_BIN_S / (hist.t[1] - hist.t[0]))
    assert lo[5] == hist.disp[5 * m:6 * m, 10].min() and hi[5] == hist.disp[5 * m:6 * m, 10].max()
    t, v = read_series(path, "/series/tmd_stroke/passive")
    assert np.abs(v).max() == np.abs(hist.stroke).max()


class Faulty:
    """Roof feedback with one internal signal, whose force turns non-finite after `nan_at` updates."""
    name = "faulty"
    sensors = ("disp_11",)

    def __init__(self, nan_at=1500):
        self.nan_at, self.calls = nan_at, 0

    def reset(self, context):
        self.calls = 0

    def update(self, y):
        self.calls += 1
        return math.nan if self.calls > self.nan_at else 1e6 * y[0]

    def signals(self):
        return {"calls": float(self.calls)}


def test_fallback_is_an_event_and_signals_have_their_views(tmp_path, spec, records):
    st = SimSettings(duration=3.0)
    hist = simulate(building_model(spec, Plant(), True, st), records["elcentro"], st, Faulty())
    assert hist.fallback is not None
    path = write_recording(tmp_path / "r.rrd", spec, [("faulty", hist)], title="fault")
    logs = []
    for chunk in rerun.chunk.RrdReader(str(path)).stream():
        if str(chunk.entity_path) == "/events/faulty":
            rb = chunk.to_record_batch()
            logs += list(zip(rb.column("time").cast(pa.int64()).to_numpy() * 1e-9,
                             [v[0] for v in rb.column("TextLog:text").to_pylist()]))
    assert len(logs) == 1
    t, text = logs[0]
    assert t == pytest.approx(hist.fallback["time_s"]) and "fell back to the passive TMD" in text
    t, v = read_series(path, "/signals/faulty/calls")  # one sample per 3D frame
    every = round(FRAME_DT / (hist.signal_t[1] - hist.signal_t[0]))
    np.testing.assert_array_equal(v, np.asarray(hist.signals["calls"])[::every][:len(v)])
    assert np.diff(t).max() <= FRAME_DT + (hist.signal_t[1] - hist.signal_t[0]) + 1e-6
    views = blueprint({"faulty": ["calls"], "passive": []})
    names = [str(tab.name) for tab in views.root_container.contents[1].contents]
    assert names == ["response", "faulty signals", "events"]


def test_one_colour_per_controller_and_drift_colours():
    order = ["uncontrolled", "passive", "lqr", "mpc", "bound"]
    assert colour_of("lqr", order) != colour_of("mpc", order)
    assert colour_of("passive", order) == colour_of("passive", ["passive"])  # references keep theirs
    c = drift_colours(np.array([0.0, 0.004, 0.01, 0.02, 0.05]))
    assert c[0].tolist() == c[1].tolist() == [170, 170, 180, 255]       # grey below 0.5 %
    assert c[2].tolist() == [240, 200, 40, 255] and c[3].tolist() == c[4].tolist() == [215, 30, 30, 255]


def test_camera_sees_every_building(tmp_path, spec, records):
    """The blueprint's camera looks along +y at the middle of the row, far enough back for the whole row."""
    from atmd_mujoco.recording import BUILDING_SPACING, side_view
    eye = side_view(12, 33.0)
    pos = np.array(eye.position.as_arrow_array().to_pylist()[0])
    target = np.array(eye.look_target.as_arrow_array().to_pylist()[0])
    assert target[0] == pytest.approx(BUILDING_SPACING * 11 / 2) and pos[0] == target[0]
    half_width = BUILDING_SPACING * 11 / 2 + 10
    assert -pos[1] * math.tan(math.radians(30)) >= half_width  # a 60 degree field of view holds the row
