"""Controller parameter files (YAML): hand-set configurations (osac.yaml, at2nf.yaml) and the results of
`python -m atmd_mujoco.tune NAME --install` (flc.yaml, fopid.yaml, with their convergence logs)."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml

from atmd_mujoco import UserError


def params_path(name: str) -> Path:
    return Path(str(resources.files("controllers.params"))) / f"{name}.yaml"


def load_params(name: str) -> dict:
    """The `parameters` mapping of controllers/params/<name>.yaml."""
    path = params_path(name)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserError(f"controller {name!r}: its parameter file {path} is missing"
                        + (f"; run python -m atmd_mujoco.tune {name} --install" if name in ("flc", "fopid") else "")) from None
    except yaml.YAMLError as exc:
        raise UserError(f"controller {name!r}: {path} is not valid YAML ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise UserError(f"controller {name!r}: {path} has no 'parameters' mapping")
    return data["parameters"]
