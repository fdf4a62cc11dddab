"""The Rerun recording of a command: every run's histories, logged in bulk (`send_columns`), and a blueprint.

Entities:
- /building/<controller>/...: the 3D view, the table and the floors and the TMD as boxes whose x position is the
  table's plus DISPLAY_SCALE times the motion relative to it (centimetres become visible), one building per
  controller side by side, at 50 frames per second of simulated time;
- /ground/acceleration: the record as the table is driven, and /ground/table_acceleration, its accelerometer;
- /series/<quantity>/<controller>: roof displacement, story-1 drift, roof absolute acceleration, control force,
  TMD stroke; one plot per quantity holds all controllers;
- /signals/<controller>/<name>: a controller's internal signals (adaptive gains, estimates), when it has any;
- /events/<controller>: what happened to a run, at the time it happened (a fallback to the passive TMD, a stop).
Time is the timeline `time` (simulated seconds). The blueprint puts the response plots, each adaptive controller's
signals (one plot per signal: their scales differ by decades) and the events in tabs beside the 3D view.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .histories import envelope
from .spec import BuildingSpec

DISPLAY_SCALE = 20.0  # relative motion is drawn this many times larger
FRAME_DT = 0.05       # s between 3D frames (20 per second of simulated time)
SERIES_BIN_S = 0.04   # s: the plots hold each bin's minimum and maximum (a peak is exact; 1000 px show ~30 ms each)
SERIES = {  # quantity -> (label, unit)
    "roof_displacement": ("roof displacement", "m"),
    "story1_drift": ("story 1 drift", "m"),
    "roof_acceleration": ("roof absolute acceleration", "m/s^2"),
    "control_force": ("control force", "N"),
    "tmd_stroke": ("TMD stroke", "m"),
}


def series_of(hist, n_floors: int) -> dict[str, np.ndarray | None]:
    """The logged time series of one run (the test reads them back from the .rrd)."""
    return {
        "roof_displacement": hist.disp[:, n_floors - 1],
        "story1_drift": hist.disp[:, 0],
        "roof_acceleration": hist.abs_acc[:, n_floors - 1],
        "control_force": hist.force,
        "tmd_stroke": hist.stroke,
    }


def write_recording(path: Path, spec: BuildingSpec, runs: list[tuple[str, object]], title: str) -> Path:
    """runs: (controller name, Histories) pairs on one record. Written to a temporary file, then renamed."""
    path = Path(path)
    tmp = path.with_name(path.name + ".partial")
    rec = rr.RecordingStream("atmd_mujoco", recording_id=title)
    rec.save(tmp, default_blueprint=blueprint({name: sorted(hist.signals or {}) for name, hist in runs}))
    n = spec.n_floors
    heights = np.cumsum(spec.story_height_m)
    first = runs[0][1]
    for entity, values in (("ground/acceleration", first.ground_acc), ("ground/table_acceleration", first.table_acc)):
        t_env, v_env = envelope_line(first.t, values)
        rec.send_columns(entity, indexes=[rr.TimeColumn("time", duration=t_env)],
                         columns=rr.Scalars.columns(scalars=v_env))
    rec.log("ground/acceleration", rr.SeriesLines(names="ground acceleration (m/s^2)"), static=True)
    for j, (name, hist) in enumerate(runs):
        for key, values in series_of(hist, n).items():
            if values is None:
                continue
            label, unit = SERIES[key]
            rec.log(f"series/{key}/{name}", rr.SeriesLines(names=f"{name} ({unit})"), static=True)
            t_env, v_env = envelope_line(hist.t, values)
            rec.send_columns(f"series/{key}/{name}", indexes=[rr.TimeColumn("time", duration=t_env)],
                             columns=rr.Scalars.columns(scalars=v_env))
        st = np.asarray(hist.signal_t) if hist.signal_t is not None else None
        every = max(1, int(round(FRAME_DT / float(st[1] - st[0])))) if st is not None and len(st) > 1 else 1
        for sig, values in (hist.signals or {}).items():  # slow internal states: one sample per frame
            rec.send_columns(f"signals/{name}/{sig}", indexes=[rr.TimeColumn("time", duration=st[::every])],
                             columns=rr.Scalars.columns(scalars=np.asarray(values)[::every]))
        _log_building(rec, f"building/{name}", hist, heights, y_offset=16.0 * j)
    for name, text, time_s in events_of(runs):
        rec.set_time("time", duration=time_s)
        rec.log(f"events/{name}", rr.TextLog(text, level="WARN"))
    rec.flush()
    rec.disconnect()
    os.replace(tmp, path)
    return path


def envelope_line(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The series as the plots draw it: through each SERIES_BIN_S bin's minimum and maximum (histories.envelope),
    so a peak is exact and the recording holds 2 points per bin instead of every physics step."""
    t = np.asarray(t)
    if len(t) < 2:
        return t, np.asarray(x)
    m = max(1, int(round(SERIES_BIN_S / float(t[1] - t[0]))))
    if m == 1:
        return t, np.asarray(x)
    lo, hi = envelope(x, m)
    t0 = t[::m]
    return np.column_stack([t0, t0 + m * float(t[1] - t[0]) / 2]).ravel(), np.column_stack([lo, hi]).ravel()


