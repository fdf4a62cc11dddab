"""The Rerun recording holds the run's own arrays: read the .rrd back and compare one series numerically."""
import math

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk

from atmd_mujoco.case import run_case
from atmd_mujoco.recording import blueprint, envelope_line, write_recording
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
    t_env, v_env = envelope_line(hist.t, hist.disp[:, 10])  # each 40 ms bin's minimum and maximum
    np.testing.assert_allclose(t, t_env, atol=1e-9)
    np.testing.assert_array_equal(v, v_env)
    assert np.abs(v).max() == np.abs(hist.disp[:, 10]).max()  # the peak is the run's
    lo, hi = v[0::2], v[1::2]
    assert lo[5] == hist.disp[200:240, 10].min() and hi[5] == hist.disp[200:240, 10].max()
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
    t, v = read_series(path, "/signals/faulty/calls")  # one sample per 3D frame (50 ms)
    every = round(0.05 / (hist.signal_t[1] - hist.signal_t[0]))
    np.testing.assert_array_equal(v, np.asarray(hist.signals["calls"])[::every][:len(v)])
    assert np.diff(t).max() <= 0.05 + 1e-6
    views = blueprint({"faulty": ["calls"], "passive": []})
    names = [str(tab.name) for tab in views.root_container.contents[1].contents]
    assert names == ["response", "faulty signals", "events"]
