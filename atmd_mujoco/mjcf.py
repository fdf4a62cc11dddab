"""Spec -> MJCF, authored with dm_control's `mjcf` module.

The model:
- `table`: a shaking-table body on a slide joint (x) in the world. It is driven as an ideal acceleration source:
  its joint carries a very large armature I_t (TABLE_INERTIA_RATIO times the building's mass) and the actuator
  `table_drive` pushes it with I_t * act, where act integrates the actuator's control (dyntype "integrator").
  The simulation loop sets that control to the slope of the ground acceleration over each step, so act, and with it
  the table's acceleration, is the record interpolated linearly *inside* every integrator stage. The building's
  reaction disturbs the table's acceleration by at most (base shear) / I_t, about 1e-12 of the record.
- `floor_i`: children of the table on slide joints, so joint positions are displacements relative to the ground
  (the table). Joint damping: the floor's dashpot to the ground (the mass-proportional Rayleigh part).
- `story_i` fixed tendons (q_i - q_{i-1}) carry the story's stiffness and its dashpot (the stiffness-proportional
  part): together K and the full C of the description, exactly.
- one body per damper (named as in the description), on its own slide joint, tied to its floor by a tendon
  (q_damper - q_floor; `stroke` for the active damper, `stroke_<name>` for a passive one) with its k and c. The
  actuator `damper` acts on the active damper's tendon (D = -1 on its floor, +1 on it), force range +-u_max.
- sensors: the output map's (atmd_mujoco/outputs.py), one MuJoCo sensor per named output.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from dm_control import mjcf

from .io import atomic_write_text
from .spec import BuildingSpec, Plant
from .structure import plant_properties

TABLE_INERTIA_RATIO = 1e12
TABLE_MASS_RATIO = 0.01  # the table's own (physical) mass, for display; the armature dominates
SLAB_SIZE = (6.0, 6.0, 0.15)  # half sizes (m) of the floor slabs in the 3D model, display only


def build_mjcf(spec: BuildingSpec, plant: Plant | None = None, with_tmd: bool = True, physics_dt: float = 1e-3,
               integrator: str = "RK4", end_stops: bool = False) -> mjcf.RootElement:
    """The plant `spec.perturbed(plant)` on its shaking table; its sensors are the output map's (outputs.py)."""
    spec = spec.perturbed(plant)
    n = spec.n_floors
    heights = spec.floor_heights_m
    prop = plant_properties(spec)

    root = mjcf.RootElement(model=f"{spec.name}{'' if with_tmd else '_bare'}")
    root.compiler.inertiafromgeom = "false"
    root.compiler.angle = "radian"
    root.option.timestep = physics_dt
    root.option.integrator = integrator
    root.option.gravity = [0.0, 0.0, -spec.gravity_mps2]
    root.option.flag.contact = "disable"
    root.visual.map.znear = 0.01
    root.visual.map.zfar = 1000.0
    root.visual.scale.framelength = 1.0
    root.visual.scale.framewidth = 0.1
    root.asset.add("material", name="slab", rgba=[0.7, 0.7, 0.75, 1])
    root.asset.add("material", name="tmd", rgba=[0.85, 0.3, 0.2, 1])
    root.asset.add("material", name="table", rgba=[0.3, 0.35, 0.45, 1])
    root.worldbody.add("light", pos=[0, -40, 60], dir=[0, 0.5, -1], directional="true")

    size = slab_size(spec)
    m_building = float(prop.floor_mass_kg.sum())  # the plant's (the table's inertia is relative to it)
    table = root.worldbody.add("body", name="table", pos=[0, 0, 0])
    table.add("inertial", pos=[0, 0, 0], mass=TABLE_MASS_RATIO * m_building, diaginertia=[1.0, 1.0, 1.0])
    table.add("joint", name="table", type="slide", axis=[1, 0, 0], armature=TABLE_INERTIA_RATIO * m_building)
    table.add("geom", name="table", type="box", size=[size[0] * 5 / 3, size[1] * 5 / 3, size[2] * 5 / 3],
              pos=[0, 0, -size[2] * 5 / 3], material="table", contype=0, conaffinity=0)
    table.add("site", name="table", pos=[0, 0, 0])

    for i in range(n):  # joint damping: the floor's dashpot to the ground (mass-proportional Rayleigh part)
        body = table.add("body", name=f"floor_{i + 1}", pos=[0, 0, heights[i]])
        body.add("inertial", pos=[0, 0, 0], mass=prop.floor_mass_kg[i], diaginertia=[1.0, 1.0, 1.0])
        body.add("joint", name=f"floor_{i + 1}", type="slide", axis=[1, 0, 0], damping=prop.floor_damping_Ns_per_m[i])
        body.add("geom", name=f"floor_{i + 1}", type="box", size=list(size), material="slab", contype=0, conaffinity=0)
        body.add("site", name=f"floor_{i + 1}", pos=[0, 0, 0])

    hyst = spec.hysteresis
    elastic_part = 1.0 if hyst is None else hyst.post_yield_ratio  # a yielding story's spring: alpha k
    for i in range(n):
        tendon = root.tendon.add("fixed", name=f"story_{i + 1}", stiffness=elastic_part * prop.story_stiffness_N_per_m[i]
                                 - prop.story_geometric_stiffness_N_per_m[i],  # P-Delta: -P_i / h_i (structure.py)
                                 damping=prop.story_damping_Ns_per_m[i], springlength=[0.0, 0.0])
        tendon.add("joint", joint=f"floor_{i + 1}", coef=1.0)
        if i > 0:
            tendon.add("joint", joint=f"floor_{i}", coef=-1.0)

    for d in spec.dampers if with_tmd else ():
        box = damper_half_size(spec)
        body = table.add("body", name=d.name, pos=[0, 0, heights[d.floor - 1] + size[2] + box[2]])
        body.add("inertial", pos=[0, 0, 0], mass=d.mass_kg, diaginertia=[1.0, 1.0, 1.0])
        body.add("joint", name=d.name, type="slide", axis=[1, 0, 0])
        body.add("geom", name=d.name, type="box", size=list(box), material="tmd", contype=0, conaffinity=0)
        body.add("site", name=d.name, pos=[0, 0, 0])
        stroke = root.tendon.add("fixed", name=stroke_tendon(d), stiffness=d.stiffness_N_per_m,
                                 damping=d.damping_Ns_per_m, springlength=[0.0, 0.0])
        if end_stops and d.active:  # the realism option: a stiff, damped bumper at +-s_max (a tendon limit)
            from .imperfections import BUMPER_SOLREF
            stroke.limited = "true"
            stroke.range = [-spec.stroke_limit_m, spec.stroke_limit_m]
            stroke.solreflimit = list(BUMPER_SOLREF)
            # the table's huge armature makes the constraint problem stiff: the default 100 Newton iterations stop
            # short and the bumper force chatters between steps (measured: 0.2 to 206 MN); converged, it is smooth
            root.option.iterations = 1000
            root.option.tolerance = 1e-14
        stroke.add("joint", joint=d.name, coef=1.0)
        stroke.add("joint", joint=f"floor_{d.floor}", coef=-1.0)

    root.actuator.add("general", name="table_drive", joint="table", dyntype="integrator",
                      gainprm=[TABLE_INERTIA_RATIO * m_building + TABLE_MASS_RATIO * m_building],
                      biastype="none", ctrllimited="false", actlimited="false")
    if hyst is not None:  # each story's Bouc-Wen part: an actuator of user dynamics, activation z (hysteresis.py)
        for i in range(n):
            k, x_y = prop.story_stiffness_N_per_m[i], hyst.yield_drift_m[i]
            root.actuator.add("general", name=f"hysteresis_{i + 1}", tendon=f"story_{i + 1}", dyntype="user",
                              dynprm=[x_y, hyst.beta, hyst.gamma, hyst.n, 1.0] + [0.0] * 5, gaintype="fixed",
                              gainprm=[-(1.0 - hyst.post_yield_ratio) * k * x_y], biastype="none",
                              ctrllimited="false", actlimited="false")
    if with_tmd:
        u = spec.force_limit_N
        root.actuator.add("general", name="damper", tendon=stroke_tendon(spec.active), gear=[1.0], ctrllimited="true",
                          ctrlrange=[-u, u], forcelimited="true", forcerange=[-u, u])

    dof_body = spec.outputs(with_tmd).dof_names
    for o in spec.outputs(with_tmd).outputs:
        target = dof_body[o.dof] if o.dof >= 0 else None
        if o.kind == "disp":
            root.sensor.add("jointpos", name=o.name, joint=target)
        elif o.kind == "vel":
            root.sensor.add("jointvel", name=o.name, joint=target)
        elif o.kind == "acc":  # the x component is the slide's direction
            root.sensor.add("accelerometer", name=o.name, site=target)
        elif o.kind == "drift":
            root.sensor.add("tendonpos", name=o.name, tendon=f"story_{o.dof + 1}")
        elif o.kind in ("stroke", "stroke_rate"):
            d = next(d for d in spec.dampers if d.name == target)
            root.sensor.add("tendonpos" if o.kind == "stroke" else "tendonvel", name=o.name, tendon=stroke_tendon(d))
        elif o.kind == "table_pos":
            root.sensor.add("jointpos", name=o.name, joint="table")
        elif o.kind == "table_vel":
            root.sensor.add("jointvel", name=o.name, joint="table")
        elif o.kind == "table_acc":
            root.sensor.add("accelerometer", name=o.name, site="table")
        elif o.kind == "damper_force":
            root.sensor.add("actuatorfrc", name=o.name, actuator="damper")
        elif o.kind == "hysteretic_force":  # the force on the story tendon: minus the restoring part
            root.sensor.add("actuatorfrc", name=o.name, actuator=f"hysteresis_{o.dof + 1}")
    if with_tmd and end_stops:
        root.sensor.add("tendonlimitfrc", name="bumper_force", tendon=stroke_tendon(spec.active))

    root.worldbody.add("camera", name="side", pos=[0, -3.2 * heights[-1], 0.55 * heights[-1]],
                       xyaxes=[1, 0, 0, 0, 0, 1])
    return root


