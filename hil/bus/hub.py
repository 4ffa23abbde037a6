"""Virtual CAN bus: a hub that speaks the socketcand rawmode text protocol over TCP.

Every client connects, is greeted with ``< hi >``, opens a bus by name (``< open vcan0 >`` →
``< ok >``), switches to raw mode (``< rawmode >`` → ``< ok >``) and then sends frames as
``< send ID LEN B0 B1 ... >`` (hex; ID of 1..3 digits = standard 11-bit, 8 digits = extended
29-bit). The hub relays each frame to every *other* raw-mode client of the same bus as
``< frame ID SECS.USECS DATA >`` (ID as 3 or 8 upper-case hex digits, DATA one run of hex
digits, empty for DLC 0), in the order it received them, and never back to the sender.
python-can's stock ``socketcand`` interface (``can.Bus(interface="socketcand", host=...,
port=..., channel=BUS, tcp_tune=True)``) and tools built on it connect unchanged.  The
elements are read and written by :mod:`hil.bus.socketcand`, as on the lock-step runner's bus.

Also understood: ``< echo >`` (answered ``< echo >``), ``< bcmmode >`` (stop receiving frames),
and ``< send ... >`` before ``< rawmode >`` (sends without receiving, as socketcand's BCM mode).
Anything else is answered ``< error REASON >`` and otherwise ignored; a message longer than
``max_line`` bytes, or a client that reads too slowly (``max_out_bytes`` of frames pending), is
disconnected. No client's input can delay, reorder or corrupt other clients' traffic.

Details worth knowing:

* After ``< rawmode >`` → ``< ok >`` the hub holds frames for that client for ``raw_grace_s``
  (default 50 ms) before delivering them: python-can reads its handshake replies with a single
  ``recv`` and would fail if a frame arrived in the same TCP segment as the ``< ok >``. Frames
  are held, not dropped.
* Each ``< frame ... >`` line is left-padded with spaces to 64 bytes (``pad_frames``). Clients
  skip whitespace between messages, and python-can reads with ``recv(1024)``: with 64-byte
  lines a read then ends on a message boundary instead of splitting a frame (which python-can
  answers with a warning log line per split). The longest frame line is 53 bytes.
* ``bitrate``: the hub then models one classic CAN bus per bus name. Frame time = bit count
  with worst-case bit stuffing and the 3-bit intermission (standard id: ``47 + 8n +
  (34 + 8n - 1) // 4`` bits, extended id: ``67 + 8n + (54 + 8n - 1) // 4``; 135 and 160 bits
  for 8 data bytes) divided by the bit rate. Whenever the bus goes idle, the lowest
  arbitration key among the frames received so far wins (11-bit base id first, then
  standard before extended, then the extended bits) and is delivered when its transmission
  ends; frames of one id keep their order. A sender with more than ``max_pending`` frames
  waiting is not read from until its queue drains (a full transmit buffer), so the hub's
  memory stays bounded.
* ``log_path``: every frame put on a bus is appended as a candump log line
  ``(SECS.USECS) BUS ID#DATA`` (the format of ``candump -L``; readable by ``cantools decode``
  and python-can's ``can.LogReader``), flushed after every batch.

Run ``ringclimb hub`` or ``python -m ringclimb.hil.bus.hub``; in-process use :class:`Hub`
(``start()`` runs the loop in a thread, ``port`` is the bound port, ``stop()`` shuts down).
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import errno
import heapq
import logging
import re
import selectors
import signal
import socket
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import IO

from ringclimb.hil.bus import socketcand as sc
from ringclimb.host import cliargs

log = logging.getLogger(__name__)

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 29536

_FRAME_SLOT = 64  #: frame lines are left-padded with spaces to this many bytes (pad_frames)
_PADDING = b" " * _FRAME_SLOT
_RECV_SIZE = 1 << 16

_BUS_RE = re.compile(rb"[A-Za-z0-9_.\-]{1,16}")


def frame_bits(dlc: int, extended: bool = False) -> int:
    """Bits of a classic CAN data frame on the bus: worst-case stuffing, incl. intermission."""
    if not 0 <= dlc <= 8:
        raise ValueError("dlc must be 0..8")
    if extended:
        return 67 + 8 * dlc + (54 + 8 * dlc - 1) // 4
    return 47 + 8 * dlc + (34 + 8 * dlc - 1) // 4


def frame_time_s(dlc: int, bitrate: int, extended: bool = False) -> float:
    """Duration of one frame on a bus of ``bitrate`` bit/s."""
    return frame_bits(dlc, extended) / float(bitrate)


def arbitration_key(can_id: int, extended: bool) -> int:
    """Integer that orders frames as CAN arbitration does (smaller wins)."""
    if extended:
        return ((can_id >> 18) & 0x7FF) << 19 | 1 << 18 | (can_id & 0x3FFFF)
    return (can_id & 0x7FF) << 19


@dataclass
class HubConfig:
    """Settings of a :class:`Hub`."""

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT  #: 0 = pick a free port (see Hub.port)
    log_path: Path | None = None
    bitrate: int | None = None  #: bit/s; None = deliver as fast as possible
    max_line: int = 256  #: longest accepted message, bytes from '<' to '>'
    max_out_bytes: int = 8 << 20  #: a client with more unsent output (beyond the kernel's
    #: socket buffer) is disconnected
    sndbuf_bytes: int = 1 << 20  #: kernel send buffer per client (bounds hidden buffering)
    max_clients: int = 128
    max_pending: int = 256  #: bitrate mode: frames one sender may have waiting
    raw_grace_s: float = 0.05  #: hold frames this long after '< rawmode >' is acknowledged
    pad_frames: bool = True  #: left-pad frame lines with spaces to 64 bytes (see module doc)


@dataclass
class HubStats:
    """Counters of a running hub (read them with Hub.stats())."""

    clients_accepted: int = 0
    clients_now: int = 0
    frames_in: int = 0
    frames_out: int = 0
    errors_sent: int = 0
    disconnects_forced: int = 0


_NEW, _OPEN, _RAW, _CLOSED = range(4)


@dataclass(eq=False)
class _Client:
    sock: socket.socket
    addr: str
    state: int = _NEW
    bus: _Bus | None = None
    inbuf: bytearray = field(default_factory=bytearray)
    outq: list[bytes] = field(default_factory=list)
    outlen: int = 0
    partial: bytes = b""
    hold_until: float = 0.0
    held: list[bytes] = field(default_factory=list)
    pending: int = 0
    reading: bool = True
    writing: bool = False


@dataclass(order=True)
class _Queued:
    key: int
    seq: int
    arrival: float = field(compare=False)
    id_text: bytes = field(compare=False)
    data: bytes = field(compare=False)
    extended: bool = field(compare=False)
    sender: _Client = field(compare=False)


@dataclass(eq=False)
class _Bus:
    name: str
    members: int = 0  #: clients that opened this bus
    receivers: list[_Client] = field(default_factory=list)
    # bitrate mode
    arrivals: collections.deque[_Queued] = field(default_factory=collections.deque)
    ready: list[_Queued] = field(default_factory=list)
    in_flight: _Queued | None = None
    in_flight_end: float = 0.0
    idle_from: float = 0.0


class Hub:
    """The virtual CAN hub. Use as ``with Hub(HubConfig(port=0)) as hub: ...`` or start()/stop()."""

    def __init__(self, config: HubConfig | None = None) -> None:
        self.config = config or HubConfig()
        self._sel = selectors.DefaultSelector()
        self._listener: socket.socket | None = None
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._clients: dict[socket.socket, _Client] = {}
        self._buses: dict[str, _Bus] = {}
        self._dirty: set[_Client] = set()
        self._holding: set[_Client] = set()
        self._busy_buses: set[_Bus] = set()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._log_file: IO[str] | None = None
        self._log_dirty = False
        self._seq = 0
        self._stats = HubStats()
        self._stats_lock = threading.Lock()
        # wall clock = monotonic + offset: schedules use monotonic, timestamps the wall clock
        self._wall_offset = time.time() - time.monotonic()
        self._bound = False
        self._serving = False
        self._closed = False

    # ------------------------------------------------------------------ lifecycle
    def bind(self) -> None:
        """Create the listening socket (idempotent); afterwards ``port`` is known."""
        if self._bound:
            return
        cfg = self.config
        family = socket.AF_INET6 if ":" in cfg.host else socket.AF_INET
        lst = socket.socket(family, socket.SOCK_STREAM)
        lst.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        lst.bind((cfg.host, cfg.port))
        lst.listen(64)
        lst.setblocking(False)
        self._listener = lst
        self._sel.register(lst, selectors.EVENT_READ, "listen")
        self._sel.register(self._wake_r, selectors.EVENT_READ, "wake")
        if cfg.log_path is not None:
            cfg.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log_file = cfg.log_path.open("a", encoding="ascii", buffering=1 << 16)
        self._bound = True
        log.info("hub listening on %s:%d%s", cfg.host, self.port,
                 f" at {cfg.bitrate} bit/s" if cfg.bitrate else "")

    @property
    def port(self) -> int:
        """The TCP port the hub listens on (after bind/start)."""
        if self._listener is None:
            raise RuntimeError("hub not bound yet")
        return int(self._listener.getsockname()[1])

    @property
    def host(self) -> str:
        return self.config.host

    def start(self) -> Hub:
        """Bind and run the loop in a background thread."""
        self.bind()
        self._thread = threading.Thread(target=self.serve_forever, name="can-hub", daemon=True)
        self._thread.start()
        return self

    def request_stop(self) -> None:
        """Ask the loop to end (thread- and signal-safe)."""
        self._stop.set()
        with contextlib.suppress(OSError):
            self._wake_w.send(b"x")

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the loop and close every socket (also for a hub that was only bound)."""
        self.request_stop()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        elif self._bound and not self._serving and not self._closed:
            self._shutdown()

    def __enter__(self) -> Hub:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stats(self) -> HubStats:
        """A snapshot of the counters (approximate while the hub runs)."""
        with self._stats_lock:
            return HubStats(**vars(self._stats))

    # ------------------------------------------------------------------ main loop
    def serve_forever(self) -> None:
        """Run until request_stop()/stop(); closes everything on the way out."""
        self.bind()
        if self._closed:
            return
        self._serving = True
        try:
            while not self._stop.is_set():
                timeout = self._next_timeout()
                events = self._sel.select(timeout)
                for key, mask in events:
                    tag = key.data
                    if tag == "listen":
                        self._accept()
                    elif tag == "wake":
                        self._drain_wake()
                    else:
                        client: _Client = tag
                        if client.state == _CLOSED:
                            continue
                        if mask & selectors.EVENT_READ:
                            self._read(client)
                        if mask & selectors.EVENT_WRITE and client.state != _CLOSED:
                            self._write(client)
                self._run_timers()
                self._flush()
        finally:
            self._serving = False
            self._shutdown()

    def _next_timeout(self) -> float | None:
        deadlines: list[float] = []
        if self._holding:
            deadlines.append(min(c.hold_until for c in self._holding))
        for bus in self._busy_buses:
            if bus.in_flight is not None:
                deadlines.append(bus.in_flight_end)
        if not deadlines:
            return None
        return max(0.0, min(deadlines) - time.monotonic())

    def _run_timers(self) -> None:
        if not self._holding and not self._busy_buses:
            return
        now = time.monotonic()
        for client in [c for c in self._holding if c.hold_until <= now]:
            self._holding.discard(client)
            if client.state == _CLOSED:
                continue
            for line in client.held:
                self._queue(client, line)
            client.held.clear()
        for bus in list(self._busy_buses):
            self._advance_bus(bus, now)

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(4096):
                pass
        except BlockingIOError:
            pass

    def _shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        for client in list(self._clients.values()):
            self._close(client, "hub shutting down")
        if self._listener is not None:
            with contextlib.suppress(KeyError, ValueError):
                self._sel.unregister(self._listener)
            self._listener.close()
        with contextlib.suppress(KeyError, ValueError):
            self._sel.unregister(self._wake_r)
        self._sel.close()
        self._wake_r.close()
        self._wake_w.close()
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
        st = self.stats()
        log.info("hub stopped: %d frames in, %d out, %d clients served, %d errors sent",
                 st.frames_in, st.frames_out, st.clients_accepted, st.errors_sent)

    # ------------------------------------------------------------------ connections
    def _accept(self) -> None:
        assert self._listener is not None
        while True:
            try:
                sock, addr = self._listener.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:  # e.g. EMFILE: keep serving the others
                log.warning("accept failed: %s", exc)
                return
            if len(self._clients) >= self.config.max_clients:
                with contextlib.suppress(OSError):
                    sock.send(b"< error too many clients >")
                sock.close()
                continue
            sock.setblocking(False)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            if self.config.sndbuf_bytes:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, self.config.sndbuf_bytes)
            client = _Client(sock=sock, addr=f"{addr[0]}:{addr[1]}")
            self._clients[sock] = client
            self._sel.register(sock, selectors.EVENT_READ, client)
            with self._stats_lock:
                self._stats.clients_accepted += 1
                self._stats.clients_now = len(self._clients)
            log.debug("client %s connected", client.addr)
            self._queue(client, sc.HELLO)

    def _close(self, client: _Client, why: str) -> None:
        if client.state == _CLOSED:
            return
        log.debug("client %s closed: %s", client.addr, why)
        client.state = _CLOSED
        bus = client.bus
        if bus is not None:
            if client in bus.receivers:
                bus.receivers.remove(client)
            bus.members -= 1
            if bus.members <= 0 and bus not in self._busy_buses:
                self._buses.pop(bus.name, None)  # a bus exists while someone has it open
        client.bus = None
        self._dirty.discard(client)
        self._holding.discard(client)
        self._clients.pop(client.sock, None)
        with contextlib.suppress(KeyError, ValueError):
            self._sel.unregister(client.sock)
        try:
            if client.outq or client.partial:  # best effort: a final error reply
                client.sock.send(client.partial + b"".join(client.outq))
        except OSError:
            pass
        client.sock.close()
        client.outq.clear()
        client.held.clear()
        client.hold_until = 0.0
        with self._stats_lock:
            self._stats.clients_now = len(self._clients)

    def _read(self, client: _Client) -> None:
        try:
            chunk = client.sock.recv(_RECV_SIZE)
        except (BlockingIOError, InterruptedError):
            return
        except OSError as exc:
            self._close(client, f"recv: {exc}")
            return
        if not chunk:
            self._close(client, "peer closed")
            return
        self._handle_input(client, chunk)

    def _set_events(self, client: _Client) -> None:
        if client.state == _CLOSED:
            return
        events = 0
        if client.reading:
            events |= selectors.EVENT_READ
        if client.writing:
            events |= selectors.EVENT_WRITE
        registered = client.sock in self._sel.get_map()
        if events and registered:
            self._sel.modify(client.sock, events, client)
        elif events:
            self._sel.register(client.sock, events, client)
        elif registered:  # paused reader with nothing to write: wait for the bus to drain
            self._sel.unregister(client.sock)

    # ------------------------------------------------------------------ output
    def _queue(self, client: _Client, data: bytes) -> None:
        if client.state == _CLOSED:
            return
        client.outq.append(data)
        client.outlen += len(data)
        self._dirty.add(client)

    def _overflow(self, client: _Client) -> None:
        with self._stats_lock:
            self._stats.disconnects_forced += 1
        log.warning("client %s too slow (%d bytes pending): disconnected",
                    client.addr, client.outlen)
        client.outq.clear()
        client.outlen = 0
        client.partial = b""
        self._close(client, "output overflow")

    def _error(self, client: _Client, reason: str) -> None:
        with self._stats_lock:
            self._stats.errors_sent += 1
        log.debug("client %s: error %s", client.addr, reason)
        self._queue(client, sc.error_element(reason))

    def _flush(self) -> None:
        if self._log_dirty and self._log_file is not None:
            self._log_file.flush()
            self._log_dirty = False
        if not self._dirty:
            return
        dirty = self._dirty
        self._dirty = set()
        for client in dirty:
            if client.state != _CLOSED and not client.writing:
                self._write(client)

    def _write(self, client: _Client) -> None:
        data = client.partial + b"".join(client.outq) if client.outq else client.partial
        client.outq.clear()
        client.outlen = 0
        if not data:
            client.partial = b""
            if client.writing:
                client.writing = False
                self._set_events(client)
            return
        try:
            sent = client.sock.send(data)
        except (BlockingIOError, InterruptedError):
            sent = 0
        except OSError as exc:
            client.partial = b""
            self._close(client, f"send: {exc}")
            return
        client.partial = data[sent:]
        client.outlen = len(client.partial)
        if client.outlen > self.config.max_out_bytes:
            self._overflow(client)
            return
        want = bool(client.partial)
        if want != client.writing:
            client.writing = want
            self._set_events(client)

    # ------------------------------------------------------------------ input parsing
    def _handle_input(self, client: _Client, chunk: bytes) -> None:
        buf = client.inbuf
        buf += chunk
        items, pos = sc.scan(buf, self.config.max_line)
        now = time.monotonic()
        for item in items:
            if client.state == _CLOSED:
                return
            if isinstance(item, sc.Malformed):
                self._error(client, item.reason)
                if item.fatal:
                    self._close(client, item.reason)
                    return
            else:
                self._command(client, item, now)
        if client.state != _CLOSED:
            del buf[:pos]

    def _command(self, client: _Client, body: bytes, now: float) -> None:
        words = body.split()
        if not words:
            self._error(client, "empty command")
            return
        verb = words[0]
        if verb == b"send":
            if client.state in (_OPEN, _RAW):
                self._send(client, words, now)
            else:
                self._error(client, "no bus open")
            return
        if verb == b"open":
            if client.state != _NEW:
                self._error(client, "bus already open")
                return
            if len(words) != 2 or not _BUS_RE.fullmatch(words[1]):
                self._error(client, "bad bus name")
                return
            name = words[1].decode("ascii")
            bus = self._buses.get(name)
            if bus is None:
                bus = self._buses[name] = _Bus(name=name)
            others = sorted(b.name for b in self._buses.values() if b.members > 0)
            if bus.members == 0 and others:
                log.warning("client %s opened bus %r, which no other client uses (in use: %s):"
                            " a wrong bus name?", client.addr, name, ", ".join(others))
            bus.members += 1
            client.bus = bus
            client.state = _OPEN
            self._queue(client, sc.OK)
            return
        if verb == b"rawmode":
            if client.state == _NEW:
                self._error(client, "no bus open")
                return
            if client.state == _OPEN and client.bus is not None:
                client.state = _RAW
                client.bus.receivers.append(client)
                if self.config.raw_grace_s > 0:
                    client.hold_until = now + self.config.raw_grace_s
                    self._holding.add(client)
            self._queue(client, sc.OK)
            return
        if verb == b"bcmmode":
            if client.state == _NEW:
                self._error(client, "no bus open")
                return
            if client.state == _RAW and client.bus is not None:
                client.bus.receivers.remove(client)
                client.state = _OPEN
                client.held.clear()
                self._holding.discard(client)
            self._queue(client, sc.OK)
            return
        if verb == b"echo" and len(words) == 1:
            self._queue(client, sc.ECHO)
            return
        self._error(client, "unsupported command " + verb[:16].decode("ascii", "replace"))

    def _send(self, client: _Client, words: list[bytes], now: float) -> None:
        try:
            can_id, extended, data = sc.parse_send(words)
        except sc.ElementError as exc:
            self._error(client, str(exc))
            return
        id_text = sc.id_text(can_id, extended)
        bus = client.bus
        assert bus is not None
        self._stats.frames_in += 1
        if self.config.bitrate:
            self._enqueue(bus, client, can_id, extended, id_text, data, now)
        else:
            self._relay(bus, client, id_text, data, now + self._wall_offset)

    # ------------------------------------------------------------------ delivery
    def _relay(self, bus: _Bus, sender: _Client, id_text: bytes, data: bytes,
               wall: float) -> None:
        secs = int(wall)
        usecs = int((wall - secs) * 1e6)
        if usecs > 999999:
            usecs = 999999
        hexdata = data.hex().upper().encode("ascii")
        if self._log_file is not None:
            self._log_file.write(
                f"({secs}.{usecs:06d}) {bus.name} {id_text.decode()}#{hexdata.decode()}\n")
            self._log_dirty = True
        line = sc.frame_element(id_text, secs, usecs, hexdata)
        if self.config.pad_frames and len(line) < _FRAME_SLOT:
            line = _PADDING[len(line):] + line
        n = 0
        overflow: list[_Client] = []
        limit = self.config.max_out_bytes
        holding = self._holding
        for rx in bus.receivers:
            if rx is sender:
                continue
            n += 1
            if holding and rx in holding:
                rx.held.append(line)
                if len(rx.held) * len(line) > limit:
                    overflow.append(rx)
            else:
                rx.outq.append(line)
                rx.outlen += len(line)
                self._dirty.add(rx)
                if rx.writing and rx.outlen > limit:
                    overflow.append(rx)  # already backlogged in the kernel and still growing
        for rx in overflow:
            self._overflow(rx)
        self._stats.frames_out += n

    def _enqueue(self, bus: _Bus, client: _Client, can_id: int, extended: bool,
                 id_text: bytes, data: bytes, now: float) -> None:
        self._seq += 1
        bus.arrivals.append(_Queued(arbitration_key(can_id, extended), self._seq, now, id_text,
                                    data, extended, client))
        client.pending += 1
        if client.pending >= self.config.max_pending and client.reading:
            client.reading = False
            self._set_events(client)
        self._busy_buses.add(bus)
        self._advance_bus(bus, now)

    def _advance_bus(self, bus: _Bus, now: float) -> None:
        bitrate = self.config.bitrate
        assert bitrate
        while True:
            if bus.in_flight is not None:
                if bus.in_flight_end > now:
                    return
                done = bus.in_flight
                bus.in_flight = None
                bus.idle_from = bus.in_flight_end
                self._finish(bus, done)
            if not bus.ready and not bus.arrivals:
                self._busy_buses.discard(bus)
                if bus.members <= 0:
                    self._buses.pop(bus.name, None)
                return
            t_arb = bus.idle_from
            if not bus.ready and bus.arrivals[0].arrival > t_arb:
                t_arb = bus.arrivals[0].arrival
            while bus.arrivals and bus.arrivals[0].arrival <= t_arb:
                heapq.heappush(bus.ready, bus.arrivals.popleft())
            frame = heapq.heappop(bus.ready)
            bus.in_flight = frame
            bus.in_flight_end = t_arb + frame_time_s(len(frame.data), bitrate, frame.extended)

    def _finish(self, bus: _Bus, frame: _Queued) -> None:
        sender = frame.sender
        sender.pending -= 1
        if (not sender.reading and sender.state != _CLOSED
                and sender.pending <= self.config.max_pending // 2):
            sender.reading = True
            self._set_events(sender)
        self._relay(bus, sender, frame.id_text, frame.data, bus.in_flight_end + self._wall_offset)


# ---------------------------------------------------------------------- command line
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The hub's options (shared by ``ringclimb hub`` and ``python -m ringclimb.hil.bus.hub``)."""
    parser.add_argument("--host", default=DEFAULT_HOST,
                        help="address to listen on (default %(default)s, loopback only)")
    parser.add_argument("--port", type=cliargs.port_or_any, default=DEFAULT_PORT,
                        help="TCP port, 1-65535 (default %(default)s; 0 = any free port)")
    parser.add_argument("--log", type=cliargs.writable_file, default=None, metavar="FILE",
                        help="append every frame to FILE in candump log format")
    parser.add_argument("--bitrate", type=cliargs.int_range("bitrate", 1000, 10_000_000),
                        default=None, metavar="BPS",
                        help="deliver no faster than a classic CAN bus of BPS bit/s "
                        "(1000-10000000)")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more logging (-v info, -vv debug)")


def run(args: argparse.Namespace) -> int:
    """Run a hub in the foreground until SIGINT/SIGTERM. Prints ``listening HOST:PORT`` first."""
    if args.bitrate is not None and not 1000 <= args.bitrate <= 10_000_000:
        log.error("--bitrate must be 1000..10000000 bit/s")
        return 2
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(asctime)s %(name)s: %(message)s")
    hub = Hub(HubConfig(host=args.host, port=args.port, log_path=args.log,
                        bitrate=args.bitrate))
    try:
        hub.bind()
    except OSError as exc:
        log.error("cannot listen on %s:%d: %s", args.host, args.port, exc)
        return 1 if exc.errno != errno.EADDRINUSE else 3

    def _on_signal(signum: int, _frame: FrameType | None) -> None:
        hub.request_stop()

    old = {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        sys.stdout.write(f"listening {args.host}:{hub.port}\n")
        sys.stdout.flush()
        hub.serve_forever()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ringclimb.hil.bus.hub",
                                     description="Virtual CAN hub (socketcand protocol).")
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
