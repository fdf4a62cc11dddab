"""`python -m atmd_mujoco.remote --bench`: the bridge's timing on this machine, measured through the real paths.

Each measurement is a paced run (`run --realtime`) of El Centro with the device as built, the roof PD law of
examples/roof_pd.py computed (a) in-process, (b) by the Python reference client (`python -m atmd_mujoco.remote`,
its own process), (c) by the C client (examples/remote_pd.c, compiled with the system's cc), over UDP on localhost,
with the reply deadline one control period. It reports the round trip per period (SENSOR sent to FORCE
accepted), the release jitter, the period's median work, the deadline misses and the periods without a reply, idle
and with one busy process added (a spinning Python loop: "the other core busy"), then sweeps the rate (the control
period 1/rate; the physics step the building's where it divides it, else the period) to where more than 1 % of the
periods miss their deadline.
The machine is shared: other processes' load is part of every number.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .device import Device
from .io import atomic_write_text
from .workspace import examples_dir

PD = f"policy:{examples_dir() / 'roof_pd.py'}:make"
SENSORS = "roof_displacement,roof_velocity,stroke,stroke_rate"  # what roof_pd.py reads; the C law the first two
RATES_HZ = (50, 100, 250, 500, 1000, 2000, 4000, 8000)  # the sweep for the onset of misses
ONSET_FRACTION = 0.01  # misses begin where more than 1 % of the periods miss their deadline


@contextmanager
def client(kind: str, workdir: Path):
    """A reference client process listening on a free port: yields the port; stopped (by its pid) afterwards."""
    if kind == "python":
        cmd = [sys.executable, "-m", "atmd_mujoco.remote", "--controller", PD, "--listen", "0"]
    else:
        exe = workdir / "remote_pd"
        if not exe.exists():
            subprocess.run([shutil.which("cc"), "-O2", "-ffp-contract=off", "-o", str(exe),
                            str(examples_dir() / "remote_pd.c")], check=True)
        cmd = [str(exe), "0", "1000000"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=workdir)
    try:
        line = proc.stdout.readline()
        yield int(line.rsplit(":", 1)[1].split()[0])
    finally:
        proc.kill()
        proc.wait()


@contextmanager
def busy(on: bool):
    """One more process spinning on a core while the measurement runs (nothing when `on` is False)."""
    proc = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if on else None
    try:
        yield
    finally:
        if proc is not None:
            proc.kill()
            proc.wait()


def measure(spec, record, controller: str, rate_hz: float, seconds: float) -> dict:
    from .case import run_case
    from .sim import SimSettings
    from .spec import make_plant
    from .realtime import paced_settings
    settings = paced_settings(SimSettings.for_building(spec, duration=seconds), spec, rate_hz, None, None)
    s = run_case(spec, record, controller, make_plant("nominal"), settings, device=Device()).run
    out = {"rate_hz": rate_hz, **{k: v for k, v in s.realtime.to_dict().items() if k != "rate_hz"}}
    if s.remote:
        r = s.remote
        out |= {"round_trip_p50_s": r.round_trip_p50_s, "round_trip_p99_s": r.round_trip_p99_s,
                "round_trip_max_s": r.round_trip_max_s, "reply_misses": r.misses, "late": r.late}
    return out


def remote_name(port: int) -> str:
    return f"remote:udp://127.0.0.1:{port}?sensors={SENSORS}&fallback=100000000"


def bench(seconds: float = 5.0, json_path: str | None = None) -> int:
    from .records import load_record
    from .spec import load_spec
    spec = load_spec()
    record = load_record("elcentro", None)
    kinds = ["python"] + (["c"] if shutil.which("cc") else [])
    rows = []
    us = lambda s: f"{'-' if s is None else f'{1e6 * s:.0f}':>8}"  # noqa: E731
    load = os.getloadavg()
    print(f"El Centro, {seconds:g} s simulated per row, UDP on 127.0.0.1, reply deadline one period; times in us; "
          f"the machine is shared: {os.cpu_count()} cores, load average {load[0]:.1f} (1 min) at the start")
    print(f"{'client':<11}{'load':<6}{'Hz':>6}{'periods':>8}{'rtt p50':>8}{'p99':>8}{'max':>8}{'jit p50':>8}"
          f"{'p99':>8}{'max':>8}{'work p50':>9}{'misses':>8}{'no rpl':>7}")

    def show(row):
        print(f"{row['client']:<11}{row['load']:<6}{row['rate_hz']:>6g}{row['periods']:>8}"
              f"{us(row.get('round_trip_p50_s'))}{us(row.get('round_trip_p99_s'))}{us(row.get('round_trip_max_s'))}"
              f"{us(row['jitter_p50_s'])}{us(row['jitter_p99_s'])}{us(row['jitter_max_s'])} {us(row['work_p50_s'])}"
              f"{row['misses']:>8}{row.get('reply_misses', '-'):>7}", flush=True)

    with tempfile.TemporaryDirectory() as tmp:
        for load in ("idle", "busy"):
            with busy(load == "busy"):
                row = {"client": "in-process", "load": load, **measure(spec, record, PD, 1000, seconds)}
                rows.append(row)
                show(row)
                for kind in kinds:
                    with client(kind, Path(tmp)) as port:
                        row = {"client": kind, "load": load,
                               **measure(spec, record, remote_name(port), 1000, seconds)}
                    rows.append(row)
                    show(row)
        onset, clean = {}, {}
        for kind in ["in-process"] + kinds:
            onset[kind] = clean[kind] = None
            for rate in RATES_HZ:
                if kind == "in-process":
                    row = {"client": kind, "load": "idle", **measure(spec, record, PD, rate, min(seconds, 2.0))}
                else:
                    with client(kind, Path(tmp)) as port:
                        row = {"client": kind, "load": "idle",
                               **measure(spec, record, remote_name(port), rate, min(seconds, 2.0))}
                rows.append(row)
                show(row)
                if row["misses"] > ONSET_FRACTION * row["periods"]:  # the first rate past 1 %
                    onset[kind] = rate
                    break
                clean[kind] = rate
    end_load = os.getloadavg()[0]
    print(f"load average {end_load:.1f} (1 min) at the end")
    for row in rows[:len(kinds) + 1]:  # idle, 1 kHz: the rate one period's median work would allow
        print(f"{row['client']}: median work per period {1e6 * row['work_p50_s']:.0f} us (control, round trip, "
              f"physics): at most {1 / row['work_p50_s']:.0f} Hz on a core of its own")
    for kind, rate in onset.items():
        below = f"above {clean[kind]} Hz, at {rate} Hz" if clean[kind] else f"at {rate} Hz or below"
        print(f"{kind}: deadline misses begin (> {100 * ONSET_FRACTION:g} % of the periods) "
              + (below if rate else f"nowhere up to {RATES_HZ[-1]} Hz"))
    if json_path:
        atomic_write_text(Path(json_path), json.dumps({"rows": rows, "miss_onset_hz": onset, "clean_up_to_hz": clean,
                                                         "load_average_1min": [load[0], end_load]}, indent=2))
    return 0
