"""The lab's bridge (atmd_mujoco/remote.py, realtime.py): a controller over real localhost sockets, and pacing.

Timing-free by construction where numbers are compared: the reply deadline is long (seconds), so no reply is late
on a loaded machine, and each test asserts that none was."""
from __future__ import annotations

import math
import shutil
import socket
import struct
import subprocess
import sys
import threading
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.case import run_case
from atmd_mujoco.records import load_record
from atmd_mujoco.recording import events_of
from atmd_mujoco.remote import (BYE, HEADER, HELLO, MISSING_SENSOR, REPLY, Endpoint, Hello, Session,
                                RemoteController, serve)
from atmd_mujoco.realtime import Pacer, paced_settings
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import make_plant

ROOT = Path(__file__).resolve().parents[1]
PD = f"policy:{ROOT / 'examples' / 'roof_pd.py'}:make"
SLOW_OK = "deadline=5"  # no reply is late on a loaded machine: the comparisons do not depend on timing


@pytest.fixture(scope="module")
def quake():
    return load_record("elcentro")


def settings(duration=2.0, **kw):
    return SimSettings(duration=duration, **kw)


def run(spec, quake, name, duration=2.0, **kw):
    return run_case(spec, quake, name, make_plant("nominal"), settings(duration, **kw))


def assert_same_run(a, b):
    """The histories of two runs agree to 1e-12 (relative to each history's peak)."""
    for key in ("disp", "vel", "abs_acc", "force", "stroke"):
        x, y = getattr(a.hist, key), getattr(b.hist, key)
        assert x.shape == y.shape
        assert np.max(np.abs(x - y)) <= 1e-12 * max(np.max(np.abs(x)), 1e-300), key


def served(controller, protocol="udp", sessions=1):
    """The reference client in a thread on a free port: (port, thread, stop)."""
    ready, stop = threading.Event(), threading.Event()
    port = []
    th = threading.Thread(target=serve, args=(controller, 0), daemon=True,
                          kwargs=dict(protocol=protocol, sessions=sessions, log=lambda m: None, stop=stop,
                                      on_ready=lambda p: (port.append(p), ready.set())))
    th.start()
    assert ready.wait(30)
    return port[0], th, stop


