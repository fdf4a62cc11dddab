"""The building as an OpenSees model: the one description the benchmark runs in process and
`python -m atmd_mujoco.opensees --building NAME --out model.py` (opensees.py, the command) writes as a standalone
OpenSeesPy script.

The model (`model_commands`): one node per floor and one per damper (the TMD) on a 1-D line, the ground node fixed; each
story a zeroLength element between its floors (an Elastic material of k_i, or for a yielding building a BoucWen one:
OpenSees' z is a displacement, F = alpha k u + (1 - alpha) k z, ours is z / x_y, so its beta and gamma are ours over
x_y^n, A = 1, no degradation); each damper's spring and dashpot (k_T, c_T) to its floor; Rayleigh damping as specified,
C = a0 M on the floor masses and a1 K on the story springs (on the initial stiffness for a yielding story). The
analysis (`analysis_commands`): the record as a Path time series (linear between samples, a zero after it, as the
testbed drives its table), UniformExcitation, Newmark average acceleration (gamma 1/2, beta 1/4) at step h.
The TMD is passive (no actuator): the script is the testbed's `passive` run, and matches its peak roof.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .io import atomic_write_text

ACCEL = "ACCEL"  # the record's values stand in the script as this list, not inline


def model_commands(spec) -> list[tuple[str, tuple]]:
    """(OpenSeesPy function, arguments) in order: nodes 0 (ground) .. n (roof), then n + 1, n + 2, .. the dampers
    (spec.dampers' order: the TMD of the shipped building, both of the tower's); materials and elements 1 .. n the
    stories, then the dampers' springs and dashpots to their floors."""
    n, hyst, dampers = spec.n_floors, spec.hysteresis, spec.dampers
    cmds: list[tuple[str, tuple]] = [("wipe", ()), ("model", ("basic", "-ndm", 1, "-ndf", 1)), ("node", (0, 0.0)),
                                     ("fix", (0, 1))]
    cmds += [("node", (i, 0.0)) for i in range(1, n + len(dampers) + 1)]
    cmds += [("mass", (i, float(m))) for i, m in enumerate(spec.floor_mass_kg, start=1)]
    cmds += [("mass", (n + j, float(d.mass_kg))) for j, d in enumerate(dampers, start=1)]
    for i, k in enumerate(spec.story_stiffness_N_per_m, start=1):
        if hyst is None:
            cmds.append(("uniaxialMaterial", ("Elastic", i, float(k))))
        else:
            scale = float(hyst.yield_drift_m[i - 1]) ** hyst.n
            cmds.append(("uniaxialMaterial", ("BoucWen", i, float(hyst.post_yield_ratio), float(k), float(hyst.n),
                                              float(hyst.gamma) / scale, float(hyst.beta) / scale, 1.0, 0.0, 0.0,
                                              0.0)))
        cmds.append(("element", ("zeroLength", i, i - 1, i, "-mat", i, "-dir", 1, "-doRayleigh", 1)))
    for j, d in enumerate(dampers, start=1):  # an active mass driver (k = 0) is its dashpot alone
        cmds.append(("uniaxialMaterial", ("Elastic", n + j, float(d.stiffness_N_per_m), float(d.damping_Ns_per_m))))
        cmds.append(("element", ("zeroLength", n + j, d.floor, n + j, "-mat", n + j, "-dir", 1)))
    # "-nodeOnly" / "-eleOnly": a plain "-node" region also takes the elements between its nodes (and "-ele" their
    # nodes), so the second region would reset the first one's factors (measured: 5% off)
    cmds.append(("region", (1, "-nodeOnly", *range(1, n + 1), "-rayleigh", float(spec.rayleigh_a0), 0.0, 0.0, 0.0)))
    beta_k = (float(spec.rayleigh_a1), 0.0) if hyst is None else (0.0, float(spec.rayleigh_a1))
    cmds.append(("region", (2, "-eleOnly", *range(1, n + 1), "-rayleigh", 0.0, *beta_k, 0.0)))
    return cmds


