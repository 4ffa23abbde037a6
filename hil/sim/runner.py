"""The lock-step HIL run: the plant owns simulated time; the firmware nodes step with it.

The runner is the bus: :class:`SimBus` serves the socketcand rawmode protocol to the two
firmware nodes itself (one thread, blocking sockets, one ``send`` per node and tick), so no hub
thread relays frames and nothing competes for the interpreter lock.

Per control period (tick k, time t):
  1. every node gets, in one write and in this order: the frames the OTHER node sent while the
     runner collected tick k−1 (in the order that node sent them; its SimStepDone(k−1) last but
     for anything it sent after it), then the host frames queued for tick k, then the plant's
     outputs (measured legs, clamp inputs, ultrasonic readings), then SimTick(k, t) last;
  2. each node runs its control step on what it has received and answers with SimStepDone(k)
     after its own outputs (leg setpoints, clamp drive, requests, telemetry);
  3. the runner reads each node's stream up to its SimStepDone(k), E2E-checks the plant's
     inputs, feeds telemetry to the oracles, and advances the plant by one period.

A frame a node sends between ticks (a console command in ``--realtime`` runs) is read with the
next tick's answers and relayed with the next batch. The trace is written with simulated time
stamps and, within a tick, in a canonical order (host and plant frames and SimTick, then node
1's, then node 2's, each in the order sent), so the same scenario and seed give a
byte-identical trace.
"""

from __future__ import annotations

import logging
import socket
import struct
import time
from binascii import hexlify, unhexlify
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

from ringclimb.hil.bus import socketcand as sc
from ringclimb.hil.sim.simcodec import Codec, FastE2EReceiver
from ringclimb.protocol.db import database
from ringclimb.protocol.e2e import E2ESender, Verdict

log = logging.getLogger(__name__)

SIM_TICK = 0x7E0
STEP_DONE = {0x7E1: 1, 0x7E2: 2}
_TICK_FMT = struct.Struct("<II")
_ACCEPTED = frozenset((Verdict.OK, Verdict.INITIAL))
TRACE_TICKS = 64  # ticks formatted and written to the trace at once
HANDSHAKE_MAX = 256  # longest handshake element, bytes from '<' to '>'
#: the send heads a peer's short way knows at most: every standard id with 0..8 bytes
_SEND_HEADS_MAX = (sc.STANDARD_ID_MAX + 1) * 9


def senders_by_id() -> dict[int, int]:
    """Frame id -> sending node (1 or 2) from the DBC's transmitters; plant and host frames are
    absent."""
    out = {}
    for m in database().messages:
        for sender in m.senders:
            if sender in ("Node1", "Node2"):
                out[m.frame_id] = int(sender[-1])
    return out


class _Peer:
    """One node's connection."""

    def __init__(self, sock: socket.socket, addr: str) -> None:
        self.sock = sock
        self.addr = addr
        self.buf = b""
        self.relay: list[bytes] = []  # frame lines from the other node for the next batch
        self.malformed = 0
        #: b"< send ID LEN" (as the firmware writes it) -> (frame id, the element's length up to
        #: its ">", its spaces: every third character from the one after LEN, LEN); learnt from
        #: the elements the general parse took (SimBus._parse)
        self.heads: dict[bytes, tuple[int, int, bytes, int]] = {}
        self.node = 0  # which node (1, 2), from its SimStepDone; 0 until known
        self.io_timeout: float | None = None  # the kernel's send/receive timeout, once set

    def stream(self, timeout_s: float) -> None:
        """After the handshake: a blocking socket whose sends and receives the kernel times
        out (``SO_SNDTIMEO``/``SO_RCVTIMEO``), so that a tick's read or write is one system
        call (a Python socket timeout polls before every call, and setting it is another)."""
        if self.io_timeout == timeout_s:
            return
        secs = int(timeout_s)
        tv = struct.pack("ll", secs, max(int((timeout_s - secs) * 1e6), 1 if secs == 0 else 0))
        self.sock.settimeout(None)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO, tv)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDTIMEO, tv)
        self.io_timeout = timeout_s

    def send(self, data: bytes) -> None:
        try:
            self.sock.sendall(data)
        except BlockingIOError:  # the kernel's send timeout: the node does not read
            raise TimeoutError(f"node at {self.addr}: not reading") from None

    def take(self) -> None:
        """Receive what the node sent (blocking, up to the kernel's timeout)."""
        try:
            chunk = self.sock.recv(65536)
        except BlockingIOError:  # the kernel's receive timeout
            raise TimeoutError(f"node at {self.addr}: no answer") from None
        if not chunk:
            raise ConnectionError(f"node at {self.addr} closed its bus connection")
        self.buf += chunk

    def element(self, deadline: float) -> list[bytes]:
        """The words of the next element (handshake only; anything malformed before it is
        skipped)."""
        while True:
            items, used = sc.scan(self.buf, HANDSHAKE_MAX, limit=1)
            self.buf = self.buf[used:]
            for item in items:
                if not isinstance(item, sc.Malformed):
                    return item.split()
                if item.fatal:
                    raise ConnectionError(f"node at {self.addr}: {item.reason}")
            self.recv(deadline)

    def recv(self, deadline: float) -> None:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError(f"node at {self.addr}: no answer")
        self.sock.settimeout(left)
        try:
            chunk = self.sock.recv(65536)
        except TimeoutError:
            raise TimeoutError(f"node at {self.addr}: no answer") from None
        if not chunk:
            raise ConnectionError(f"node at {self.addr} closed its bus connection")
        self.buf += chunk


