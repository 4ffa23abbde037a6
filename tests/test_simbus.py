"""The lock-step run's own bus (hil.sim.runner.SimBus) against two scripted socketcand nodes: the
handshake, the node-visible frame order per tick (the other node's tick k-1 frames, then the
tick k inputs, SimTick(k) last), malformed elements counted, a silent node named."""

from __future__ import annotations

import random
import socket
import struct
import threading

import pytest

from ringclimb.hil.sim import runner
from ringclimb.hil.sim.runner import SIM_TICK, TRACE_TICKS, LockStep, SimBus

STEP_DONE_ID = {1: 0x7E1, 2: 0x7E2}
HEARTBEAT_ID = {1: 0x081, 2: 0x082}


class FakeNode(threading.Thread):
    """Connects, does the handshake, and per SimTick records what it got since the last one,
    then answers a heartbeat carrying the tick and SimStepDone (``extra`` first, if any)."""

    def __init__(self, port: int, node: int, bus: str = "vcan0", answer: bool = True,
                 extra: bytes = b"") -> None:
        super().__init__(daemon=True)
        self.node = node
        self.bus = bus
        self.answer = answer
        self.extra = extra
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        self.got: list[list[tuple[int, bytes]]] = []
        self.error: str | None = None

    def run(self) -> None:
        buf = b""
        frames: list[tuple[int, bytes]] = []
        stage = 0
        try:
            while True:
                chunk = self.sock.recv(65536)
                if not chunk:
                    return
                buf += chunk
                while b">" in buf:
                    elem, buf = buf.split(b">", 1)
                    words = elem.strip().lstrip(b"<").split()
                    if stage == 0 and words == [b"hi"]:
                        self.sock.sendall(f"< open {self.bus} >".encode())
                        stage = 1
                    elif stage == 1 and words == [b"ok"]:
                        self.sock.sendall(b"< rawmode >")
                        stage = 2
                    elif stage == 2 and words == [b"ok"]:
                        stage = 3
                    elif words[:1] == [b"error"]:
                        self.error = elem.decode()
                        return
                    elif stage == 3 and words[0] == b"frame":
                        fid = int(words[1], 16)
                        data = bytes.fromhex(words[3].decode()) if len(words) > 3 else b""
                        frames.append((fid, data))
                        if fid == SIM_TICK:
                            self._tick(frames)
                            frames = []
        except OSError:
            return

    def _tick(self, frames: list[tuple[int, bytes]]) -> None:
        self.got.append(frames)
        tick = struct.unpack("<II", frames[-1][1])[0]
        if not self.answer:
            return
        hb = bytes([tick & 0xFF, 0, 0, 0, 0, 0, 0, 0])
        done = struct.pack("<IB", tick, 2)
        self.sock.sendall(self.extra + f"< send {HEARTBEAT_ID[self.node]:03X} 8 ".encode()
                          + b" ".join(f"{b:02X}".encode() for b in hb) + b" >")
        self.sock.sendall(f"< send {STEP_DONE_ID[self.node]:03X} 5 ".encode()
                          + b" ".join(f"{b:02X}".encode() for b in done) + b" >")


def _tick_frame(k: int) -> tuple[int, bytes]:
    return SIM_TICK, struct.pack("<II", k, 20_000 * k)


@pytest.fixture
def bus() -> SimBus:
    b = SimBus()
    yield b
    b.close()


def test_each_node_gets_the_other_nodes_frames_then_the_inputs_then_simtick(bus: SimBus) -> None:
    nodes = [FakeNode(bus.port, 1), FakeNode(bus.port, 2)]
    for n in nodes:
        n.start()
    bus.accept(2, timeout_s=10)
    for k in range(1, 6):
        inputs = [(0x720, bytes([k] * 8)), (0x731, bytes([k, 0])), _tick_frame(k)]
        got = bus.exchange(inputs, 20_000 * k, k)
        # one list per connection, each ending with that node's SimStepDone(k)
        assert sorted(frames[-1][0] for frames in got) == [0x7E1, 0x7E2]
        for frames in got:
            assert struct.unpack("<I", frames[-1][1][:4])[0] == k
    for n in nodes:
        other = 3 - n.node
        assert len(n.got) == 5
        for k, frames in enumerate(n.got, start=1):
            inputs = [(0x720, bytes([k] * 8)), (0x731, bytes([k, 0])), _tick_frame(k)]
            relayed = [] if k == 1 else [(HEARTBEAT_ID[other], bytes([k - 1] + [0] * 7)),
                                         (STEP_DONE_ID[other], struct.pack("<IB", k - 1, 2))]
            assert frames == relayed + inputs, (n.node, k)
    assert bus.malformed == 0


