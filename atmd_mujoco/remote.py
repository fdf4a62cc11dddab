"""The lab's bridge: a controller in another process, language or machine, over UDP or TCP (docs/bridge.md).

`--controller remote:udp://HOST:PORT` (or tcp://) is a controller of the testbed whose force comes from a client
listening at HOST:PORT. Protocol version 1, every field a little-endian float64 (struct "<...d"):

    HELLO  testbed -> client   [-1, version, n, control_dt, force_limit_N, seed, actuator_lag_s,
                                actuator_rate_limit_N_per_s (inf: none), stroke_guard (0/1), deadline_s,
                                fallback_after (periods), text_bytes]  then text_bytes of UTF-8 text:
                                the building's name and the n sensor names, one per line ("\\n")
    ACK    client -> testbed   [-1, status]             status 0: ready; else refused (STATUS)
    SENSOR testbed -> client   [k, t_k, y_1 .. y_n]     once per control period, k = 0, 1, ...
    FORCE  client -> testbed   [k, u_k]                 the force (N) for period k
    BYE    testbed -> client   [-2, code, 0 .. 0]       the size of a SENSOR packet; code 0: the run ended,
                                                        1: the testbed fell back to the passive TMD

Each period the testbed sends SENSOR k and waits up to the deadline (default one control period) for FORCE k.
None by then: the last accepted force is held (it still passes the device: clip, stroke guard, actuator); after
`fallback` periods in a row without one, the run falls back to the passive TMD (the loop's fallback, sim.py) with
an event in the summary and the recording. A reply of the wrong size, a sequence number not yet sent or not whole,
or a non-finite force is refused and counted (malformed); one for an earlier period is counted late; a datagram
from any address but the one that acknowledged the HELLO is dropped and counted (foreign). Nothing received is
evaluated or unpickled: the testbed reads fixed-layout numbers only.

`python -m atmd_mujoco.remote --controller NAME --listen PORT` is the reference client: any registered controller,
served over the same protocol (a run against it gives the in-process controller's numbers when no reply is late).
`python -m atmd_mujoco.remote --bench` measures the round trip and the pacing on this machine.
"""
from __future__ import annotations

import argparse
import ipaddress
import math
import select
import socket
import struct
import sys
import time
from dataclasses import dataclass, field
from urllib.parse import parse_qs, urlsplit

import numpy as np

from . import UserError
from .results import LinkReport
from controllers.base import Controller, Diverged

VERSION = 1
HELLO, BYE = -1.0, -2.0          # the sequence field of the control packets (a period's is k >= 0)
HEADER = struct.Struct("<12d")   # HELLO's numbers, before its text
REPLY = struct.Struct("<2d")     # ACK and FORCE
READY, BAD_VERSION, MISSING_SENSOR, OTHER_BUILDING, BUSY, CANNOT_SERVE = range(6)
STATUS = {BAD_VERSION: "it does not speak this protocol version", MISSING_SENSOR: "it needs a sensor the testbed "
          "does not send (name them with ?sensors=)", OTHER_BUILDING: "it was started for another building "
          "(give it the same --building)", BUSY: "it is serving another testbed", CANNOT_SERVE: "it cannot serve this "
          "run (see its own output)"}
BYE_END, BYE_FALLBACK = 0.0, 1.0
FALLBACK_AFTER = 10              # periods in a row without a reply before the passive TMD (10 ms at 1 kHz)
CONNECT_TIMEOUT_S = 5.0          # the handshake's wait
HELLO_RETRY_S = 0.25             # a lost HELLO (UDP) is sent again this often
MAX_DATAGRAM = 65507


def sensor_packet(n: int) -> struct.Struct:
    return struct.Struct(f"<{n + 2}d")


def hello_packet(n: int, control_dt: float, force_limit: float, seed: int, lag: float, rate: float, guard: bool,
                 deadline: float, fallback_after: int, building: str, sensors: tuple[str, ...]) -> bytes:
    text = "\n".join((building,) + tuple(sensors)).encode()
    return HEADER.pack(HELLO, VERSION, n, control_dt, force_limit, seed, lag, rate, float(guard), deadline,
                       fallback_after, len(text)) + text