def _parse_send(peer: _Peer, part: bytes) -> tuple[int, bytes] | None:
    """A node's stream up to (not including) one ``>``, read as the hub reads a client's
    (:func:`hil.bus.socketcand.scan`, :func:`hil.bus.socketcand.parse_send`): the frame of the send
    element it ends with, or None.  Every fault in it is counted (``malformed``) and logged; so
    is an element other than a send of a standard id.  An element in the firmware's own form
    (:func:`hil.bus.socketcand.send_element`) teaches the peer its head for the short way."""
    items, _ = sc.scan(part + b">", len(part) + 1)
    frame = None
    for item in items:
        if isinstance(item, sc.Malformed):
            reason = item.reason
        else:
            words = item.split()
            if words[:1] != [b"send"]:
                reason = "not a send element"
            else:
                try:
                    fid, extended, data = sc.parse_send(words)
                except sc.ElementError as exc:
                    reason = str(exc)
                else:
                    if not extended:
                        frame = (fid, data)
                        continue
                    reason = "extended id"
        peer.malformed += 1
        log.warning("bus: node at %s sent %r (%s): dropped", peer.addr, part[:80] + b">",
                    reason)
    if frame is not None:
        fid, data = frame
        n = len(data)
        head = b"< send %03X %d" % (fid, n)
        if part[:12] == head and len(peer.heads) < _SEND_HEADS_MAX:
            peer.heads[head] = (fid, 13 + 3 * n, b" " * (n + 1), n)
    return frame


