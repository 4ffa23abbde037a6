"""Fault injection for HIL runs: the scenario's ``[[faults]]`` and what each does to the loop.

Every kind of fault is one registered definition, a :class:`FaultKind` in :data:`FAULT_KINDS`:
its name and description, the :class:`Fault` keys it reads, the hooks where it acts on the
loop, how the soak draws it (:class:`SoakDraw`), what a climb with it must show
(:class:`Expectation`, which ``tests/test_faults.py`` checks) and its rows of the table in
``docs/faults.md`` (:class:`DocRow`; ``make faults-doc`` writes the table).  The scenario loader
(the keys of each ``[[faults]]`` table), the injector, the soak and the docs all read the
registry, so a new kind is one class here.

A fault is active from ``at_s`` for ``duration_s`` of simulated time (0 = until the end of the
run).  The injector (:class:`FaultInjector`) is a set of pure hooks the loop calls at fixed
points; each calls the kinds' hook of the same name for the faults active then, in the
scenario's order, so the same scenario and seed inject the same faults at the same ticks:

* ``sensor`` — the plant's ultrasonic readings before they are encoded;
* ``frame`` — each frame a node (or the host) puts on the bus, which reaches everyone or no one;
  ``cuts_off`` — a node that receives nothing but its local I/O;
* ``stalls_leg`` — the leg setpoints the plant follows;
* ``blocks_clamp`` — whether a ring's clamp pads reach the surface;
* ``outage`` — the firmware processes (killed, and started again when the fault ends);
* ``silences_host`` — the host's commands;
* ``surface`` — the structure itself, from the start of the run (:class:`BumpedStructure`).

A fault is logged for the report (:class:`Injected`) when a hook first finds it active.  The sim
range of identifiers (0x700-0x7EF: the plant's I/O, SimTick and SimStepDone) stands for each
node's local wiring and the simulator's clock, not for the bus under test: bus faults never
touch it.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import operator
import random
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike

from ringclimb.hil.plant.params import param
from ringclimb.hil.plant.structures import Structure
from ringclimb.protocol.enums import FaultCode

SIM_RANGE = range(0x700, 0x7F0)

#: the hooks a kind may act at (the methods of :class:`FaultKind` of these names)
HOOKS = ("sensor", "frame", "cuts_off", "stalls_leg", "blocks_clamp", "outage", "silences_host",
         "surface")


# ------------------------------------------------------------------------------------------------
# What a kind declares besides its hooks
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SoakDraw:
    """How the soak (``ringclimb soak``, :func:`hil.sim.soak.random_fault`) draws a fault of the
    kind: its duration and its size; the other keys are drawn alike for every kind."""

    #: uniform range of the duration (s); None: the fault lasts to the end of the run
    duration_s: tuple[float, float] | None
    #: uniform range of ``magnitude_mm``, and whether it takes a random sign
    magnitude_mm: tuple[float, float] = (10.0, 80.0)
    signed: bool = True

    def duration(self, rng: random.Random) -> float:
        return 0.0 if self.duration_s is None else rng.uniform(*self.duration_s)

    def magnitude(self, rng: random.Random) -> float:
        if self.signed:
            return rng.choice((-1, 1)) * rng.uniform(*self.magnitude_mm)
        return rng.uniform(*self.magnitude_mm)


_OPS: dict[str, Callable[[Any, Any], bool]] = {"<": operator.lt, ">": operator.gt}


@dataclass(frozen=True)
class Bound:
    """A bound on a figure of the run's report (a key of ``report.json``)."""

    key: str
    op: Literal["<", ">"]
    value: float
    why: str = ""

    def holds(self, report: Mapping[str, Any]) -> bool:
        return _OPS[self.op](report[self.key], self.value)

    def __str__(self) -> str:
        return f"{self.key} {self.op} {self.value:g}"


@dataclass(frozen=True)
class Expectation:
    """What a climb with one fault of the kind must show: ``tests/test_faults.py`` climbs a
    straight tube 250 mm with the fault ``case``, the host's recovery policy on.  Every such
    climb also has no fall, no collision and no invariant violation."""

    #: the fault's keys in that climb (besides ``kind``)
    case: Mapping[str, Any]
    #: the fault the firmware must report (FaultReport), within ``within_s`` of the fault's start
    code: FaultCode | None = None
    within_s: float = 0.0
    #: some fault (whichever its state waits for first) reported within this of the start
    reported_within_s: float | None = None
    #: the robot reaches the target and ends idle; False: no safe automatic recovery exists,
    #: it stays in FAULT with both rings clamped
    recovers: bool = True
    #: further bounds on the report's figures
    bounds: tuple[Bound, ...] = ()


