"""The building on its shaking table as one dm_control `Physics`: what the simulation loop (sim.py: raw `mj_step`
and `mujoco.rollout` on its model and data), the environment (env.py: `step`) and the tuner (through run_case)
all step. It compiles the description's MJCF (mjcf.py), knows where each named output (outputs.py) sits in
`sensordata`, and is the one place that drives the table: before every physics step the table drive's control
is the record's slope over that step (`table_drive_controls`), so the table's acceleration is the record
interpolated linearly inside every integrator stage.
"""
from __future__ import annotations

import contextlib

import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco

from . import UserError
from .mjcf import mjcf_xml
from .records import G


@contextlib.contextmanager
def control_callback(cb):
    """Install cb as MuJoCo's (process-global) control callback for the block; restore the previous one after."""
    previous = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(cb)
    try:
        yield cb
    finally:
        mujoco.set_mjcb_control(previous)


def table_drive_controls(ag: np.ndarray, h: float) -> np.ndarray:
    """The table drive's control over each physics step: the slope of the ground acceleration (see mjcf.py).
    MuJoCo zeroes every control beyond mjMAXVAL (1e10) with a warning (mjWARN_BADCTRL): the table would then stand
    still while the analytic model shakes, so such a record is refused here."""
    slope = np.diff(ag) / h
    if len(slope) and not np.max(np.abs(slope)) < mujoco.mjMAXVAL:
        raise UserError(f"the ground acceleration changes by {np.max(np.abs(slope)):.3g} m/s^3 within a physics step "
                        f"(PGA {np.max(np.abs(ag)) / G:.3g} g), beyond what MuJoCo accepts as the table's "
                        f"control ({mujoco.mjMAXVAL:g}); check the record's units, --scale and --pga")
    return slope


class BuildingPhysics(dm_mujoco.Physics):
    """One plant of a description (with or without its dampers), compiled, with its sensors' addresses."""

    @classmethod
    def build(cls, spec, plant=None, with_tmd: bool = True, physics_dt: float = 1e-3, integrator: str = "RK4",
              end_stops: bool = False) -> "BuildingPhysics":
        end_stops = end_stops and with_tmd
        with control_callback(None):  # compiling runs mj_forward: no foreign callback may see our model
            physics = cls.from_xml_string(mjcf_xml(spec, plant, with_tmd, physics_dt, integrator, end_stops))
        physics.bind(spec, plant, with_tmd, end_stops)
        physics.act_dyn = None
        if spec.hysteresis is not None:  # the yielding stories' Bouc-Wen law (hysteresis.py), process-global
            from .hysteresis import install_act_dyn
            physics.act_dyn = install_act_dyn()
        return physics

    def bind(self, spec, plant, with_tmd: bool, end_stops: bool) -> None:
        """The description and the addresses of its outputs, joints and actuators in this model."""
        m = self.model.ptr
        self.spec, self.plant, self.with_tmd, self.end_stops = spec, plant, with_tmd, end_stops
        self.mj_model, self.mj_data = m, self.data.ptr  # the raw structs, for the loop's own mj_step
        self.outputs = spec.outputs(with_tmd)
        self.channels = {m.sensor(i).name: int(m.sensor(i).adr[0]) for i in range(m.nsensor)}  # x of a 3-vector
        self.dof_names = self.outputs.dof_names
        self.disp_idx, self.vel_idx, self.acc_idx = (
            np.array([self.channels[f"{kind}_{s}"] for s in self.outputs.suffixes]) for kind in ("disp", "vel", "acc"))
        self.drive = m.actuator("table_drive").id
        self.damper = m.actuator("damper").id if with_tmd else None
        self._floor_q = np.array([m.jnt_qposadr[m.joint(f"floor_{i + 1}").id] for i in range(spec.n_floors)])
        self._floor_v = np.array([m.jnt_dofadr[m.joint(f"floor_{i + 1}").id] for i in range(spec.n_floors)])
        if with_tmd:
            active = spec.active  # the damper with the actuator, on its floor
            self._tmd_q, self._tmd_v = m.jnt_qposadr[m.joint(active.name).id], m.jnt_dofadr[m.joint(active.name).id]
            self._base = active.floor - 1
            self._acc_adr = self.channels[self.outputs.damper_floor_acceleration]
        self._slope = np.zeros(0)
        self._k = 0

    def sensor_index(self, names) -> np.ndarray:
        """The sensordata addresses of these outputs (aliases such as roof_displacement resolved)."""
        return np.array([self.channels[self.outputs[n].name] for n in names], dtype=int)

    # --- stepping under a record (the environment's way; sim.py runs its own loop on mj_model/mj_data) -----------
    def load_record(self, ground_acc: np.ndarray) -> None:
        """Rest, with the table drive at the record's first sample; `step` then follows the record."""
        m, d = self.mj_model, self.mj_data
        mujoco.mj_resetData(m, d)
        self._slope = table_drive_controls(ground_acc, m.opt.timestep)
        self._k = 0
        d.act[m.actuator_actadr[self.drive]] = ground_acc[0]
        mujoco.mj_forward(m, d)

    @property
    def steps_taken(self) -> int:
        return self._k

    @property
    def steps_available(self) -> int:
        return len(self._slope)

    def step(self, nstep: int = 1) -> None:
        m, d = self.mj_model, self.mj_data
        with self.check_invalid_state():
            for _ in range(nstep):
                d.ctrl[self.drive] = self._slope[self._k] if self._k < len(self._slope) else 0.0
                mujoco.mj_step(m, d)
                self._k += 1

    def set_force(self, force_N: float) -> None:
        self.mj_data.ctrl[self.damper] = force_N

    # --- named readings (relative to the ground, of the state after the last step) ------------------------------
    def damper_floor_acceleration(self) -> float:
        """The accelerometer (absolute, x) of the floor the active damper stands on, as of the last physics step."""
        return float(self.mj_data.sensordata[self._acc_adr])

    def floor_displacements(self) -> np.ndarray:
        return self.mj_data.qpos[self._floor_q].copy()

    def drifts(self) -> np.ndarray:
        return np.diff(self.floor_displacements(), prepend=0.0)

    def roof_displacement(self) -> float:
        return float(self.mj_data.qpos[self._floor_q[-1]])

    def roof_velocity(self) -> float:
        return float(self.mj_data.qvel[self._floor_v[-1]])

    def stroke(self) -> float:
        return float(self.mj_data.qpos[self._tmd_q] - self.mj_data.qpos[self._floor_q[self._base]])

    def stroke_rate(self) -> float:
        return float(self.mj_data.qvel[self._tmd_v] - self.mj_data.qvel[self._floor_v[self._base]])

    def table_acceleration(self) -> float:
        return float(self.mj_data.sensordata[self.channels["table_acc"]])
