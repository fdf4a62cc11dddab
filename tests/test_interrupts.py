"""Interrupts and faults (docs/interrupts.md): Ctrl-C through a terminal, a second Ctrl-C, kill -9 of the parent,
damaged stored runs, the per-run cache keys."""
import fcntl
import json
import os
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import numpy as np
import pytest

from atmd_mujoco import studies as study_mod
from atmd_mujoco.faults import stored_run_damage
from atmd_mujoco.studies import load_study, plan, run_study
from tests.conftest import ROOT

# one record (El Centro ships with a package: no records folder needed), many runs of it: still running seconds in
SLOW_STUDY = """name: ctrlc
records: [elcentro]
controllers: [passive, lqr]
plants: [nominal]
monte_carlo: {n: 20, seed: 1}
histories: none
"""


def spawn(args, cwd=ROOT):
    """The command on a pseudo-terminal (a user's terminal: tqdm draws its bar, Ctrl-C goes to the group)."""
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))  # 120 columns: tqdm draws its bar
    p = subprocess.Popen([sys.executable, *args], cwd=cwd, stdin=slave, stdout=slave, stderr=slave,
                         start_new_session=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    os.close(slave)
    return p, master


def read_until(master, p, needle: str, timeout: float, text: list[str]) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if needle in "".join(text):
            return True
        if p.poll() is not None:
            break
        r, _, _ = select.select([master], [], [], 0.1)
        if r:
            try:
                text.append(os.read(master, 65536).decode(errors="replace"))
            except OSError:
                break
    return needle in "".join(text)


def drain(master, text: list[str]) -> str:
    while True:
        r, _, _ = select.select([master], [], [], 0.2)
        if not r:
            break
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        text.append(chunk.decode(errors="replace"))
    os.close(master)
    return "".join(text)


def wait_exit(p, timeout: float) -> float:
    t0 = time.monotonic()
    try:
        p.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        pytest.fail(f"no exit {timeout} s after Ctrl-C")
    return time.monotonic() - t0


def children(pid: int) -> list[int]:
    """Every descendant's pid (from /proc: no extra package)."""
    parents = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
                parents[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, frontier = [], [pid]
    while frontier:
        q = frontier.pop()
        kids = [c for c, pp in parents.items() if pp == q]
        out += kids
        frontier += kids
    return out


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended: only its exit status waits for a reaper


@pytest.fixture
def slow_study(tmp_path):
    (tmp_path / "ctrlc.yaml").write_text(SLOW_STUDY)
    return tmp_path / "ctrlc.yaml", tmp_path / "out"


def study_args(yaml, out):
    return ["-m", "atmd_mujoco.study", str(yaml), "--out", str(out), "--workers", "2", "--no-rerun"]


@pytest.mark.slow  # the command and its workers started, run until they are interrupted
def test_ctrl_c_stops_a_study_with_the_resume_line(slow_study):
    yaml, out = slow_study
    p, master = spawn(study_args(yaml, out))
    text: list[str] = []
    assert read_until(master, p, "study ctrlc", 120, text), "".join(text)  # the bar: the workers are running
    time.sleep(1.0)
    workers = children(p.pid)
    assert workers, "no worker processes"
    os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
    took = wait_exit(p, 10)
    output = drain(master, text)
    assert p.returncode == 130, output
    assert took < 5, f"{took:.1f} s from Ctrl-C to exit"
    assert "Traceback" not in output and "KeyboardInterrupt" not in output, output
    assert f"resume with:  python -m atmd_mujoco.study {yaml} --out {out}" in output
    time.sleep(0.5)
    assert not [w for w in workers if alive(w)]
    runs = out / "runs"
    assert not list(runs.glob(".*.partial"))
    for f in runs.glob("*.json"):  # every stored run whole
        assert json.loads(f.read_text())["key"] == f.stem


@pytest.mark.slow  # the command and its workers started, run until they are interrupted
def test_a_second_ctrl_c_exits_at_once(slow_study):
    yaml, out = slow_study
    p, master = spawn(study_args(yaml, out))
    text: list[str] = []
    assert read_until(master, p, "study ctrlc", 120, text), "".join(text)
    time.sleep(0.5)
    os.killpg(p.pid, signal.SIGINT)
    time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)
    took = wait_exit(p, 10)
    output = drain(master, text)
    assert p.returncode == 130 and took < 5, (took, output)
    assert "Traceback" not in output, output


@pytest.mark.slow  # the command and its workers started, run until they are interrupted
def test_ctrl_c_stops_a_run_and_leaves_no_folder(tmp_path):
    out = tmp_path / "run"
    p, master = spawn(["-m", "atmd_mujoco.run", "--quake", "elcentro", "--controller", "lqr", "--controller",
                       "osac", "--controller", "lqg", "--workers", "2", "--no-rerun", "--out", str(out)])
    text: list[str] = []
    assert read_until(master, p, "elcentro (nominal)", 120, text), "".join(text)  # the bar
    time.sleep(0.5)
    os.killpg(p.pid, signal.SIGINT)
    took = wait_exit(p, 10)
    output = drain(master, text)
    assert p.returncode == 130 and took < 5, (took, output)
    assert "Traceback" not in output and "interrupted" in output, output
    assert not out.exists()  # no empty folder, no half run


@pytest.mark.slow  # the command and its workers started, run until they are interrupted
def test_workers_end_when_their_parent_is_killed(slow_study):
    yaml, out = slow_study
    p = subprocess.Popen([sys.executable, *study_args(yaml, out)], cwd=ROOT, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    end = time.monotonic() + 120
    workers: list[int] = []
    while time.monotonic() < end and len(workers) < 2:  # the pool's two workers
        time.sleep(0.2)
        workers = children(p.pid)
    assert len(workers) >= 2, workers
    time.sleep(0.5)
    p.kill()  # kill -9: the parent has no chance to end them
    p.wait()
    end = time.monotonic() + 5
    while time.monotonic() < end and [w for w in workers if alive(w)]:
        time.sleep(0.1)
    assert not [w for w in workers if alive(w)], "orphaned workers 5 s after their parent's kill -9"


# --- damaged stored runs -----------------------------------------------------------------------------------------

def short_record(folder: Path) -> Path:
    """3 s of a 1 Hz sine at 0.2 g, dt 0.01 s: a record file that makes a run cheap."""
    t = np.arange(301) * 0.01
    path = folder / "sine3s.txt"
    np.savetxt(path, np.column_stack([t, 0.2 * np.sin(2 * np.pi * t)]), header="time, acceleration (g)")
    return path


@pytest.mark.slow  # three tiny studies with their figures: 17-40 s on the loaded 2-core machine
def test_a_damaged_stored_run_is_named_and_computed_again(tmp_path, capsys, monkeypatch):
    rec = short_record(tmp_path)
    (tmp_path / "tiny.yaml").write_text(f"name: tiny\nrecords: [{rec}]\ncontrollers: [passive]\nplants: [nominal]\n")
    study = load_study(str(tmp_path / "tiny.yaml"))
    out = tmp_path / "out"
    first = run_study(study, out, None, workers=1, scheduler=None, recordings=False)["summary"]
    assert first["computed"] == 2
    tasks = {t.controller: t for t in plan(study, None)}
    runs = out / "runs"
    unc, passive = tasks["uncontrolled"].key, tasks["passive"].key
    text = (runs / f"{unc}.json").read_text()
    (runs / f"{unc}.json").write_text(text[: len(text) // 2])  # truncated
    (runs / f"{passive}.npz").write_bytes(b"")  # an empty histories file
    assert "not whole JSON" in stored_run_damage(runs, unc, True)
    assert "is empty" in stored_run_damage(runs, passive, True)
    capsys.readouterr()
    again = run_study(study, out, None, workers=1, scheduler=None, recordings=False)["summary"]
    err = capsys.readouterr().err
    assert again["computed"] == 2 and again["reused"] == 0
    lines = [ln for ln in err.splitlines() if ln.startswith("warning: stored run")]
    assert len(lines) == 2, err
    assert any(unc in ln and f"uncontrolled on {rec}" in ln and "not whole JSON" in ln for ln in lines)
    assert any(passive in ln and f"passive on {rec}" in ln and ".npz (its histories) is empty" in ln
               for ln in lines)
    assert stored_run_damage(runs, unc, True) is None and stored_run_damage(runs, passive, True) is None
    # the recomputed runs are the same numbers
    by = {r["controller"]: r for r in again["runs"]}
    for r in first["runs"]:
        assert by[r["controller"]]["peak_displacement_m"] == r["peak_displacement_m"]
    (runs / f"{passive}.json").write_text("")  # one damaged of two: the resume says so
    (runs / f".{passive}.json.x.partial").write_text("{")  # and a killed worker's temporary file goes
    third = run_study(study, out, None, workers=1, scheduler=None, recordings=False)["summary"]
    err = capsys.readouterr().err
    assert (third["computed"], third["reused"]) == (1, 1)
    assert f"{passive}.json is empty; computing it again" in err
    assert f"resuming study tiny in {out}: 1 of 2 runs stored, computing the other 1" in err
    assert not list(runs.glob(".*.partial"))


# --- the per-run cache keys --------------------------------------------------------------------------------------

def test_editing_one_controllers_parameters_changes_only_its_runs_keys(tmp_path, monkeypatch):
    (tmp_path / "k.yaml").write_text("records: [elcentro]\ncontrollers: [passive, lqr, osac, mpc, bound]\n"
                                     "plants: [nominal]\n")
    study = load_study(str(tmp_path / "k.yaml"))
    before = {t.controller: t.key for t in plan(study, None)}
    params = tmp_path / "params"
    params.mkdir()
    for f in study_mod.params_root().glob("*.yaml"):
        (params / f.name).write_bytes(f.read_bytes())
    monkeypatch.setattr(study_mod, "params_root", lambda: params)
    assert {t.controller: t.key for t in plan(study, None)} == before  # the same files: the same keys
    osac = params / "osac.yaml"
    osac.write_text(osac.read_text() + "\n# retuned\n")
    after = {t.controller: t.key for t in plan(study, None)}
    assert after["osac"] != before["osac"]
    assert all(after[c] == before[c] for c in ("uncontrolled", "passive", "lqr", "mpc", "bound"))
    (params / "mpc.yaml").write_text((params / "mpc.yaml").read_text() + "\n# retuned\n")
    last = {t.controller: t.key for t in plan(study, None)}
    assert last["mpc"] != after["mpc"] and all(last[c] == after[c] for c in after if c != "mpc")


WATCHED = """
import hashlib, sys
from atmd_mujoco import faults
faults.INTERRUPT_DEADLINE_S = 2.0
def main():
    print("ready", flush=True)
    hashlib.pbkdf2_hmac("sha256", b"x", b"y", 10**9)  # minutes in C: Python's SIGINT handler cannot run
    return 0
faults.watch_interrupts(faults.INTERRUPT_DEADLINE_S)
faults.exit_code(main())
"""


def test_a_ctrl_c_the_main_thread_cannot_see_still_ends_the_command():
    p, master = spawn(["-c", WATCHED])
    text: list[str] = []
    assert read_until(master, p, "ready", 60, text), "".join(text)
    time.sleep(0.3)
    os.killpg(p.pid, signal.SIGINT)
    took = wait_exit(p, 10)
    output = drain(master, text)
    assert p.returncode == 130 and 1.9 < took < 4, (took, output)
    assert "did not stop in time; exiting now" in output and "Traceback" not in output