def events_of(runs: list[tuple[str, object]]) -> list[tuple[str, str, float]]:
    """(controller, message, time in s) for every run that fell back to the passive TMD or was stopped."""
    out = []
    for name, hist in runs:
        if hist.fallback:
            out.append((name, f"{name} fell back to the passive TMD: {hist.fallback['reason']}",
                        hist.fallback["time_s"]))
        if hist.partial:
            out.append((name, f"{name} stopped: {hist.partial['reason']}", hist.partial["time_s"]))
    return out


def _log_building(rec, root: str, hist, heights: np.ndarray, y_offset: float) -> None:
    every = max(1, int(round(FRAME_DT / (hist.t[1] - hist.t[0])))) if len(hist.t) > 1 else 1
    idx = np.arange(0, len(hist.t), every)
    time_col = [rr.TimeColumn("time", duration=hist.t[idx])]
    table_x = hist.table_pos[idx]
    zeros = np.zeros(len(idx))
    rec.log(f"{root}/table", rr.Boxes3D(half_sizes=[[8.0, 7.0, 0.25]], centers=[[0, y_offset, -0.25]],
                                        colors=[[80, 90, 115]], labels=[root.split("/")[-1]]), static=True)
    rec.send_columns(f"{root}/table", indexes=time_col,
                     columns=rr.Transform3D.columns(translation=np.column_stack([table_x, zeros, zeros])))
    n_dof = hist.disp.shape[1]
    n_floors = len(heights)
    for i in range(n_dof):
        is_tmd = i >= n_floors
        z = heights[-1] + 0.65 if is_tmd else heights[i]
        name = "tmd" if is_tmd else f"floor_{i + 1}"
        box = rr.Boxes3D(half_sizes=[[1.5, 1.5, 0.5] if is_tmd else [6.0, 6.0, 0.15]], centers=[[0, y_offset, z]],
                         colors=[[215, 75, 50] if is_tmd else [180, 180, 190]])
        rec.log(f"{root}/{name}", box, static=True)
        x = table_x + DISPLAY_SCALE * hist.disp[idx, i]
        rec.send_columns(f"{root}/{name}", indexes=time_col,
                         columns=rr.Transform3D.columns(translation=np.column_stack([x, zeros, zeros])))


def blueprint(signals: dict[str, list[str]]) -> rrb.Blueprint:
    """signals: controller -> the names of its internal signals."""
    plots = [rrb.TimeSeriesView(origin=f"/series/{key}", name=f"{label} ({unit})")
             for key, (label, unit) in SERIES.items()]
    plots.insert(0, rrb.TimeSeriesView(origin="/ground", name="ground acceleration (m/s^2)"))
    tabs = [rrb.Vertical(*plots, name="response")]
    tabs += [rrb.Vertical(*[rrb.TimeSeriesView(origin=f"/signals/{name}/{sig}", name=sig) for sig in sigs],
                          name=f"{name} signals") for name, sigs in signals.items() if sigs]
    tabs.append(rrb.TextLogView(origin="/events", name="events"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/building", name=f"building (motion x{DISPLAY_SCALE:g})"),
            rrb.Tabs(*tabs),
            column_shares=[2, 3],
        ),
        collapse_panels=True,
    )
