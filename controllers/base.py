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

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from atmd_mujoco import UserError
from atmd_mujoco.spec import BuildingSpec


class Diverged(ArithmeticError):
    """Raised by a controller whose internal state became non-finite: the loop falls back to the passive TMD."""


@dataclass(frozen=True)
class GroundPreview:
    """What an early-warning system tells a controller that asks for it (a `preview_s` attribute > 0): the ground
    acceleration at the run's control periods, at most `horizon_s` ahead of the present one (inf: the whole record)."""
    accel: np.ndarray   # (K,) m/s^2 at t_k = k dt
    dt: float
    horizon_s: float

    def window(self, k: int, n: int) -> np.ndarray:
        """a_g at periods k .. k+n-1 as far as the preview reaches from period k, zeros beyond it and the run."""
        out = np.zeros(n)
        reach = n if math.isinf(self.horizon_s) else min(n, int(round(self.horizon_s / self.dt)))
        seen = self.accel[k:k + reach]
        out[:len(seen)] = seen
        return out


@dataclass(frozen=True)
class ControlContext:
    control_dt: float          # s, the period between updates
    force_limit_N: float       # the actuator's saturation
    nominal: BuildingSpec      # the designer's model (model-based designs only); never the simulated plant
    seed: int = 0
    actuator_lag_s: float = 0.0  # the device's actuator (a first-order lag of the command, per control period)
    actuator_rate_limit_N_per_s: float = math.inf  # and its rate limit
    ground_preview: GroundPreview | None = None    # only for a controller with a preview (mpc-preview)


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
    variant: Callable[[str], Controller] | None = None  # "name:arg" builds variant(arg) (mpc-preview:0.5)


REGISTRY: dict[str, Entry] = {}


def register(name: str, factory: Callable[[], Controller] | None, description: str, with_tmd: bool = True,
             in_default: bool = True, clairvoyant: bool = False,
             variant: Callable[[str], Controller] | None = None) -> None:
    REGISTRY[name] = Entry(name, factory, with_tmd, description, in_default, clairvoyant, variant)


register("uncontrolled", None, "the bare building, no TMD", with_tmd=False)
register("passive", None, "the TMD with zero actuator force")
register("bound", None, "clairvoyant bound on the device as built (force, rate and stroke limits, lag): the "
         "least peak roof displacement any force history could reach with the whole record known (not a controller)",
         clairvoyant=True)
register("bound-ideal", None, "clairvoyant bound on the ideal device (force limit only; not a controller)",
         clairvoyant=True)


def registered() -> dict[str, Entry]:
    """All registered controllers (importing the modules that register themselves)."""
    from . import at2nf, feedback, flc, fopid, lqg, lqr, mpc, osac, osmc  # noqa: F401
    return REGISTRY


def default_comparison() -> list[str]:
    return [e.name for e in registered().values() if e.in_default]


def lookup(name: str) -> Entry:
    if name.startswith("policy:"):
        from .policy import PolicyController
        target = name.split(":", 1)[1]
        return Entry(name, lambda: PolicyController(target), True, f"the policy {target}", in_default=False)
    entries = registered()
    base, _, arg = name.partition(":")
    if arg and base in entries and entries[base].variant is not None:
        make = entries[base].variant
        make(arg)  # a malformed argument is refused here, before any run
        return Entry(name, lambda: make(arg), True, f"{entries[base].description} ({arg})", in_default=False)
    if name not in entries:
        raise UserError(f"unknown controller {name!r}; choose from {', '.join(entries)}, or policy:<module:function "
                        f"or file.npz>")
    return entries[name]