class SimBus:
    """A socketcand rawmode server for the lock-step run (module docstring).

    ``accept(n)`` takes ``n`` node connections and does the handshake (``< hi >``, ``< open
    BUS >`` → ``< ok >``, ``< rawmode >`` → ``< ok >``); ``exchange(inputs, t_us, tick)``
    writes one batch to every node and returns, per node connection, the frames it sent up to
    and including its SimStepDone(tick). Nodes send ``< send ID LEN B0 .. >``; an element that
    is anything else is counted (``malformed``) and dropped."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0, bus: str = "vcan0") -> None:
        self.bus = bus
        self._listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._listener.bind((host, port))
        self._listener.listen(8)
        self.host = host
        self.peers: list[_Peer] = []
        self._ordered = False  # the nodes accepted by accept() put in the order of their numbers
        self._streams = False  # every peer's socket set up for the exchanges (_Peer.stream)
        self._timeout_s = 0.0  # the timeout the peers' sockets have
        #: fault injection (:class:`hil.sim.faults.FaultInjector`): bus faults on the frames
        self.faults: Any = None
        #: wall time spent (s): writing batches, in the idle hook, waiting for the answers
        self.timing = {"send": 0.0, "idle": 0.0, "wait": 0.0}

    @property
    def port(self) -> int:
        return int(self._listener.getsockname()[1])

    @property
    def malformed(self) -> int:
        return sum(p.malformed for p in self.peers)

    def accept(self, n: int = 2, timeout_s: float = 10.0) -> None:
        deadline = time.monotonic() + timeout_s
        self._ordered = False
        while len(self.peers) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"only {len(self.peers)} of {n} nodes connected to the bus")
            self._listener.settimeout(left)
            try:
                sock, addr = self._listener.accept()
            except TimeoutError:
                continue
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            peer = _Peer(sock, f"{addr[0]}:{addr[1]}")
            try:
                self._handshake(peer, deadline)
            except (OSError, TimeoutError, ConnectionError) as exc:
                log.warning("bus: node at %s: handshake failed (%s)", peer.addr, exc)
                sock.close()
                continue
            self.peers.append(peer)
            self._streams = False

    def _handshake(self, peer: _Peer, deadline: float) -> None:
        peer.sock.sendall(sc.HELLO)
        words = peer.element(deadline)
        if words != [b"open", self.bus.encode()]:
            peer.sock.sendall(sc.error_element(f"expected open {self.bus}"))
            raise ConnectionError(f"expected '< open {self.bus} >', got {b' '.join(words)!r}")
        peer.sock.sendall(sc.OK)
        words = peer.element(deadline)
        if words != [b"rawmode"]:
            peer.sock.sendall(sc.error_element("expected rawmode"))
            raise ConnectionError(f"expected '< rawmode >', got {b' '.join(words)!r}")
        peer.sock.sendall(sc.OK)

    def accept_pending(self, timeout_s: float = 2.0) -> None:
        """Take a node that (re)connected since the last tick (a restarted firmware process)."""
        self._listener.setblocking(False)
        try:
            sock, addr = self._listener.accept()
        except (BlockingIOError, InterruptedError):
            return
        finally:
            self._listener.setblocking(True)
        sock.setblocking(True)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        peer = _Peer(sock, f"{addr[0]}:{addr[1]}")
        try:
            self._handshake(peer, time.monotonic() + timeout_s)
        except (OSError, TimeoutError, ConnectionError) as exc:
            log.warning("bus: node at %s: handshake failed (%s)", peer.addr, exc)
            sock.close()
            return
        log.info("bus: node at %s connected", peer.addr)
        self.peers.append(peer)
        self._streams = False

    def drop(self, node: int) -> None:
        """Forget a node's connection (its process was stopped)."""
        for peer in [p for p in self.peers if p.node == node]:
            peer.sock.close()
            self.peers.remove(peer)

    def exchange(self, inputs: list[tuple[int, bytes]], t_us: int, tick: int,
                 timeout_s: float = 5.0,
                 idle: Callable[[], None] | None = None) -> list[list[tuple[int, bytes]]]:
        t0 = time.perf_counter()
        if not self._streams or timeout_s != self._timeout_s:
            for peer in self.peers:
                peer.stream(timeout_s)
            self._streams = True
            self._timeout_s = timeout_s
        stamp = sc.stamp(t_us)
        batch = b"".join(sc.frame_elements(inputs, stamp))
        t_s = t_us / 1e6
        faults = self.faults
        sim_batch = b""
        if faults is not None:
            sim_batch = b"".join(sc.frame_elements([f for f in inputs if 0x700 <= f[0] < 0x7F0],
                                                   stamp))
        for peer in self.peers:
            if faults is not None and peer.node and faults.cut_off(t_s, peer.node):
                peer.send(sim_batch)  # cut off: its local I/O only
                peer.relay = []
            elif peer.relay:
                peer.relay.append(batch)
                peer.send(b"".join(peer.relay))
                peer.relay = []
            else:
                peer.send(batch)
        t1 = time.perf_counter()
        if idle is not None:
            idle()  # work that needs no answer, while the nodes compute
        t2 = time.perf_counter()
        got = []
        deadline = t2 + timeout_s
        for peer in self.peers:
            try:
                got.append((peer, self._collect(peer, tick & 0xFFFFFFFF, deadline, timeout_s)))
            except TimeoutError:
                raise TimeoutError(f"tick {tick}: no step done from the node at "
                                   f"{peer.addr}") from None
        if not self._ordered and all(p.node for p in self.peers):
            # the nodes connect in whichever order they start up: from their first answers
            # on, they are taken in the order of their numbers (a restarted node comes last),
            # so that the fault injector draws for them in the same order in every run
            got.sort(key=lambda pf: pf[0].node)
            self.peers = [p for p, _ in got]
            self._ordered = True
        out = []
        peers = self.peers
        for peer, frames in got:
            if faults is not None and peer.node:
                frames = faults.from_node(t_s, peer.node, frames)
            if frames:
                lines = sc.frame_elements(frames, stamp)
                for other in peers:
                    if other is not peer:
                        other.relay.extend(lines)
            out.append(frames)
        timing = self.timing
        timing["send"] += t1 - t0
        timing["idle"] += t2 - t1
        timing["wait"] += time.perf_counter() - t2
        return out

    def _collect(self, peer: _Peer, tick: int, deadline: float,
                 timeout_s: float) -> list[tuple[int, bytes]]:
        """The frames ``peer`` sent up to its step done for ``tick``. Its first read waits up
        to the kernel's timeout (``timeout_s``); further reads, while the answer is not
        complete, up to ``deadline`` (``time.perf_counter``)."""
        frames: list[tuple[int, bytes]] = []
        done = False
        parse = self._parse
        first = True
        while True:
            buf = peer.buf
            if b">" in buf:
                done = parse(peer, buf, tick, frames) or done
            if done:
                if peer.io_timeout != timeout_s:
                    peer.stream(timeout_s)  # the whole timeout again for the next tick
                return frames
            if not first:
                left = deadline - time.perf_counter()
                if left <= 0:
                    raise TimeoutError(f"node at {peer.addr}: no answer")
                peer.stream(left)
            peer.take()
            first = False

    @staticmethod
    def _parse(peer: _Peer, buf: bytes, tick: int, frames: list[tuple[int, bytes]]) -> bool:
        """Every complete element of ``buf`` (a frame appended to ``frames``, anything
        malformed counted and dropped; the rest kept in ``peer.buf``); whether a step done
        frame for ``tick`` was among them.

        An element in the form the nodes write (``< send %03X %u`` then `` %02X`` per byte)
        whose head (``< send ID LEN``) was seen before takes a short way: its length and
        spacing checked against the head's, its bytes read from the hex digits, the same
        frame as the general parse gives."""
        done = False
        parts = buf.split(b">")
        peer.buf = parts.pop()
        heads = peer.heads
        append = frames.append
        for part in parts:
            head = heads.get(part[:12])
            if head is not None and len(part) == head[1] and part[12::3] == head[2]:
                try:
                    data: bytes | None = unhexlify(part[13:-1].replace(b" ", b""))
                except ValueError:  # not hex digits: the general parse names it
                    data = None
                if data is not None and len(data) == head[3]:  # else a space among digits
                    fid = head[0]
                    append((fid, data))
                    if fid in STEP_DONE:
                        peer.node = STEP_DONE[fid]
                        if len(data) >= 4 and int.from_bytes(data[:4], "little") == tick:
                            done = True
                    continue
            frame = _parse_send(peer, part)
            if frame is None:
                continue
            fid, data = frame
            append(frame)
            if fid in STEP_DONE:
                peer.node = STEP_DONE[fid]
                if len(data) >= 4 and int.from_bytes(data[:4], "little") == tick:
                    done = True
        return done

    def close(self) -> None:
        for peer in self.peers:
            peer.sock.close()
        self.peers = []
        self._listener.close()


