"""The Rerun recording of a command: every run's histories, logged in bulk (`send_columns`), and a blueprint.

Entities:
- /building/<controller>/...: the 3D view: the table, the floors and the TMD as boxes whose x position is the table's
  plus DISPLAY_SCALE times the motion relative to it (centimetres become visible), and the columns of every story
  (`columns`) coloured by the story's drift ratio (grey below 0.5 %, through yellow at 1 % to red at 2 % and
  beyond); one building per controller, in a near-square block of rows (grid_of: 4 x 3 for 12) with its name under
  its table, seen from the side (the blueprint's camera), at 1 / FRAME_DT frames per second of simulated time;
- /ground/record: the record as the table is driven, and /ground/table_accelerometer (m/s²);
- /series/<quantity>/<controller>: roof displacement and story-1 drift (cm), roof absolute acceleration (m/s²),
  control force (kN), TMD stroke (m); one plot per quantity holds all controllers, each in its own colour everywhere
  (colours.py: its line in every plot, its building's label and slabs, and the figures of `run` and the study);
- /signals/<controller>/<name>: a controller's internal signals (adaptive gains, estimates; forces in kN), when it
  has any; beside a roof estimate, <name>/measured: the measured roof;
- /events/<controller>: what happened to a run, at the time it happened (a fallback to the passive TMD, a stop).
Time is the timeline `time` (simulated seconds), selected when the viewer opens. The blueprint puts the 3D view on
the left and the plots in tabs on the right, one per tab, each legend in the room past the record (LEGEND_ROOM);
then each controller's signals (one plot per signal: their scales differ by decades) and, when something happened,
the events.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .colours import colour_of, style_of
from .histories import envelope
from .mjcf import damper_half_size, slab_size
from .spec import BuildingSpec

DISPLAY_SCALE = 20.0  # relative motion is drawn this many times larger
FRAME_DT = 0.08       # s between 3D frames (12.5 per second of simulated time, 12 per period of the first mode)
BUILDING_SPACING = 24.0  # m between the buildings of a row, along x
SERIES_BIN_S = 0.05   # s: the plots hold each bin's minimum and maximum (a peak is exact; 1000 px show ~40 ms each)
LEGEND_ROOM = 0.45    # the plots' time axis runs this fraction past the record: the legend stands there, off the data


@dataclass(frozen=True)
class Quantity:
    label: str
    unit: str
    scale: float = 1.0  # logged value = scale x the SI value (cm for displacements, kN for forces)
    tab: str = ""  # the tab that holds its plot

    @property
    def title(self) -> str:
        return f"{self.label} ({self.unit})"


SERIES = {  # quantity -> how it is plotted, one plot per tab (the height a dozen legend entries need)
    "roof_displacement": Quantity("roof displacement", "cm", 100.0, tab="roof"),
    "story1_drift": Quantity("story 1 drift", "cm", 100.0, tab="drift"),
    "roof_acceleration": Quantity("roof absolute acceleration", "m/s²", tab="acceleration"),
    "control_force": Quantity("control force", "kN", 1e-3, tab="force"),
    "tmd_stroke": Quantity("TMD stroke", "m", tab="stroke"),
}
GROUND = Quantity("ground acceleration", "m/s²", tab="ground")
GROUND_SERIES = {"record": "record (as the table is driven)", "table_accelerometer": "table accelerometer"}
ROOF_ESTIMATE = "roof_estimate_m"  # a controller's estimate of the roof: plotted beside the measured roof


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
    """The time series of one run, SI units (the recording logs each times its Quantity's scale)."""
    return {
        "roof_displacement": hist.disp[:, n_floors - 1],
        "story1_drift": hist.disp[:, 0],
        "roof_acceleration": hist.abs_acc[:, n_floors - 1],
        "control_force": hist.force,
        "tmd_stroke": hist.stroke,
    }


UNIT_SUFFIXES = {  # a signal's name ends in its SI unit; shown as (unit, scale): forces in kN as everywhere else
    "m_per_N": ("m/kN", 1e3), "N": ("kN", 1e-3), "m": ("m", 1.0), "s": ("s", 1.0), "mps": ("m/s", 1.0),
}
GREEK = {"alpha": "α", "beta": "β", "gamma": "γ", "sigma": "σ", "lambda": "λ", "theta": "θ", "mu": "μ"}


def signal_quantity(name: str) -> Quantity:
    """How a controller's signal is labelled: `roof_estimate_m` is "roof estimate (m)", `u_pid_N` "u pid (kN)",
    a symbol keeps its subscript (`gamma_I` is "γ_I (-)"); a name without a unit suffix is dimensionless."""
    for suffix, (unit, scale) in UNIT_SUFFIXES.items():
        if name.endswith("_" + suffix) and len(name) > len(suffix) + 1:
            stem = name[:-len(suffix) - 1]
            break
    else:
        stem, unit, scale = name, "-", 1.0
    parts = [GREEK.get(w, w) for w in stem.split("_")]
    symbol = all(len(w) <= 2 or w in GREEK.values() for w in parts)  # gamma_I, K_I, e_y: a symbol, subscripted
    return Quantity("_".join(parts) if symbol else " ".join(parts), unit, scale)


def grid_of(n: int) -> tuple[int, int]:
    """(columns, rows) of the 3-D view's buildings: a near-square block fills a half-screen view (4 x 3 for 12)."""
    cols = max(1, min(n, math.ceil(math.sqrt(1.3 * n))))
    return cols, max(1, math.ceil(n / cols))


def building_origin(j: int, n: int, height_m: float, scale: float) -> tuple[float, float]:
    """(x, z) of the j-th building's table: rows from the top left, BUILDING_SPACING apart along x, one
    building's height and a label's room apart in z."""
    cols, rows = grid_of(n)
    row, col = divmod(j, cols)
    return BUILDING_SPACING * scale * col, row_pitch(height_m, scale) * (rows - 1 - row)


def row_pitch(height_m: float, scale: float) -> float:
    return height_m + 12.0 * scale


def write_recording(path: Path, spec: BuildingSpec, runs: list[tuple[str, object]], title: str) -> Path:
    """runs: (controller name, Histories) pairs on one record. Written to a temporary file, then renamed."""
    path = Path(path)
    tmp = path.with_name(path.name + ".partial")
    rec = rr.RecordingStream("atmd_mujoco", recording_id=title)
    height, scale = float(np.sum(spec.story_height_m)), length_scale(spec)
    events = events_of(runs)
    end_s = max(float(hist.t[-1]) for _, hist in runs)
    rec.save(tmp, default_blueprint=blueprint({name: sorted(hist.signals or {}) for name, hist in runs},
                                              height, scale, spec.n_floors if spec.hysteresis is not None else 0,
                                              events=bool(events), end_s=end_s))
    n = spec.n_floors
    first = runs[0][1]
    for (key, label), values in zip(GROUND_SERIES.items(), (first.ground_acc, first.table_acc)):
        entity = f"ground/{key}"
        rec.log(entity, rr.SeriesLines(names=label, colors=[(128, 128, 128) if key == "record" else (31, 119, 180)]),
                static=True)
        _send_line(rec, entity, first.t, values)
    order = [name for name, _ in runs]
    for j, (name, hist) in enumerate(runs):
        colour, width = colour_of(name, order), style_of(name, order).width
        for key, values in series_of(hist, n).items():
            if values is None:
                continue
            q = SERIES[key]
            rec.log(f"series/{key}/{name}", rr.SeriesLines(names=name, colors=[colour], widths=[width]), static=True)
            _send_line(rec, f"series/{key}/{name}", hist.t, q.scale * np.asarray(values))
        st = np.asarray(hist.signal_t) if hist.signal_t is not None else None
        every = max(1, int(round(FRAME_DT / float(st[1] - st[0])))) if st is not None and len(st) > 1 else 1
        for sig, values in (hist.signals or {}).items():  # slow internal states: one sample per frame
            q = signal_quantity(sig)
            entity = f"signals/{name}/{sig}"
            rec.log(entity, rr.SeriesLines(names=f"{q.label} ({name})", colors=[colour]), static=True)
            rec.send_columns(entity, indexes=[rr.TimeColumn("time", duration=st[::every])],
                             columns=rr.Scalars.columns(scalars=q.scale * np.asarray(values)[::every]))
            if sig == ROOF_ESTIMATE:  # the measured roof beside the estimate, in the same view
                rec.log(f"{entity}/measured", rr.SeriesLines(names="measured roof displacement",
                                                             colors=[(128, 128, 128)], widths=[2.0]), static=True)
                _send_line(rec, f"{entity}/measured", hist.t, hist.disp[:, n - 1])
        x0, z0 = building_origin(j, len(runs), height, scale)
        _log_building(rec, f"building/{name}", hist, spec, x_offset=x0, colour=colour, z_offset=z0,
                      label_row=j % 2 if max(map(len, order)) > LONG_NAME else 0)
        if hist.hysteretic_force is not None:
            _log_loops(rec, name, hist, spec, colour)
    for name, text, time_s in events:
        rec.set_time("time", duration=time_s)
        rec.log(f"events/{name}", rr.TextLog(text, level="WARN"))
    rec.flush()
    rec.disconnect()
    os.replace(tmp, path)
    return path


LONG_NAME = 16  # characters: longer names under neighbouring buildings go on alternate rows, so they never touch


def _send_line(rec, entity: str, t: np.ndarray, values: np.ndarray) -> None:
    t_env, v_env = envelope_line(t, values)
    rec.send_columns(entity, indexes=[rr.TimeColumn("time", duration=t_env)],
                     columns=rr.Scalars.columns(scalars=v_env))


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
            out.append((name, f"{name} fell back to the passive TMD: {hist.fallback.reason}",
                        hist.fallback.time_s))
        if hist.partial:
            out.append((name, f"{name} stopped: {hist.partial['reason']}", hist.partial["time_s"]))
        out += [(name, f"{name}: {text}", t) for t, text in hist.events]
        ev = hist.plant_event
        if ev is not None and ev.fired:
            out.append((name, f"plant event: {ev.where} lost {100 * ev.loss:g} % of its stiffness", ev.time_s_fired))
    return out


def _log_building(rec, root: str, hist, spec: BuildingSpec, x_offset: float, colour, z_offset: float = 0.0,
                  label_row: int = 0) -> None:
    """One building on its table, its table's centre at (x_offset, 0, z_offset)."""
    heights = z_offset + np.cumsum(spec.story_height_m)
    every = max(1, int(round(FRAME_DT / (hist.t[1] - hist.t[0])))) if len(hist.t) > 1 else 1
    idx = np.arange(0, len(hist.t), every)
    time_col = [rr.TimeColumn("time", duration=hist.t[idx])]
    table_x = hist.table_pos[idx]
    n_frames = len(idx)
    zeros = np.zeros(n_frames)
    name = root.split("/")[-1]
    s = length_scale(spec)
    rec.log(f"{root}/table", rr.Boxes3D(half_sizes=[[9.0 * s, 7.0 * s, 0.25 * s]],
                                        centers=[[x_offset, 0, z_offset - 0.25 * s]],
                                        colors=[colour]), static=True)
    # the name under the table, neighbours on alternate rows: a dozen names side by side do not run together
    rec.log(f"{root}/name", rr.Points3D([[x_offset, -7.0 * s, z_offset - (2.5 + 3.5 * label_row) * s]], radii=[0.01],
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
    z0 = np.concatenate([[z_offset], heights[:-1]])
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


FOV_Y = math.radians(50.0)  # what Rerun's camera shows (measured on a screenshot: 50-52 degrees, both ways)
VIEW_ASPECT = 0.85  # the 3-D view's width over its height (half of a 1400 x 800 window, under the tab bar)


def side_view(n_buildings: int, height_m: float, scale: float = 1.0) -> rrb.EyeControls3D:
    """A camera in front of the block of buildings (they stand in grid_of's rows, move along x), looking along +y
    at its middle, just far enough back that the whole block and its labels fill the view, z up."""
    cols, rows = grid_of(n_buildings)
    width = scale * (BUILDING_SPACING * (cols - 1) + 20.0)
    height = row_pitch(height_m, scale) * rows
    centre_x = scale * BUILDING_SPACING * (cols - 1) / 2
    centre_z = row_pitch(height_m, scale) * (rows - 1) / 2 + 0.4 * height_m
    distance = 1.1 * max(height / 2, width / 2 / VIEW_ASPECT) / math.tan(FOV_Y / 2)
    return rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=[centre_x, -distance, centre_z],
                             look_target=[centre_x, 0.0, centre_z], eye_up=[0.0, 0.0, 1.0])


def plot(origin: str, name: str, end_s: float, legend: bool = True) -> rrb.TimeSeriesView:
    """A time series view over the whole run, its time axis LEGEND_ROOM longer: the legend stands at the top
    right, in the room past the record, not over the data (and it lists every series)."""
    span = rr.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                        end=rrb.TimeRangeBoundary.absolute(seconds=(1 + LEGEND_ROOM) * end_s))
    return rrb.TimeSeriesView(
        origin=origin, name=name, axis_x=rrb.TimeAxis(view_range=span),
        plot_legend=rrb.PlotLegend(corner="RightTop", visible=legend))


def blueprint(signals: dict[str, list[str]], height_m: float = 33.0, scale: float = 1.0,
              loops: int = 0, events: bool = False, end_s: float = 60.0) -> rrb.Blueprint:
    """signals: controller -> the names of its internal signals (one building per controller). Opens on the
    simulated-time timeline `time` (every series is on it), the 3-D view on the left, the plots in tabs on the
    right, one per tab (the whole height: a dozen legend entries and many ticks), the ground's after the roof's
    acceleration."""
    plots = [(q.tab, plot(f"/series/{key}", q.title, end_s)) for key, q in SERIES.items()]
    plots.insert(3, (GROUND.tab, plot("/ground", GROUND.title, end_s)))
    containers = [rrb.Vertical(view, name=tab) for tab, view in plots]
    for name, sigs in signals.items():
        if sigs:
            views = [plot(f"/signals/{name}/{sig}", signal_quantity(sig).title, end_s, legend=sig == ROOF_ESTIMATE)
                     for sig in sigs]
            containers.append(rrb.Grid(*views, name=f"{name} signals") if len(views) > 2 else
                              rrb.Vertical(*views, name=f"{name} signals"))
    if loops:  # a yielding building: each story's loop (force up, drift along; y flipped to point up)
        containers.append(rrb.Grid(*[rrb.Spatial2DView(origin=f"/hysteresis/story_{i + 1}",
                                                       name=f"story {i + 1} (cm, MN)") for i in range(loops)],
                                   name="hysteresis loops"))
    if events:  # only when something happened: an empty events tab says nothing
        containers.append(rrb.TextLogView(origin="/events", name="events"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/building", name=f"building (motion x{DISPLAY_SCALE:g}, columns by "
                              f"{'ductility demand' if loops else 'drift'})",
                              eye_controls=side_view(len(signals), height_m, scale)),
            rrb.Tabs(*containers),
            column_shares=[1, 1],
        ),
        rrb.TimePanel(timeline="time", state="collapsed", play_state="paused"),
        collapse_panels=True,
    )