def analysis_commands(spec, record_dt: float, accel) -> list[tuple[str, tuple]]:
    """The excitation and the transient analysis; `accel` the record's values (m/s^2) with a zero appended, or the
    name ACCEL for a script's list."""
    values = (ACCEL,) if isinstance(accel, str) else tuple(float(a) for a in accel)
    yielding = spec.hysteresis is not None
    return [("timeSeries", ("Path", 1, "-dt", float(record_dt), "-values", *values)),
            ("pattern", ("UniformExcitation", 1, 1, "-accel", 1)),
            ("constraints", ("Plain",)), ("numberer", ("Plain",)), ("system", ("BandGeneral",)),
            ("test", ("NormDispIncr", 1e-12, 50 if yielding else 10)),
            ("algorithm", ("Newton" if yielding else "Linear",)),
            ("integrator", ("Newmark", 0.5, 0.25)), ("analysis", ("Transient",))]


def apply(ops, commands: list[tuple[str, tuple]]) -> None:
    """Issue the commands to an OpenSeesPy module."""
    for name, args in commands:
        getattr(ops, name)(*args)


def _call(name: str, args: tuple) -> str:
    parts = ["*ACCEL" if a == ACCEL else repr(a) for a in args]
    return f"    ops.{name}({', '.join(parts)})"


def excitation(record) -> np.ndarray:
    """The record's values as the Path series takes them: the testbed's ground (Record.ground_acceleration) is
    linear between samples and zero after the last, through one record step."""
    return np.append(record.accel, 0.0)


def script(spec, record, h: float | None = None) -> str:
    """A standalone OpenSeesPy script: this building, this record, the analysis at step h (default the
    building's physics step); run it to print the peak roof displacement, --out FILE for the roof history."""
    h = spec.physics_dt_s if h is None else h
    n_steps = int(round(record.npts * record.dt / h))
    accel = ",\n    ".join(", ".join(repr(float(a)) for a in row) for row in np.array_split(
        excitation(record), max(1, -(-len(excitation(record)) // 6))))
    lines = [
        f'"""OpenSeesPy model of the building {spec.name} ({spec.n_floors} stories, {len(spec.dampers)} passive '
        f'damper(s)) on the record {record.name},',
        "written by `python -m atmd_mujoco.opensees` (atmd-mujoco). Units: SI (kg, N/m, N s/m, m, s).",
        "",
        "    python model.py                # prints the peak roof displacement relative to the ground",
        "    python model.py --out roof.csv # and writes the roof displacement history (t_s, roof_disp_m)",
        '"""',
        "import sys",
        "",
        "import openseespy.opensees as ops",
        "",
        f"ROOF_NODE = {spec.n_floors}",
        f"H = {h!r}  # s, the analysis step",
        f"N_STEPS = {n_steps}",
        f"RECORD_DT = {float(record.dt)!r}  # s",
        "ACCEL = [  # m/s^2, the record as the table is driven, a zero after it",
        f"    {accel},",
        "]",
        "",
        "",
        "def build():",
        "    \"\"\"The building: nodes, masses, story springs, the TMD, Rayleigh damping.\"\"\"",
        *[_call(name, args) for name, args in model_commands(spec)],
        "",
        "",
        "def analyze():",
        "    \"\"\"The record through the building: the roof displacement relative to the ground at every step.\"\"\"",
        *[_call(name, args) for name, args in analysis_commands(spec, record.dt, ACCEL)],
        "    roof = [0.0]",
        "    for k in range(N_STEPS):",
        "        if ops.analyze(1, H) != 0:",
        "            sys.exit(f\"the analysis failed at step {k + 1}\")",
        "        roof.append(ops.nodeDisp(ROOF_NODE, 1))",
        "    return roof",
        "",
        "",
        "if __name__ == \"__main__\":",
        "    build()",
        "    roof = analyze()",
        "    print(f\"peak roof displacement {max(abs(x) for x in roof):.9e} m\")",
        "    if \"--out\" in sys.argv:",
        "        with open(sys.argv[sys.argv.index(\"--out\") + 1], \"w\") as f:",
        "            f.write(\"t_s,roof_disp_m\\n\")",
        "            f.writelines(f\"{k * H!r},{x!r}\\n\" for k, x in enumerate(roof))",
        "",
    ]
    return "\n".join(lines)


def write_script(spec, record, path: Path, h: float | None = None) -> Path:
    return atomic_write_text(Path(path), script(spec, record, h))