def test_a_malformed_element_is_counted_and_the_tick_completes(bus: SimBus) -> None:
    nodes = [FakeNode(bus.port, 1, extra=b"< send 7G1 2 00 >< sned 123 >"), FakeNode(bus.port, 2)]
    for n in nodes:
        n.start()
    bus.accept(2, timeout_s=10)
    got = bus.exchange([_tick_frame(1)], 20_000, 1)
    assert bus.malformed == 2
    assert sorted(len(frames) for frames in got) == [2, 2]  # heartbeat + step done each


def test_a_node_that_does_not_answer_is_named(bus: SimBus) -> None:
    nodes = [FakeNode(bus.port, 1), FakeNode(bus.port, 2, answer=False)]
    for n in nodes:
        n.start()
    bus.accept(2, timeout_s=10)
    with pytest.raises(TimeoutError, match="tick 1: no step done from the node at 127.0.0.1:"):
        bus.exchange([_tick_frame(1)], 20_000, 1, timeout_s=0.5)


def test_a_client_for_another_bus_is_refused(bus: SimBus) -> None:
    wrong = FakeNode(bus.port, 1, bus="can7")
    wrong.start()
    with pytest.raises(TimeoutError, match="only 0 of 1 nodes"):
        bus.accept(1, timeout_s=1.0)
    wrong.join(5)
    assert wrong.error is not None and "expected open vcan0" in wrong.error


class _FailingPlant:
    """A plant that fails in its step ``fail_at``."""

    def __init__(self, fail_at: int) -> None:
        self.fail_at = fail_at
        self.steps = 0

    def inputs(self) -> list[tuple[int, bytes]]:
        return [(0x720, bytes([self.steps & 0xFF] * 8))]

    def apply(self, name: str, signals: dict[str, int]) -> None:
        pass

    def advance(self, dt_s: float) -> None:
        self.steps += 1
        if self.steps == self.fail_at:
            raise RuntimeError("plant failed")


@pytest.mark.slow
def test_a_run_that_fails_leaves_the_trace_up_to_the_failing_tick(bus: SimBus,
                                                                   tmp_path) -> None:
    nodes = [FakeNode(bus.port, 1), FakeNode(bus.port, 2)]
    for n in nodes:
        n.start()
    bus.accept(2, timeout_s=10)
    trace = tmp_path / "trace.log"
    fail_at = TRACE_TICKS * 2 + 5  # not a multiple of the ticks written at once
    ls = LockStep(bus, _FailingPlant(fail_at), trace_path=trace)
    with pytest.raises(RuntimeError, match="plant failed"):
        try:
            for _ in range(fail_at + 10):
                ls.step()
        finally:
            ls.close()
    ticks = [ln for ln in trace.read_text().splitlines() if f" {SIM_TICK:03X}#" in ln]
    # every tick up to the failing one, in order, each with its simulated time
    assert len(ticks) == fail_at
    for k, ln in enumerate(ticks, start=1):
        secs, usecs = divmod(k * 20_000, 1_000_000)
        assert ln.startswith(f"({secs}.{usecs:06d}) vcan0 7E0#"), ln
        assert struct.unpack("<II", bytes.fromhex(ln.split("#")[1]))[0] == k


def test_the_short_way_for_the_nodes_form_parses_as_the_general_parse() -> None:
    """Elements in the nodes' form, and the same with a character changed, dropped or doubled
    or a byte's digits blanked: every one parses to the frame (or the malformed count) the
    general parse gives."""
    rng = random.Random(5)
    alphabet = b"0123456789ABCDEFabcdefGx <>\t"
    for _ in range(3000):
        fid, n = rng.randrange(0x800), rng.randrange(9)
        elem = bytearray(f"< send {fid:03X} {n}".encode()
                         + b"".join(b" %02X" % rng.randrange(256) for _ in range(n)) + b" >")
        if n and rng.random() < 0.2:  # a byte's two digits as spaces: length and spacing hold
            k = 13 + 3 * rng.randrange(n)
            elem[k:k + 2] = b"  "
        for _ in range(rng.choice((0, 0, 1, 2))):
            k = rng.randrange(len(elem) - 1)
            op = rng.randrange(3)
            if op == 0:
                elem[k] = rng.choice(alphabet)
            elif op == 1:
                del elem[k]
            else:
                elem.insert(k, elem[k])
        buf = bytes(elem) * 2  # the second time, the head is known
        fast, general = _Node(), _Node()
        frames: list[tuple[int, bytes]] = []
        SimBus._parse(fast, buf, 0, frames)
        expected = []
        for part in buf.split(b">")[:-1]:
            frame = runner._parse_send(general, part)
            if frame is not None:
                expected.append(frame)
        assert frames == expected, buf
        assert fast.malformed == general.malformed, buf


class _Node:
    """What the parse needs of a peer."""

    def __init__(self) -> None:
        self.buf = b""
        self.malformed = 0
        self.node = 0
        self.addr = "test"
        self.heads: dict[bytes, tuple[int, int, bytes, int]] = {}
