"""The Rerun recording holds the run's own arrays: read the .rrd back and compare one series numerically."""
import math

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk

from atmd_mujoco.case import run_case
from atmd_mujoco.colours import CONTROLLER_ORDER, REFERENCES, chroma, colour_of, lightness, style_of
from atmd_mujoco.recording import (FRAME_DT, SERIES_BIN_S, blueprint, drift_colours, envelope_line,
                                   signal_quantity, write_recording)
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
    np.testing.assert_array_equal(v, 100 * v_env)  # in cm
    assert np.abs(v).max() == 100 * np.abs(hist.disp[:, 10]).max()  # the peak is the run's
    lo, hi = v[0::2], v[1::2]
    m = round(SERIES_BIN_S / (hist.t[1] - hist.t[0]))
    assert lo[5] == 100 * hist.disp[5 * m:6 * m, 10].min() and hi[5] == 100 * hist.disp[5 * m:6 * m, 10].max()
    t, v = read_series(path, "/series/tmd_stroke/passive")
    assert np.abs(v).max() == np.abs(hist.stroke).max()
    t, v = read_series(path, "/series/control_force/passive")  # forces in kN
    assert np.abs(v).max() == pytest.approx(np.abs(hist.force).max() / 1e3, abs=1e-12)


def blueprint_rows(path, entity):
    reader = rerun.chunk.RrdReader(str(path))
    (store,) = reader.blueprints()
    return [row for chunk in reader.stream(store=store) if str(chunk.entity_path) == entity
            for row in chunk.to_record_batch().to_pylist()]


def test_opens_on_simulated_time_without_an_empty_events_tab(tmp_path, spec, records):
    """The viewer selects the timeline every series is on (`time`, simulated seconds), not log_time; a recording
    where nothing happened has no events tab."""
    st = SimSettings(duration=1.0)
    runs = [("uncontrolled", run_case(spec, records["elcentro"], "uncontrolled", Plant(), st).hist)]
    path = write_recording(tmp_path / "r.rrd", spec, runs, title="t")
    timelines = [row.get("TimePanelBlueprint:timeline") for row in blueprint_rows(path, "/time_panel")]
    assert [tl for tl in timelines if tl] == [["time"]]
    t, _ = read_series(path, "/series/roof_displacement/uncontrolled")  # the data's timeline is that one
    assert t[-1] == pytest.approx(1.0, abs=SERIES_BIN_S)
    names = [str(tab.name) for tab in blueprint({"uncontrolled": []}).root_container.contents[1].contents]
    assert names == ["roof", "drift", "acceleration", "ground", "force", "stroke"]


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
    assert t == pytest.approx(hist.fallback.time_s) and "fell back to the passive TMD" in text
    t, v = read_series(path, "/signals/faulty/calls")  # one sample per 3D frame
    every = round(FRAME_DT / (hist.signal_t[1] - hist.signal_t[0]))
    np.testing.assert_array_equal(v, np.asarray(hist.signals["calls"])[::every][:len(v)])
    assert np.diff(t).max() <= FRAME_DT + (hist.signal_t[1] - hist.signal_t[0]) + 1e-6
    views = blueprint({"faulty": ["calls"], "passive": []}, events=True)
    names = [str(tab.name) for tab in views.root_container.contents[1].contents]
    assert names == ["roof", "drift", "acceleration", "ground", "force", "stroke", "faulty signals", "events"]


def test_one_colour_per_controller_and_drift_colours():
    order = ["uncontrolled", "passive", "bound", "bound-ideal", *CONTROLLER_ORDER, "policy:a.py:f", "policy:b.py:f"]
    colours = [colour_of(n, order) for n in order]
    gaps = [math.dist(a, b) for i, a in enumerate(colours) for b in colours[i + 1:]]
    assert min(gaps) > 45  # never two alike (RGB distance; measured 49.9, passive against bound-ideal)
    assert all(chroma(REFERENCES[n].rgb) <= 65 for n in REFERENCES)  # references muted: greys, greyed tints
    assert all(chroma(colour_of(n, order)) >= 85 for n in order if n not in REFERENCES)  # controllers saturated
    assert all(style_of(n).dash != "-" for n in REFERENCES if n != "uncontrolled")  # dashed in the figures
    assert all(30 <= lightness(c) <= 80 for c in colours)  # readable on white and on black
    assert colour_of("lqr", ["lqr"]) == colour_of("lqr", order)  # a controller keeps its colour from run to run
    c = drift_colours(np.array([0.0, 0.004, 0.01, 0.02, 0.05]))
    assert c[0].tolist() == c[1].tolist() == [170, 170, 180, 255]       # grey below 0.5 %
    assert c[2].tolist() == [240, 200, 40, 255] and c[3].tolist() == c[4].tolist() == [215, 30, 30, 255]


