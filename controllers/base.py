"""The controller interface and the registry of controller names.

A controller knows nothing of MuJoCo. The simulation loop calls `reset(context)` once before a run, then
`update(y)` once per control period with the readings of the sensors it names in `sensors` (in that order, SI
units, relative to the ground), and applies the returned force (N, positive pushes the TMD in +x and the roof in
-x), clipped to +-force_limit_N. A controller subclasses `Controller`, whose optional abilities have defaults
(`signals`, `stats`, `report`, `linear_law`, `close`, `preview_s`, `open_loop_force`, `sensors_for`); a user's
object that does not subclass it gets the same defaults from `as_controller`.

Sensor names are the building's named outputs (atmd_mujoco/outputs.py): disp_<i>, vel_<i>, acc_<i> (absolute),
drift_<i> per floor, the same of each damper (disp_tmd, ...), stroke and stroke_rate (the active damper's),
table_pos, table_vel, table_acc, damper_force, and the aliases roof_displacement, roof_velocity, roof_acceleration.
A controller whose sensors depend on the building (the full state: `nominal.outputs().state_names()`) names them
in `sensors_for(nominal)`, so that they are known before its reset.

Registry: every module of this package (and of the folder $ATMD_CONTROLLERS_DIR) is imported by `registered()`
and calls `register(name, factory, description)` (an `Entry`); the references (uncontrolled, passive, bound,
bound-ideal) are of their own kind (`Reference`: no controller), listed first.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Callable

import numpy as np

from atmd_mujoco import UserError
from atmd_mujoco.spec import BuildingSpec

if TYPE_CHECKING:
    from atmd_mujoco.results import LinkReport
    from .linear import LinearLaw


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
    stroke_guard: bool = False  # the device's stroke guard stands between the controller and the actuator


class Controller(ABC):
    """What the loop calls (the module docstring). `reset` and `update` are a controller's own; every other hook is
    optional and its default here says what the loop assumes without it."""
    name: str = "controller"
    sensors: tuple[str, ...] = ()  # the readings `update` gets, in this order (output names, outputs.py)
    preview_s: float = 0.0  # > 0: told the ground acceleration this far ahead (context.ground_preview; inf: all)

    def sensors_for(self, nominal: BuildingSpec) -> tuple[str, ...]:
        """The sensors it will read on this building, known before its reset (default: `sensors`)."""
        return tuple(self.sensors)

    @abstractmethod
    def reset(self, context: ControlContext) -> None:
        """Before a run: design for the nominal model, the control period and the device in `context`."""

    @abstractmethod
    def update(self, y) -> float:
        """One control period: the readings y (`sensors`' order) -> the commanded force, N."""

    def signals(self) -> dict[str, float]:
        """Its internal state after the last update, logged with the run (default: none)."""
        return {}

    def stats(self) -> dict | None:
        """What an optimising controller reports of its solves (the summary's `solver`; default: none)."""
        return None

    def report(self) -> "LinkReport | None":
        """What a remote controller reports of its link (the summary's `remote`; default: none)."""
        return None

    def linear_law(self) -> "LinearLaw | None":
        """Its law declared linear (controllers/linear.py: the loop may run it in C), after reset; default: none."""
        return None

    def open_loop_force(self, n: int) -> np.ndarray | None:
        """The forces of the first n control periods when they are known in advance (a replay), after reset: the
        loop then runs open loop; default: None, a closed loop."""
        return None

    def close(self) -> None:
        """The end of the run, however it ended (a remote controller closes its link); default: nothing to do."""


HOOKS = ("sensors_for", "signals", "stats", "report", "linear_law", "open_loop_force", "close")


class _Adapted(Controller):
    """A controller object that does not subclass Controller (a user's, a test's): its own hooks where it has them,
    the base's defaults elsewhere. The one place that looks for optional methods."""

    def __init__(self, obj):
        self.obj = obj
        self.name = getattr(obj, "name", "controller")
        self.preview_s = getattr(obj, "preview_s", 0.0)
        for hook in HOOKS:
            if callable(getattr(obj, hook, None)):
                setattr(self, hook, getattr(obj, hook))

    @property
    def sensors(self) -> tuple[str, ...]:
        return tuple(self.obj.sensors)

    def reset(self, context: ControlContext) -> None:
        self.obj.reset(context)

    def update(self, y) -> float:
        return self.obj.update(y)


def as_controller(obj) -> Controller:
    """`obj` with the base's defaults for the hooks it lacks (itself when it subclasses Controller)."""
    return obj if isinstance(obj, Controller) else _Adapted(obj)


@dataclass(frozen=True)
class Entry:
    """A registered controller: `factory` builds a fresh one (the building carries its dampers)."""
    name: str
    factory: Callable[[], Controller]
    description: str
    in_default: bool = True  # part of the default comparison
    variant: Callable[[str], Controller] | None = None  # "name:arg" builds variant(arg) (mpc-preview:0.5)
    params: str | None = None  # its parameter file's name when the parameters are in one building's units
    is_reference = False
    clairvoyant = False
    with_tmd = True

    def available_on(self, spec: BuildingSpec) -> bool:
        """Designed from the description, or with a parameter file for this building (controllers/params)."""
        from .params import building_params_path
        return self.params is None or building_params_path(self.params, spec) is not None

    def require(self, spec: BuildingSpec) -> None:
        """Refuse a controller that has no parameters for this building, in one line that says where they go."""
        if not self.available_on(spec):
            from .params import load_params
            load_params(self.params, {}, spec)  # raises the message


@dataclass(frozen=True)
class Reference:
    """A reference, not a controller: the bare building (`with_tmd` False), the passive damper, or a clairvoyant
    bound: the least peak roof any force history could reach on a device with the whole record known, on the run's
    device (`bound` "run") or on the ideal device ("ideal"); its LP's force history is replayed."""
    name: str
    description: str
    with_tmd: bool = True
    bound: str | None = None  # None: no force; "run" or "ideal": the device the bound's LP is of
    in_default = True
    is_reference = True

    @property
    def clairvoyant(self) -> bool:
        return self.bound is not None

    def available_on(self, spec: BuildingSpec) -> bool:
        return True

    def require(self, spec: BuildingSpec) -> None:
        """Every reference runs on every building."""


REGISTRY: dict[str, Entry | Reference] = {}


def register(name: str, factory: Callable[[], Controller], description: str, in_default: bool = True,
             variant: Callable[[str], Controller] | None = None, params: str | None = None) -> None:
    """Called by a controller's module at import: `factory()` builds a fresh controller. `params`: the name of its
    parameter file when its parameters are in one building's units (controllers/params: the shipped file for the
    building it was tuned on, params/<building>/<name>.yaml for another; without one it is refused there)."""
    if not callable(factory):
        raise UserError(f"controller {name!r}: register() needs a factory that builds the controller")
    REGISTRY[name] = Entry(name, factory, description, in_default, variant, params=params)


REFERENCES = (
    Reference("uncontrolled", "the bare building, no dampers", with_tmd=False),
    Reference("passive", "the dampers with zero actuator force"),
    Reference("bound", "clairvoyant bound on the device as built (force, rate and stroke limits, lag): the least peak "
              "roof displacement any force history could reach with the whole record known (not a controller)",
              bound="run"),
    Reference("bound-ideal", "clairvoyant bound on the ideal device (force limit only; not a controller)",
              bound="ideal"),
)
REGISTRY.update({r.name: r for r in REFERENCES})

NOT_CONTROLLERS = {"base", "params", "linear"}  # modules of this package that register nothing
_discovered = False


def registered() -> dict[str, Entry]:
    """Every reference and controller: each module of this package registers itself at import (discovered,
    not listed), then each `*.py` of the folder named by $ATMD_CONTROLLERS_DIR (a user's controllers)."""
    global _discovered
    if not _discovered:
        import importlib
        import pkgutil
        from pathlib import Path
        package = Path(__file__).parent
        for info in sorted(pkgutil.iter_modules([str(package)]), key=lambda i: i.name):
            if info.name not in NOT_CONTROLLERS and not info.name.startswith("_"):
                importlib.import_module(f"{__package__}.{info.name}")
        _discovered = True  # before the user folder: a broken user file stays an error on every call
    _discover_user_folder()
    return REGISTRY


_user_loaded: set = set()


def _discover_user_folder() -> None:
    from atmd_mujoco.workspace import CONTROLLERS_ENV, user_controllers_dir
    path = user_controllers_dir()  # a folder of the user's controller modules, discovered like ours
    if path is None:
        return
    folder = str(path)
    if not path.is_dir():
        raise UserError(f"${CONTROLLERS_ENV} {folder}: no such folder; point it at a folder of controller modules")
    from atmd_mujoco.io import import_file
    for file in sorted(path.glob("*.py")):
        if file.stem.startswith("_") or str(file) in _user_loaded:
            continue
        import_file(file, f"atmd_user_controller_{file.stem}", f"${CONTROLLERS_ENV}")
        _user_loaded.add(str(file))


def default_comparison(spec: BuildingSpec | None = None) -> list[str]:
    """The references and controllers compared by default (on `spec`: those available on that building)."""
    return [e.name for e in registered().values() if e.in_default and (spec is None or e.available_on(spec))]


def lookup(name: str) -> Entry | Reference:
    entries = registered()
    base, _, arg = name.partition(":")
    if arg and isinstance(entries.get(base), Entry) and entries[base].variant is not None:
        make = entries[base].variant
        make(arg)  # a malformed argument is refused here, before any run
        return Entry(name, lambda: make(arg), f"{entries[base].description} ({arg})", in_default=False)
    if name not in entries:
        raise UserError(f"unknown controller {name!r}; choose from {', '.join(entries)}, or policy:<module:function "
                        f"or file.npz>")
    return entries[name]
