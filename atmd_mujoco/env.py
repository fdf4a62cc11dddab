"""The ATMD building as a dm_control environment (`dm_env` interface), for learned controllers.

    env = atmd_mujoco.env.load(quake="elcentro", plant="nominal", seed=0)

- Physics: the testbed's one Physics (physics.py: `BuildingPhysics`, the description's MJCF), with named accessors
  (roof displacement and velocity, stroke, floor displacements, drifts, table acceleration). Its `step` drives the
  shaking table exactly as the simulation loop does: before every physics step the table drive's control is the
  record's slope over that step.
- Task: `EarthquakeTask`; an episode is one record on one plant. `quake` may be a list of names or files (one is
  drawn per episode) with an optional random scale `scale_range=(lo, hi)`; `plant` a name, a Plant, or a
  distribution {"dM": (lo, hi), "dK": (lo, hi)} (and optional "dC", and "story_dK", each story drawn on its own)
  drawn per episode (the model is rebuilt). All draws are seeded.
- Observations (what a real controller may read, relative to the ground): roof_displacement (m), roof_velocity
  (m/s), stroke (m), stroke_rate (m/s), each shape (1,). Action: the normalised actuator force in [-1, 1]
  (times u_max, the same force limit as the testbed; clipped to it; a NaN or more than one value is refused),
  commanded to the device as built (`device=Device()`, as in `run`): the stroke guard, the actuator's lag and
  rate limit, and the end stops (device.py); `device=IDEAL` applies the action as it is.
- Reward:  r = -( |x_roof| / 0.1 m  +  0.5 max_i |d_i| / 0.01 m  +  0.1 |a| ),  a the action: normalised roof
  displacement, story drift and control effort.
- Episode: the record and its ramp to zero (time limit); it ends early, with discount 0, if a floor passes 5% of
  the building's height or its state is no longer finite (the physical bound a run stops at, sim.py).
- Steps: the physics step is the model's timestep (the building's, 1 ms for the full-scale ones, RK4); the control
  step is n_sub_steps physics steps (dm_control's convention); control_dt must be a whole number of physics steps.
- `building`: any building (a name or a YAML, spec.py); its records run at its `record_time_scale`, and a yielding
  one's stories hysteretic (the compiled Bouc-Wen callback is installed with the Physics).
"""
from __future__ import annotations

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from . import UserError
from .device import Device, DeviceForce
from .mjcf import mjcf_xml
from .records import Record, load_record
from .physics import BuildingPhysics
from .sim import SimSettings
from .spec import BuildingSpec, Plant, load_spec, make_plant, plant_ranges

REWARD_WEIGHTS = {"roof": 1.0, "drift": 0.5, "effort": 0.1}
ROOF_REF, DRIFT_REF = 0.1, 0.01