def test_a_roof_estimate_has_the_measured_roof_beside_it(tmp_path, spec, records):
    st = SimSettings(duration=3.0)
    hist = run_case(spec, records["elcentro"], "lqg", Plant(), st).hist
    path = write_recording(tmp_path / "r.rrd", spec, [("lqg", hist)], title="estimate")
    t, v = read_series(path, "/signals/lqg/roof_estimate_m/measured")
    np.testing.assert_array_equal(v, envelope_line(hist.t, hist.disp[:, 10])[1])  # m, as the estimate
    t_est, est = read_series(path, "/signals/lqg/roof_estimate_m")
    roof = np.interp(t_est, hist.t, hist.disp[:, 10])
    assert np.corrcoef(est, roof)[0, 1] > 0.9  # the estimate follows the roof it is drawn beside
    views = blueprint({"lqg": ["roof_estimate_m"]}).root_container.contents[1].contents
    assert [str(v.name) for v in views][-1] == "lqg signals"


def test_signal_names_say_their_units():
    assert signal_quantity("roof_estimate_m").title == "roof estimate (m)"
    q = signal_quantity("u_pid_N")
    assert q.title == "u pid (kN)" and q.scale == 1e-3  # forces in kN everywhere
    assert signal_quantity("jacobian_m_per_N").title == "jacobian (m/kN)"
    assert signal_quantity("gamma_I").title == "γ_I (-)"
    assert signal_quantity("weights_norm").title == "weights norm (-)"


def test_camera_sees_every_building():
    """The buildings stand in a near-square block (4 x 3 for 12); the camera looks along +y at its middle, far
    enough back for the whole block in a 60 degree field of view."""
    from atmd_mujoco.recording import BUILDING_SPACING, FOV_Y, VIEW_ASPECT, building_origin, grid_of, side_view
    assert grid_of(12) == (4, 3) and grid_of(2) == (2, 1) and grid_of(1) == (1, 1)
    eye = side_view(12, 33.0)
    pos = np.array(eye.position.as_arrow_array().to_pylist()[0])
    target = np.array(eye.look_target.as_arrow_array().to_pylist()[0])
    xs, zs = zip(*(building_origin(j, 12, 33.0, 1.0) for j in range(12)))
    assert len(set(zip(xs, zs))) == 12  # no two in one place
    assert target[0] == pytest.approx((min(xs) + max(xs)) / 2) and pos[0] == target[0] and pos[2] == target[2]
    half_w, half_h = (max(xs) - min(xs)) / 2 + 10, (max(zs) - min(zs) + 33 + 12) / 2
    assert -pos[1] * math.tan(FOV_Y / 2) * VIEW_ASPECT >= half_w and -pos[1] * math.tan(FOV_Y / 2) >= half_h
    assert BUILDING_SPACING * 1.0 > 20  # neighbours' slabs (+-9 m) and labels apart


def test_a_plant_event_that_fired_is_an_event_of_the_recording(spec, records):
    """A run whose first story lost stiffness during the record: its event is in the recording's events, at the
    time it fired; one that did not fire says nothing."""
    from atmd_mujoco.events import PlantEvent
    from atmd_mujoco.recording import events_of
    st = SimSettings(duration=3.0)
    bm = building_model(spec, Plant(), True, st)
    fired = simulate(bm, records["elcentro"], st, None, PlantEvent(story=1, loss=0.3, time_s=1.5))
    never = simulate(bm, records["elcentro"], st, None, PlantEvent(story=1, loss=0.3, drift_ratio=0.5))
    (name, text, t), = events_of([("passive", fired), ("quiet", never)])
    assert name == "passive" and text == "plant event: story 1 lost 30 % of its stiffness"
    assert t == pytest.approx(1.5, abs=st.physics_dt) and not never.plant_event.fired
