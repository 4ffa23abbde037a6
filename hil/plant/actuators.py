"""Leg actuators and clamps (press systems) of the plant.

Legs (:class:`LegActuators`): six linear drives whose length (joint centre to joint centre)
follows its setpoint at most ``robot.leg_speed_um_s`` (25 mm/s), never overshooting; hard end
stops at ``robot.leg_min_um``/``leg_max_um`` widened by ``LegConfig.overtravel_mm`` (0: the stops
are the stroke limits, 380–580 mm); position feedback quantised to ``LegConfig.quantum_um``
(10 µm). A leg holds (brake) when the drives are disabled, when no setpoint was received yet, when
the plant blocks it (both rings clamped: the legs stall against the clamps) or when the optional
fault hook stalls it.

Clamps (:class:`Clamp`): spring-applied, power-released. ``release = True`` drives the pads open,
``False`` lets the spring close them. The mechanism travels linearly between open and closed in
``ClampConfig.travel_time_s`` (0.6 s) either way (reversing mid-travel goes back from where it
is). Pad ``k`` (at ``pad_angles_deg[k]`` in the ring frame) extends from the ring's inner edge
inward by ``travel · pad_reach``; it is stopped by the surface (its spring takes the rest of the
travel) and its contact/force switch closes once the spring is compressed by
``contact_travel_mm``: ``contact_k = travel·reach ≥ gap_k + contact_travel`` with ``gap_k`` the
distance from the pad's rest position to the surface along the pad. The clamp HOLDS when all
three pads are in contact. The end switches report the mechanism's position (closed = full
travel, open = none), whether or not the pads found the surface: a clamp that closed without
reaching is "closed, not holding".
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.plant.params import param
from ringclimb.hil.robot import UM, Robot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

log = logging.getLogger(__name__)

# (t_us, positions_m, setpoints_m or None) -> (stalled mask, drive-fault mask), both (6,) bool.
LegFaultHook = Callable[[int, FloatArray, FloatArray | None], tuple[BoolArray, BoolArray]]


@dataclass(frozen=True)
class LegConfig:
    """Leg drives (scenario table ``[legs]``); speed and stroke come from the robot."""

    quantum_um: float = param(10.0, lo=0.001, hi=1000.0, unit="um",
                              doc="position feedback resolution")
    overtravel_mm: float = param(0.0, lo=0.0, hi=50.0, unit="mm",
                                 doc="hard end stops beyond the stroke limits")
    deadband_um: float = param(10.0, lo=0.0, hi=1000.0, unit="um",
                               doc="a setpoint further than this from the position is a "
                                   "command to move (for the both-clamped invariant)")


@dataclass(frozen=True)
class ClampConfig:
    """Press systems (scenario table ``[clamps]``); the ring's inner radius comes from the
    robot."""

    travel_time_s: float = param(0.6, lo=0.001, hi=60.0, lo_open=False, unit="s",
                                 doc="time to close or to open")
    pad_reach_mm: float = param(120.0, lo=1.0, hi=240.0, unit="mm",
                                doc="how far the pads reach inward from the ring's inner edge")
    pad_angles_deg: tuple[float, ...] = param((30.0, 150.0, 270.0), lo=-360.0, hi=360.0,
                                              unit="deg", length=3,
                                              doc="pad directions in the ring frame")
    contact_travel_mm: float = param(1.0, lo=0.0, hi=50.0, unit="mm",
                                     doc="pad spring compression that closes its contact switch")

    @property
    def travel_us(self) -> int:
        return max(1, int(round(self.travel_time_s * 1e6)))


class LegActuators:
    """The six legs (true lengths in metres, float64)."""

    def __init__(self, robot: Robot, config: LegConfig, lengths_m: ArrayLike,
                 fault_hook: LegFaultHook | None = None) -> None:
        self.robot = robot
        self.config = config
        self.speed_m_s = robot.leg_speed_um_s * UM
        self.stop_min_m = robot.leg_min_um * UM - config.overtravel_mm * 1e-3
        self.stop_max_m = robot.leg_max_um * UM + config.overtravel_mm * 1e-3
        self.quantum_m = config.quantum_um * UM
        self.fault_hook = fault_hook
        pos = np.array(lengths_m, dtype=np.float64).reshape(6)
        if np.any(pos < self.stop_min_m - 1e-12) or np.any(pos > self.stop_max_m + 1e-12):
            raise ValueError(f"initial leg lengths {np.round(pos * 1e3, 3)} mm outside the end "
                             f"stops {self.stop_min_m * 1e3:g}–{self.stop_max_m * 1e3:g} mm")
        self.position_m = pos
        self.setpoint_m: FloatArray | None = None
        self.stalled = np.zeros(6, dtype=bool)
        self.drive_fault = np.zeros(6, dtype=bool)
        self.at_stop = self._at_stop()

    def _at_stop(self) -> BoolArray:
        eps = 1e-12
        lo, hi = self.stop_min_m + eps, self.stop_max_m - eps
        return np.array([x <= lo or x >= hi for x in self.position_m.tolist()])

    def command_error_m(self, setpoints_m: FloatArray | None) -> float:
        """Largest ``|setpoint − position|`` (m), 0 without setpoints."""
        if setpoints_m is None:
            return 0.0
        return float(np.max(np.abs(setpoints_m - self.position_m)))

    def step(self, t_us: int, dt_us: int, setpoints_m: ArrayLike | None, enable: bool = True,
             blocked: bool = False) -> bool:
        """Advance ``dt_us``; returns whether any leg moved."""
        sp = None if setpoints_m is None else np.asarray(setpoints_m, dtype=np.float64).reshape(6)
        self.setpoint_m = sp
        if self.fault_hook is not None:
            stall, fault = self.fault_hook(t_us, self.position_m, sp)
            self.stalled = np.asarray(stall, dtype=bool).reshape(6)
            self.drive_fault = np.asarray(fault, dtype=bool).reshape(6)
        if sp is None or not enable or blocked:
            self.at_stop = self._at_stop()
            return False
        # Per leg in Python floats (six legs: cheaper than numpy's per-call overhead); the
        # same operations as np.minimum/np.maximum/np.where, so the same bits:
        # target = clip(sp, stops), delta = clip(target - pos, ±vmax), a stalled leg holds,
        # and a leg within this step's reach of its target lands exactly on it.
        lo, hi = self.stop_min_m, self.stop_max_m
        vmax = self.speed_m_s * dt_us * 1e-6
        pos = self.position_m.tolist()
        stalled = self.stalled.tolist()
        new = []
        moved = False
        for x, s_i, st in zip(pos, sp.tolist(), stalled, strict=True):
            target = min(max(s_i, lo), hi)
            d = target - x
            delta = 0.0 if st else min(max(d, -vmax), vmax)
            if delta != 0.0:
                moved = True
            new.append(target if (abs(d) <= vmax and not st) else x + delta)
        if not moved:
            self.at_stop = self._at_stop()
            return False
        self.position_m = np.array(new)
        self.at_stop = self._at_stop()
        return True

    def restore(self, lengths_m: FloatArray) -> None:
        """Put the legs back (the plant undoes a step whose lengths no pose satisfies)."""
        self.position_m = np.array(lengths_m, dtype=np.float64)
        self.at_stop = self._at_stop()

    @property
    def reported_m(self) -> FloatArray:
        """Position feedback (m), quantised."""
        return np.rint(self.position_m / self.quantum_m) * self.quantum_m

    @property
    def reported_10um(self) -> tuple[int, ...]:
        """Position feedback in 10 µm units (the DBC's ``LegNPos_10um``); :attr:`reported_m`'s
        arithmetic in Python floats (``round`` rounds half to even as ``np.rint`` does)."""
        q = self.quantum_m
        return tuple(round(round(x / q) * q * 1e5) for x in self.position_m.tolist())

    @property
    def end_stop_mask(self) -> int:
        return sum(1 << i for i, v in enumerate(self.at_stop.tolist()) if v)

    @property
    def drive_fault_mask(self) -> int:
        return sum(1 << i for i, v in enumerate(self.drive_fault.tolist()) if v)


class Clamp:
    """One ring's press system (integer-microsecond travel, so timing is exact)."""

    def __init__(self, config: ClampConfig, closed: bool = True) -> None:
        self.config = config
        self.full_us = config.travel_us
        self.travel_us = self.full_us if closed else 0
        self.release = not closed
        self.reach_m = config.pad_reach_mm * 1e-3
        self.contact_travel_m = config.contact_travel_mm * 1e-3

    def step(self, dt_us: int, release: bool) -> bool:
        """Advance ``dt_us`` with the release drive on (``True``) or off; returns whether the
        mechanism moved."""
        self.release = bool(release)
        before = self.travel_us
        if self.release:
            self.travel_us = max(0, self.travel_us - dt_us)
        else:
            self.travel_us = min(self.full_us, self.travel_us + dt_us)
        return self.travel_us != before

    @property
    def fraction(self) -> float:
        return self.travel_us / self.full_us

    @property
    def extension_m(self) -> float:
        return self.fraction * self.reach_m

    @property
    def closed_switch(self) -> bool:
        return self.travel_us == self.full_us

    @property
    def open_switch(self) -> bool:
        return self.travel_us == 0

    def contacts(self, pad_gaps_m: Sequence[float]) -> tuple[bool, ...]:
        """Contact switch of each pad given the gaps from the pads' rest positions to the
        surface along the pads (m; NaN = the pad line misses the structure: no contact)."""
        ext = self.extension_m - self.contact_travel_m
        return tuple(bool(ext >= float(g)) for g in pad_gaps_m)  # NaN compares False

    def holding(self, pad_gaps_m: Sequence[float]) -> bool:
        return all(self.contacts(pad_gaps_m))

    @staticmethod
    def contact_mask(contacts: Sequence[bool]) -> int:
        return sum(1 << i for i, c in enumerate(contacts) if c)
