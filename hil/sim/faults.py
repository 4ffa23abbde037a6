"""Fault injection for HIL runs: the scenario's ``[[faults]]`` and what each does to the loop.

A fault is active from ``at_s`` for ``duration_s`` of simulated time (0 = until the end of the
run).  The injector is a set of pure hooks the loop calls at fixed points, so the same scenario
and seed inject the same faults at the same ticks:

* ``sensor(t, ring, us_um, echo)`` — the plant's ultrasonic readings before they are encoded:
  ``sensor_no_echo`` (a short loss of echo), ``sensor_dead`` (no echo for many intervals),
  ``sensor_stuck`` (the reading freezes at its value when the fault begins), ``sensor_spike``
  (with probability ``rate`` per firing a reading jumps by ``magnitude_mm``);
* ``from_node(t, node, frames)`` / ``cut_off(t, node)`` — frames on the bus:
  ``frame_loss`` (each frame dropped with probability ``rate``), ``frame_corrupt`` (a bit of an
  end-to-end protected frame flipped with probability ``rate``: its CRC must catch it),
  ``frame_delay`` (a node's frames reach the bus ``delay_ms`` late, in order), ``bus_restart``
  (every frame lost while the bus is down), ``node_cut_off`` (the node neither sends nor
  receives);
* ``leg_setpoints(t, setpoints, positions)`` — ``leg_stall``: the leg stops where it is;
* ``clamp_reaches(t, ring)`` — ``clamp_no_reach``: the ring's pads do not reach the surface;
* ``node_events(t)`` — ``node_restart`` (the firmware process is killed, and started again
  after ``duration_s``) and ``node_power_loss`` (the node is off for ``duration_s``: its clamp
  springs shut wherever the ring is, its leg drives stop);
* ``host_silent(t)`` — the host sends nothing from ``at_s`` on.

The sim range of identifiers (0x700-0x7EF: the plant's I/O, SimTick and SimStepDone) stands for
each node's local wiring and the simulator's clock, not for the bus under test: bus faults never
touch it.
"""

from __future__ import annotations

import dataclasses
import math
import random
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ringclimb.hil.plant.params import param
from ringclimb.hil.plant.structures import Structure

FAULT_KINDS: dict[str, str] = {
    "sensor_no_echo": "one sensor returns no echo (a short window)",
    "sensor_dead": "one sensor returns no echo for many intervals",
    "sensor_stuck": "one sensor repeats the reading it had when the fault began",
    "sensor_spike": "one sensor's readings jump by magnitude_mm with probability rate",
    "frame_loss": "every frame on the bus is lost with probability rate",
    "frame_corrupt": "a bit of each end-to-end protected frame flips with probability rate",
    "frame_delay": "a node's frames reach the bus delay_ms late",
    "bus_restart": "the bus (hub) restarts: every frame is lost while it is down",
    "node_cut_off": "a node neither sends nor receives",
    "node_restart": "a firmware process is killed and started again after duration_s",
    "node_power_loss": "a node is off for duration_s: its clamp springs shut, its legs stop",
    "host_silent": "the host sends nothing more",
    "leg_stall": "a leg actuator stops where it is, short of its setpoint",
    "clamp_no_reach": "a ring's clamp pads do not reach the surface",
    "bump": "a bump on one side of the structure, magnitude_mm high, at_height_mm above the start",
}

SIM_RANGE = range(0x700, 0x7F0)


@dataclass(frozen=True)
class Fault:
    """One fault of a scenario (``[[faults]]``)."""

    kind: str = param(dataclasses.MISSING, choices=tuple(FAULT_KINDS), doc="what fails")
    at_s: float = param(0.0, lo=0.0, hi=1e6, unit="s", doc="when it begins (simulated time)")
    duration_s: float = param(0.0, lo=0.0, hi=1e6, unit="s",
                              doc="how long it lasts; 0 = to the end of the run")
    ring: str = param("B", choices=("A", "B"), doc="the ring (sensor, clamp faults)")
    sensor: int = param(1, lo=1, hi=3, doc="the sensor (1-3)")
    leg: int = param(1, lo=1, hi=6, doc="the leg (1-6)")
    node: int = param(2, lo=1, hi=2, doc="the node (bus, node faults)")
    rate: float = param(0.1, lo=0.0, hi=1.0, doc="probability per frame or firing")
    magnitude_mm: float = param(50.0, lo=-1000.0, hi=1000.0, unit="mm",
                                doc="size of a spike")
    delay_ms: float = param(100.0, lo=0.0, hi=5000.0, unit="ms", doc="frame delay")
    at_height_mm: float = param(100.0, lo=0.0, hi=100_000.0, unit="mm",
                                doc="bump: its centre, along the structure above ring A's start")
    length_mm: float = param(60.0, lo=5.0, hi=2000.0, unit="mm", doc="bump: its length")
    azimuth_deg: float = param(90.0, lo=-360.0, hi=360.0, unit="deg",
                               doc="bump: the side it is on, around the centre line")

    def active(self, t: float) -> bool:
        return t >= self.at_s and (self.duration_s == 0.0 or t < self.at_s + self.duration_s)