@dataclass(frozen=True)
class Hello:
    """A HELLO as the client reads it."""
    version: int
    control_dt: float
    force_limit_N: float
    seed: int
    actuator_lag_s: float
    actuator_rate_limit_N_per_s: float
    stroke_guard: bool
    deadline_s: float
    fallback_after: int
    building: str
    sensors: tuple[str, ...]

    @classmethod
    def parse(cls, data: bytes) -> "Hello | None":
        """The HELLO in `data`, or None when it is not one (a client must not trust what it receives either)."""
        if len(data) < HEADER.size:
            return None
        h = HEADER.unpack_from(data)
        if h[0] != HELLO or not all(math.isfinite(x) for x in h[1:7] + h[8:]) or len(data) != HEADER.size + h[11]:
            return None
        try:
            lines = data[HEADER.size:].decode().split("\n")
        except UnicodeDecodeError:
            return None
        n = int(h[2])
        if len(lines) != n + 1:
            return None
        return cls(int(h[1]), h[3], h[4], int(h[5]), h[6], h[7], bool(h[8]), h[9], int(h[10]), lines[0],
                   tuple(lines[1:]))


# --- the testbed's side -----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Endpoint:
    """`remote:` followed by udp://HOST:PORT or tcp://HOST:PORT and options ?deadline=S&fallback=N&sensors=a,b
    &local=ADDR:PORT&connect_timeout=S."""
    protocol: str
    host: str
    port: int
    deadline_s: float | None = None   # None: the control period
    fallback_after: int = FALLBACK_AFTER
    sensors: tuple[str, ...] | None = None  # None: every output of the building, in its order
    local: tuple[str, int] | None = None    # the testbed's own address (default 127.0.0.1, or the route's, port 0)
    connect_timeout_s: float = CONNECT_TIMEOUT_S

    @property
    def url(self) -> str:
        return f"{self.protocol}://{self.host}:{self.port}"

    @classmethod
    def parse(cls, text: str) -> "Endpoint":
        usage = ("give remote:udp://HOST:PORT or remote:tcp://HOST:PORT, options ?deadline=SECONDS&fallback=PERIODS"
                 "&sensors=NAME,NAME&local=ADDR:PORT&connect_timeout=SECONDS")
        u = urlsplit(text)
        if u.scheme not in ("udp", "tcp") or u.path or u.fragment:
            raise UserError(f"remote:{text}: {usage}")
        try:
            port = u.port
        except ValueError:
            port = None
        if not port:
            raise UserError(f"remote:{text}: no port (1-65535); {usage}")
        opts = parse_qs(u.query, keep_blank_values=True, strict_parsing=False)
        unknown = set(opts) - {"deadline", "fallback", "sensors", "local", "connect_timeout"}
        if unknown:
            raise UserError(f"remote:{text}: unknown option {sorted(unknown)[0]!r}; {usage}")
        one = lambda k: opts[k][-1] if k in opts else None  # noqa: E731

        def seconds(key):
            v = one(key)
            if v is None:
                return None
            try:
                s = float(v)
            except ValueError:
                s = math.nan
            if not (math.isfinite(s) and 0 < s <= 60):
                raise UserError(f"remote:{text}: {key}={v}: give a time in s, above 0 and at most 60")
            return s
        fallback = one("fallback")
        if fallback is not None:
            if not fallback.isdigit() or int(fallback) < 1:
                raise UserError(f"remote:{text}: fallback={fallback}: give a whole number of periods, 1 or more")
        sensors = tuple(s for s in one("sensors").split(",") if s) if one("sensors") is not None else None
        if sensors == ():
            raise UserError(f"remote:{text}: sensors=: name at least one sensor")
        local = None
        if one("local") is not None:
            host, sep, lport = one("local").rpartition(":")
            if not sep or not lport.isdigit() or int(lport) > 65535:
                raise UserError(f"remote:{text}: local={one('local')}: give ADDR:PORT (port 0: any)")
            local = (host or "127.0.0.1", int(lport))
        return cls(u.scheme, u.hostname or "127.0.0.1", port, seconds("deadline"),
                   int(fallback) if fallback is not None else FALLBACK_AFTER, sensors, local,
                   seconds("connect_timeout") or CONNECT_TIMEOUT_S)


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def _resolve(ep: Endpoint, kind) -> tuple[str, int]:
    try:
        info = socket.getaddrinfo(ep.host, ep.port, socket.AF_INET, kind)
    except socket.gaierror as exc:
        raise UserError(f"remote:{ep.url}: cannot resolve host {ep.host!r} ({exc.strerror})") from None
    return info[0][4]


