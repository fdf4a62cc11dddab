"""`policy:<target>`: any policy (observation -> action) as a testbed controller, and any controller as a policy.

A policy is a callable taking the environment's observation dict (roof_displacement, roof_velocity, stroke,
stroke_rate: arrays of shape (1,), SI units, relative to the ground) and returning the normalised force in [-1, 1].
`target` is either `package.module:function` (a callable, or a factory: if calling it with no argument returns a
callable, that is the policy), or a saved file: a `.npz` with a linear or small MLP policy (keys `W0`, `b0`, `W1`,
`b1`, ...; tanh between layers, and on the output), as the training example (atmd_mujoco/train.py) writes it.
The adapter reads the same four sensors, calls the policy once per control period and applies action * u_max:
a trained policy is run, measured, cross-validated and recorded exactly like the built-in controllers.
"""
from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np

from atmd_mujoco import UserError

from .base import ControlContext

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


def resolve_policy(target: str):
    path = Path(target)
    if path.suffix == ".npz":
        if not path.is_file():
            raise UserError(f"policy file {target}: no such file")
        return MLPPolicy.load(path)
    if ":" not in target:
        raise UserError(f"policy {target!r}: give package.module:function or a saved .npz file")
    module, _, attr = target.partition(":")
    try:
        obj = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise UserError(f"policy {target!r}: cannot import it ({exc})") from None
    return obj


class PolicyController:
    def __init__(self, target: str):
        self.name = f"policy:{target}"
        self.target = target
        self.sensors: tuple[str, ...] = ()

    def reset(self, context: ControlContext) -> None:
        n = context.nominal.n_floors
        self.sensors = (f"disp_{n}", f"vel_{n}", "stroke", "stroke_rate")
        self.u_max = context.force_limit_N
        obj = resolve_policy(self.target)
        if not isinstance(obj, MLPPolicy) and getattr(obj, "wants_context", False):
            obj = obj(context)  # a factory that needs the control period and the nominal model
        self.policy = obj
        self.action = 0.0

    def update(self, y) -> float:
        obs = {k: np.array([float(v)]) for k, v in zip(OBS_KEYS, y)}
        self.action = float(np.clip(np.asarray(self.policy(obs), dtype=float).reshape(-1)[0], -1.0, 1.0))
        return self.action * self.u_max


def as_policy(controller, context: ControlContext):
    """A testbed controller that reads (a subset of) roof displacement, roof velocity, stroke and stroke rate, as a
    policy: observation -> normalised force. The controller is reset with `context` first."""
    controller.reset(context)
    n = context.nominal.n_floors
    names = {f"disp_{n}": "roof_displacement", f"vel_{n}": "roof_velocity", "stroke": "stroke",
             "stroke_rate": "stroke_rate"}
    try:
        keys = [names[s] for s in controller.sensors]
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
