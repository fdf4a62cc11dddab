"""A run's time histories (`Histories`, what `sim.simulate` returns), what a run keeps of them on disk, and how
it is read back: one layout for `run` and the study.

By default each series is kept as its envelope: the minimum and the maximum over bins of BIN_S (20 ms: about 50 bins
per period of the first mode, 0.95 s), in float32 (7 significant digits), compressed. A peak of the stored series is the run's peak
(to float32), so every peak metric and figure is unchanged; what is lost is the 1 ms shape inside a bin. `full`
keeps every physics step in float64 (`--full-histories`).

Layout of the .npz: `t` (the bin starts, s; in full, the sample times), `bin_s` (0 in full), the ground's series
(ground_acc, table_pos, table_acc: once, unprefixed) and, per series key and run prefix (`<controller>/` in a run
folder, none in a study's runs/<key>.npz): `<prefix><key>_min` and `<prefix><key>_max` of shape (bins, ...), or
`<prefix><key>` in full.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .results import Fallback, PlantEventReport

BIN_S = 0.02
GROUND_KEYS = ("ground_acc", "table_pos", "table_acc")  # the same in every run on a record
KEYS = GROUND_KEYS + ("disp", "vel", "abs_acc", "force", "stroke")


@dataclass
class Histories:
    """Time histories at t_k, k = 0..N; DOFs are floor 1..n (and the TMD last when present)."""
    t: np.ndarray
    ground_acc: np.ndarray   # the record as the table is driven (m/s^2)
    table_pos: np.ndarray
    table_vel: np.ndarray | None  # None when read back from the stored layout (not kept)
    table_acc: np.ndarray    # the table's accelerometer
    disp: np.ndarray         # (N+1, ndof) relative to the ground
    vel: np.ndarray
    abs_acc: np.ndarray      # accelerometers, world x
    force: np.ndarray        # damper actuator force, held over [t_k, t_k+1)
    stroke: np.ndarray | None
    stroke_rate: np.ndarray | None
    signals: dict[str, np.ndarray] = field(default_factory=dict)  # controller internals, at control updates
    signal_t: np.ndarray | None = None
    fallback: Fallback | None = None
    partial: dict | None = None  # {"time_s", "reason"} when the run stopped early (unstable)
    bumper_force: np.ndarray | None = None  # end stops' force on the stroke (the actuator's sign), when modelled
    hysteretic_force: np.ndarray | None = None  # (N+1, n) yielding stories' Bouc-Wen restoring part (N)
    realtime: object | None = None  # a paced run's realtime.Pacer (its per-period records and report)
    events: list = field(default_factory=list)  # (time s, message): what a controller's link reported (remote.py)
    plant_event: PlantEventReport | None = None  # events.py: the event, and when it fired
    loop: str = "rollout"  # how it was stepped: "rollout" (open loop), "python" or "native" (a linear law in C)


def envelope(x: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-bin minimum and maximum of x over bins of m samples along axis 0 (the last bin may be shorter)."""
    x = np.asarray(x)
    n_bins = -(-len(x) // m)
    pad = n_bins * m - len(x)
    if pad:  # repeat the last sample: neither extreme changes
        x = np.concatenate([x, np.repeat(x[-1:], pad, axis=0)])
    b = x.reshape((n_bins, m) + x.shape[1:])
    return b.min(axis=1), b.max(axis=1)


def history_arrays(hist, prefix: str = "", full: bool = False, with_time: bool = True) -> dict[str, np.ndarray]:
    """The arrays of one run's Histories in the layout of the module docstring; without `with_time` (the other runs
    of a run folder) the time and the ground's series are left to the first run's arrays, unprefixed."""
    dt = float(hist.t[1] - hist.t[0]) if len(hist.t) > 1 else BIN_S
    m = max(1, int(round(BIN_S / dt)))
    out: dict[str, np.ndarray] = {}
    if with_time:
        out["t"] = np.asarray(hist.t) if full else np.asarray(hist.t[::m])
        out["bin_s"] = np.array(0.0 if full else m * dt)
    for key in KEYS:
        x = getattr(hist, key, None)
        if x is None or (key in GROUND_KEYS and not with_time):
            continue
        pre = "" if key in GROUND_KEYS else prefix
        if full:
            out[f"{pre}{key}"] = np.asarray(x)
        else:
            lo, hi = envelope(x, m)
            out[f"{pre}{key}_min"], out[f"{pre}{key}_max"] = lo.astype(np.float32), hi.astype(np.float32)
    return out


def read_series(arrays, prefix: str = "") -> dict[str, np.ndarray]:
    """{"t": times, key: values} from the stored layout, for figures and recordings: a full history as it is; an
    envelope as a line through each bin's minimum and maximum (at the bin's start and middle), which draws the
    same band as the 1 ms series and keeps its peaks."""
    files = list(arrays.keys()) if hasattr(arrays, "keys") else list(arrays.files)
    t = np.asarray(arrays["t"])
    bin_s = float(arrays["bin_s"]) if "bin_s" in files else 0.0
    out: dict[str, np.ndarray] = {}
    for key in KEYS:
        name = key if key in GROUND_KEYS else f"{prefix}{key}"
        if bin_s == 0.0 and name in files:
            out[key] = np.asarray(arrays[name], dtype=float)
        elif f"{name}_min" in files:
            lo = np.asarray(arrays[f"{name}_min"], dtype=float)
            hi = np.asarray(arrays[f"{name}_max"], dtype=float)
            out[key] = np.stack([lo, hi], axis=1).reshape((2 * len(lo),) + lo.shape[1:])
    out["t"] = t if bin_s == 0.0 else np.column_stack([t, t + bin_s / 2]).ravel()
    return out


def stored_histories(arrays, prefix: str = ""):
    """The stored layout read back as a typed `Histories`: the series of read_series, the controller's
    signals, and None for what a run does not keep (table velocity, stroke rate)."""
    files = list(arrays.keys()) if hasattr(arrays, "keys") else list(arrays.files)
    h = read_series(arrays, prefix)
    signals = {k.split("/", 1)[1]: np.asarray(arrays[k]) for k in files if k.startswith(f"{prefix}signal/")}
    return Histories(t=h["t"], ground_acc=h["ground_acc"], table_pos=h["table_pos"], table_vel=None,
                     table_acc=h["table_acc"], disp=h["disp"], vel=h["vel"], abs_acc=h["abs_acc"], force=h["force"],
                     stroke=h.get("stroke"), stroke_rate=None, signals=signals,
                     signal_t=np.asarray(arrays[f"{prefix}signal_t"]) if f"{prefix}signal_t" in files else None)