@dataclass
class LinkStats:
    """What happened on the link; `events` are (simulated time s, message)."""
    periods: int = 0
    replies: int = 0
    misses: int = 0          # periods without an accepted reply by the deadline (the force held)
    late: int = 0            # replies for an earlier period (after its deadline), dropped
    malformed: int = 0       # refused: wrong size, sequence number not sent or not whole, non-finite force
    foreign: int = 0         # datagrams from another address than the handshake's, dropped
    longest_miss_streak: int = 0
    first_miss_at_s: float | None = None
    disconnected_at_s: float | None = None
    fallback_at_s: float | None = None
    events: list = field(default_factory=list)


class _Link:
    """One connection to a client: handshake, then one exchange per period."""

    def __init__(self, ep: Endpoint):
        self.ep = ep
        self.closed = False
        self.disconnected: str | None = None

    def close(self, code: float, n: int) -> None:
        if self.closed:
            return
        self.closed = True
        try:
            if self.disconnected is None:
                self._send(sensor_packet(n).pack(BYE, code, *([0.0] * n)))
        except OSError:
            pass
        self.sock.close()

    def _refused(self, status: float) -> None:
        self.sock.close()
        why = STATUS.get(int(status), f"status {status:g}") if math.isfinite(status) else "an invalid status"
        raise UserError(f"remote:{self.ep.url}: the client refused the handshake: {why}")


class UdpLink(_Link):
    def __init__(self, ep: Endpoint, hello: bytes):
        super().__init__(ep)
        self.dest = _resolve(ep, socket.SOCK_DGRAM)
        local = ep.local or ("127.0.0.1" if _is_loopback(self.dest[0]) else _route_address(self.dest), 0)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind(local)
        except OSError as exc:
            self.sock.close()
            raise UserError(f"remote:{ep.url}: cannot listen on udp {local[0]}:{local[1]}: {exc.strerror}; give "
                            f"another with ?local=ADDR:PORT") from None
        self.sock.setblocking(False)
        self.peer = self._handshake(hello)

    def _send(self, data: bytes) -> None:
        self.sock.sendto(data, self.dest)

    def _handshake(self, hello: bytes):
        end = time.monotonic() + self.ep.connect_timeout_s
        next_hello = 0.0
        while True:
            now = time.monotonic()
            if now >= end:
                self.sock.close()
                raise UserError(f"remote:{self.ep.url}: no client answered within {self.ep.connect_timeout_s:g} s; "
                                f"start it first (python -m atmd_mujoco.remote --controller NAME --listen "
                                f"{self.ep.port}) or check the address")
            if now >= next_hello:
                try:
                    self._send(hello)
                except OSError as exc:
                    self.sock.close()
                    raise UserError(f"remote:{self.ep.url}: cannot reach the host: {exc.strerror}") from None
                next_hello = now + HELLO_RETRY_S
            ready, _, _ = select.select([self.sock], [], [], max(0.0, min(end, next_hello) - now))
            if not ready:
                continue
            try:
                data, addr = self.sock.recvfrom(MAX_DATAGRAM)
            except OSError:  # an ICMP error of an earlier HELLO (nothing listens yet): keep asking
                continue
            if addr[0] != self.dest[0] or len(data) != REPLY.size:
                continue
            seq, status = REPLY.unpack(data)
            if seq != HELLO:
                continue
            if status != READY:
                self._refused(status)
            return addr

    def exchange(self, packet: bytes, k: int, timeout: float, stats: LinkStats) -> float | None:
        sock, peer, clock = self.sock, self.peer, time.perf_counter
        try:
            sock.sendto(packet, self.dest)
        except OSError:
            pass  # a full buffer or an ICMP error: this period's reply will be missing, counted as a miss
        deadline = clock() + timeout
        while True:
            remaining = deadline - clock()
            if remaining <= 0.0:
                return None
            if not select.select([sock], [], [], remaining)[0]:
                return None
            try:
                data, addr = sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, ConnectionError):
                continue
            if addr != peer:
                stats.foreign += 1
                continue
            if len(data) != REPLY.size:
                stats.malformed += 1
                continue
            u = _accept(data, k, stats)
            if u is not None:
                return u

    def drain(self) -> None:
        """Drop what arrived before the first period (a second ACK of a repeated HELLO)."""
        while select.select([self.sock], [], [], 0.0)[0]:
            try:
                self.sock.recvfrom(MAX_DATAGRAM)
            except OSError:
                break


