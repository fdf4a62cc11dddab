"""Measure the Ctrl-C sequence of a study (docs/interrupts.md): seconds from the signal to the exit, for one Ctrl-C,
for two, and from a kill -9 of the main process to its last worker gone; as the machine is, then with busy-loop
processes loading the cores.

    python examples/measure_ctrl_c.py [--repeats 3] [--busy 1]

Each try starts `python -m atmd_mujoco.study` on a small study (El Centro, 63 runs, 2 workers) on a
pseudo-terminal, waits for its progress bar and 1.5 s more, and sends SIGINT to its process group (what a terminal's
Ctrl-C does).
"""
from __future__ import annotations

import argparse
import fcntl
import os
import select
import signal
import statistics
import struct
import subprocess
import sys
import tempfile
import termios
import time
from pathlib import Path

STUDY = """name: ctrlc
records: [elcentro]
controllers: [passive, lqr]
plants: [nominal]
monte_carlo: {n: 20, seed: 1}
histories: none
"""
ROOT = Path(__file__).resolve().parents[1]


def descendants(pid: int) -> list[int]:
    parents = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parents[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        q = todo.pop()
        kids = [c for c, p in parents.items() if p == q]
        out += kids
        todo += kids
    return out


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def start(folder: Path):
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    p = subprocess.Popen([sys.executable, "-m", "atmd_mujoco.study", str(folder / "ctrlc.yaml"), "--out",
                          str(folder / "out"), "--workers", "2", "--no-rerun"], cwd=ROOT, stdin=slave, stdout=slave,
                         stderr=slave, start_new_session=True)
    os.close(slave)
    seen = b""
    end = time.monotonic() + 180
    while b"study ctrlc" not in seen and time.monotonic() < end and p.poll() is None:
        if select.select([master], [], [], 0.1)[0]:
            seen += os.read(master, 65536)
    time.sleep(1.5)
    return p, master


def one_try(kind: str) -> float:
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        (folder / "ctrlc.yaml").write_text(STUDY)
        p, master = start(folder)
        workers = descendants(p.pid)
        t0 = time.monotonic()
        if kind == "kill -9":
            p.kill()
            p.wait()
            while any(alive(w) for w in workers) and time.monotonic() - t0 < 60:
                time.sleep(0.01)
        else:
            os.killpg(p.pid, signal.SIGINT)
            if kind == "Ctrl-C twice":
                time.sleep(0.1)
                os.killpg(p.pid, signal.SIGINT)
            try:
                p.wait(60)
            except subprocess.TimeoutExpired:  # a hang: counted as 60 s
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
            print(f"  {kind}: exit {p.returncode} after {time.monotonic() - t0:.2f} s", flush=True)
        took = time.monotonic() - t0
        os.close(master)
        return took


def main() -> None:
    global ROOT
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--busy", type=int, default=1, help="busy-loop processes for the loaded case (default 1)")
    ap.add_argument("--root", type=Path, default=None, help="the checkout to measure (default this one; another "
                                                            "to compare, e.g. an export of an earlier commit)")
    args = ap.parse_args()
    ROOT = (args.root or ROOT).resolve()
    for label, busy in (("as is", 0), (f"{args.busy} busy loop(s)", args.busy)):
        loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(busy)]
        try:
            load = os.getloadavg()[0]
            for kind in ("Ctrl-C", "Ctrl-C twice", "kill -9"):
                t = [one_try(kind) for _ in range(args.repeats)]
                print(f"{label:<16} load {load:4.1f}  {kind:<13} to exit / workers gone: median "
                      f"{statistics.median(t):.2f} s, max {max(t):.2f} s ({args.repeats} tries)", flush=True)
        finally:
            for q in loops:
                q.kill()
                q.wait()


if __name__ == "__main__":
    main()
