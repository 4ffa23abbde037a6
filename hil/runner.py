"""The lock-step HIL run: the plant owns simulated time; the firmware nodes step with it.

Per control period (tick k, time t):
  1. the plant's outputs go on the bus: measured legs (node 1), clamp inputs and ultrasonic
     readings (both nodes);
  2. SimTick(k, t) follows; each node runs its control step on what it has received and answers
     with SimStepDone(k) after its own outputs (leg setpoints, clamp drive, requests,
     telemetry);
  3. the runner collects everything up to both SimStepDone frames, E2E-checks the plant's
     inputs, feeds telemetry to the oracles, and advances the plant by one period.

The hub relays in order, so everything a node sent before its SimStepDone has arrived by then.
The trace is written with simulated time stamps and, within a tick, in a canonical order
(plant frames, then node 1's, then node 2's, each in the order sent), so the same scenario and
seed give a byte-identical trace.
"""

from __future__ import annotations

import logging
import socket
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from protocol.db import database
from protocol.e2e import E2EReceiver, E2ESender, Verdict

log = logging.getLogger(__name__)

SIM_TICK = 0x7E0
STEP_DONE = {0x7E1: 1, 0x7E2: 2}


def senders_by_id() -> dict[int, int]:
    """Frame id -> sending node (1 or 2) from the DBC's transmitters; plant and host frames are
    absent."""
    out = {}
    for m in database().messages:
        for sender in m.senders:
            if sender in ("Node1", "Node2"):
                out[m.frame_id] = int(sender[-1])
    return out


class SocketcandClient:
    """A minimal, fast socketcand rawmode client (the runner sends and receives thousands of
    frames per simulated minute; python-can's per-frame overhead would dominate)."""

    def __init__(self, host: str, port: int, bus: str, timeout: float = 5.0) -> None:
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._buf = b""
        self._expect(b"< hi >")
        self.sock.sendall(f"< open {bus} >".encode())
        self._expect(b"< ok >")
        self.sock.sendall(b"< rawmode >")
        self._expect(b"< ok >")

    def _element(self) -> bytes:
        while True:
            start = self._buf.find(b"<")
            end = self._buf.find(b">", start + 1)
            if start >= 0 and end > start:
                elem = self._buf[start:end + 1]
                self._buf = self._buf[end + 1:]
                return elem
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("the hub closed the connection")
            self._buf += chunk

    def _expect(self, what: bytes) -> None:
        got = self._element()
        if got != what:
            raise ConnectionError(f"hub handshake: expected {what!r}, got {got!r}")

    def send_many(self, frames: Iterable[tuple[int, bytes]]) -> None:
        out = []
        for fid, data in frames:
            out.append(f"< send {fid:03X} {len(data)} {' '.join(f'{b:02X}' for b in data)} >"
                       .encode())
        self.sock.sendall(b"".join(out))

    def recv(self) -> tuple[int, bytes]:
        """The next frame (blocking, with the socket timeout)."""
        while True:
            elem = self._element()
            if not elem.startswith(b"< frame "):
                if elem.startswith(b"< error"):
                    log.warning("hub: %s", elem.decode(errors="replace"))
                continue
            parts = elem[8:-1].split()
            fid = int(parts[0], 16)
            data = bytes.fromhex(parts[2].decode()) if len(parts) > 2 else b""
            return fid, data

    def close(self) -> None:
        self.sock.close()


class PlantIO(Protocol):
    """What the runner needs of a plant."""

    def inputs(self) -> list[tuple[int, bytes]]:
        """The frames the plant puts on the bus before a tick."""

    def apply(self, name: str, signals: dict[str, int]) -> None:
        """Take one decoded node output (leg setpoints, clamp drive)."""

    def advance(self, dt_s: float) -> None:
        """Advance the physics by one period."""


@dataclass
class TickLog:
    """Per-tick record kept for the report."""

    t_s: float
    frames: list[tuple[int, bytes]] = field(default_factory=list)


class LockStep:
    """Drives a plant and the two nodes through the hub in lock-step."""

    def __init__(self, client: SocketcandClient, plant: PlantIO, period_ms: int = 20,
                 trace_path: Path | None = None,
                 on_frame: Callable[[int, bytes, float], None] | None = None) -> None:
        self.client = client
        self.plant = plant
        self.period_us = period_ms * 1000
        self.db = database()
        self.e2e = E2EReceiver(self.db)
        self.tick = 0
        self.rejected_inputs = 0
        self.on_frame = on_frame
        self._trace = trace_path.open("w") if trace_path else None
        self._names = {m.frame_id: m for m in self.db.messages}
        self._sender = senders_by_id()
        self.host_tx = E2ESender(self.db)
        self._host_queue: list[tuple[int, bytes]] = []

    @property
    def time_s(self) -> float:
        return self.tick * self.period_us / 1e6

    def queue_host_frame(self, fid: int, data: bytes) -> None:
        """A host frame (a command) to send with the next tick's inputs."""
        self._host_queue.append((fid, data))

    def _write(self, t_us: int, frames: list[tuple[int, bytes]]) -> None:
        if self._trace is None:
            return
        secs, usecs = divmod(t_us, 1_000_000)
        for fid, data in frames:
            self._trace.write(f"({secs}.{usecs:06d}) vcan0 {fid:03X}#{data.hex().upper()}\n")

    def step(self, timeout_s: float = 5.0) -> None:
        self.tick += 1
        t_us = self.tick * self.period_us
        inputs = self._host_queue + self.plant.inputs()
        self._host_queue = []
        tick_msg = self.db.get_message_by_name("SimTick")
        inputs.append((SIM_TICK, tick_msg.encode({"Tick": self.tick & 0xFFFFFFFF,
                                                  "Time_us": t_us & 0xFFFFFFFF})))
        self.client.send_many(inputs)
        per_node: dict[int, list[tuple[int, bytes]]] = {1: [], 2: []}
        done: set[int] = set()
        deadline = time.monotonic() + timeout_s
        while done != {1, 2}:
            if time.monotonic() > deadline:
                raise TimeoutError(f"tick {self.tick}: no step done from {({1, 2} - done)}")
            fid, data = self.client.recv()
            if fid in STEP_DONE:
                d = self.db.decode_message(fid, data, decode_choices=False)
                if d["Tick"] != self.tick & 0xFFFFFFFF:
                    continue  # a late answer to an earlier tick (after a restart)
                done.add(STEP_DONE[fid])
                per_node[STEP_DONE[fid]].append((fid, data))
                continue
            n = self._sender.get(fid, 0)
            if n in per_node:
                per_node[n].append((fid, data))
        frames = per_node[1] + per_node[2]
        self._write(t_us, inputs + frames)
        for fid, data in frames:
            msg = self._names.get(fid)
            if msg is None:
                continue
            if 0x700 <= fid < 0x720:  # node outputs to the plant: E2E protected
                if self.e2e.receive((fid, data)) not in (Verdict.OK, Verdict.INITIAL):
                    self.rejected_inputs += 1
                    continue
                self.plant.apply(msg.name, self.db.decode_message(fid, data,
                                                                  decode_choices=False))
            if self.on_frame is not None:
                self.on_frame(fid, data, t_us / 1e6)
        self.plant.advance(self.period_us / 1e6)

    def close(self) -> None:
        if self._trace is not None:
            self._trace.close()
