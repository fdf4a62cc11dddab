"""`policy:<target>`: any policy (observation -> action) as a testbed controller, and any controller as a policy.

A policy is a callable taking the environment's observation dict (roof_displacement, roof_velocity, stroke,
stroke_rate: arrays of shape (1,), SI units, relative to the ground) and returning the normalised force in [-1, 1]
(times u_max; positive pushes the damper towards +x and the roof towards -x, so u = +k * roof_velocity damps).
`target` is `package.module:function` (importable from the working directory or installed),
`path/to/file.py:function`, or a saved `.npz` with a linear or small MLP policy (keys `W0`, `b0`, `W1`, `b1`, ...;
tanh between layers, and on the output), as the training example (atmd_mujoco/train.py) writes it. The function is
the policy itself, a factory of no argument that returns it, or a factory of the ControlContext (an argument named
`context`, or `wants_context = True`): see `build_policy` and examples/roof_pd.py.
The adapter reads the same four sensors, calls the policy once per control period and applies action * u_max:
a trained policy is run, measured, cross-validated and recorded exactly like the built-in controllers.
"""
from __future__ import annotations

import importlib
import importlib.util
import inspect
from pathlib import Path

import numpy as np

from atmd_mujoco import UserError
from atmd_mujoco.io import import_file

from .base import ControlContext, Controller, register

OBS_KEYS = ("roof_displacement", "roof_velocity", "stroke", "stroke_rate")


class MLPPolicy:
    """a = tanh(W_L ... tanh(W_0 o_n + b_0) ... + b_L), o_n the observation divided by `obs_scale`."""

    def __init__(self, layers: list[tuple[np.ndarray, np.ndarray]], obs_scale: np.ndarray):
        self.layers, self.obs_scale = layers, obs_scale

    @classmethod
    def load(cls, path: Path) -> "MLPPolicy":
        try:
            with np.load(path) as f:
                n = len([k for k in f.files if k.startswith("W")])
                layers = [(f[f"W{i}"], f[f"b{i}"]) for i in range(n)]
                scale = f["obs_scale"] if "obs_scale" in f.files else np.ones(len(OBS_KEYS))
        except (OSError, KeyError, ValueError) as exc:
            raise UserError(f"policy file {path}: not a saved policy (.npz with W0, b0, ...): {exc}") from None
        if not layers:
            raise UserError(f"policy file {path}: no layers (W0, b0, ...)")
        return cls(layers, scale)

    def save(self, path: Path) -> None:
        arrays = {"obs_scale": self.obs_scale}
        for i, (W, b) in enumerate(self.layers):
            arrays[f"W{i}"], arrays[f"b{i}"] = W, b
        np.savez(path, **arrays)

    def __call__(self, obs: dict) -> np.ndarray:
        x = np.array([float(obs[k][0]) for k in OBS_KEYS]) / self.obs_scale
        for W, b in self.layers:
            x = np.tanh(W @ x + b)
        return x


def split_target(target: str) -> tuple[str, str]:
    """'package.module:function' or '/path/to/file.py:function' -> (module or file, function)."""
    module, sep, attr = target.rpartition(":")
    if not sep or not module or not attr:
        raise UserError(f"policy {target!r}: give package.module:function, path/to/file.py:function or a saved "
                        f".npz file")
    return module, attr


def _import(module: str, target: str):
    if module.endswith(".py"):  # a file anywhere: imported under its own name
        path = Path(module).expanduser()
        if not path.is_file():
            raise UserError(f"policy {target!r}: no such file {path}")
        return import_file(path, f"atmd_policy_{path.stem}", f"policy {target!r}")
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise UserError(f"policy {target!r}: cannot import {module} ({exc}); it must be importable from the "
                        f"working directory or installed, or give its file: path/to/file.py:function") from None


def resolve_policy(target: str):
    """The object `target` names: a saved MLP (.npz) or the attribute of a module or file."""
    path = Path(target)
    if path.suffix == ".npz":
        if not path.is_file():
            raise UserError(f"policy file {target}: no such file")
        return MLPPolicy.load(path)
    module, attr = split_target(target)
    mod = _import(module, target)
    if not hasattr(mod, attr):
        raise UserError(f"policy {target!r}: {module} has no {attr!r}")
    return getattr(mod, attr)


def _required_positional(fn) -> list[str] | None:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return None
    return [p.name for p in sig.parameters.values()
            if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty]


def build_policy(obj, context: ControlContext, target: str):
    """The three forms a target may take (README, 'Your own controller'):
    - a policy: a callable of one argument, the observation dict -> the action in [-1, 1];
    - a factory of no argument that returns the policy;
    - a factory of the control context (an argument named `context`, or `wants_context = True`) that returns it."""
    if isinstance(obj, MLPPolicy):
        return obj
    if not callable(obj):
        raise UserError(f"policy {target!r}: {obj!r} is not callable")
    params = _required_positional(obj)
    if getattr(obj, "wants_context", False) or params == ["context"]:
        policy = obj(context)
    elif params == []:
        policy = obj()
    else:
        return obj
    if not callable(policy):
        raise UserError(f"policy {target!r}: the factory returned {type(policy).__name__}, not a callable policy")
    return policy


class PolicyController(Controller):
    def __init__(self, target: str):
        self.name = f"policy:{target}"
        self.target = target
        self.sensors = OBS_KEYS  # output names (atmd_mujoco/outputs.py)

    def reset(self, context: ControlContext) -> None:
        self.u_max = context.force_limit_N
        self.policy = build_policy(resolve_policy(self.target), context, self.target)
        self.action = 0.0

    def update(self, y) -> float:
        obs = {k: np.array([float(v)]) for k, v in zip(OBS_KEYS, y)}
        action = np.asarray(self.policy(obs), dtype=float).reshape(-1)
        if action.size == 0 or not np.isfinite(action[0]):
            return float("nan")  # the loop falls back to the passive TMD and says so
        self.action = float(np.clip(action[0], -1.0, 1.0))
        return self.action * self.u_max


def as_policy(controller, context: ControlContext):
    """A testbed controller that reads (a subset of) roof displacement, roof velocity, stroke and stroke rate, as a
    policy: observation -> normalised force. The controller is reset with `context` first."""
    controller.reset(context)
    out = context.nominal.outputs()
    names = {out.resolve(k): k for k in OBS_KEYS}
    try:
        keys = [names[out.resolve(s)] for s in controller.sensors]
    except KeyError as exc:
        raise UserError(f"{controller.name} reads {exc.args[0]}, which the environment does not observe") from None

    def policy(obs):
        u = controller.update(np.array([float(obs[k][0]) for k in keys]))
        return np.array([np.clip(u / context.force_limit_N, -1.0, 1.0)])
    return policy


def lqg_policy(context: ControlContext):
    """`lqg` as a policy (for `--controller policy:controllers.policy:lqg_policy`, and the environment's tests)."""
    from .lqg import LQG
    return as_policy(LQG(), context)


lqg_policy.wants_context = True


def _policy_variant(target: str) -> PolicyController:
    if not target:
        raise UserError("policy: give policy:<package.module:function>, policy:<file.py:function> or policy:<file.npz>")
    return PolicyController(target)


register("policy", lambda: _policy_variant(""), "a user's policy: policy:<package.module:function>, policy:<file.py:function> "
         "or policy:<file.npz> (README: 'Your own controller')", in_default=False, variant=_policy_variant)