@dataclass(frozen=True)
class DocRow:
    """A row of the table in ``docs/faults.md``: how the firmware and the host meet the fault."""

    detection: str
    reaction: str
    recovery: str
    #: which case of the kind the row is about, when it has several (e.g. ``node 1``)
    case: str = ""
    #: the test; default: the kind's climb in ``tests/test_faults.py``
    test: str = ""


# ------------------------------------------------------------------------------------------------
# The kinds
# ------------------------------------------------------------------------------------------------


class FaultKind:
    """One kind of fault.  A subclass sets the class attributes below, overrides the hooks where
    the kind acts (:data:`HOOKS`; the defaults do nothing) and is registered with
    :func:`register`.  The hooks get the fault (its keys) and, where the kind keeps state or
    draws random numbers, the injector (:attr:`FaultInjector.rng`, :attr:`FaultInjector.memo`)."""

    name: ClassVar[str]
    description: ClassVar[str]
    #: the :class:`Fault` keys the kind reads, besides ``kind``, ``at_s`` and ``duration_s``
    keys: ClassVar[tuple[str, ...]] = ()
    #: ``at_s`` and ``duration_s`` apply; False: the fault is part of the whole run
    timed: ClassVar[bool] = True
    #: the report's detail of the fault, ``str.format``-ted with its keys
    detail: ClassVar[str] = ""
    soak: ClassVar[SoakDraw]
    expect: ClassVar[Expectation]
    doc: ClassVar[tuple[DocRow, ...]]

    @property
    def hooks(self) -> frozenset[str]:
        """The hooks the kind acts at (those it overrides)."""
        return frozenset(h for h in HOOKS if getattr(type(self), h) is not getattr(FaultKind, h))

    @property
    def allowed_keys(self) -> tuple[str, ...]:
        """The keys of a ``[[faults]]`` table of this kind."""
        return ("kind", *(("at_s", "duration_s") if self.timed else ()), *self.keys)

    def describe(self, f: Fault) -> str:
        return self.detail.format_map(vars(f))

    # ---- hooks ---------------------------------------------------------------------------------
    def sensor(self, f: Fault, inj: FaultInjector, i: int, ring: int, us: list[int],
               echo: list[bool]) -> None:
        """Change ring ``ring``'s (0 = A) readings in place (µm; echo flags)."""

    def frame(self, f: Fault, inj: FaultInjector, t: float, node: int, fid: int, data: bytes,
              keep: bool) -> tuple[bool, bytes]:
        """A frame node ``node`` (0 = the host) puts on the bus: whether it goes on (``keep``:
        so far), and its bytes."""
        return keep, data

    def cuts_off(self, f: Fault, node: int) -> bool:
        """Node ``node`` receives nothing but its local I/O."""
        return False

    def stalls_leg(self, f: Fault) -> int | None:
        """The leg (0-5) that stops where it is."""
        return None

    def blocks_clamp(self, f: Fault, ring: int) -> bool:
        """Ring ``ring``'s (0 = A) pads do not reach the surface."""
        return False

    def outage(self, f: Fault) -> int | None:
        """The node whose firmware process is down while the fault is active."""
        return None

    def silences_host(self, f: Fault) -> bool:
        """The host sends nothing."""
        return False

    def surface(self, f: Fault, s: np.ndarray, phi: np.ndarray, s_start_m: float) -> Any:
        """How far (m) the surface comes towards the centre line at arc length ``s`` and angle
        ``phi`` (ring A started at ``s_start_m``)."""
        return 0.0

    def surface_amplitude_m(self, f: Fault) -> float:
        """The most :meth:`surface` moves the surface (m)."""
        return 0.0


#: every fault kind, by name.  The order is the soak's: it draws every kind's duration in this
#: order (:func:`hil.sim.soak.random_fault`), so a new kind goes at the end.
FAULT_KINDS: dict[str, FaultKind] = {}