def test_python_client_process_gives_the_in_process_numbers(spec, quake):
    """`python -m atmd_mujoco.remote` in its own process, over UDP on localhost: lqg's numbers to 1e-12."""
    proc = subprocess.Popen([sys.executable, "-m", "atmd_mujoco.remote", "--controller", "lqg", "--listen", "0",
                             "--sessions", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        port = int(proc.stdout.readline().split("udp://127.0.0.1:")[1].split()[0])
        remote = run(spec, quake, f"remote:udp://127.0.0.1:{port}?{SLOW_OK}")
        assert proc.wait(30) == 0  # it served one run to its BYE and exited
    finally:
        proc.kill()
    r = remote.summary["remote"]
    assert (r["periods"], r["replies"], r["misses"], r["malformed"], r["foreign"]) == (2000, 2000, 0, 0, 0)
    assert r["sensors"][:2] == ["disp_1", "disp_2"] and r["round_trip_max_s"] > 0
    assert remote.summary["fallback"] is None
    local = run(spec, quake, "lqg")
    assert_same_run(remote, local)
    assert abs(remote.summary["peak_displacement_m"][-1] - local.summary["peak_displacement_m"][-1]) <= 1e-15


def test_tcp_and_a_chosen_sensor_list(spec, quake):
    port, th, _ = served("velocity-feedback", protocol="tcp")
    remote = run(spec, quake, f"remote:tcp://127.0.0.1:{port}?{SLOW_OK}&sensors=roof_velocity")
    th.join(10)
    assert remote.summary["remote"]["sensors"] == ["vel_11"] and remote.summary["remote"]["misses"] == 0
    assert_same_run(remote, run(spec, quake, "velocity-feedback"))


def test_c_client(spec, quake, tmp_path):
    cc = shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler (cc) on this machine")
    exe = tmp_path / "remote_pd"
    subprocess.run([cc, "-O2", "-Wall", "-ffp-contract=off", "-o", str(exe), str(ROOT / "examples" / "remote_pd.c")],
                   check=True)
    proc = subprocess.Popen([str(exe), "0"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        port = int(proc.stdout.readline().rsplit(":", 1)[1].split()[0])
        remote = run(spec, quake, f"remote:udp://127.0.0.1:{port}?{SLOW_OK}&sensors=roof_displacement,roof_velocity")
        assert proc.wait(10) == 0
    finally:
        proc.kill()
    assert remote.summary["remote"]["misses"] == 0 and remote.summary["remote"]["replies"] == 2000
    assert_same_run(remote, run(spec, quake, PD))  # examples/roof_pd.py's law, in C


class FakeClient(threading.Thread):
    """A client on real sockets that answers like velocity-feedback (through Session) until period `stop_at`, and
    misbehaves as asked: garbage before each good reply, and a second sender's replies before them."""

    def __init__(self, stop_at=None, garbage=False, intruder=False, force=None):
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(20)
        self.port = self.sock.getsockname()[1]
        self.stop_at, self.garbage, self.force = stop_at, garbage, force
        self.intruder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM) if intruder else None
        self.start()

    def run(self):
        from atmd_mujoco.spec import load_spec
        data, peer = self.sock.recvfrom(65536)
        session = Session(Hello.parse(data), "velocity-feedback", load_spec())
        self.sock.sendto(REPLY.pack(HELLO, session.status), peer)
        while True:
            data, addr = self.sock.recvfrom(65536)
            seq = struct.unpack_from("<d", data)[0]
            if seq == BYE:
                return
            if self.stop_at is not None and seq >= self.stop_at:
                continue  # silent from here on
            if self.intruder is not None:  # a well-formed reply with a huge force, from another address
                self.intruder.sendto(REPLY.pack(seq, 1e12), addr)
            if self.garbage:
                for bad in (b"\x00" * 10, REPLY.pack(seq + 7, 0.0), REPLY.pack(seq, math.nan),
                            REPLY.pack(seq, math.inf), REPLY.pack(seq + 0.5, 0.0), REPLY.pack(seq, 1e12)[:15],
                            REPLY.pack(math.nan, 0.0), REPLY.pack(-math.inf, 0.0), REPLY.pack(-5.0, 0.0)):
                    self.sock.sendto(bad, addr)
            good = session.answer(data) if self.force is None else REPLY.pack(seq, self.force)
            self.sock.sendto(good, addr)


def test_malformed_replies_and_a_second_sender_are_refused(spec, quake):
    client = FakeClient(garbage=True, intruder=True)
    res = run(spec, quake, f"remote:udp://127.0.0.1:{client.port}?{SLOW_OK}", duration=1.0)
    client.join(10)
    r = res.summary["remote"]
    assert (r["replies"], r["misses"], r["malformed"], r["foreign"]) == (1000, 0, 9 * 1000, 1000)
    assert_same_run(res, run(spec, quake, "velocity-feedback", duration=1.0))  # none of them was applied


def test_a_force_over_the_limit_is_clipped_then_shaped_by_the_device(spec, quake):
    client = FakeClient(force=1e12)
    res = run(spec, quake, f"remote:udp://127.0.0.1:{client.port}?{SLOW_OK}", duration=1.0)
    client.join(10)
    f, limit = np.abs(res.hist.force), spec.force_limit_N
    assert res.summary["remote"]["replies"] == 1000 and res.summary["fallback"] is None
    assert f.max() <= limit * (1 + 1e-12)  # clipped, as any controller's force
    rate = np.diff(res.hist.force) / 1e-3  # and the actuator's rate limit applies to it
    assert np.max(np.abs(rate)) <= spec.actuator_rate_limit_N_per_s * (1 + 1e-9)


def test_a_client_that_stops_answering_falls_back_at_the_stated_period(spec, quake):
    client = FakeClient(stop_at=500)
    res = run(spec, quake, f"remote:udp://127.0.0.1:{client.port}?deadline=0.05&fallback=5", duration=1.0)
    client.join(10)
    s, r = res.summary, res.summary["remote"]
    assert not s["partial"] and s["settings"]["duration_s"] == pytest.approx(1.0)  # the run completed
    assert (r["replies"], r["misses"], r["longest_miss_streak"]) == (500, 5, 5)
    assert r["first_miss_at_s"] == pytest.approx(0.500) and r["fallback_at_s"] == pytest.approx(0.504)
    assert s["fallback"]["time_s"] == pytest.approx(0.504) and "5 periods in a row" in s["fallback"]["reason"]
    f = res.hist.force
    assert np.all(f[506:] == 0.0) and np.any(f[400:500] != 0.0)  # passive after the fallback, active before
    events = [(text, t) for _, text, t in events_of([(s["controller"], res.hist)])]
    assert any("fell back to the passive TMD" in text and t == pytest.approx(0.504) for text, t in events)
    assert any("no valid reply to period 500" in text and t == pytest.approx(0.5) for text, t in events)


def test_a_tcp_client_that_disconnects_mid_run(spec, quake):
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)

    def client():
        from atmd_mujoco.spec import load_spec
        conn, _ = srv.accept()
        head = conn.recv(HEADER.size, socket.MSG_WAITALL)
        text = conn.recv(int(HEADER.unpack(head)[11]), socket.MSG_WAITALL)
        session = Session(Hello.parse(head + text), "velocity-feedback", load_spec())
        conn.sendall(REPLY.pack(HELLO, session.status))
        for _ in range(300):
            conn.sendall(session.answer(conn.recv(session.packet.size, socket.MSG_WAITALL)))
        conn.close()
    th = threading.Thread(target=client, daemon=True)
    th.start()
    res = run(spec, quake, f"remote:tcp://127.0.0.1:{srv.getsockname()[1]}?{SLOW_OK}&fallback=3", duration=1.0)
    th.join(10)
    srv.close()
    r = res.summary["remote"]
    assert r["replies"] == 300 and r["disconnected_at_s"] == pytest.approx(0.300)
    assert res.summary["fallback"]["time_s"] == pytest.approx(0.302)
    assert not res.summary["partial"] and res.hist.t[-1] == pytest.approx(1.0)


def test_the_handshake_refuses_a_client_without_the_sensors(spec):
    hello = Hello.parse(RemoteHello.make(spec, ("vel_11",)))
    assert Session(hello, "lqg", spec).status == MISSING_SENSOR  # lqg reads roof displacement and stroke too


class RemoteHello:
    @staticmethod
    def make(spec, sensors):
        from atmd_mujoco.remote import hello_packet
        return hello_packet(len(sensors), 1e-3, spec.force_limit_N, 0, 0.02, math.inf, True, 1e-3, 10, spec.name,
                            sensors)


@pytest.mark.parametrize("arg, message", [
    ("http://127.0.0.1:9000", "give remote:udp"),
    ("udp://127.0.0.1", "no port"),
    ("udp://127.0.0.1:9000?deadline=-1", "deadline=-1"),
    ("udp://127.0.0.1:9000?fallback=0", "fallback=0"),
    ("udp://127.0.0.1:9000?timeout=1", "unknown option 'timeout'"),
])
def test_bad_addresses_are_refused_before_any_run(arg, message):
    with pytest.raises(UserError, match=message.replace("?", r"\?")):
        Endpoint.parse(arg)


def test_port_in_use_and_nobody_listening_are_one_line_exit_2(tmp_path, capsys):
    from atmd_mujoco import remote, run as run_cmd
    taken = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    taken.bind(("127.0.0.1", 0))
    port = taken.getsockname()[1]
    common = ["--quake", "elcentro", "--duration", "0.1", "--workers", "1", "--no-rerun", "--out", str(tmp_path)]
    cases = [
        (lambda: remote.main(["--controller", "lqg", "--listen", str(port)]), "cannot listen on udp"),
        (lambda: run_cmd.main(common + ["--controller", f"remote:udp://127.0.0.1:9?local=127.0.0.1:{port}"]),
         "cannot listen on udp 127.0.0.1"),
        (lambda: run_cmd.main(common + ["--controller", "remote:udp://127.0.0.1:9?connect_timeout=0.3"]),
         "no client answered within 0.3 s"),
        (lambda: run_cmd.main(common + ["--controller", "remote:tcp://127.0.0.1:9"]), "cannot connect"),
    ]
    for call, message in cases:
        assert call() == 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1, err
    taken.close()


def test_realtime_keeps_the_plain_runs_numbers(spec, quake):
    plain = run(spec, quake, "velocity-feedback", duration=1.0)
    paced = run(spec, quake, "velocity-feedback", duration=1.0, realtime=True)
    rt = paced.summary["realtime"]
    assert rt["periods"] == 1000 and rt["rate_hz"] == 1000
    assert paced.summary["sim_wall_s"] >= 0.999  # it was paced: a thousand 1 ms periods take a second at least
    for key in ("disp", "vel", "abs_acc", "force"):  # pacing only waits: the same numbers, missed or not
        assert np.array_equal(getattr(paced.hist, key), getattr(plain.hist, key))
    assert "realtime" not in plain.summary  # an unpaced run has no pacing entry


def test_1024_hz_pacing(spec, quake):
    s = paced_settings(SimSettings.for_building(spec, duration=0.25), spec, 1024.0, None, None)
    assert (s.control_dt, s.physics_dt, s.realtime) == (1 / 1024, 1 / 1024, True)
    res = run_case(spec, quake, "velocity-feedback", make_plant("nominal"), s)
    assert res.summary["realtime"]["rate_hz"] == 1024 and res.summary["realtime"]["periods"] == 256
    with pytest.raises(UserError, match="give one of them"):
        paced_settings(SimSettings.for_building(spec), spec, 1024.0, 1e-3, None)


def test_pacer_counts_misses_on_a_given_clock(monkeypatch):
    """A fake clock: period 2 works 2.5 periods long, so it and the next one miss; the schedule does not slip."""
    now = [0.0]
    monkeypatch.setattr("atmd_mujoco.realtime.time.sleep", lambda s: now.__setitem__(0, now[0] + s))
    p = Pacer(1.0, 5, clock=lambda: now[0], spin_s=0.0)
    for work in (0.5, 0.5, 2.5, 0.2, 0.1):
        p.tick()
        now[0] += work
    p.finish()
    rep = p.report()
    assert rep.periods == 5 and rep.misses == 2 and rep.overruns == 1 and rep.longest_miss_streak == 2
    assert rep.longest_miss_s == pytest.approx(1.5) and rep.longest_miss_at_s == 2.0
    assert rep.first_miss_at_s == 2.0
    assert list(p.lateness) == pytest.approx([0, 0, 0, 1.5, 0.7])
    assert list(p.missed) == [False, False, True, True, False]


def test_run_realtime_from_the_command_line(tmp_path, capsys):
    import json
    from atmd_mujoco import run as run_cmd
    out = tmp_path / "o"
    code = run_cmd.main(["--quake", "elcentro", "--duration", "0.5", "--controller", "velocity-feedback",
                         "--realtime", "--no-rerun", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0 and "velocity-feedback paced at 1000 Hz over 500 periods" in printed
    runs = {r["controller"]: r for r in json.loads((out / "summary.json").read_text())["runs"]}
    assert runs["velocity-feedback"]["realtime"]["periods"] == 500 and "realtime" not in runs["uncontrolled"]
    with np.load(out / "histories.npz") as h:
        assert h["velocity-feedback/realtime_lateness_s"].shape == (500,)
    assert run_cmd.main(["--quake", "elcentro", "--realtime", "1024", "--control-dt", "0.001",
                         "--out", str(tmp_path / "p")]) == 2
    assert "give one of them" in capsys.readouterr().err


@pytest.mark.slow  # paces some thirty short runs, two with a client process each
def test_the_bridge_benchmark_runs_from_outside_the_checkout(tmp_path):
    """`python -m atmd_mujoco.remote --bench` (docs/bridge.md), from a folder that is not the checkout: the roof PD
    law and the C client come from the package's examples (workspace.examples_dir); every client at 1 kHz, idle and
    busy, then the rate sweep until the misses begin."""
    import json
    import shutil
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "atmd_mujoco.remote", "--bench", "--seconds", "0.2", "--json",
                        str(tmp_path / "b.json")], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads((tmp_path / "b.json").read_text())
    clients = ["in-process", "python"] + (["c"] if shutil.which("cc") else [])
    at_1khz = [(row["client"], row["load"]) for row in out["rows"] if row["rate_hz"] == 1000 and row["periods"] == 200]
    assert {(c, load) for c in clients for load in ("idle", "busy")} <= set(at_1khz)
    assert set(out["miss_onset_hz"]) == set(clients)
    assert all(f"{c}: median work per period" in r.stdout for c in clients)
