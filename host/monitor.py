"""Live decoded view of the bus (``ringclimb monitor``).

One line per frame: time since the first frame, identifier, message name, its signals in
the DBC's physical units (mm, s) with value-table names, and the E2E verdict of safety frames.
When the last frame of a telemetry set (Centring, IkPose, IkLegs) arrives, a summary line of
the whole set follows.
"""

from __future__ import annotations

import fnmatch
import threading
import time
from dataclasses import dataclass
from typing import TextIO

import can
from cantools.database.can import Database, Message

from ringclimb.host.canlink import bus_peer_closed
from ringclimb.host.telemetry import CentringResult, IkLegs, IkPose, Telemetry, TelemetryDecoder
from ringclimb.protocol import E2EReceiver, Verdict, database, e2e_table, is_sim_id


class BusClosedError(ConnectionError):
    """The bus went away while monitoring."""


@dataclass(frozen=True)
class MonitorOptions:
    raw: bool = False  #: also print the payload bytes
    sets: bool = True  #: print assembled telemetry sets
    only: tuple[str, ...] = ()  #: message-name patterns (fnmatch); empty = all
    hide_sim: bool = False  #: hide the simulation I/O range
    count: int | None = None  #: stop after this many frames
    duration_s: float | None = None  #: stop after this long


def physical_text(msg: Message, data: bytes) -> str:
    """``Name=value unit`` for every signal of a frame, in the DBC's physical units (value-table
    names for enumerated signals), as cantools and other DBC tools show them."""
    signals = msg.decode(data, decode_choices=True, scaling=True)
    parts = []
    for name, value in signals.items():
        unit = msg.get_signal_by_name(name).unit
        parts.append(f"{name}={value}" + (f" {unit}" if unit and unit != "count" else ""))
    return " ".join(parts)


def format_set(obj: Telemetry) -> str | None:
    """One-line summary of an assembled telemetry set."""
    if isinstance(obj, CentringResult):
        rd = " ".join(f"{r / 1000:.3f}" for r in obj.readings_um)
        return (f"Centring_N{obj.node} interval {obj.interval}: dx {obj.dx_um / 1000:+.4f} mm "
                f"dy {obj.dy_um / 1000:+.4f} mm r {obj.radius_um / 1000:.4f} mm "
                f"readings [{rd}] mm valid {obj.valid_mask:03b} used {obj.used_mask:03b} "
                f"{obj.fit_status.name} {obj.method.name}")
    if isinstance(obj, IkPose):
        pos = " ".join(f"{p / 1000:+.3f}" for p in obj.pos_um)
        rot = " ".join(f"{r / (1 << 30):+.6f}" for r in obj.rot_q30)
        return (f"IkPose_N{obj.node} interval {obj.interval}: pos [{pos}] mm rot [{rot}] "
                f"step {obj.step_um / 1000:.3f} mm {obj.verdict.name} {obj.frame.name}")
    if isinstance(obj, IkLegs):
        legs = " ".join(f"{v / 256000:.4f}" for v in obj.legs_q8)
        return (f"IkLegs_N{obj.node} interval {obj.interval}: legs [{legs}] mm "
                f"{obj.verdict.name} limits {obj.limit_mask:06b}")
    return None


class Monitor:
    """Reads a python-can bus and writes decoded lines to ``out``."""

    def __init__(self, bus: can.BusABC, out: TextIO, options: MonitorOptions | None = None,
                 db: Database | None = None) -> None:
        self.bus = bus
        self.out = out
        self.options = options or MonitorOptions()
        self.db = db or database()
        self._decoder = TelemetryDecoder(self.db)
        self._e2e = E2EReceiver(self.db)
        self._protected = set(e2e_table(self.db))
        self._t0: float | None = None
        self.frames = 0

    def _wanted(self, name: str, frame_id: int) -> bool:
        if self.options.hide_sim and is_sim_id(frame_id):
            return False
        if not self.options.only:
            return True
        return any(fnmatch.fnmatchcase(name, pat) for pat in self.options.only)

    def format(self, msg: can.Message) -> list[str]:
        """Lines for one frame (empty when filtered out)."""
        if self._t0 is None:
            self._t0 = msg.timestamp
        t = msg.timestamp - self._t0
        data = bytes(msg.data)
        width = 8 if msg.is_extended_id else 3
        ident = f"{msg.arbitration_id:0{width}X}"
        if msg.is_error_frame:
            return [f"{t:12.6f} {ident} ERROR FRAME"]
        try:
            dbmsg = None if msg.is_extended_id else self.db.get_message_by_frame_id(
                msg.arbitration_id)
        except KeyError:
            dbmsg = None
        if dbmsg is None:
            if self.options.only:
                return []
            return [f"{t:12.6f} {ident:>8} {'?':<18} [{len(data)}] {data.hex(' ').upper()}"]
        if not self._wanted(dbmsg.name, msg.arbitration_id):
            return []
        lines: list[str] = []
        tail = ""
        if msg.arbitration_id in self._protected:
            verdict = self._e2e.receive((msg.arbitration_id, data))
            tail = f"  e2e {verdict.value}"
            if verdict not in (Verdict.OK, Verdict.INITIAL):
                lines.append(f"{t:12.6f} {ident:>8} {dbmsg.name:<18} [{len(data)}] "
                             f"{data.hex(' ').upper()}{tail}")
                return lines
        try:
            text = physical_text(dbmsg, data)
        except Exception as exc:  # undecodable payload: show it, never stop the monitor
            text = f"undecodable ({exc}) {data.hex(' ').upper()}"
        raw = f" [{data.hex(' ').upper()}]" if self.options.raw else ""
        lines.append(f"{t:12.6f} {ident:>8} {dbmsg.name:<18} {text}{raw}{tail}")
        if self.options.sets:
            try:
                objs = self._decoder.decode(msg.arbitration_id, data, msg.timestamp)
            except Exception:
                objs = []
            for obj in objs:
                summary = format_set(obj)
                if summary is not None:
                    lines.append(f"{t:12.6f} {'---':>8} {summary}")
        return lines

    def run(self, stop: threading.Event | None = None) -> int:
        """Print frames until ``stop`` is set, the count or duration is reached; frames seen."""
        opts = self.options
        deadline = None if opts.duration_s is None else time.monotonic() + opts.duration_s
        while stop is None or not stop.is_set():
            if deadline is not None and time.monotonic() >= deadline:
                break
            msg = self.bus.recv(0.2)
            if msg is None:
                if bus_peer_closed(self.bus):
                    raise BusClosedError("the bus connection was closed")
                continue
            self.frames += 1
            for line in self.format(msg):
                self.out.write(line + "\n")
            self.out.flush()
            if opts.count is not None and self.frames >= opts.count:
                break
        return self.frames
