"""The Rerun recording of a command: every run's histories, logged in bulk (`send_columns`), and a blueprint.

Entities:
- /building/<controller>/...: the 3D view: the table, the floors and the TMD as boxes whose x position is the table's plus DISPLAY_SCALE times the motion relative to it (centimetres become visible), and
  the columns of every story (`columns`) coloured by the story's drift ratio (grey below 0.5 %, through yellow at
  1 % to red at 2 % and beyond), one building per controller side by side along x, seen from the side (the
  blueprint's camera), at 1 / FRAME_DT frames per second of simulated time;
- /ground/acceleration: the record as the table is driven, and /ground/table_acceleration, its accelerometer;
- /series/<quantity>/<controller>: roof displacement, story-1 drift, roof absolute acceleration, control force
  (kN), TMD stroke; one plot per quantity holds all controllers, each controller in its own colour everywhere
  (`colour_of`: its line in every plot, its building's label and slabs);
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
from .mjcf import damper_half_size, slab_size
from .spec import BuildingSpec

DISPLAY_SCALE = 20.0  # relative motion is drawn this many times larger
FRAME_DT = 0.08       # s between 3D frames (12.5 per second of simulated time, 12 per period of the first mode)
BUILDING_SPACING = 24.0  # m between the buildings, along x
SERIES_BIN_S = 0.05   # s: the plots hold each bin's minimum and maximum (a peak is exact; 1000 px show ~40 ms each)
SERIES = {  # quantity -> (label, unit)
    "roof_displacement": ("roof displacement", "m"),
    "story1_drift": ("story 1 drift", "m"),
    "roof_acceleration": ("roof absolute acceleration", "m/s^2"),
    "control_force": ("control force", "kN"),
    "tmd_stroke": ("TMD stroke", "m"),
}


PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
           (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207), (0, 0, 128), (128, 64, 0),
           (0, 128, 128), (96, 0, 160)]
FIXED = {"uncontrolled": (60, 60, 60), "passive": (127, 127, 127), "bound": (0, 0, 0), "bound-ideal": (90, 90, 90)}


def colour_of(name: str, order: list[str]) -> tuple[int, int, int]:
    """One colour per controller in every view: the references fixed, the others by their place in the run."""
    if name in FIXED:
        return FIXED[name]
    others = [n for n in order if n not in FIXED]
    return PALETTE[others.index(name) % len(PALETTE)] if name in others else PALETTE[0]


def drift_colours(ratio: np.ndarray) -> np.ndarray:
    """RGBA per story from its drift ratio: grey up to 0.5 %, yellow at 1 %, red from 2 %."""
    r = np.clip((np.abs(ratio) - 0.005) / 0.015, 0.0, 1.0)
    grey, yellow, red = np.array([170, 170, 180]), np.array([240, 200, 40]), np.array([215, 30, 30])
    first = np.clip(r * 3.0, 0.0, 1.0)[..., None]          # 0.5 % -> 1 %: grey to yellow
    second = np.clip((r - 1 / 3) * 1.5, 0.0, 1.0)[..., None]  # 1 % -> 2 %: yellow to red
    rgb = grey * (1 - first) + yellow * first
    rgb = rgb * (1 - second) + red * second
    return np.rint(np.concatenate([rgb, np.full(rgb.shape[:-1] + (1,), 255.0)], axis=-1)).astype(np.uint8)


def series_of(hist, n_floors: int) -> dict[str, np.ndarray | None]:
    """The logged time series of one run (the test reads them back from the .rrd)."""
    return {
        "roof_displacement": hist.disp[:, n_floors - 1],
        "story1_drift": hist.disp[:, 0],
        "roof_acceleration": hist.abs_acc[:, n_floors - 1],
        "control_force": hist.force / 1e3,
        "tmd_stroke": hist.stroke,
    }


def write_recording(path: Path, spec: BuildingSpec, runs: list[tuple[str, object]], title: str) -> Path:
    """runs: (controller name, Histories) pairs on one record. Written to a temporary file, then renamed."""
    path = Path(path)
    tmp = path.with_name(path.name + ".partial")
    rec = rr.RecordingStream("atmd_mujoco", recording_id=title)
    rec.save(tmp, default_blueprint=blueprint({name: sorted(hist.signals or {}) for name, hist in runs},
                                              float(np.sum(spec.story_height_m)), length_scale(spec),
                                              spec.n_floors if spec.hysteresis is not None else 0))
    n = spec.n_floors
    first = runs[0][1]
    for entity, values in (("ground/acceleration", first.ground_acc), ("ground/table_acceleration", first.table_acc)):
        t_env, v_env = envelope_line(first.t, values)
        rec.send_columns(entity, indexes=[rr.TimeColumn("time", duration=t_env)],
                         columns=rr.Scalars.columns(scalars=v_env))
    rec.log("ground/acceleration", rr.SeriesLines(names="ground acceleration (m/s^2)"), static=True)
    order = [name for name, _ in runs]
    for j, (name, hist) in enumerate(runs):
        colour = colour_of(name, order)
        for key, values in series_of(hist, n).items():
            if values is None:
                continue
            label, unit = SERIES[key]
            rec.log(f"series/{key}/{name}", rr.SeriesLines(names=f"{name} ({unit})", colors=[colour]), static=True)
            t_env, v_env = envelope_line(hist.t, values)
            rec.send_columns(f"series/{key}/{name}", indexes=[rr.TimeColumn("time", duration=t_env)],
                             columns=rr.Scalars.columns(scalars=v_env))
        st = np.asarray(hist.signal_t) if hist.signal_t is not None else None
        every = max(1, int(round(FRAME_DT / float(st[1] - st[0])))) if st is not None and len(st) > 1 else 1
        for sig, values in (hist.signals or {}).items():  # slow internal states: one sample per frame
            rec.send_columns(f"signals/{name}/{sig}", indexes=[rr.TimeColumn("time", duration=st[::every])],
                             columns=rr.Scalars.columns(scalars=np.asarray(values)[::every]))
        _log_building(rec, f"building/{name}", hist, spec, x_offset=BUILDING_SPACING * length_scale(spec) * j,
                      colour=colour, label_row=j % 2)
        if hist.hysteretic_force is not None:
            _log_loops(rec, name, hist, spec, colour)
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
        out += [(name, f"{name}: {text}", t) for t, text in getattr(hist, "events", ())]
        ev = getattr(hist, "plant_event", None)
        if ev and ev.get("fired"):
            where = "every story" if ev["story"] == "all" else f"story {ev['story']}"
            out.append((name, f"plant event: {where} lost {100 * ev['loss']:g} % of its stiffness",
                        ev["time_s_fired"]))
    return out


def _log_building(rec, root: str, hist, spec: BuildingSpec, x_offset: float, colour, label_row: int = 0) -> None:
    heights = np.cumsum(spec.story_height_m)
    every = max(1, int(round(FRAME_DT / (hist.t[1] - hist.t[0])))) if len(hist.t) > 1 else 1
    idx = np.arange(0, len(hist.t), every)
    time_col = [rr.TimeColumn("time", duration=hist.t[idx])]
    table_x = hist.table_pos[idx]
    n_frames = len(idx)
    zeros = np.zeros(n_frames)
    name = root.split("/")[-1]
    s = length_scale(spec)
    rec.log(f"{root}/table", rr.Boxes3D(half_sizes=[[9.0 * s, 7.0 * s, 0.25 * s]], centers=[[x_offset, 0, -0.25 * s]],
                                        colors=[colour]), static=True)
    # the name under the table, neighbours on alternate rows: a dozen names side by side do not run together
    rec.log(f"{root}/name", rr.Points3D([[x_offset, -7.0 * s, -(2.5 + 3.0 * label_row) * s]], radii=[0.01],
                                        colors=[colour], labels=[name], show_labels=True), static=True)
    rec.send_columns(f"{root}/table", indexes=time_col,
                     columns=rr.Transform3D.columns(translation=np.column_stack([table_x, zeros, zeros])))
    n_dof = hist.disp.shape[1]
    n_floors = len(heights)
    slab, box = slab_size(spec), damper_half_size(spec)
    z = np.append(heights, [heights[d.floor - 1] + slab[2] + box[2] for d in spec.dampers])[:n_dof]
    names = spec.outputs(n_dof > n_floors).dof_names
    x = table_x[:, None] + DISPLAY_SCALE * hist.disp[idx]              # (frames, dof), relative to the table
    tint = (np.array(colour) * 0.35 + np.array([185, 185, 195]) * 0.65).astype(int).tolist()
    for i in range(n_dof):  # one entity per slab (and the TMD): a static box moved by its own translation
        is_tmd = i >= n_floors
        shape = rr.Boxes3D(half_sizes=[box if is_tmd else slab], centers=[[x_offset, 0, z[i]]],
                           colors=[[215, 75, 50] if is_tmd else tint])
        entity = f"{root}/{names[i]}"
        rec.log(entity, shape, static=True)
        rec.send_columns(entity, indexes=time_col,
                         columns=rr.Transform3D.columns(translation=np.column_stack([x[:, i], zeros, zeros])))
    # the columns: one line per story, from the floor below to the floor above, coloured by its drift ratio
    below = np.concatenate([np.zeros((n_frames, 1)), x[:, :n_floors - 1] - table_x[:, None]], axis=1)
    above = x[:, :n_floors] - table_x[:, None]
    z0 = np.concatenate([[0.0], heights[:-1]])
    p0 = np.stack([x_offset + below, np.full_like(below, -slab[1]), np.broadcast_to(z0, below.shape)], -1)
    p1 = np.stack([x_offset + above, np.full_like(above, -slab[1]), np.broadcast_to(heights, above.shape)], -1)
    strips = np.stack([p0, p1], axis=2)                                # (frames, stories, 2, 3)
    drift = hist.disp[idx, :n_floors] - np.concatenate([np.zeros((n_frames, 1)), hist.disp[idx, :n_floors - 1]],
                                                       axis=1)
    if spec.hysteresis is None:
        col = drift_colours(drift / np.asarray(spec.story_height_m))   # (frames, stories, 4)
    else:  # a yielding story by its ductility demand: grey to mu 0.5, yellow at yield (mu 1), red from mu 2
        col = drift_colours(0.01 * np.maximum.accumulate(np.abs(drift), axis=0) / np.asarray(spec.hysteresis.yield_drift_m))
    n_strips = strips.shape[1]
    rec.log(f"{root}/columns", rr.LineStrips3D.from_fields(radii=[0.45]), static=True)
    rec.send_columns(f"{root}/columns", indexes=time_col,
                     columns=[*rr.Transform3D.columns(translation=np.column_stack([table_x, zeros, zeros])),
                              *rr.LineStrips3D.columns(strips=strips.reshape(-1, 2, 3).astype(np.float32),
                                                       colors=col.reshape(-1, 4)).partition([n_strips] * n_frames)])


LOOP_DT = 0.02  # s between the points of a hysteresis loop


def _log_loops(rec, name: str, hist, spec, colour) -> None:
    """Each yielding story's hysteresis loop (its Bouc-Wen force, MN, against its drift, cm), the whole run."""
    every = max(1, int(round(LOOP_DT / float(hist.t[1] - hist.t[0])))) if len(hist.t) > 1 else 1
    d = np.diff(hist.disp[::every, :spec.n_floors], axis=1, prepend=0.0)
    f = hist.hysteretic_force[::every]
    for i in range(spec.n_floors):
        rec.log(f"hysteresis/story_{i + 1}/{name}", rr.LineStrips2D(
            [np.column_stack([100 * d[:, i], -f[:, i] / 1e6]).astype(np.float32)], colors=[colour], radii=[0.02],
            labels=[name]), static=True)