def _route_address(dest) -> str:
    """The local address the system routes `dest` through (the testbed binds that one, not every interface)."""
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.connect(dest)
        return probe.getsockname()[0]
    except OSError as exc:
        raise UserError(f"cannot reach {dest[0]}: {exc.strerror}") from None
    finally:
        probe.close()


def _accept(data: bytes, k: int, stats: LinkStats) -> float | None:
    """The force of a 16-byte reply when it is period k's and finite; else counts it and returns None."""
    seq, u = REPLY.unpack(data)
    if seq == k:
        if math.isfinite(u):
            return u
        stats.malformed += 1
    elif seq == HELLO:
        pass  # a repeated ACK (the client answered a HELLO sent again): a valid packet, no force in it
    elif math.isfinite(seq) and seq == int(seq) and 0 <= seq < k:
        stats.late += 1
    else:
        stats.malformed += 1
    return None


class TcpLink(_Link):
    def __init__(self, ep: Endpoint, hello: bytes):
        super().__init__(ep)
        dest = _resolve(ep, socket.SOCK_STREAM)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)  # one packet per period, now
        try:
            if ep.local is not None:
                self.sock.bind(ep.local)
            self.sock.settimeout(ep.connect_timeout_s)
            self.sock.connect(dest)
        except OSError as exc:
            self.sock.close()
            what = "nothing listens there; start the client first" if isinstance(exc, ConnectionRefusedError) \
                else (exc.strerror or "no answer")
            raise UserError(f"remote:{ep.url}: cannot connect: {what}") from None
        self.buffer = b""
        try:
            self.sock.sendall(hello)
            while len(self.buffer) < REPLY.size:
                chunk = self.sock.recv(4096)
                if not chunk:
                    raise ConnectionResetError
                self.buffer += chunk
        except (OSError, ConnectionError):
            self.sock.close()
            raise UserError(f"remote:{ep.url}: the client did not acknowledge the handshake within "
                            f"{ep.connect_timeout_s:g} s") from None
        seq, status = REPLY.unpack(self.buffer[:REPLY.size])
        self.buffer = self.buffer[REPLY.size:]
        if seq != HELLO or status != READY:
            self._refused(status if seq == HELLO else math.nan)
        self.sock.setblocking(False)

    def _send(self, data: bytes) -> None:
        self.sock.setblocking(True)
        self.sock.settimeout(0.1)
        self.sock.sendall(data)

    def drain(self) -> None:
        self.buffer = b""

    def exchange(self, packet: bytes, k: int, timeout: float, stats: LinkStats) -> float | None:
        if self.disconnected is not None:
            return None
        sock, clock = self.sock, time.perf_counter
        try:
            sent = sock.send(packet)  # small: the socket's buffer takes it whole unless the client stopped reading
        except BlockingIOError:
            sent = 0
        except OSError as exc:
            self.disconnected = exc.strerror or "the connection broke"
            return None
        if sent < len(packet):  # a part of a packet would shift every later one: the stream is given up
            self.disconnected = "the client stopped reading its packets"
            return None
        deadline = clock() + timeout
        while True:
            while len(self.buffer) >= REPLY.size:
                data, self.buffer = self.buffer[:REPLY.size], self.buffer[REPLY.size:]
                u = _accept(data, k, stats)
                if u is not None:
                    return u
            remaining = deadline - clock()
            if remaining <= 0.0 or not select.select([sock], [], [], remaining)[0]:
                return None
            try:
                chunk = sock.recv(65536)
            except BlockingIOError:
                continue
            except OSError as exc:
                chunk, why = b"", exc.strerror
            else:
                why = "the client closed the connection"
            if not chunk:
                self.disconnected = why or "the connection broke"
                return None
            self.buffer += chunk


