"""Interrupts and faults of the commands: worker processes that stop on one Ctrl-C and die with their parent, a
second Ctrl-C that exits at once, a run folder that never keeps half a run, and stored study runs checked before
they are reused (docs/interrupts.md).

A terminal's Ctrl-C goes to every process of the foreground group: the workers ignore it and the parent alone
decides (it ends them, so no worker prints a KeyboardInterrupt traceback). Every file is written atomically
(io.py: a hidden `.NAME.*.partial` beside it, renamed at the end), so an ended worker leaves at most such a
temporary file, which the parent removes.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import threading
import time
import zipfile
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path

from . import UserError
from .io import remove_partials

PARENT_POLL_S = 0.5  # a worker whose parent died ends within this (where prctl's death signal is not available)
STOP_GRACE_S = 2.0  # the workers' time to end on SIGTERM before SIGKILL
PR_SET_PDEATHSIG = 1  # linux/prctl.h


def worker_init() -> None:
    """Every worker process, at its start: Ctrl-C left to the parent, death with the parent. (Each case runs on one
    BLAS thread wherever it runs: case.run_case.)"""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()


def die_with_parent() -> None:
    """End this process when its parent dies: Linux's parent-death signal (prctl PR_SET_PDEATHSIG, SIGKILL), and
    everywhere a thread that polls the parent's pid (a reparented process sees another one)."""
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no libc to call: the thread below is enough
            pass
    if os.getppid() != parent:  # died before the signal was asked for
        os._exit(1)

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)
    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def exit_on_second_interrupt() -> None:
    """After the first Ctrl-C (which stops the command in order), a second one exits at once, whatever is still
    running or being cleaned up."""
    def now(signum, frame):
        os.write(2, b"interrupted again: exiting now\n")
        os._exit(130)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, now)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel the runs not started and end the running workers now (SIGTERM, then SIGKILL after STOP_GRACE_S),
    without waiting for their runs: what they computed is lost, what is stored stays whole."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        try:
            p.terminate()
        except (OSError, ValueError, AttributeError):  # already gone
            pass
    deadline = time.monotonic() + STOP_GRACE_S
    for p in processes:
        try:
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(1.0)
        except (OSError, ValueError, AssertionError):
            pass


@contextmanager
def worker_pool(workers: int):
    """A ProcessPoolExecutor of `workers` processes (worker_init) that, when its block is left by an error or a
    Ctrl-C, ends its workers at once instead of waiting for their runs (the executor's own exit waits for them)."""
    pool = ProcessPoolExecutor(max_workers=workers, initializer=worker_init)
    try:
        yield pool
    except BaseException as exc:
        if isinstance(exc, KeyboardInterrupt):
            exit_on_second_interrupt()
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)


INTERRUPT_DEADLINE_S = 6.0  # a Ctrl-C that has not ended the command by then ends it from the watchdog


def watch_interrupts(deadline_s: float = INTERRUPT_DEADLINE_S) -> None:
    """A guarantee behind the orderly stop: Python runs its SIGINT handler only when the main thread returns from C
    code (an LP solve in a serial run can take a minute), so a thread is told of every SIGINT at once (the
    interpreter's wakeup fd, written by its C-level handler) and, if the process still runs `deadline_s` later,
    ends it with code 130."""
    if threading.current_thread() is not threading.main_thread():
        return
    read_end, write_end = os.pipe()
    os.set_blocking(write_end, False)
    signal.set_wakeup_fd(write_end, warn_on_full_buffer=False)

    def watch():
        while True:
            got = os.read(read_end, 64)
            if signal.SIGINT in got:
                time.sleep(deadline_s)
                os.write(2, b"interrupted: the command did not stop in time; exiting now\n")
                os._exit(130)
    threading.Thread(target=watch, name="interrupt-watch", daemon=True).start()


def program(main) -> None:
    """`python -m atmd_mujoco.<command>`: main() under the interrupt watchdog, its code the exit status."""
    watch_interrupts()
    exit_code(main())


def exit_code(code: int) -> None:
    """The end of a command run as a program: exit with `code`; an interrupted one (130) without the interpreter's
    exit handlers, which can wait on a worker that is already gone."""
    if code == 130:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(130)
    sys.exit(code)


# --- the run folder ------------------------------------------------------------------------------------------------

RUN_FILES = ("summary.json", "histories.npz", "recording.rrd")  # summary.json last: its presence means complete


class RunFolder:
    """The output folder of `run`: refused if it holds a complete earlier run (its summary.json) unless overwrite.
    If the command fails or is interrupted, the folder keeps no part of this run: the files it wrote go, and the
    folder too if this run made it (never an empty folder)."""

    def __init__(self, out: Path, overwrite: bool, option: str = "--out"):
        self.out = Path(out)
        if self.out.exists() and not self.out.is_dir():
            raise UserError(f"{option} {self.out}: is a file; give a folder")
        if (self.out / "summary.json").exists() and not overwrite:
            raise UserError(f"{option} {self.out}: holds an earlier run (summary.json); give a new folder, or add "
                            f"--overwrite to replace it")
        self.made = not self.out.exists()
        self.writing = False

    def open(self) -> "RunFolder":
        self.out.mkdir(parents=True, exist_ok=True)
        return self

    __enter__ = open

    def begin_writing(self) -> None:
        """From here the earlier run, if any, is replaced: its summary.json goes first, so that the folder never
        holds a summary with another run's histories."""
        (self.out / "summary.json").unlink(missing_ok=True)
        self.writing = True

    def abandon(self) -> None:
        """The command failed or was interrupted: remove what this run wrote (and the folder, if it made it)."""
        remove_partials(self.out)
        if self.writing:
            for name in RUN_FILES:
                (self.out / name).unlink(missing_ok=True)
        if self.made:
            shutil.rmtree(self.out, ignore_errors=True)

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is not None:
            self.abandon()
        return False


# --- a study's stored runs -----------------------------------------------------------------------------------------

def stored_run_damage(runs: Path, key: str, with_histories: bool) -> str | None:
    """Why the stored run `key` under `runs` cannot be reused (its <key>.json unreadable, not this run's, or its
    histories <key>.npz missing, empty or not a whole zip archive), or None if it is whole. A run not stored at all
    is not damaged: the caller checks <key>.json exists first."""
    path = runs / f"{key}.json"
    try:
        text = path.read_text(encoding="utf-8")
        summary = json.loads(text)
    except (OSError, UnicodeDecodeError) as exc:
        return f"{path.name} cannot be read ({exc})"
    except json.JSONDecodeError as exc:
        return f"{path.name} is empty" if not text.strip() else f"{path.name} is not whole JSON ({exc.msg} at " \
                                                                f"character {exc.pos} of {len(text)})"
    if not isinstance(summary, dict) or summary.get("key") != key:
        return f"{path.name} is not this run's summary"
    if with_histories:
        npz = runs / f"{key}.npz"
        if not npz.is_file():
            return f"{npz.name} (its histories) is missing"
        if npz.stat().st_size == 0:
            return f"{npz.name} (its histories) is empty"
        try:
            with zipfile.ZipFile(npz) as z:
                bad = z.testzip()
                if bad is not None or not z.namelist():
                    return f"{npz.name} (its histories) is damaged" + (f" (member {bad})" if bad else " (no arrays)")
        except (OSError, zipfile.BadZipFile, EOFError) as exc:
            return f"{npz.name} (its histories) is damaged ({exc})"
    return None


def discard_stored_run(runs: Path, key: str) -> None:
    for suffix in (".json", ".npz"):
        (runs / f"{key}{suffix}").unlink(missing_ok=True)
