"""Atomic file output: write to a temporary file beside the target, then rename, so that an interrupted command
never leaves a half-written file that looks complete."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np


def _atomic(path: Path, write) -> Path:
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: Path, text: str) -> Path:
    return _atomic(path, lambda f: f.write(text.encode("utf-8")))


def atomic_savez(path: Path, arrays: dict[str, np.ndarray]) -> Path:
    return _atomic(path, lambda f: np.savez_compressed(f, **arrays))