class RemoteController(Controller):
    """The testbed's controller whose force comes over the link: one SENSOR out and (up to the deadline) one FORCE
    in per period; the last accepted force held when none came; Diverged (the loop's fallback to the passive TMD)
    after `fallback_after` periods in a row without one."""

    def __init__(self, arg: str):
        self.endpoint = Endpoint.parse(arg)
        self.name = f"remote:{arg}"
        self.sensors: tuple[str, ...] = ()
        self.link = None

    def sensors_for(self, nominal) -> tuple[str, ...]:
        """The address's sensors (?sensors=a,b), or every output of the building, in its order."""
        out = nominal.outputs()
        names = out.names if self.endpoint.sensors is None else tuple(out.resolve(s) for s in self.endpoint.sensors)
        for s in names:
            out[s]  # an unknown name: one line that lists the building's
        return names

    def reset(self, context) -> None:
        ep = self.endpoint
        self.sensors = names = self.sensors_for(context.nominal)
        self.dt = context.control_dt
        self.deadline = ep.deadline_s if ep.deadline_s is not None else context.control_dt
        self.packet = sensor_packet(len(names))
        self.close()
        hello = hello_packet(len(names), context.control_dt, context.force_limit_N, context.seed,
                             context.actuator_lag_s, context.actuator_rate_limit_N_per_s, context.stroke_guard,
                             self.deadline, ep.fallback_after, context.nominal.name, names)
        self.link = (UdpLink if ep.protocol == "udp" else TcpLink)(ep, hello)
        self.link.drain()
        self.link_stats = LinkStats()
        self.k = 0
        self.u = 0.0
        self.streak = 0
        self.rtt: list[float] = []

    def update(self, y) -> float:
        k, st, t = self.k, self.link_stats, self.k * self.dt
        self.k += 1
        st.periods += 1
        t_send = time.perf_counter()
        u = self.link.exchange(self.packet.pack(k, t, *y.tolist()), k, self.deadline, st)
        if self.link.disconnected is not None and st.disconnected_at_s is None:
            st.disconnected_at_s = t
            st.events.append((t, f"remote client disconnected at t = {t:.3f} s ({self.link.disconnected}); "
                                 f"holding {self.u:.6g} N"))
        if u is not None:
            self.rtt.append(time.perf_counter() - t_send)
            st.replies += 1
            self.streak = 0
            self.u = u
            return u
        st.misses += 1
        self.streak += 1
        st.longest_miss_streak = max(st.longest_miss_streak, self.streak)
        if st.first_miss_at_s is None:
            st.first_miss_at_s = t
            st.events.append((t, f"remote client: no valid reply to period {k} within {1e3 * self.deadline:g} ms "
                                 f"(t = {t:.3f} s): force held at {self.u:.6g} N"))
        if self.streak >= self.endpoint.fallback_after:
            st.fallback_at_s = t
            self.close(BYE_FALLBACK)
            raise Diverged(f"remote client {self.endpoint.url}: no valid reply for {self.streak} periods in a row "
                           f"(the last at t = {t:.3f} s; deadline {1e3 * self.deadline:g} ms, fallback after "
                           f"{self.endpoint.fallback_after})")
        return self.u

    def close(self, code: float = BYE_END) -> None:
        """The end of the run: BYE to the client, the socket closed (sim.simulate calls it, through the wrappers)."""
        if self.link is not None:
            self.link.close(code, len(self.sensors))
            self.link = None

    def report(self) -> LinkReport:
        """The link's counters, round trip (s) and events, as kept in the run's summary (`remote`)."""
        st = self.link_stats
        rtt = np.array(self.rtt)
        q = (lambda p: float(np.percentile(rtt, p))) if len(rtt) else (lambda p: None)  # noqa: E731
        return LinkReport(
            url=self.endpoint.url, protocol_version=VERSION, sensors=list(self.sensors), deadline_s=self.deadline,
            fallback_after=self.endpoint.fallback_after, periods=st.periods, replies=st.replies, misses=st.misses,
            late=st.late, malformed=st.malformed, foreign=st.foreign, longest_miss_streak=st.longest_miss_streak,
            first_miss_at_s=st.first_miss_at_s, disconnected_at_s=st.disconnected_at_s, fallback_at_s=st.fallback_at_s,
            round_trip_p50_s=q(50), round_trip_p99_s=q(99), round_trip_max_s=float(rtt.max()) if len(rtt) else None,
            events=[{"time_s": t, "message": m} for t, m in st.events])


# --- the reference client -----------------------------------------------------------------------------------------