class EarthquakeTask(base.Task):
    def __init__(self, spec: BuildingSpec, records: list[Record], plant, settings: SimSettings,
                 scale_range: tuple[float, float] | None = None, random=None, device: Device = Device()):
        super().__init__(random=random)
        self.spec, self.records, self.plant_def, self.settings = spec, records, plant, settings
        # a distribution: its ranges read (and a bad one refused) once, here, not at every episode
        self.plant_ranges = ({"dM": (0.0, 0.0), "dK": (0.0, 0.0), **plant_ranges(plant, "env.load: plant")}
                             if isinstance(plant, dict) else None)
        self.device = device
        self.scale_range = scale_range
        self.u_max = spec.force_limit_N
        self.roof_bound = settings.roof_bound_m(spec)
        self.record: Record | None = None
        self.plant: Plant | None = None
        self._action = 0.0

    def draw_plant(self) -> Plant:
        p = self.plant_def
        if isinstance(p, Plant):
            return p
        if isinstance(p, str) or p is None:
            return make_plant(p)
        r = self.plant_ranges
        dM, dK = float(self.random.uniform(*r["dM"])), float(self.random.uniform(*r["dK"]))  # drawn as always
        dC = float(self.random.uniform(*r["dC"])) if "dC" in r else None
        story = tuple(self.random.uniform(*r["story_dK"], self.spec.n_floors)) if "story_dK" in r else ()
        return make_plant(None, dM, dK, dC, story)

    def initialize_episode(self, physics: BuildingPhysics) -> None:
        rec = self.records[self.random.randint(len(self.records))]
        if self.scale_range is not None:
            rec = rec.scaled(float(self.random.uniform(*self.scale_range)))
        plant = self.draw_plant()
        if plant != self.plant:
            physics.reload_from_xml_string(mjcf_xml(self.spec, plant, True, self.settings.physics_dt,
                                                    self.settings.integrator, self.device.end_stops))
            physics.bind(self.spec, plant, True, self.device.end_stops)
        self.record, self.plant = rec, plant
        physics.load_record(rec.ground_acceleration(self.settings.physics_dt, self.settings.n_steps(rec)))
        self._action = 0.0
        self.force = DeviceForce(self.spec, self.device, self.settings.control_dt)

    def action_spec(self, physics):
        return specs.BoundedArray((1,), np.float64, -1.0, 1.0, name="normalised_force")

    def observation_spec(self, physics):
        return {k: specs.Array((1,), np.float64, name=k)
                for k in ("roof_displacement", "roof_velocity", "stroke", "stroke_rate")}

    def before_step(self, action, physics: BuildingPhysics) -> None:
        raw = np.asarray(action, dtype=float).reshape(-1)
        if raw.size != 1 or not np.isfinite(raw[0]):  # a learner's NaN would otherwise surface as MuJoCo's BADCTRL
            raise UserError(f"action {action!r}: one finite number, the normalised force (clipped to [-1, 1])")
        a = float(np.clip(raw[0], -1.0, 1.0))
        self._action = a
        physics.set_force(self.force.shape(a * self.u_max, physics.stroke(), physics.stroke_rate(),
                                           physics.damper_floor_acceleration()))

    def get_observation(self, physics: BuildingPhysics):
        return {"roof_displacement": np.array([physics.roof_displacement()]),
                "roof_velocity": np.array([physics.roof_velocity()]),
                "stroke": np.array([physics.stroke()]),
                "stroke_rate": np.array([physics.stroke_rate()])}

    def get_reward(self, physics: BuildingPhysics) -> float:
        w = REWARD_WEIGHTS
        return -(w["roof"] * abs(physics.roof_displacement()) / ROOF_REF
                 + w["drift"] * float(np.max(np.abs(physics.drifts()))) / DRIFT_REF
                 + w["effort"] * abs(self._action))

    def get_termination(self, physics: BuildingPhysics):
        if not np.all(np.abs(physics.floor_displacements()) <= self.roof_bound):  # every floor, as a run (NaN too)
            return 0.0  # the building passed its physical bound: a terminal failure
        if physics.steps_taken >= physics.steps_available:
            return 1.0  # the record is over
        return None


def load(quake="elcentro", plant="nominal", seed: int | None = 0, *, records_dir=None, building=None,
         physics_dt: float | None = None, control_dt: float | None = None, integrator: str = "RK4",
         scale_range: tuple[float, float] | None = None, device: Device = Device()) -> control.Environment:
    spec = load_spec(building)
    settings = SimSettings.for_building(spec, physics_dt, control_dt, integrator)
    physics_dt = settings.physics_dt
    names = [quake] if isinstance(quake, str) else list(quake)
    if not names:
        raise UserError("env.load: quake must name at least one record")
    records = [load_record(q, records_dir).time_scaled(spec.record_time_scale) for q in names]
    task = EarthquakeTask(spec, records, plant, settings, scale_range, random=np.random.RandomState(seed),
                          device=device)
    first_plant = task.draw_plant() if isinstance(plant, (str, Plant)) or plant is None else make_plant(None)
    physics = BuildingPhysics.build(spec, first_plant, True, physics_dt, integrator, device.end_stops)
    task.plant = first_plant
    # no time limit: the task ends the episode when its record (of whatever length) is over
    return control.Environment(physics, task, time_limit=float("inf"), n_sub_steps=settings.steps_per_control,
                               flat_observation=False)
