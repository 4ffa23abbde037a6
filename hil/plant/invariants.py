"""Safety invariants checked at every tick, and their bookkeeping over a run.

:func:`check_tick` is a pure function of one tick's :class:`TickState` and returns the findings of
that tick; :class:`InvariantMonitor` merges consecutive findings of the same kind (and ring or
leg) into one :class:`Violation` episode with its start, end, tick count and worst value, and
keeps the running extremes the report needs (largest true centring error, smallest ring gap).

Invariants (``kind``):

* ``no_ring_holding`` — at least one ring is clamped (holding: all its pads in contact).
* ``fall`` — the robot never falls: neither ring holding is a fall (the plant then stops
  simulating motion), reported once per episode like every kind.
* ``legs_driven_while_both_clamped`` — no leg moves while both rings are clamped: a setpoint
  further than the dead band (one feedback quantum) from its leg while both rings hold (the legs
  stall against the clamps; the worst value is the largest setpoint error, m).
* ``leg_out_of_stroke`` — every leg within ``[leg_min, leg_max]`` (value: the excursion, m);
  ``leg_setpoint_out_of_stroke`` — the drive was commanded beyond the stroke (it stops at its end
  stop).
* ``ring_contact`` — no ring touches the structure: the ring's inner circle keeps a positive
  distance from the surface (value: the minimum gap, m, ≤ 0; on a structure with bark the gap to
  the smooth surface minus the bark's bound, a safe lower bound).
* ``kinematics`` — the legs' lengths have a pose next to the previous one (forward kinematics
  converged in the same assembly); the plant undoes such a step.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.robot import UM, Robot

FloatArray = NDArray[np.float64]

log = logging.getLogger(__name__)

KINDS = (
    "no_ring_holding",
    "fall",
    "legs_driven_while_both_clamped",
    "leg_out_of_stroke",
    "leg_setpoint_out_of_stroke",
    "ring_contact",
    "kinematics",
)

RING_NAMES = ("A", "B")


@dataclass(frozen=True)
class TickState:
    """What the invariants look at, for one tick (SI units)."""

    t_us: int
    holding: tuple[bool, bool]
    leg_lengths_m: FloatArray  # (6,)
    leg_setpoints_m: FloatArray | None  # (6,) or None (no command yet)
    legs_enabled: bool
    ring_gap_m: tuple[float, float]  # min distance of each ring's inner circle to the surface
    centring_error_m: tuple[float, float]  # true centring error of each ring
    fallen: bool = False
    kinematics_error: str = ""  # non-empty when this tick's FK failed


@dataclass(frozen=True)
class Finding:
    kind: str
    where: str  # "A"/"B", "leg 3", or "" for the robot
    value: float
    detail: str


@dataclass
class Violation:
    """One episode of a violated invariant (times in seconds)."""

    kind: str
    where: str
    t_start_s: float
    t_end_s: float
    ticks: int
    worst: float
    detail: str

    def as_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "where": self.where, "t_s": round(self.t_start_s, 6),
                "t_end_s": round(self.t_end_s, 6), "ticks": self.ticks,
                "worst": self.worst, "what": self.detail}


def check_tick(state: TickState, robot: Robot, deadband_m: float = 10 * UM) -> list[Finding]:
    """The findings of one tick (empty when every invariant holds)."""
    out: list[Finding] = []
    hold_a, hold_b = state.holding
    if not (hold_a or hold_b):
        out.append(Finding("no_ring_holding", "", 0.0, "neither ring is clamped"))
    if state.fallen or not (hold_a or hold_b):
        out.append(Finding("fall", "", 0.0, "the robot fell: no ring holds it"))
    sp = state.leg_setpoints_m
    lengths = np.asarray(state.leg_lengths_m, dtype=np.float64)
    if hold_a and hold_b and sp is not None and state.legs_enabled:
        err = float(np.max(np.abs(np.asarray(sp) - lengths)))
        if err > deadband_m:
            out.append(Finding("legs_driven_while_both_clamped", "", err,
                               f"legs commanded {err * 1e3:.3f} mm away while both rings are "
                               "clamped"))
    lo, hi = robot.leg_min_um * UM, robot.leg_max_um * UM
    tol = 1e-9
    bad = (lengths < lo - tol) | (lengths > hi + tol)
    if sp is not None:
        bad = bad | (sp < lo - tol) | (sp > hi + tol)
    for i in np.flatnonzero(bad).tolist():
        li = float(lengths[i])
        if li < lo - tol or li > hi + tol:
            exc = li - lo if li < lo else li - hi
            out.append(Finding("leg_out_of_stroke", f"leg {i + 1}", exc,
                               f"leg {i + 1} at {li * 1e3:.3f} mm, stroke "
                               f"{lo * 1e3:g}–{hi * 1e3:g} mm"))
        if sp is not None and (sp[i] < lo - tol or sp[i] > hi + tol):
            exc = float(sp[i] - lo if sp[i] < lo else sp[i] - hi)
            out.append(Finding("leg_setpoint_out_of_stroke", f"leg {i + 1}", exc,
                               f"leg {i + 1} commanded to {sp[i] * 1e3:.3f} mm, stroke "
                               f"{lo * 1e3:g}–{hi * 1e3:g} mm"))
    for r, gap in enumerate(state.ring_gap_m):
        if not gap > 0.0:
            out.append(Finding("ring_contact", RING_NAMES[r], float(gap),
                               f"ring {RING_NAMES[r]} touches the structure (gap "
                               f"{gap * 1e3:.3f} mm)"))
    if state.kinematics_error:
        out.append(Finding("kinematics", "", 0.0,
                           f"no pose for the legs' lengths: {state.kinematics_error}"))
    return out


def _all_hold(state: TickState, robot: Robot, deadband_m: float) -> bool:
    """True only when :func:`check_tick` has no finding for ``state`` (a cheaper test of the
    common tick in Python floats; False sends the tick to :func:`check_tick`, so a NaN or any
    doubt just takes the full check)."""
    hold_a, hold_b = state.holding
    if state.fallen or not (hold_a or hold_b) or state.kinematics_error:
        return False
    lo, hi = InvariantMonitor.stroke_bounds(robot)
    lengths = state.leg_lengths_m.tolist() if isinstance(state.leg_lengths_m, np.ndarray) \
        else [float(x) for x in state.leg_lengths_m]
    for x in lengths:
        if not lo <= x <= hi:
            return False
    sp = state.leg_setpoints_m
    if sp is not None:
        spl = sp.tolist() if isinstance(sp, np.ndarray) else [float(x) for x in sp]
        for x in spl:
            if not lo <= x <= hi:
                return False
        if hold_a and hold_b and state.legs_enabled:
            for a, b in zip(spl, lengths, strict=True):
                if not abs(a - b) <= deadband_m:
                    return False
    return all(gap > 0.0 for gap in state.ring_gap_m)


def _worse(kind: str, a: float, b: float) -> float:
    """The worse of two values of a kind (smaller gap, larger excursion or error)."""
    if kind == "ring_contact":
        return min(a, b)
    return a if abs(a) >= abs(b) else b


@dataclass
class InvariantMonitor:
    """Collects findings tick by tick into episodes, and the run's extremes."""

    robot: Robot
    deadband_m: float = 10 * UM
    violations: list[Violation] = field(default_factory=list)
    max_centring_error_m: list[float] = field(default_factory=lambda: [0.0, 0.0])
    min_gap_m: list[float] = field(default_factory=lambda: [math.inf, math.inf])
    ticks: int = 0
    _open: dict[tuple[str, str], Violation] = field(default_factory=dict)

    @staticmethod
    def stroke_bounds(robot: Robot) -> tuple[float, float]:
        """The stroke as the quick test sees it (widened by the check's 1 nm tolerance); the
        compiled plant's quick test (``pg_plant_all_hold``) gets the same two numbers."""
        return robot.leg_min_um * UM - 1e-9, robot.leg_max_um * UM + 1e-9

    def close_all(self) -> None:
        """A tick with no finding: every open episode ends."""
        self._open.clear()

    def update(self, state: TickState) -> list[Violation]:
        """Check one tick; returns the episodes that START at this tick."""
        self.ticks += 1
        t = state.t_us * 1e-6
        for r in range(2):
            if math.isfinite(state.centring_error_m[r]):
                self.max_centring_error_m[r] = max(self.max_centring_error_m[r],
                                                   state.centring_error_m[r])
            self.min_gap_m[r] = min(self.min_gap_m[r], state.ring_gap_m[r])
        if _all_hold(state, self.robot, self.deadband_m):
            self.close_all()
            return []
        found = check_tick(state, self.robot, self.deadband_m)
        seen: set[tuple[str, str]] = set()
        new: list[Violation] = []
        for f in found:
            key = (f.kind, f.where)
            seen.add(key)
            v = self._open.get(key)
            if v is None:
                v = Violation(f.kind, f.where, t, t, 1, f.value, f.detail)
                self._open[key] = v
                self.violations.append(v)
                new.append(v)
                log.warning("t = %.3f s: invariant %s violated: %s", t, f.kind, f.detail)
            else:
                v.t_end_s = t
                v.ticks += 1
                if _worse(f.kind, f.value, v.worst) != v.worst:
                    v.worst = f.value
                    v.detail = f.detail
        for key in [k for k in self._open if k not in seen]:
            del self._open[key]
        return new

    @property
    def count(self) -> int:
        return len(self.violations)

    def of_kind(self, kind: str) -> list[Violation]:
        return [v for v in self.violations if v.kind == kind]

    def as_list(self) -> list[dict[str, object]]:
        return [v.as_dict() for v in self.violations]