def length_scale(spec) -> float:
    """Display lengths (slabs, spacing) for this building's size: 1 for 3 m stories."""
    return float(np.mean(spec.story_height_m)) / 3.0


def side_view(n_buildings: int, height_m: float, scale: float = 1.0) -> rrb.EyeControls3D:
    """A camera in front of the row of buildings (they stand along x, move along x), looking along +y, far
    enough back that every building is in view, z up."""
    width = scale * (BUILDING_SPACING * max(n_buildings - 1, 0) + 20.0)
    centre = scale * BUILDING_SPACING * max(n_buildings - 1, 0) / 2
    distance = max(1.2 * width, 2.6 * height_m)
    return rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=[centre, -distance, 0.55 * height_m],
                             look_target=[centre, 0.0, 0.45 * height_m], eye_up=[0.0, 0.0, 1.0])


def blueprint(signals: dict[str, list[str]], height_m: float = 33.0, scale: float = 1.0,
              loops: int = 0) -> rrb.Blueprint:
    """signals: controller -> the names of its internal signals (one building per controller)."""
    plots = [rrb.TimeSeriesView(origin=f"/series/{key}", name=f"{label} ({unit})")
             for key, (label, unit) in SERIES.items()]
    plots.insert(0, rrb.TimeSeriesView(origin="/ground", name="ground acceleration (m/s^2)"))
    tabs = [rrb.Vertical(*plots, name="response")]
    tabs += [rrb.Vertical(*[rrb.TimeSeriesView(origin=f"/signals/{name}/{sig}", name=sig) for sig in sigs],
                          name=f"{name} signals") for name, sigs in signals.items() if sigs]
    if loops:  # a yielding building: each story's loop (force up, drift along; y flipped to point up)
        tabs.append(rrb.Grid(*[rrb.Spatial2DView(origin=f"/hysteresis/story_{i + 1}", name=f"story {i + 1} (cm, MN)")
                               for i in range(loops)], name="hysteresis loops"))
    tabs.append(rrb.TextLogView(origin="/events", name="events"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/building", name=f"building (motion x{DISPLAY_SCALE:g}, columns by "
                              f"{'ductility demand' if loops else 'drift'})",
                              eye_controls=side_view(len(signals), height_m, scale)),
            rrb.Tabs(*tabs),
            column_shares=[1, 1],
        ),
        collapse_panels=True,
    )
