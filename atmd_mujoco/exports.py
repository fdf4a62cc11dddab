"""`run --export csv,mat,h5`: every run's full time histories (every physics step, float64) in the formats other
tools read, each name carrying its SI unit (docs/exports.md gives the layouts).

One table of columns per run (`columns`): the time, the ground's series, each degree of freedom's displacement,
velocity and absolute acceleration (floor_1 .. floor_n, then the TMD), the control force, the TMD stroke, and, when
the run has them, the end stops' and the yielding stories' forces. Units in the names: `_s`, `_m`, `_mps` (m/s),
`_mps2` (m/s^2), `_N`.
- csv: one file per run, `histories-<controller>.csv`, a header row of the column names, then one row per step
  (10 significant digits);
- mat: `histories.mat` (scipy.io.savemat, MATLAB 5): `t_s`, the ground's series, `controllers` (the names) and a
  struct `runs` with one field per run (its name, `-` and `:` as `_`), each a struct of the run's matrices (steps x
  DOFs), `name` and `dof_names`;
- h5: `histories.h5` (h5py): `/t_s`, `/ground/<series>`, `/runs/<controller>/<series>` (steps x DOFs), each dataset's
  `unit` attribute, each run's `dof_names` and `controller` attributes, and a controller's internal signals under
  `/runs/<controller>/signals/` with their own time `signal_t_s`.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from . import UserError
from .io import atomic_write_file, atomic_write_path

FORMATS = ("csv", "mat", "h5")
GROUND = {"ground_acc_mps2": "ground_acc", "table_pos_m": "table_pos", "table_acc_mps2": "table_acc"}
PER_DOF = {"disp_m": "disp", "vel_mps": "vel", "abs_acc_mps2": "abs_acc"}  # (steps, DOFs)
PER_RUN = {"control_force_N": "force", "tmd_stroke_m": "stroke", "bumper_force_N": "bumper_force",
           "hysteretic_force_N": "hysteretic_force"}  # the last two only when modelled
UNITS = {"s": "s", "m": "m", "mps": "m/s", "mps2": "m/s^2", "N": "N"}


def formats(text: str) -> tuple[str, ...]:
    """--export: a comma-separated subset of csv, mat, h5."""
    asked = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in asked if f not in FORMATS]
    if bad or not asked:
        import argparse
        raise argparse.ArgumentTypeError(f"{text!r}: give one or more of {', '.join(FORMATS)}, comma-separated "
                                         f"(--export csv,mat,h5)")
    return asked


def unit_of(name: str) -> str:
    return UNITS[name.rsplit("_", 1)[1]]


def run_series(hist) -> dict[str, np.ndarray]:
    """A run's own series by exported name (SI): the per-DOF matrices, the force and stroke, what is modelled."""
    out = {name: np.asarray(getattr(hist, key), dtype=float) for name, key in PER_DOF.items()}
    for name, key in PER_RUN.items():
        x = getattr(hist, key)  # None when not modelled
        if x is not None:
            out[name] = np.asarray(x, dtype=float)
    return out


def dof_names(spec, hist) -> tuple[str, ...]:
    """The names of a run's degrees of freedom: floor_1 .. floor_n, and the TMD's when the run has it."""
    return spec.outputs(hist.disp.shape[1] > spec.n_floors).dof_names


def columns(hist, spec) -> dict[str, np.ndarray]:
    """One run as named 1-D columns: t_s, the ground's, then disp_floor_1_m .. (the unit stays last); a
    yielding story's force is hysteretic_force_story_<i>_N."""
    dofs, n_floors = dof_names(spec, hist), spec.n_floors
    out = {"t_s": np.asarray(hist.t, dtype=float)}
    out.update({name: np.asarray(getattr(hist, key), dtype=float) for name, key in GROUND.items()})
    for name, x in run_series(hist).items():
        stem, unit = name.rsplit("_", 1)
        if x.ndim == 1:
            out[name] = x
        else:
            labels = dofs if name in PER_DOF else [f"story_{i + 1}" for i in range(n_floors)]
            for j, label in enumerate(labels):
                out[f"{stem}_{label}_{unit}"] = x[:, j]
    return out


def safe_name(controller: str) -> str:
    """A controller's name as a file name part and a MATLAB field: letters, digits and _ only."""
    name = re.sub(r"[^0-9A-Za-z_]", "_", controller)
    return name if name[:1].isalpha() else f"run_{name}"


def write_csv(out: Path, runs, spec) -> list[Path]:
    paths = []
    for controller, hist in runs:
        cols = columns(hist, spec)
        data = np.column_stack(list(cols.values()))
        path = out / f"histories-{safe_name(controller)}.csv"
        atomic_write_file(path, lambda f: np.savetxt(f, data, fmt="%.10g", delimiter=",", header=",".join(cols),
                                           comments=""))
        paths.append(path)
    return paths


def write_mat(out: Path, runs, spec) -> list[Path]:
    import scipy.io
    first = runs[0][1]
    names = [safe_name(c) for c, _ in runs]
    if len(set(names)) != len(names):
        raise UserError(f"--export mat: the controllers {', '.join(c for c, _ in runs)} collide as MATLAB names")
    content = {"t_s": np.asarray(first.t, dtype=float),
               **{name: np.asarray(getattr(first, key), dtype=float) for name, key in GROUND.items()},
               "controllers": np.array([c for c, _ in runs], dtype=object),
               "runs": {safe: {"name": c, "dof_names": np.array(dof_names(spec, h), dtype=object), **run_series(h),
                              **_signals(h)} for safe, (c, h) in zip(names, runs)}}
    path = out / "histories.mat"
    atomic_write_file(path, lambda f: scipy.io.savemat(f, content, oned_as="column", long_field_names=True))
    return [path]


def _signals(hist) -> dict:
    if not hist.signals:
        return {}
    return {"signal_t_s": np.asarray(hist.signal_t, dtype=float),
            "signals": {safe_name(k): np.asarray(v, dtype=float) for k, v in hist.signals.items()}}


def write_h5(out: Path, runs, spec) -> list[Path]:
    import h5py

    def write(f):
        with h5py.File(f, "w") as h5:
            first = runs[0][1]
            h5.create_dataset("t_s", data=np.asarray(first.t, dtype=float)).attrs["unit"] = "s"
            for name, key in GROUND.items():
                h5.create_dataset(f"ground/{name}", data=np.asarray(getattr(first, key), dtype=float),
                                  compression="gzip").attrs["unit"] = unit_of(name)
            for controller, hist in runs:
                g = h5.create_group(f"runs/{controller.replace('/', '_')}")
                g.attrs["controller"] = controller
                g.attrs["dof_names"] = np.array(dof_names(spec, hist), dtype="S")
                for name, x in run_series(hist).items():
                    g.create_dataset(name, data=x, compression="gzip").attrs["unit"] = unit_of(name)
                if hist.signals:
                    g.create_dataset("signals/signal_t_s", data=np.asarray(hist.signal_t, dtype=float)).attrs[
                        "unit"] = "s"
                    for k, v in hist.signals.items():
                        g.create_dataset(f"signals/{k}", data=np.asarray(v, dtype=float))
    path = out / "histories.h5"
    atomic_write_path(path, write)
    return [path]


WRITERS = {"csv": write_csv, "mat": write_mat, "h5": write_h5}


def export_histories(out: Path, spec, runs: list[tuple[str, object]], asked: tuple[str, ...]) -> list[Path]:
    """Write `asked` formats of the runs ((controller, Histories) pairs on one record) into the folder `out`."""
    paths = []
    for fmt in asked:
        paths += WRITERS[fmt](Path(out), runs, spec)
    return paths