def register(cls: type[FaultKind]) -> type[FaultKind]:
    """Add a kind to :data:`FAULT_KINDS` (a class decorator); an incomplete kind is refused."""
    kind = cls()
    missing = [a for a in ("name", "description", "soak", "expect", "doc")
               if not hasattr(cls, a)]
    if missing:
        raise TypeError(f"fault kind {cls.__name__}: no {', '.join(missing)}")
    if kind.name in FAULT_KINDS:
        raise TypeError(f"fault kind {kind.name!r} registered twice")
    if not kind.hooks:
        raise TypeError(f"fault kind {kind.name!r} acts at no hook ({', '.join(HOOKS)})")
    if not kind.doc:
        raise TypeError(f"fault kind {kind.name!r}: no row for docs/faults.md")
    FAULT_KINDS[kind.name] = kind
    return cls


def _flip_bit(rng: random.Random, data: bytes) -> bytes:
    bit = rng.randrange(8 * len(data))
    b = bytearray(data)
    b[bit // 8] ^= 1 << (bit % 8)
    return bytes(b)


class _SensorFault(FaultKind):
    """A fault of one ultrasonic sensor (``ring``, ``sensor``)."""

    keys: ClassVar[tuple[str, ...]] = ("ring", "sensor")
    detail = "ring {ring} sensor {sensor}"

    def sensor(self, f: Fault, inj: FaultInjector, i: int, ring: int, us: list[int],
               echo: list[bool]) -> None:
        if f.ring == "AB"[ring]:
            self.reading(f, inj, i, f.sensor - 1, us, echo)

    def reading(self, f: Fault, inj: FaultInjector, i: int, k: int, us: list[int],
                echo: list[bool]) -> None:
        """Change reading ``k`` (0-2) of the fault's ring in place."""
        us[k], echo[k] = 0, False  # no echo


@register
class SensorNoEcho(_SensorFault):
    name = "sensor_no_echo"
    description = "one sensor returns no echo (a short window)"
    soak = SoakDraw(duration_s=(0.05, 0.5))
    expect = Expectation(case={"at_s": 3.0, "duration_s": 0.1, "ring": "B"})
    doc = (DocRow(
        detection="the fit of that period is invalid (`fit_code`); the gait waits for the next "
                  "valid result",
        reaction="none needed: the interval waits one sensor cycle",
        recovery="automatic"),)


@register
class SensorDead(_SensorFault):
    name = "sensor_dead"
    description = "one sensor returns no echo for many intervals"
    soak = SoakDraw(duration_s=(3.0, 15.0))
    expect = Expectation(case={"at_s": 3.0, "duration_s": 8.0, "ring": "B", "sensor": 2},
                         code=FaultCode.SENSOR_NO_ECHO, within_s=4.0)
    doc = (DocRow(
        detection="no valid centring in the settle window: `SENSOR_NO_ECHO` (2) within 2 s of "
                  "the settle start (≤ 4 s of the fault)",
        reaction="free ring clamps, legs hold",
        recovery="`resume` once the sensor answers (host policy)"),)


@register
class SensorStuck(_SensorFault):
    name = "sensor_stuck"
    description = "one sensor repeats the reading it had when the fault began"
    soak = SoakDraw(duration_s=(2.0, 10.0))
    expect = Expectation(case={"at_s": 3.0, "duration_s": 8.0, "ring": "B", "sensor": 3},
                         code=FaultCode.SENSOR_NO_ECHO, within_s=4.0)
    doc = (DocRow(
        detection="its reading stays the same to the µm while the others change: after 12 such "
                  "frames (≈ 0.24 s) it counts as silent, so the centring waits and ends in "
                  "`SENSOR_NO_ECHO` (2) within 2 s of the settle start; meanwhile an offset "
                  "beyond 10 mm is not acted on",
        reaction="free ring clamps, legs hold",
        recovery="`resume` once the reading changes (host policy)"),)

    def reading(self, f: Fault, inj: FaultInjector, i: int, k: int, us: list[int],
                echo: list[bool]) -> None:
        us[k], echo[k] = inj.memo.setdefault(i, (us[k], echo[k]))


@register
class SensorSpike(_SensorFault):
    name = "sensor_spike"
    description = "one sensor's readings jump by magnitude_mm with probability rate"
    keys = ("ring", "sensor", "rate", "magnitude_mm")
    soak = SoakDraw(duration_s=(5.0, 30.0))
    expect = Expectation(case={"at_s": 2.0, "duration_s": 20.0, "ring": "B", "rate": 0.3,
                               "magnitude_mm": 40.0})
    doc = (DocRow(
        detection="a centring offset beyond 10 mm is counted as an outlier (`gait.outliers`)",
        reaction="the result is not acted on; the gait waits for the next",
        recovery="automatic"),)

    def reading(self, f: Fault, inj: FaultInjector, i: int, k: int, us: list[int],
                echo: list[bool]) -> None:
        if echo[k] and inj.rng.random() < f.rate:
            us[k] = max(0, us[k] + int(round(f.magnitude_mm * 1000)))


@register
class FrameLoss(FaultKind):
    name = "frame_loss"
    description = "every frame on the bus is lost with probability rate"
    keys = ("rate",)
    detail = "rate {rate:g}"
    soak = SoakDraw(duration_s=(2.0, 20.0))
    expect = Expectation(case={"at_s": 2.0, "duration_s": 20.0, "rate": 0.2})
    doc = (DocRow(
        detection="E2E alive counter gaps on the safety frames; stale ClampState (200 ms) is "
                  "UNKNOWN",
        reaction="the interlock holds; a lost command is sent again by the host (same Seq: "
                 "acted on once)",
        recovery="automatic; a stale peer during a motion is a `PEER_TIMEOUT` fault (then "
                 "`resume`)"),)

    def frame(self, f: Fault, inj: FaultInjector, t: float, node: int, fid: int, data: bytes,
              keep: bool) -> tuple[bool, bytes]:
        return (False if inj.rng.random() < f.rate else keep), data


@register
class FrameCorrupt(FaultKind):
    name = "frame_corrupt"
    description = "a bit of each end-to-end protected frame flips with probability rate"
    keys = ("rate",)
    detail = "rate {rate:g}"
    soak = SoakDraw(duration_s=(2.0, 20.0))
    expect = Expectation(case={"at_s": 2.0, "duration_s": 20.0, "rate": 0.2})
    doc = (DocRow(
        detection="E2E CRC-8: rejected and counted (`Status.Rejected`, reason `crc`)",
        reaction="as a lost frame",
        recovery="automatic",
        test="`test_faults[frame_corrupt]`, `test_node_rules`, fuzz `e2e`"),)

    def frame(self, f: Fault, inj: FaultInjector, t: float, node: int, fid: int, data: bytes,
              keep: bool) -> tuple[bool, bytes]:
        if fid in inj.protected_ids and data and inj.rng.random() < f.rate:
            data = _flip_bit(inj.rng, data)
        return keep, data


class _NodeFault(FaultKind):
    """A fault of one node (``node``)."""

    keys: ClassVar[tuple[str, ...]] = ("node",)
    detail = "node {node}"


@register
class NodeCutOff(_NodeFault):
    name = "node_cut_off"
    description = "a node neither sends nor receives"
    soak = SoakDraw(duration_s=(0.5, 5.0))
    expect = Expectation(case={"at_s": 5.0, "duration_s": 3.0, "node": 2},
                         code=FaultCode.PEER_TIMEOUT, within_s=1.5)
    doc = (DocRow(
        detection="the other node's ClampState goes stale: `PEER_TIMEOUT` (1) within 200 ms + "
                  "one period",
        reaction="the free ring clamps, legs hold; node 2 closes its clamp when node 1's "
                 "requests go stale",
        recovery="`resume` once the node is back (host policy)"),)

    def frame(self, f: Fault, inj: FaultInjector, t: float, node: int, fid: int, data: bytes,
              keep: bool) -> tuple[bool, bytes]:
        return keep and f.node != node, data

    def cuts_off(self, f: Fault, node: int) -> bool:
        return f.node == node


@register
class FrameDelay(FaultKind):
    name = "frame_delay"
    description = "a node's frames reach the bus delay_ms late"
    keys = ("node", "delay_ms")
    detail = "node {node}, {delay_ms:g} ms"
    soak = SoakDraw(duration_s=(1.0, 10.0))
    expect = Expectation(case={"at_s": 5.0, "duration_s": 3.0, "node": 2, "delay_ms": 400.0},
                         code=FaultCode.PEER_TIMEOUT, within_s=1.0)
    doc = (DocRow(
        detection="a delay beyond `peer_timeout_ms` (200 ms) makes the other node's ClampState "
                  "stale: `PEER_TIMEOUT` (1); shorter delays are tolerated",
        reaction="as a stale peer: free ring clamps, legs hold",
        recovery="`resume` (host policy)"),)

    def frame(self, f: Fault, inj: FaultInjector, t: float, node: int, fid: int, data: bytes,
              keep: bool) -> tuple[bool, bytes]:
        if f.node == node and keep:  # it reaches the bus later, in order
            inj.hold(node, t + f.delay_ms / 1000.0, fid, data)
            return False, data
        return keep, data


@register
class BusRestart(FaultKind):
    name = "bus_restart"
    description = "the bus (hub) restarts: every frame is lost while it is down"
    soak = SoakDraw(duration_s=(0.2, 3.0))
    expect = Expectation(case={"at_s": 5.0, "duration_s": 1.0})
    doc = (DocRow(
        detection="every frame is lost while it is down; as a cut-off of every node — a motion "
                  "under way ends in `PEER_TIMEOUT` within 200 ms + one period, a wait for "
                  "centring waits up to 2 s",
        reaction="as a stale peer: free ring clamps, legs hold",
        recovery="`resume` once the bus is back"),)

    def frame(self, f: Fault, inj: FaultInjector, t: float, node: int, fid: int, data: bytes,
              keep: bool) -> tuple[bool, bytes]:
        return False, data


@register
class NodeRestart(_NodeFault):
    name = "node_restart"
    description = "a firmware process is killed and started again after duration_s"
    soak = SoakDraw(duration_s=(0.1, 1.0))
    expect = Expectation(case={"at_s": 5.0, "duration_s": 1.0, "node": 1},
                         code=FaultCode.POSE_UNKNOWN, within_s=2.0, recovers=False)
    doc = (
        DocRow(case="node 2",
               detection="as a node cut off, then the node boots clamped",
               reaction="as a node cut off: free ring clamps, legs hold",
               recovery="`resume` (the host gives the booted node its parameters again)",
               test="soak"),
        DocRow(case="node 1",
               detection="the node boots with unequal legs: `POSE_UNKNOWN` (21) at its first "
                         "period",
               reaction="nothing moves; `resume` is refused (no forward kinematics on board: "
                        "the pose cannot be recovered)",
               recovery="none automatic: an operator puts the robot at the neutral pose"),
    )

    def outage(self, f: Fault) -> int | None:
        return f.node


@register
class NodePowerLoss(_NodeFault):
    name = "node_power_loss"
    description = "a node is off for duration_s: its clamp springs shut, its legs stop"
    soak = SoakDraw(duration_s=(0.5, 5.0))
    # node 2 gone: node 1 sees the lost centring or the stale clamp state, whichever its state
    # waits for first
    expect = Expectation(case={"at_s": 5.0, "duration_s": 3.0, "node": 2},
                         reported_within_s=3.0)
    doc = (DocRow(
        detection="its clamp springs shut, its drives stop; the other node sees it stale "
                  "(`PEER_TIMEOUT`) or, if waiting for centring, `SENSOR_NO_ECHO`, within 2 s",
        reaction="free ring clamps, legs hold",
        recovery="`resume` once it is back"),)

    def outage(self, f: Fault) -> int | None:
        return f.node


@register
class HostSilent(FaultKind):
    name = "host_silent"
    description = "the host sends nothing more"
    soak = SoakDraw(duration_s=None)
    expect = Expectation(case={"at_s": 3.0}, bounds=(
        Bound("returned_home_error_mm", ">", 100.0, "the home command never went out"),))
    doc = (DocRow(
        detection="none needed: a job runs to its end without the host",
        reaction="the robot finishes the climb and holds with both rings clamped",
        recovery="the next host command"),)

    def silences_host(self, f: Fault) -> bool:
        return True


@register
class LegStall(FaultKind):
    name = "leg_stall"
    description = "a leg actuator stops where it is, short of its setpoint"
    keys = ("leg",)
    detail = "leg {leg}"
    soak = SoakDraw(duration_s=(2.0, 10.0))
    expect = Expectation(case={"at_s": 4.0, "duration_s": 6.0, "leg": 2},
                         code=FaultCode.LEG_TRACKING, within_s=0.2)
    doc = (DocRow(
        detection="following error: a leg more than two command steps plus `leg_tolerance_um` "
                  "behind its last command (1.2 mm at the defaults: within 3 ticks of the stall "
                  "while the legs move), or the legs missing their deadline (travel at the "
                  "commanded speed + 2 s): `LEG_TRACKING` (6)",
        reaction="legs hold where they are (pose lost), free ring clamps",
        recovery="`resume` finishes the interval once the leg moves again"),)

    def stalls_leg(self, f: Fault) -> int | None:
        return f.leg - 1


@register
class ClampNoReach(FaultKind):
    name = "clamp_no_reach"
    description = "a ring's clamp pads do not reach the surface"
    keys = ("ring",)
    detail = "ring {ring}"
    soak = SoakDraw(duration_s=(2.0, 12.0))
    expect = Expectation(case={"at_s": 2.0, "duration_s": 12.0, "ring": "B"},
                         code=FaultCode.CLAMP_TIMEOUT, within_s=10.0)
    doc = (DocRow(
        detection="the clamp does not confirm in `clamp_timeout_ms` (2 s): `CLAMP_TIMEOUT` (4)",
        reaction="the other ring keeps holding; nothing is released",
        recovery="`resume` when the clamp holds again"),)

    def blocks_clamp(self, f: Fault, ring: int) -> bool:
        return f.ring == "AB"[ring]


@register
class Bump(FaultKind):
    """A raised cosine along the centre line (``length_mm`` long, centred ``at_height_mm`` above
    ring A's start) times cos⁴ of the angle from its side (``azimuth_deg``), ``magnitude_mm``
    towards the centre line."""

    name = "bump"
    description = "a bump on one side of the structure, magnitude_mm high, at_height_mm above " \
                  "the start"
    keys = ("magnitude_mm", "at_height_mm", "length_mm", "azimuth_deg")
    timed = False
    detail = ("{magnitude_mm:g} mm high, {length_mm:g} mm long, {at_height_mm:g} mm up, "
              "at {azimuth_deg:g} deg")
    # a bump the ring can pass
    soak = SoakDraw(duration_s=None, magnitude_mm=(2.0, 20.0), signed=False)
    expect = Expectation(
        case={"at_height_mm": 120.0, "magnitude_mm": 20.0, "length_mm": 80.0},
        bounds=(Bound("min_gap_mm", "<", 75.0, "the rings pass it: 88 mm of least ring-surface "
                      "gap on this tube without it, 68 with it"),))
    doc = (DocRow(
        detection="the sensors on its side see the surface closer: the centring shifts the ring "
                  "away; an offset beyond 10 mm is an outlier (not acted on, the centring waits: "
                  "`SENSOR_NO_ECHO` (2) if it lasts 2 s); the ring clearance and the clamp pads "
                  "meet it as part of the surface",
        reaction="none needed for a bump the ring clears (a 20 mm bump leaves 68 of 88 mm of "
                 "gap on the test tube)",
        recovery="—"),)

    def surface(self, f: Fault, s: np.ndarray, phi: np.ndarray, s_start_m: float) -> Any:
        half = f.length_mm * 5e-4
        x = (s - (s_start_m + f.at_height_mm * 1e-3)) / half
        along = np.where(np.abs(x) < 1.0, 0.5 * (1.0 + np.cos(np.pi * x)), 0.0)
        side = np.maximum(np.cos(phi - math.radians(f.azimuth_deg)), 0.0) ** 4
        return f.magnitude_mm * 1e-3 * along * side

    def surface_amplitude_m(self, f: Fault) -> float:
        return abs(f.magnitude_mm) * 1e-3


# ------------------------------------------------------------------------------------------------
# A scenario's faults and the injector
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Fault:
    """One fault of a scenario (``[[faults]]``); which keys apply depends on its kind
    (:attr:`FaultKind.keys`)."""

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
        #: the draws of every random fault, in the order the hooks are called
        self.rng = random.Random(self.seed ^ 0x5EED_FA17)
        #: what a fault keeps between calls (by its index), e.g. a stuck sensor's reading
        self.memo: dict[int, Any] = {}
        self._started: set[int] = set()
        self._node_down: dict[int, bool] = {}
        self._delayed: dict[int, list[tuple[float, int, bytes]]] = {}
        kinds = [FAULT_KINDS[f.kind] for f in self.faults]
        #: per hook: the faults whose kind acts there, in the scenario's order
        self._at = {h: [(i, f, k) for i, (f, k) in enumerate(zip(self.faults, kinds, strict=True))
                        if h in k.hooks] for h in HOOKS}
        for _, f, k in self._at["surface"]:  # part of the structure from the start
            self.log.append(Injected(0.0, f.kind, k.describe(f)))

    # ------------------------------------------------------------------ bookkeeping
    def _active(self, t: float, hook: str) -> list[tuple[int, Fault, FaultKind]]:
        out = []
        for i, f, k in self._at[hook]:
            if f.active(t):
                self._begin(t, i, f, k)
                out.append((i, f, k))
        return out

    def _begin(self, t: float, i: int, f: Fault, k: FaultKind) -> None:
        if i not in self._started:
            self._started.add(i)
            self.log.append(Injected(t, f.kind, k.describe(f)))

    def hold(self, node: int, ready_t: float, fid: int, data: bytes) -> None:
        """Keep a frame of ``node`` off the bus until ``ready_t`` (a delayed frame)."""
        self._delayed.setdefault(node, []).append((ready_t, fid, data))

    @property
    def injected(self) -> int:
        return len(self.log)

    # ------------------------------------------------------------------ hooks
    def sensor(self, t: float, ring: int, us_um: list[int], echo: list[bool]
               ) -> tuple[list[int], list[bool]]:
        """Readings of ring 0 (A) or 1 (B) as the node will see them."""
        us, ec = list(us_um), list(echo)
        for i, f, k in self._active(t, "sensor"):
            k.sensor(f, self, i, ring, us, ec)
        return us, ec

    def from_node(self, t: float, node: int, frames: list[tuple[int, bytes]]
                  ) -> list[tuple[int, bytes]]:
        """The frames a node (0 = the host) puts on the bus that reach it: lost, corrupted,
        delayed or cut off at the source, as on a real bus everyone sees the same frame or none;
        frames delayed earlier that are due now come first."""
        held = self._delayed.get(node)
        due: list[tuple[int, bytes]] = []
        if held:
            due = [(fid, data) for ready, fid, data in held if ready <= t + 1e-9]
            self._delayed[node] = [h for h in held if h[0] > t + 1e-9]
        active = self._active(t, "frame")
        if not active:
            return due + frames if due else frames
        out = []
        for fid, data in frames:
            if fid in SIM_RANGE:
                out.append((fid, data))
                continue
            keep = True
            for _, f, k in active:
                keep, data = k.frame(f, self, t, node, fid, data, keep)
            if keep:
                out.append((fid, data))
        return due + out

    def cut_off(self, t: float, node: int) -> bool:
        """The node receives nothing but its local I/O."""
        return any([k.cuts_off(f, node) for _, f, k in self._active(t, "cuts_off")])

    def stalled_legs(self, t: float) -> set[int]:
        """The legs (0-5) that stop where they are."""
        return {leg for _, f, k in self._active(t, "stalls_leg")
                if (leg := k.stalls_leg(f)) is not None}

    def clamp_reaches(self, t: float, ring: int) -> bool:
        return not any([k.blocks_clamp(f, ring) for _, f, k in self._active(t, "blocks_clamp")])

    def node_events(self, t: float) -> list[tuple[str, int]]:
        """("stop" | "start", node) transitions of the node processes at time t."""
        events = []
        for i, f, k in self._at["outage"]:
            node = k.outage(f)
            if node is None:
                continue
            down = f.active(t)
            was = self._node_down.get(i, False)
            if down and not was:
                self._begin(t, i, f, k)
                events.append(("stop", node))
            elif was and not down:
                events.append(("start", node))
            self._node_down[i] = down
        return events

    def any_active(self, t: float) -> bool:
        return any(f.active(t) for f in self.faults)

    def will_clear(self, t: float) -> bool:
        """Every fault active at t ends at some time (none lasts to the end of the run)."""
        return all(f.duration_s > 0.0 for f in self.faults if f.active(t))

    def host_silent(self, t: float) -> bool:
        return any([k.silences_host(f) for _, f, k in self._active(t, "silences_host")])


# ------------------------------------------------------------------------------------------------
# Faults of the surface
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BumpedStructure(Structure):
    """A structure with faults of its surface (``bump``: :meth:`FaultKind.surface`).  They are
    part of the surface, so the sensors, the pads and the ring clearance all meet them (the
    Python plant: the compiled geometry knows no bumps)."""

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
            out = out - FAULT_KINDS[b.kind].surface(b, s_arr, phi_arr, self.s_start_m)
        return out

    @property
    def roughness_amplitude(self) -> float:
        assert self.base is not None
        return self.base.roughness_amplitude + sum(FAULT_KINDS[b.kind].surface_amplitude_m(b)
                                                   for b in self.bumps)

    def describe(self) -> str:
        assert self.base is not None
        return f"{self.base.describe()} with {len(self.bumps)} bump(s)"

    def __getattr__(self, name: str) -> Any:  # the base kind's own parameters
        if name in ("base", "bumps", "s_start_m") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.base, name)


