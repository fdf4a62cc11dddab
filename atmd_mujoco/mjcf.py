"""Spec -> MJCF, authored with dm_control's `mjcf` module.

The model:
- `table`: a shaking-table body on a slide joint (x) in the world. It is driven as an ideal acceleration source:
  its joint carries a very large armature I_t (TABLE_INERTIA_RATIO times the building's mass) and the actuator
  `table_drive` pushes it with I_t * act, where act integrates the actuator's control (dyntype "integrator").
  The simulation loop sets that control to the slope of the ground acceleration over each step, so act, and with it
  the table's acceleration, is the record interpolated linearly *inside* every integrator stage. The building's
  reaction disturbs the table's acceleration by at most (base shear) / I_t, about 1e-12 of the record.
- `floor_i`: children of the table on slide joints, so joint positions are displacements relative to the ground
  (the table). Joint damping a0 m_i is the mass-proportional Rayleigh part, acting towards the ground.
- `story_i` fixed tendons (q_i - q_{i-1}) carry the story stiffness (1 + dK) k_i and the stiffness-proportional damping
  (1 + dC) a1 k_i (nominal k_i): together K and the full Rayleigh C, exactly.
- `tmd`: the damper mass on its own slide joint, tied to the roof by the `stroke` tendon (q_TMD - q_roof) with
  k_T, c_T. The actuator `damper` acts on that tendon (D = [0 ... -1 +1]), force range +-u_max.
- sensors: every floor's (and the TMD's) displacement and velocity relative to the ground, absolute accelerations
  (accelerometers: the x component), the stroke and its rate, the table's position, velocity and acceleration, and
  the damper force.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from dm_control import mjcf

from .spec import BuildingSpec, Plant

TABLE_INERTIA_RATIO = 1e12
TABLE_MASS_RATIO = 0.01  # the table's own (physical) mass, for display; the armature dominates
SLAB_SIZE = (6.0, 6.0, 0.15)  # half sizes (m) of the floor slabs in the 3D model, display only


def build_mjcf(spec: BuildingSpec, plant: Plant = Plant(), with_tmd: bool = True, physics_dt: float = 1e-3,
               integrator: str = "RK4", end_stops: bool = False) -> mjcf.RootElement:
    n = spec.n_floors
    m_nom = np.asarray(spec.floor_mass_kg)
    k_nom = np.asarray(spec.story_stiffness_N_per_m)
    m, k = (1 + plant.dM) * m_nom, (1 + plant.dK) * k_nom
    # C = (1 + dC) (a0 M_nominal + a1 K_nominal): the damping follows dC alone, not dM or dK
    c_ground = (1 + plant.dC) * spec.rayleigh_a0 * m_nom
    c_story = (1 + plant.dC) * spec.rayleigh_a1 * k_nom
    heights = np.cumsum(spec.story_height_m)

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

    m_building = float(m.sum())
    table = root.worldbody.add("body", name="table", pos=[0, 0, 0])
    table.add("inertial", pos=[0, 0, 0], mass=TABLE_MASS_RATIO * m_building, diaginertia=[1.0, 1.0, 1.0])
    table_joint = table.add("joint", name="table", type="slide", axis=[1, 0, 0],
                            armature=TABLE_INERTIA_RATIO * m_building)
    table.add("geom", name="table", type="box", size=[10.0, 10.0, 0.25], pos=[0, 0, -0.25], material="table",
              contype=0, conaffinity=0)
    table.add("site", name="table", pos=[0, 0, 0])

    floors = []
    for i in range(n):
        body = table.add("body", name=f"floor_{i + 1}", pos=[0, 0, heights[i]])
        body.add("inertial", pos=[0, 0, 0], mass=m[i], diaginertia=[1.0, 1.0, 1.0])
        joint = body.add("joint", name=f"floor_{i + 1}", type="slide", axis=[1, 0, 0], damping=c_ground[i])
        body.add("geom", name=f"floor_{i + 1}", type="box", size=list(SLAB_SIZE), material="slab",
                 contype=0, conaffinity=0)
        body.add("site", name=f"floor_{i + 1}", pos=[0, 0, 0])
        floors.append(joint)

    for i in range(n):
        tendon = root.tendon.add("fixed", name=f"story_{i + 1}", stiffness=k[i], damping=c_story[i],
                                 springlength=[0.0, 0.0])
        tendon.add("joint", joint=floors[i], coef=1.0)
        if i > 0:
            tendon.add("joint", joint=floors[i - 1], coef=-1.0)

    s = root.sensor
    for i in range(n):
        s.add("jointpos", name=f"disp_{i + 1}", joint=floors[i])
    for i in range(n):
        s.add("jointvel", name=f"vel_{i + 1}", joint=floors[i])
    for i in range(n):
        s.add("accelerometer", name=f"acc_{i + 1}", site=f"floor_{i + 1}")

    if with_tmd:
        t = spec.tmd
        body = table.add("body", name="tmd", pos=[0, 0, heights[-1] + SLAB_SIZE[2] + 0.5])
        body.add("inertial", pos=[0, 0, 0], mass=t.mass_kg, diaginertia=[1.0, 1.0, 1.0])
        tmd_joint = body.add("joint", name="tmd", type="slide", axis=[1, 0, 0])
        body.add("geom", name="tmd", type="box", size=[1.5, 1.5, 0.5], material="tmd", contype=0, conaffinity=0)
        body.add("site", name="tmd", pos=[0, 0, 0])
        stroke = root.tendon.add("fixed", name="stroke", stiffness=t.stiffness_N_per_m,
                                 damping=t.damping_Ns_per_m, springlength=[0.0, 0.0])
        if end_stops:  # the realism option: a stiff, damped bumper at +-s_max (a tendon limit constraint)
            from .imperfections import BUMPER_SOLREF
            stroke.limited = "true"
            stroke.range = [-spec.stroke_limit_m, spec.stroke_limit_m]
            stroke.solreflimit = list(BUMPER_SOLREF)
            # the table's huge armature makes the constraint problem stiff: the default 100 Newton iterations stop
            # short and the bumper force chatters between steps (measured: 0.2 to 206 MN); converged, it is smooth
            root.option.iterations = 1000
            root.option.tolerance = 1e-14
        stroke.add("joint", joint=tmd_joint, coef=1.0)
        stroke.add("joint", joint=floors[-1], coef=-1.0)
        s.add("jointpos", name="disp_tmd", joint=tmd_joint)
        s.add("jointvel", name="vel_tmd", joint=tmd_joint)
        s.add("accelerometer", name="acc_tmd", site="tmd")
        s.add("tendonpos", name="stroke", tendon=stroke)
        s.add("tendonvel", name="stroke_rate", tendon=stroke)
        if end_stops:
            s.add("tendonlimitfrc", name="bumper_force", tendon=stroke)

    s.add("jointpos", name="table_pos", joint=table_joint)
    s.add("jointvel", name="table_vel", joint=table_joint)
    s.add("accelerometer", name="table_acc", site="table")

    root.actuator.add("general", name="table_drive", joint=table_joint, dyntype="integrator",
                      gainprm=[TABLE_INERTIA_RATIO * m_building + TABLE_MASS_RATIO * m_building],
                      biastype="none", ctrllimited="false", actlimited="false")
    if with_tmd:
        u = spec.force_limit_N
        root.actuator.add("general", name="damper", tendon="stroke", gear=[1.0], ctrllimited="true",
                          ctrlrange=[-u, u], forcelimited="true", forcerange=[-u, u])
        s.add("actuatorfrc", name="damper_force", actuator="damper")

    root.worldbody.add("camera", name="side", pos=[0, -3.2 * heights[-1], 0.55 * heights[-1]],
                       xyaxes=[1, 0, 0, 0, 0, 1])
    return root


def mjcf_xml(spec: BuildingSpec, plant: Plant = Plant(), with_tmd: bool = True, physics_dt: float = 1e-3,
             integrator: str = "RK4", end_stops: bool = False) -> str:
    return build_mjcf(spec, plant, with_tmd, physics_dt, integrator, end_stops).to_xml_string(precision=17)


def write_model_xml(spec: BuildingSpec, path: Path) -> None:
    """The nominal model with its TMD, as a user opens it in MuJoCo's viewer (`python -m mujoco.viewer`)."""
    path.write_text(mjcf_xml(spec), encoding="utf-8")


if __name__ == "__main__":  # python -m atmd_mujoco.mjcf: regenerate the shipped XML from the shipped spec
    from .spec import load_spec, models_dir

    target = models_dir() / "pourzeynali_11story.xml"
    write_model_xml(load_spec(), target)
    print(f"wrote {target}")