class Session:
    """One testbed served: the controller reset from the HELLO, its sensors picked from the SENSOR packets."""

    def __init__(self, hello: Hello, controller_name: str, spec):
        from controllers.base import ControlContext, lookup
        self.status, self.why = READY, ""
        self.n = len(hello.sensors)
        if hello.version != VERSION:
            self.status = BAD_VERSION
            return
        if hello.building != spec.name:
            self.status, self.why = OTHER_BUILDING, f"the testbed runs {hello.building!r}, this client {spec.name!r}"
            return
        self.controller = lookup(controller_name).factory()
        ctx = ControlContext(control_dt=hello.control_dt, force_limit_N=hello.force_limit_N, nominal=spec,
                             seed=hello.seed, actuator_lag_s=hello.actuator_lag_s,
                             actuator_rate_limit_N_per_s=hello.actuator_rate_limit_N_per_s,
                             stroke_guard=hello.stroke_guard)
        try:
            self.controller.reset(ctx)
        except Exception as exc:  # a design that fails on this building: said here, refused there
            self.status, self.why = CANNOT_SERVE, f"{type(exc).__name__}: {exc}"
            return
        out = spec.outputs()
        sent = [out.resolve(s) for s in hello.sensors]
        try:
            self.idx = np.array([sent.index(out.resolve(s)) for s in self.controller.sensors], dtype=int)
        except ValueError:
            missing = [s for s in self.controller.sensors if out.resolve(s) not in sent]
            self.status, self.why = MISSING_SENSOR, f"it reads {', '.join(missing)}"
            return
        self.packet = sensor_packet(self.n)

    def answer(self, data: bytes) -> bytes | None:
        """The FORCE for a SENSOR packet (NaN if the controller fails: the testbed refuses it and holds)."""
        if len(data) != self.packet.size:
            return None
        values = self.packet.unpack(data)
        y = np.array(values[2:])
        try:
            u = float(self.controller.update(y[self.idx]))
        except Exception:
            u = math.nan
        return REPLY.pack(values[0], u)


def check_servable(controller_name: str) -> None:
    from controllers.base import as_controller, lookup
    entry = lookup(controller_name)
    if entry.is_reference:
        raise UserError(f"{controller_name!r} is a reference, not a controller: nothing to serve")
    if controller_name.startswith("remote"):
        raise UserError("a remote controller cannot be served: give the controller itself")
    if as_controller(entry.factory()).preview_s > 0:
        raise UserError(f"{controller_name!r} reads the record ahead (a ground preview), which the protocol does not "
                        f"carry: serve a controller without preview")


def serve(controller_name: str, port: int, bind: str = "127.0.0.1", protocol: str = "udp", building=None,
          sessions: int | None = None, on_ready=None, log=print, idle_timeout_s: float = 10.0,
          stop=None) -> int:
    """Serve `controller_name` at bind:port until `sessions` testbeds have been served (None: forever) or `stop`
    (a threading.Event) is set; returns the number served. `on_ready(port)` is called once listening."""
    from .spec import load_spec
    check_servable(controller_name)
    spec = load_spec(building)
    kind = socket.SOCK_DGRAM if protocol == "udp" else socket.SOCK_STREAM
    sock = socket.socket(socket.AF_INET, kind)
    if protocol == "tcp":
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((bind, port))
        if protocol == "tcp":
            sock.listen(1)
    except OSError as exc:
        sock.close()
        raise UserError(f"cannot listen on {protocol} {bind}:{port}: {exc.strerror}; choose another --listen "
                        f"port") from None
    port = sock.getsockname()[1]
    log(f"serving {controller_name} on {protocol}://{bind}:{port} (protocol {VERSION}, building {spec.name})")
    if on_ready is not None:
        on_ready(port)
    served = 0
    try:
        while sessions is None or served < sessions:
            if stop is not None and stop.is_set():
                break
            done = (_serve_udp if protocol == "udp" else _serve_tcp)(sock, controller_name, spec, log,
                                                                     idle_timeout_s, stop)
            served += done
    finally:
        sock.close()
    return served


def _start(data: bytes, controller_name: str, spec, log) -> Session | None:
    hello = Hello.parse(data)
    if hello is None:
        return None
    s = Session(hello, controller_name, spec)
    if s.status != READY:
        log(f"refused a testbed: {STATUS[s.status]}" + (f" ({s.why})" if s.why else ""))
    return s