def faulted_structure(base: Structure, faults: tuple[Fault, ...], s_start_m: float
                      ) -> Structure | None:
    """``base`` with the faults that change its surface, or None when no fault does."""
    bumps = tuple(f for f in faults if "surface" in FAULT_KINDS[f.kind].hooks)
    return BumpedStructure(base=base, bumps=bumps, s_start_m=s_start_m) if bumps else None


# ------------------------------------------------------------------------------------------------
# The table in docs/faults.md
# ------------------------------------------------------------------------------------------------

DOC = Path(__file__).resolve().parents[2] / "docs" / "faults.md"
DOC_BEGIN = "<!-- fault kinds: written from hil/sim/faults.py by `make faults-doc` -->"
DOC_END = "<!-- end of fault kinds -->"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def doc_table() -> str:
    """The table of every kind (its rows in docs/faults.md, between the markers)."""
    lines = ["| fault (`kind`: what fails) | keys | detection (bound) | reaction | recovery | "
             "test |", "| --- | --- | --- | --- | --- | --- |"]
    for name, k in FAULT_KINDS.items():
        keys = ", ".join(f"`{key}`" for key in k.keys) or "—"
        if not k.timed:
            keys += " (no `at_s`, `duration_s`: all the run)"
        for row in k.doc:
            case = f" ({row.case})" if row.case else ""
            test = row.test or f"`test_faults[{name}]`"
            lines.append("| " + " | ".join(_cell(c) for c in (
                f"`{name}`{case}: {k.description}", keys, row.detection, row.reaction,
                row.recovery, test)) + " |")
    return "\n".join(lines)


