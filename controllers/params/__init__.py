"""Controller parameter files (YAML): hand-set configurations (osac.yaml, at2nf.yaml) and the results of
`python -m atmd_mujoco.tune NAME --install` (flc.yaml, fopid.yaml; their convergence logs, like mpc's search logs,
are research records kept in docs/research/tuning/, not package data).

A controller states what its file must hold as a schema, {key: checker}; `load_params` then refuses a missing,
unknown or malformed parameter in one line (a user edits these files) and returns the values converted."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

from atmd_mujoco import UserError
from atmd_mujoco.io import read_yaml
from atmd_mujoco import validate
from atmd_mujoco.workspace import params_root, user_params_dir

Checker = Callable[[object, str, str], object]
TUNED_ON = "pourzeynali_11story"  # the building flc and fopid were tuned on (their parameters in its units)


def number(low: float = -math.inf, positive: bool = False) -> Checker:
    """A finite number, >= low (> 0 with positive)."""
    def check(value, key, where):
        return validate.number(value, key, where, low=low, positive=positive)
    return check


def fraction(value, key, where) -> float:
    """A number in (0, 1] (a forgetting factor: above 1 the past would weigh more than the present)."""
    v = validate.number(value, key, where, positive=True)
    if v > 1.0:
        raise UserError(f"{where}: {key} must be a number in (0, 1], got {value!r}")
    return v


def integer(low: int) -> Checker:
    def check(value, key, where):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise UserError(f"{where}: {key} must be an integer >= {low}, got {value!r}")
        return value
    return check


def flag(value, key, where) -> bool:
    if not isinstance(value, bool):
        raise UserError(f"{where}: {key} must be true or false, got {value!r}")
    return value


def numbers(length: int | None = None, item: Checker = number()) -> Checker:
    """A list of values (each checked by `item`), of the given length if one is given."""
    def check(value, key, where):
        if not isinstance(value, list) or not value or (length is not None and len(value) != length):
            size = f"{length} " if length is not None else ""
            raise UserError(f"{where}: {key} must be a list of {size}values, got {value!r}")
        return [item(v, f"{key}[{i}]", where) for i, v in enumerate(value)]
    return check


def names(value, key, where) -> list[str]:
    if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
        raise UserError(f"{where}: {key} must be a list of sensor names, got {value!r}")
    return value


# a parameter file's keys: its parameters, and the provenance the tuner writes beside them (tune.py --install)
FILE_KEYS = {"parameters", "controller", "date", "objective", "optimiser", "vector"}


def params_path(name: str, building: str | None = None) -> Path:
    """controllers/params/<name>.yaml (the building it was tuned on: TUNED_ON), or <building>/<name>.yaml."""
    root = params_root()
    return root / building / f"{name}.yaml" if building else root / f"{name}.yaml"


def building_params_path(name: str, spec) -> Path | None:
    """The parameter file that fits this building: its own (params/<building>/<name>.yaml, or its family's, the
    building it extends), or the shipped one when the building is TUNED_ON's family; None if none fits."""
    user = user_params_dir()  # a user's folder of <building>/<name>.yaml, searched first
    for b in (spec.name, spec.extends):
        if b and user and (user / b / f"{name}.yaml").is_file():
            return user / b / f"{name}.yaml"
        if b and params_path(name, b).is_file():
            return params_path(name, b)
    return params_path(name) if TUNED_ON in (spec.name, spec.extends) else None


def load_params(name: str, schema: dict[str, Checker], spec=None) -> dict:
    """The `parameters` mapping of the controller's parameter file (for `spec`'s building when given: see
    building_params_path), checked against `schema`."""
    path = params_path(name) if spec is None else building_params_path(name, spec)
    if path is None:
        raise UserError(f"controller {name!r} has no parameters for the building {spec.name}: its parameters are in "
                        f"{TUNED_ON}'s units; give them in $ATMD_PARAMS_DIR/{spec.name}/{name}.yaml or "
                        f"{params_path(name, spec.name)} (the keys of {params_path(name)})")
    if not path.is_file():
        raise UserError(f"controller {name!r}: its parameter file {path} is missing"
                        + (f"; run python -m atmd_mujoco.tune {name} --install" if name in ("flc", "fopid") else ""))
    data = read_yaml(path, f"controller {name!r}: parameter file")
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise UserError(f"controller {name!r}: {path} has no 'parameters' mapping")
    validate.known(data, FILE_KEYS, f"controller {name!r}: {path}")
    return check_params(data["parameters"], schema, f"controller {name!r}: {path}")


def check_params(raw: dict, schema: dict[str, Checker], where: str) -> dict:
    """Every key of the schema present and well-formed, no other key (a misspelt name would be silently unused)."""
    unknown = sorted(set(raw) - set(schema))
    if unknown:
        raise UserError(f"{where}: unknown parameter {unknown[0]!r}; the parameters are {', '.join(schema)}")
    missing = [k for k in schema if k not in raw]
    if missing:
        raise UserError(f"{where}: parameter {missing[0]!r} is missing; the parameters are {', '.join(schema)}")
    return {k: check(raw[k], k, where) for k, check in schema.items()}