def _serve_udp(sock, controller_name, spec, log, idle_timeout_s, stop) -> int:
    """One session over UDP: 1 when a testbed was served to its BYE (or went silent), 0 on a stop."""
    session, peer = None, None
    while True:
        sock.settimeout(0.2 if session is None else idle_timeout_s)
        try:
            data, addr = sock.recvfrom(MAX_DATAGRAM)
        except (TimeoutError, socket.timeout):
            if session is not None:
                log(f"the testbed at {peer[0]}:{peer[1]} went silent for {idle_timeout_s:g} s: session ended")
                return 1
            if stop is not None and stop.is_set():
                return 0
            continue
        except ConnectionError:
            continue
        if session is None or addr != peer:
            if len(data) >= HEADER.size:
                s = _start(data, controller_name, spec, log) if session is None else None
                if s is not None:
                    sock.sendto(REPLY.pack(HELLO, s.status), addr)
                    if s.status == READY:
                        session, peer = s, addr
                        log(f"serving the testbed at {addr[0]}:{addr[1]}: {s.n} sensors, every "
                            f"{1e3 * Hello.parse(data).control_dt:g} ms")
                elif session is not None and Hello.parse(data) is not None:
                    sock.sendto(REPLY.pack(HELLO, BUSY), addr)
            continue
        if len(data) >= HEADER.size and Hello.parse(data) is not None:  # our ACK was lost: say it again
            sock.sendto(REPLY.pack(HELLO, READY), addr)
            continue
        if len(data) >= 8 and struct.unpack_from("<d", data)[0] == BYE:
            log("the testbed said bye: session ended")
            return 1
        reply = session.answer(data)
        if reply is not None:
            try:
                sock.sendto(reply, addr)
            except OSError:  # a full buffer: this period's reply is lost, the testbed holds its force
                pass


def _recv_exactly(conn, n: int) -> bytes | None:
    buf = b""
    while len(buf) < n:
        chunk = conn.recv(n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return buf


def _serve_tcp(sock, controller_name, spec, log, idle_timeout_s, stop) -> int:
    sock.settimeout(0.2)
    try:
        conn, addr = sock.accept()
    except (TimeoutError, socket.timeout):
        return 0
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    conn.settimeout(idle_timeout_s)
    try:
        head = _recv_exactly(conn, HEADER.size)
        if head is None:
            return 0
        fields = HEADER.unpack(head)
        if fields[0] != HELLO or not (0 <= fields[11] <= 65536):
            return 0
        text = _recv_exactly(conn, int(fields[11]))
        s = _start(head + (text or b""), controller_name, spec, log)
        if s is None:
            return 0
        conn.sendall(REPLY.pack(HELLO, s.status))
        if s.status != READY:
            return 0
        log(f"serving the testbed at {addr[0]}:{addr[1]} (tcp): {s.n} sensors")
        while True:
            data = _recv_exactly(conn, s.packet.size)
            if data is None or struct.unpack_from("<d", data)[0] == BYE:
                log("the testbed closed the session")
                return 1
            conn.sendall(s.answer(data))
    except (TimeoutError, socket.timeout, ConnectionError):
        log("the testbed went away: session ended")
        return 1
    finally:
        conn.close()


def main(argv: list[str] | None = None) -> int:
    from .cli import OneLineParser, count, guarded, positive_float
    p = OneLineParser(prog="python -m atmd_mujoco.remote", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--controller", help="the registered controller to serve (as `run --controller` names it)")
    p.add_argument("--listen", type=int, help="the port to listen on (0: any free one, printed)")
    p.add_argument("--bind", default="127.0.0.1", help="the address to listen on (default 127.0.0.1: this machine "
                   "only; see docs/bridge.md before opening it to a network)")
    p.add_argument("--protocol", choices=["udp", "tcp"], default="udp", help="default udp")
    p.add_argument("--building", help="the building spec the testbed runs (default the shipped one)")
    p.add_argument("--sessions", type=count, help="serve this many testbed runs, then exit (default: until Ctrl-C)")
    p.add_argument("--bench", action="store_true", help="measure round trip and pacing on this machine "
                   "(atmd_mujoco/bridge_bench.py)")
    p.add_argument("--seconds", type=positive_float, default=5.0, help="--bench: simulated seconds per measurement")
    p.add_argument("--json", help="--bench: also write the numbers to this JSON file")
    args = p.parse_args(argv)
    if args.bench:
        from .bridge_bench import bench
        return guarded(lambda: bench(args.seconds, args.json))
    if args.controller is None or args.listen is None:
        p.error("give --controller NAME and --listen PORT (or --bench)")
    if not 0 <= args.listen <= 65535:
        p.error(f"--listen {args.listen}: a port is 0-65535")

    def body():
        serve(args.controller, args.listen, args.bind, args.protocol, args.building, args.sessions,
              log=lambda m: print(m, flush=True))
        return 0
    return guarded(body, interrupted="stopped")


if __name__ == "__main__":
    sys.exit(main())
