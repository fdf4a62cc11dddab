"""Tuned parameters of the optimised controllers (YAML), written by `python -m atmd_mujoco.tune NAME --install`."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml

from atmd_mujoco import UserError


def tuned_path(name: str) -> Path:
    return Path(str(resources.files("controllers.tuned"))) / f"{name}.yaml"


def load_tuned(name: str) -> dict:
    path = tuned_path(name)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserError(f"controller {name!r}: its tuned parameters {path} are missing; run "
                        f"python -m atmd_mujoco.tune {name} --install") from None
    except yaml.YAMLError as exc:
        raise UserError(f"controller {name!r}: {path} is not valid YAML ({exc}); rerun the tuning") from None
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise UserError(f"controller {name!r}: {path} has no 'parameters' mapping; rerun the tuning")
    return data["parameters"]
