"""The controller interface and the registry of controller names.

A controller knows nothing of MuJoCo. The simulation loop calls `reset(context)` once before a run, then
`update(y)` once per control period with the readings of the sensors it names in `sensors` (in that order, SI
units, relative to the ground), and applies the returned force (N, positive pushes the TMD in +x and the roof in
-x), clipped to +-force_limit_N. A controller may expose `signals()` -> {name: float}, its internal state after
the last update, which is logged with the run.

Sensor names: disp_1 .. disp_n, vel_1 .. vel_n (floors), disp_tmd, vel_tmd, stroke, stroke_rate, acc_1 .. acc_n,
acc_tmd (absolute accelerations), table_pos, table_vel, table_acc.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

from atmd_mujoco import UserError
from atmd_mujoco.spec import BuildingSpec


class Diverged(ArithmeticError):
    """Raised by a controller whose internal state became non-finite: the loop falls back to the passive TMD."""


@dataclass(frozen=True)
class ControlContext:
    control_dt: float          # s, the period between updates
    force_limit_N: float       # the actuator's saturation
    nominal: BuildingSpec      # the designer's model (model-based designs only); never the simulated plant
    seed: int = 0
    actuator_lag_s: float = 0.0  # the device's actuator (a first-order lag of the command, per control period)


class Controller(Protocol):
    name: str
    sensors: tuple[str, ...]

    def reset(self, context: ControlContext) -> None: ...

    def update(self, y) -> float: ...


@dataclass(frozen=True)
class Entry:
    """A registered name: `factory` builds a fresh controller (None: open loop, no force), `with_tmd` says
    whether the building carries its TMD."""
    name: str
    factory: Callable[[], Controller] | None
    with_tmd: bool
    description: str
    in_default: bool = True  # part of the default comparison
    clairvoyant: bool = False  # not a controller: the force history is computed from the whole record (the bound)


REGISTRY: dict[str, Entry] = {}


def register(name: str, factory: Callable[[], Controller] | None, description: str, with_tmd: bool = True,
             in_default: bool = True, clairvoyant: bool = False) -> None:
    REGISTRY[name] = Entry(name, factory, with_tmd, description, in_default, clairvoyant)


register("uncontrolled", None, "the bare building, no TMD", with_tmd=False)
register("passive", None, "the TMD with zero actuator force")
register("bound", None, "clairvoyant bound on the device as built (force, rate and stroke limits, lag): the "
         "least peak roof displacement any force history could reach with the whole record known (not a controller)",
         clairvoyant=True)
register("bound-ideal", None, "clairvoyant bound on the ideal device (force limit only; not a controller)",
         clairvoyant=True)


def registered() -> dict[str, Entry]:
    """All registered controllers (importing the modules that register themselves)."""
    from . import at2nf, feedback, flc, fopid, lqg, lqr, osac, osmc  # noqa: F401
    return REGISTRY


def default_comparison() -> list[str]:
    return [e.name for e in registered().values() if e.in_default]


def lookup(name: str) -> Entry:
    if name.startswith("policy:"):
        from .policy import PolicyController
        target = name.split(":", 1)[1]
        return Entry(name, lambda: PolicyController(target), True, f"the policy {target}", in_default=False)
    entries = registered()
    if name not in entries:
        raise UserError(f"unknown controller {name!r}; choose from {', '.join(entries)}, or policy:<module:function "
                        f"or file.npz>")
    return entries[name]
