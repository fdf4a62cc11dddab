"""Atomic file output: write to a temporary file beside the target, then rename, so that an interrupted command
never leaves a half-written file that looks complete."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import yaml

from . import UserError


def atomic_write_file(path: Path, write) -> Path:
    """write(open binary file) into a temporary file beside path, then rename: whole or not at all."""
    def to_file(tmp: str) -> None:
        with open(tmp, "wb") as f:
            write(f)
    return atomic_write_path(path, to_file)


def remove_partials(folder: Path) -> int:
    """Remove the temporary files atomic_write_file leaves when its process is ended mid-write (a killed worker);
    returns how many."""
    n = 0
    for tmp in Path(folder).glob(".*.partial"):
        tmp.unlink(missing_ok=True)
        n += 1
    return n


def atomic_write_path(path: Path, write) -> Path:
    """As atomic_write_file, for a writer that takes a path (h5py opens its own file): write(temporary path), then
    rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: Path, text: str) -> Path:
    return atomic_write_file(path, lambda f: f.write(text.encode("utf-8")))


def atomic_savefig(fig, path: Path, dpi: int = 110) -> Path:
    """A matplotlib figure as PNG, written whole or not at all."""
    return atomic_write_file(path, lambda f: fig.savefig(f, format="png", dpi=dpi))


def atomic_savez(path: Path, arrays: dict[str, np.ndarray]) -> Path:
    return atomic_write_file(path, lambda f: np.savez_compressed(f, **arrays))


def read_yaml(path: Path, what: str):
    """Parse a YAML file; any failure is one line: what, where, and the parser's reason."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{what} {path}: cannot be read ({exc})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        reason = " ".join(str(getattr(exc, "problem", None) or exc).split())
        raise UserError(f"{what} {path}: not valid YAML{at} ({reason}); fix the file's syntax") from None


def import_file(path: Path, module_name: str, what: str):
    """Import a user's Python file as module `module_name`; any error it raises becomes one line naming `what`."""
    import importlib.util
    import sys
    spec = importlib.util.spec_from_file_location(module_name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = mod  # dataclasses and pickling look their module up by name
    try:
        spec.loader.exec_module(mod)
    except Exception as exc:  # the user's file: any error it raises is reported in one line
        del sys.modules[module_name]
        raise UserError(f"{what}: importing {path} failed ({type(exc).__name__}: {exc})") from None
    return mod
