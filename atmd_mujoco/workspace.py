"""The workspace: every folder the testbed reads from or writes to, and every `ATMD_*` variable that moves one.

The one module that reads the environment for a path (docs/workspace.md has the table). What ships is found in the
installed package's data, never from a checkout's layout; what a user adds, in a folder named by a variable
($ATMD_RECORDS_DIR, $ATMD_BUILDINGS_DIR, $ATMD_PARAMS_DIR, $ATMD_CONTROLLERS_DIR, $ATMD_PAPER_DIR); what the
testbed writes goes to the output root (logs/ under the working directory: runs, studies) or to the one cache root
(work kept between runs: $ATMD_CACHE_DIR, else $XDG_CACHE_HOME/atmd_mujoco, else ~/.cache/atmd_mujoco). Each
variable is read when asked for, not at import, so that one set by a test or a measurement applies at once.
"""
from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

RECORDS_ENV = "ATMD_RECORDS_DIR"
BUILDINGS_ENV = "ATMD_BUILDINGS_DIR"
PARAMS_ENV = "ATMD_PARAMS_DIR"
CONTROLLERS_ENV = "ATMD_CONTROLLERS_DIR"
PAPER_ENV = "ATMD_PAPER_DIR"
CACHE_ENV = "ATMD_CACHE_DIR"
VARIABLES = (RECORDS_ENV, BUILDINGS_ENV, PARAMS_ENV, CONTROLLERS_ENV, PAPER_ENV, CACHE_ENV)

OUTPUT_ROOT = Path("logs")  # the commands' default output folders, under the working directory


def _folder(variable: str) -> Path | None:
    value = os.environ.get(variable)
    return Path(value) if value else None


# --- what ships: the package's data -------------------------------------------------------------------------------
def models_dir() -> Path:
    """The shipped building specs, MJCF, studies and records (package data `atmd_mujoco.models`)."""
    return Path(str(resources.files("atmd_mujoco.models")))


def packaged_records_dir() -> Path:
    """The records shipped in the package data (`atmd_mujoco.models`, folder records/), with their README."""
    return models_dir() / "records"


def examples_dir() -> Path:
    """The shipped examples (package data `atmd_mujoco.examples`): roof_pd.py (a controller of your own), remote_pd.c
    (the bridge's C client), measure_ctrl_c.py."""
    return Path(str(resources.files("atmd_mujoco.examples")))


def params_root() -> Path:
    """The shipped controllers' parameter files (package data `controllers.params`)."""
    return Path(str(resources.files("controllers.params")))


# --- what a user adds: folders named by variables ------------------------------------------------------------------
def user_records_dir() -> Path | None:
    """$ATMD_RECORDS_DIR: a folder of record files read instead of the shipped ones, or None."""
    return _folder(RECORDS_ENV)


def user_buildings_dir() -> Path | None:
    """$ATMD_BUILDINGS_DIR: a folder of building YAMLs, or None."""
    return _folder(BUILDINGS_ENV)


def user_params_dir() -> Path | None:
    """$ATMD_PARAMS_DIR: a folder of `<building>/<name>.yaml` controller parameter files, or None."""
    return _folder(PARAMS_ENV)


def user_controllers_dir() -> Path | None:
    """$ATMD_CONTROLLERS_DIR: a folder of controller modules, or None."""
    return _folder(CONTROLLERS_ENV)


def paper_dirs() -> list[Path]:
    """Where the reference study's results are looked for, in order: $ATMD_PAPER_DIR, ./paper, ../shared/paper."""
    env = _folder(PAPER_ENV)
    return ([env] if env else []) + [Path("paper"), Path("../shared/paper")]


# --- what the testbed keeps: the one cache root ---------------------------------------------------------------------
def cache_root() -> Path:
    """$ATMD_CACHE_DIR, else $XDG_CACHE_HOME/atmd_mujoco, else ~/.cache/atmd_mujoco: one root for every cache."""
    env = _folder(CACHE_ENV)
    if env:
        return env
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "atmd_mujoco"


def cache_dir(part: str) -> Path:
    """The cache root's folder for one kind of work (`bound`: the bounds' LPs, `native`: compiled C)."""
    return cache_root() / part