def doc_with_table(text: str) -> str:
    """``text`` (docs/faults.md) with the table between its markers written anew."""
    head, sep, rest = text.partition(DOC_BEGIN)
    _, sep2, tail = rest.partition(DOC_END)
    if not sep or not sep2:
        raise ValueError(f"no {DOC_BEGIN} ... {DOC_END} in the text")
    return f"{head}{DOC_BEGIN}\n{doc_table()}\n{DOC_END}{tail}"


def main(argv: list[str] | None = None) -> int:
    """``python -m ringclimb.hil.sim.faults [--check] [DOC]``: write the table of fault kinds
    into docs/faults.md (``--check``: only say whether it is up to date)."""
    p = argparse.ArgumentParser(prog="python -m ringclimb.hil.sim.faults", description=main.__doc__)
    p.add_argument("doc", nargs="?", type=Path, default=DOC, help=f"default {DOC}")
    p.add_argument("--check", action="store_true", help="exit 1 when the table is stale")
    args = p.parse_args(argv)
    try:
        text = args.doc.read_text(encoding="utf-8")
        new = doc_with_table(text)
    except (OSError, ValueError) as exc:
        print(f"{p.prog}: {args.doc}: {exc}", file=sys.stderr)
        return 2
    if new == text:
        return 0
    if args.check:
        print(f"{p.prog}: {args.doc}: the table of fault kinds is stale: run `make faults-doc`",
              file=sys.stderr)
        return 1
    args.doc.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