class PlantIO(Protocol):
    """What the runner needs of a plant."""

    def inputs(self) -> list[tuple[int, bytes]]:
        """The frames the plant puts on the bus before a tick."""

    def apply(self, name: str, signals: dict[str, int]) -> None:
        """Take one decoded node output (leg setpoints, clamp drive)."""

    def advance(self, dt_s: float) -> None:
        """Advance the physics by one period."""


class LockStep:
    """Drives a plant and the two nodes over a :class:`SimBus` in lock-step. ``on_frames`` gets
    the node frames of a tick (in trace order, but for plant inputs the E2E check rejected),
    with the tick's time, before the plant steps; ``idle`` runs each tick
    right after the batch went out, while the nodes compute."""

    def __init__(self, bus: SimBus, plant: PlantIO, period_ms: int = 20,
                 trace_path: Path | None = None,
                 on_frames: Callable[[list[tuple[int, bytes]], float], None] | None = None,
                 idle: Callable[[], None] | None = None) -> None:
        self.bus = bus
        self.idle = idle
        self.plant = plant
        self.period_us = period_ms * 1000
        self.db = database()
        self.codec = Codec.of(self.db)
        self.e2e = FastE2EReceiver(self.db)
        self.tick = 0
        self.rejected_inputs = 0
        self.on_frames = on_frames
        self._trace = trace_path.open("wb") if trace_path else None
        self._names = {m.frame_id: m.name for m in self.db.messages}
        self._sender = senders_by_id()
        #: frame id -> the node that sends it (1, 2), or 3, 4 for node 1's, 2's step done
        self._route = self._sender | {fid: n + 2 for fid, n in STEP_DONE.items()}
        self._trace_id = {fid: b"%03X#" % fid for fid in self._names}
        self.host_tx = E2ESender(self.db)
        self._host_queue: list[tuple[int, bytes]] = []
        #: the ticks not yet in the trace file: (time, frames in trace order); formatted and
        #: written TRACE_TICKS at a time in the idle hook, the rest at close()
        self._trace_due: list[tuple[int, list[tuple[int, bytes]]]] = []
        self._timing = {"inputs": 0.0, "frames": 0.0, "plant": 0.0}
        # a plant that checks and decodes its own inputs in C (hil.sim.plant_bus.PlantBus on the
        # compiled path): 1 accepted, 0 rejected, -1 not handled there
        take = getattr(plant, "take_raw", None)
        self._take: Callable[[int, bytes], int] | None = take if callable(take) else None

    @property
    def timing(self) -> dict[str, float]:
        """Wall time (s) spent per part of the steps so far: the bus's ``send``, ``idle`` and
        ``wait``, and ``inputs`` (plant frames), ``frames`` (node outputs), ``plant``."""
        return self.bus.timing | self._timing

    @property
    def time_s(self) -> float:
        return self.tick * self.period_us / 1e6

    def queue_host_frame(self, fid: int, data: bytes) -> None:
        """A host frame (a command) to send with the next tick's inputs."""
        self._host_queue.append((fid, data))

    def _write(self) -> None:
        """The ticks due to the trace, written (in one piece: formatting many ticks at once
        keeps the loop's code and data hot)."""
        due, self._trace_due = self._trace_due, []
        if self._trace is None or not due:
            return
        ids = self._trace_id
        chunks = []
        add = chunks.append
        for t_us, frames in due:
            if not frames:
                continue
            secs, usecs = divmod(t_us, 1_000_000)
            head = b"(%d.%06d) vcan0 " % (secs, usecs)
            add(head)  # then "ID#DATA" per frame, one line each
            add((b"\n" + head).join([(ids.get(fid) or b"%03X#" % fid) + hexlify(data).upper()
                                     for fid, data in frames]))
            add(b"\n")
        self._trace.write(b"".join(chunks))

    def step(self, timeout_s: float = 5.0) -> None:
        self.tick += 1
        tick = self.tick
        t_us = tick * self.period_us
        t0 = time.perf_counter()
        host = self._host_queue
        if host:
            self._host_queue = []
            if self.bus.faults is not None:
                host = self.bus.faults.from_node(t_us / 1e6, 0, host)
            inputs = host + self.plant.inputs()
        else:
            inputs = self.plant.inputs()
        tick32 = tick & 0xFFFFFFFF
        inputs.append((SIM_TICK, _TICK_FMT.pack(tick32, t_us & 0xFFFFFFFF)))
        t1 = time.perf_counter()
        got = self.bus.exchange(inputs, t_us, tick, timeout_s, self._idle)
        t2 = time.perf_counter()
        node1: list[tuple[int, bytes]] = []
        node2: list[tuple[int, bytes]] = []
        route = self._route
        for received in got:
            for frame in received:
                n = route.get(frame[0], 0)
                if n == 1:
                    node1.append(frame)
                elif n == 2:
                    node2.append(frame)
                elif n:  # a node's step done
                    data = frame[1]
                    if len(data) >= 4 and int.from_bytes(data[:4], "little") != tick32:
                        continue  # a late answer to an earlier tick (after a restart)
                    (node1 if n == 3 else node2).append(frame)
        frames = node1 + node2
        if self._trace is not None:
            self._trace_due.append((t_us, inputs + frames))  # written in the idle hook
        names = self._names
        t_s = t_us / 1e6
        take = self._take
        seen = []  # what on_frames gets
        for fid, data in frames:
            name = names.get(fid)
            if name is None:
                continue
            if 0x700 <= fid < 0x720:  # node outputs to the plant: E2E protected
                taken = take(fid, data) if take is not None else -1
                if taken == 0:
                    self.rejected_inputs += 1
                    continue
                if taken < 0:
                    if self.e2e.receive((fid, data)) not in _ACCEPTED:
                        self.rejected_inputs += 1
                        continue
                    self.plant.apply(name, self.codec.decode(fid, data))
            seen.append((fid, data))
        if self.on_frames is not None:
            self.on_frames(seen, t_s)
        t3 = time.perf_counter()
        self.plant.advance(self.period_us / 1e6)
        timing = self._timing
        timing["inputs"] += t1 - t0
        timing["frames"] += t3 - t2
        timing["plant"] += time.perf_counter() - t3

    def _idle(self) -> None:
        if len(self._trace_due) >= TRACE_TICKS:
            self._write()
        if self.idle is not None:
            self.idle()

    def flush(self) -> None:
        """Write what the trace is due (every tick stepped so far) to its file."""
        self._write()
        if self._trace is not None:
            self._trace.flush()

    def close(self) -> None:
        """Write the rest of the trace and close it (also after an error: the trace then holds
        every tick up to it)."""
        try:
            self._write()
        finally:
            if self._trace is not None:
                self._trace.close()