def stroke_tendon(damper) -> str:
    """The tendon x_damper - x_floor that carries a damper's spring and dashpot (and the actuator)."""
    return "stroke" if damper.active else f"stroke_{damper.name}"


def slab_size(spec: BuildingSpec) -> tuple[float, float, float]:
    """Half sizes (m) of a floor slab in the 3D model, display only: 6 m x 6 m x 0.15 m for a 3 m story."""
    s = float(np.mean(spec.story_height_m)) / 3.0
    return (SLAB_SIZE[0] * s, SLAB_SIZE[1] * s, SLAB_SIZE[2] * s)


def damper_half_size(spec: BuildingSpec) -> tuple[float, float, float]:
    """Half sizes of a damper's box, display only (1.5 m x 1.5 m x 0.5 m for a 3 m story)."""
    s = float(np.mean(spec.story_height_m)) / 3.0
    return (1.5 * s, 1.5 * s, 0.5 * s)


def mjcf_xml(spec: BuildingSpec, plant: Plant | None = None, with_tmd: bool = True, physics_dt: float = 1e-3,
             integrator: str = "RK4", end_stops: bool = False) -> str:
    return build_mjcf(spec, plant, with_tmd, physics_dt, integrator, end_stops).to_xml_string(precision=17)


def write_model_xml(spec: BuildingSpec, path: Path) -> None:
    """The nominal model with its TMD, as a user opens it in MuJoCo's viewer (`python -m mujoco.viewer`)."""
    atomic_write_text(path, mjcf_xml(spec))  # a reader never finds half a model


def main(argv=None) -> int:
    """python -m atmd_mujoco.mjcf: regenerate the shipped XMLs (models/<building>.xml) from the shipped specs."""
    import argparse  # noqa: PLC0415  (a maintainer's command: argparse's usage line; cli's: a cycle, sim -> mjcf)

    from .spec import load_spec  # noqa: PLC0415
    from .workspace import models_dir  # noqa: PLC0415
    argparse.ArgumentParser(prog="python -m atmd_mujoco.mjcf", description=main.__doc__).parse_args(argv)
    for yaml_path in sorted(models_dir().glob("*.yaml")):
        target = yaml_path.with_suffix(".xml")
        write_model_xml(load_spec(yaml_path), target)
        print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