@dataclass
class Injected:
    """What the injector actually did (for the report)."""

    t_s: float
    kind: str
    detail: str


@dataclass
class FaultInjector:
    faults: tuple[Fault, ...]
    seed: int = 0
    log: list[Injected] = field(default_factory=list)
    protected_ids: frozenset[int] = frozenset()

    def __post_init__(self) -> None:
        self._rng = random.Random(self.seed ^ 0x5EED_FA17)
        self._stuck: dict[int, tuple[int, bool]] = {}
        self._started: set[int] = set()
        self._node_down: dict[int, bool] = {}
        self._delayed: dict[int, list[tuple[float, int, bytes]]] = {}
        for f in self.faults:  # a bump is part of the structure from the start
            if f.kind == "bump":
                self.log.append(Injected(0.0, f.kind, self._describe(f)))

    # ------------------------------------------------------------------ bookkeeping
    def _active(self, t: float, *kinds: str) -> list[tuple[int, Fault]]:
        out = []
        for i, f in enumerate(self.faults):
            if f.kind in kinds and f.active(t):
                if i not in self._started:
                    self._started.add(i)
                    self.log.append(Injected(t, f.kind, self._describe(f)))
                out.append((i, f))
        return out

    @staticmethod
    def _describe(f: Fault) -> str:
        if f.kind.startswith("sensor_"):
            return f"ring {f.ring} sensor {f.sensor}"
        if f.kind in ("frame_loss", "frame_corrupt"):
            return f"rate {f.rate:g}"
        if f.kind == "frame_delay":
            return f"node {f.node}, {f.delay_ms:g} ms"
        if f.kind in ("node_cut_off", "node_restart", "node_power_loss"):
            return f"node {f.node}"
        if f.kind == "leg_stall":
            return f"leg {f.leg}"
        if f.kind == "clamp_no_reach":
            return f"ring {f.ring}"
        if f.kind == "bump":
            return (f"{f.magnitude_mm:g} mm high, {f.length_mm:g} mm long, "
                    f"{f.at_height_mm:g} mm up, at {f.azimuth_deg:g} deg")
        return ""

    @property
    def injected(self) -> int:
        return len(self.log)

    # ------------------------------------------------------------------ hooks
    def sensor(self, t: float, ring: int, us_um: list[int], echo: list[bool]
               ) -> tuple[list[int], list[bool]]:
        """Readings of ring 0 (A) or 1 (B) as the node will see them."""
        us, ec = list(us_um), list(echo)
        name = "AB"[ring]
        for i, f in self._active(t, "sensor_no_echo", "sensor_dead", "sensor_stuck",
                                 "sensor_spike"):
            if f.ring != name:
                continue
            k = f.sensor - 1
            if f.kind in ("sensor_no_echo", "sensor_dead"):
                us[k], ec[k] = 0, False
            elif f.kind == "sensor_stuck":
                held = self._stuck.setdefault(i, (us[k], ec[k]))
                us[k], ec[k] = held
            elif ec[k] and self._rng.random() < f.rate:
                us[k] = max(0, us[k] + int(round(f.magnitude_mm * 1000)))
        return us, ec

    def _bus(self, t: float, node: int, frames: list[tuple[int, bytes]]
             ) -> list[tuple[int, bytes]]:
        held = self._delayed.get(node)
        due: list[tuple[int, bytes]] = []
        if held:
            due = [(fid, data) for ready, fid, data in held if ready <= t + 1e-9]
            self._delayed[node] = [h for h in held if h[0] > t + 1e-9]
        active = self._active(t, "frame_loss", "frame_corrupt", "node_cut_off", "frame_delay",
                              "bus_restart")
        if not active:
            return due + frames if due else frames
        out = []
        for fid, data in frames:
            if fid in SIM_RANGE:
                out.append((fid, data))
                continue
            keep = True
            for _, f in active:
                cut = (f.kind == "node_cut_off" and f.node == node) or f.kind == "bus_restart"
                if f.kind == "frame_delay" and f.node == node and keep:
                    self._delayed.setdefault(node, []).append((t + f.delay_ms / 1000.0, fid,
                                                               data))
                    keep = False
                elif cut or (f.kind == "frame_loss" and self._rng.random() < f.rate):
                    keep = False
                elif (f.kind == "frame_corrupt" and fid in self.protected_ids and data
                      and self._rng.random() < f.rate):
                    bit = self._rng.randrange(8 * len(data))
                    b = bytearray(data)
                    b[bit // 8] ^= 1 << (bit % 8)
                    data = bytes(b)
            if keep:
                out.append((fid, data))
        return due + out

    def from_node(self, t: float, node: int, frames: list[tuple[int, bytes]]
                  ) -> list[tuple[int, bytes]]:
        """The frames a node (0 = the host) puts on the bus that reach it: lost, corrupted or
        cut off at the source, as on a real bus everyone sees the same frame or none."""
        return self._bus(t, node, frames)

    def cut_off(self, t: float, node: int) -> bool:
        """The node receives nothing but its local I/O."""
        return any(f.node == node for _, f in self._active(t, "node_cut_off"))

    def leg_setpoints(self, t: float, setpoints: list[float], positions: list[float]
                      ) -> list[float]:
        sp = list(setpoints)
        for _, f in self._active(t, "leg_stall"):
            sp[f.leg - 1] = positions[f.leg - 1]
        return sp

    def stalled_legs(self, t: float) -> set[int]:
        return {f.leg - 1 for _, f in self._active(t, "leg_stall")}

    def clamp_reaches(self, t: float, ring: int) -> bool:
        return not any(f.ring == "AB"[ring] for _, f in self._active(t, "clamp_no_reach"))

    def node_events(self, t: float) -> list[tuple[str, int, bool]]:
        """("stop" | "start", node, power_loss) transitions at time t."""
        events = []
        for _, f in enumerate(self.faults):
            if f.kind not in ("node_restart", "node_power_loss"):
                continue
            down = f.active(t)
            was = self._node_down.get(id(f), False)
            if down and not was:
                self._active(t, f.kind)
                events.append(("stop", f.node, f.kind == "node_power_loss"))
            elif was and not down:
                events.append(("start", f.node, f.kind == "node_power_loss"))
            self._node_down[id(f)] = down
        return events

    def node_powered(self, t: float, node: int) -> bool:
        return not any(f.node == node for _, f in self._active(t, "node_power_loss"))

    def any_active(self, t: float) -> bool:
        return any(f.active(t) for f in self.faults)

    def will_clear(self, t: float) -> bool:
        """Every fault active at t ends at some time (none lasts to the end of the run)."""
        return all(f.duration_s > 0.0 for f in self.faults if f.active(t))

    def host_silent(self, t: float) -> bool:
        return bool(self._active(t, "host_silent"))


@dataclass(frozen=True)
class BumpedStructure(Structure):
    """A structure with bumps (``bump`` faults): each a raised cosine along the centre line
    (``length_mm`` long, centred ``at_height_mm`` above ``s_start_m``) times cos⁴ of the angle
    from its side, ``magnitude_mm`` towards the centre line.  It is part of the surface, so the
    sensors, the pads and the ring clearance all meet it (the Python plant: the compiled geometry
    knows no bumps)."""

    kind: ClassVar[str] = "bumped"
    base: Structure | None = None
    bumps: tuple[Fault, ...] = ()
    s_start_m: float = 0.0

    @property
    def length(self) -> float:
        assert self.base is not None
        return self.base.length

    def _eval(self, s: Any) -> Any:
        assert self.base is not None
        return self.base._eval(s)

    def roughness(self, s: ArrayLike, phi: ArrayLike) -> Any:
        assert self.base is not None
        out = np.asarray(self.base.roughness(s, phi), dtype=np.float64)
        s_arr = np.asarray(s, dtype=np.float64)
        phi_arr = np.asarray(phi, dtype=np.float64)
        for b in self.bumps:
            half = b.length_mm * 5e-4
            x = (s_arr - (self.s_start_m + b.at_height_mm * 1e-3)) / half
            along = np.where(np.abs(x) < 1.0, 0.5 * (1.0 + np.cos(np.pi * x)), 0.0)
            side = np.maximum(np.cos(phi_arr - math.radians(b.azimuth_deg)), 0.0) ** 4
            out = out - b.magnitude_mm * 1e-3 * along * side
        return out

    @property
    def roughness_amplitude(self) -> float:
        assert self.base is not None
        return self.base.roughness_amplitude + sum(abs(b.magnitude_mm) * 1e-3
                                                   for b in self.bumps)

    def describe(self) -> str:
        assert self.base is not None
        return f"{self.base.describe()} with {len(self.bumps)} bump(s)"

    def __getattr__(self, name: str) -> Any:  # the base kind's own parameters
        if name in ("base", "bumps", "s_start_m") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.base, name)

