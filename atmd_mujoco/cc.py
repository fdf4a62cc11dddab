"""Compiled C next to MuJoCo: the one way the project builds and loads its C routines.

The source is compiled once with the system's C compiler (`$CC`, else cc or gcc) against the mujoco wheel's
headers, cached in the cache root's native/ (workspace.py) by a hash of the source, the flags
and the mujoco version, and loaded by ctypes; without a compiler `build_library` returns None and the caller runs
its Python version of the same law (hysteresis.py's Bouc-Wen callback, native.py's loop: sim.py's Python loop).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import mujoco

from .workspace import cache_dir


def build_library(stem: str, source: str, flags: tuple[str, ...] = ("-O2",), loader=ctypes.CDLL):
    """`source` compiled into a shared library (cached, see the module docstring) and loaded, or None when there is
    no C compiler, no mujoco headers, or the compilation fails (with a warning)."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    include = Path(mujoco.__file__).parent / "include"
    key = hashlib.sha256((source + mujoco.__version__ + sys.platform + " ".join(flags[1:])).encode()).hexdigest()[:16]
    target = cache_dir("native") / f"{stem}_{key}.so"
    if not target.is_file():
        if cc is None or not (include / "mujoco" / "mujoco.h").is_file():
            return None
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory() as tmp:
            src, out = Path(tmp) / f"{stem}.c", Path(tmp) / f"{stem}.so"
            src.write_text(source)
            try:
                res = subprocess.run([cc, *flags, "-shared", "-fPIC", f"-I{include}", str(src), "-o", str(out),
                                      "-lm"], capture_output=True, text=True)
            except OSError as exc:  # $CC names no program
                warnings.warn(f"could not compile {stem} ({cc}: {exc})")
                return None
            if res.returncode != 0:
                warnings.warn(f"could not compile {stem} ({res.stderr.strip()[:200]})")
                return None
            partial = target.with_suffix(f".{os.getpid()}.partial")
            shutil.copyfile(out, partial)
            os.replace(partial, target)  # atomic: a concurrent worker sees the whole library or none
    return loader(str(target))
