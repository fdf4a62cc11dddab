"""Controller parameter files (YAML): hand-set configurations (osac.yaml, at2nf.yaml) and the results of
`python -m atmd_mujoco.tune NAME --install` (flc.yaml, fopid.yaml, with their convergence logs)."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from atmd_mujoco import UserError
from atmd_mujoco.io import read_yaml


def params_path(name: str) -> Path:
    return Path(str(resources.files("controllers.params"))) / f"{name}.yaml"


def load_params(name: str) -> dict:
    """The `parameters` mapping of controllers/params/<name>.yaml."""
    path = params_path(name)
    if not path.is_file():
        raise UserError(f"controller {name!r}: its parameter file {path} is missing"
                        + (f"; run python -m atmd_mujoco.tune {name} --install" if name in ("flc", "fopid") else ""))
    data = read_yaml(path, f"controller {name!r}: parameter file")
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise UserError(f"controller {name!r}: {path} has no 'parameters' mapping")
    return data["parameters"]
