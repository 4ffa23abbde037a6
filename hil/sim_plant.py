"""The robot as the lock-step runner simulates it: legs, clamps, the free ring placed by forward
kinematics from the holding ring, the ultrasonic sensors, and the invariants checked every tick.

It speaks the bus side of the HIL (``hil.runner.PlantIO``): ``inputs()`` gives the frames the
nodes read (measured legs, clamp inputs, readings), ``apply()`` takes their outputs (leg
setpoints, clamp drives), ``advance(dt)`` moves the physics on.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from hil.plant.sensors import SensorConfig, UltrasonicModel
from hil.plant.structures import Structure, ring_frame_on
from hil.reference.fk import fk
from hil.reference.ik import ik
from hil.robot import UM, Robot
from protocol.db import database

log = logging.getLogger(__name__)
FloatArray = NDArray[np.float64]

CLAMP_TIME_S = 0.6
PAD_ANGLES_DEG = (30.0, 150.0, 270.0)
PAD_REACH_M = 0.12
LEG_QUANTUM_M = 10e-6


@dataclass
class Violation:
    t_s: float
    what: str


@dataclass
class Clamp:
    release_cmd: bool = False
    opening: float = 0.0  # 0 closed .. 1 open
    pads: tuple[bool, bool, bool] = (True, True, True)  # pads touching the surface

    @property
    def closed(self) -> bool:
        return self.opening <= 0.0

    @property
    def open(self) -> bool:
        return self.opening >= 1.0

    @property
    def holding(self) -> bool:
        return self.closed and all(self.pads)


@dataclass
class SimPlant:
    robot: Robot
    structure: Structure
    sensors: SensorConfig = field(default_factory=SensorConfig)
    seed: int = 0
    start_s_m: float = 0.35
    start_height_m: float = 0.33
    leg_speed_m_s: float = 0.025

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        self.db = database()
        self.us = UltrasonicModel(self.robot, self.sensors)
        self.t_us = 0
        pa, Ra = ring_frame_on(self.structure, self.start_s_m)
        self.pose = {0: (pa, Ra)}
        self.rel_p = np.array([0.0, 0.0, self.start_height_m])
        self.rel_R = np.eye(3)
        self.pose[1] = (pa + Ra @ self.rel_p, Ra @ self.rel_R)
        self.legs = ik(self.robot, self.rel_p, self.rel_R)
        self.leg_set = self.legs.copy()
        self.legs_enable = False
        self.clamps = [Clamp(), Clamp()]
        self.readings = [[(0, False)] * 3, [(0, False)] * 3]
        self.violations: list[Violation] = []
        self.fallen = False
        self.min_gap_m = math.inf
        self.history: list[dict[str, object]] = []
        self.s_hint = [self.start_s_m, self.start_s_m + self.start_height_m]
        for ring in (0, 1):
            self._update_pads(ring)
            self._fire_all(ring)

    # ------------------------------------------------------------------ geometry
    def _cross(self, ring: int) -> tuple[FloatArray, float, float]:
        """The structure's centre in the ring plane (ring coords), its radius, its parameter."""
        p, R = self.pose[ring]
        local, s = self.structure.cross_section(p, R, self.s_hint[ring])
        self.s_hint[ring] = float(s)
        return local, float(self.structure.radius(np.array(s))), float(s)

    def centring_error_m(self, ring: int) -> float:
        local, _, _ = self._cross(ring)
        return float(math.hypot(local[0], local[1]))

    def _update_pads(self, ring: int) -> None:
        """Pads reach from the ring's inner edge up to PAD_REACH_M inward."""
        local, r, _ = self._cross(ring)
        c = local[:2]
        inner = self.robot.ring_inner_radius_um * UM
        pads = []
        for a in PAD_ANGLES_DEG:
            e = np.array([math.cos(math.radians(a)), math.sin(math.radians(a))])
            ce = float(c @ e)
            disc = ce * ce - float(c @ c) + r * r
            t = ce + math.sqrt(disc) if disc >= 0 else math.inf  # surface along e
            pads.append(inner - PAD_REACH_M <= t <= inner)
        self.clamps[ring].pads = (pads[0], pads[1], pads[2])

    def _gap_m(self, ring: int) -> float:
        """Least distance between the ring's inner circle and the surface (> 0: no touch)."""
        local, r, _ = self._cross(ring)
        off = math.hypot(local[0], local[1])
        return self.robot.ring_inner_radius_um * UM - (off + r)

    # ------------------------------------------------------------------ sensors
    def _fire(self, ring: int, k: int) -> None:
        p, R = self.pose[ring]
        s = self.s_hint[ring]
        tube = self.structure.local_tube(s)
        true_m = self.us.true_range(tube, p, R, k)
        value, echo = self.us.measure(true_m, self.rng)
        self.readings[ring][k] = (int(round(value / UM)), echo)

    def _fire_all(self, ring: int) -> None:
        for k in range(3):
            self._fire(ring, k)

    # ------------------------------------------------------------------ bus side
    def inputs(self) -> list[tuple[int, bytes]]:
        db = self.db
        out: list[tuple[int, bytes]] = []
        q = np.rint(self.legs / LEG_QUANTUM_M).astype(int)
        tick_low = (self.t_us // 20000) & 0xFF
        for name, idx in (("SimLegPos123_N1", (0, 1, 2)), ("SimLegPos456_N1", (3, 4, 5))):
            msg = db.get_message_by_name(name)
            sig = {f"Leg{i + 1}Pos_10um": int(q[i]) for i in idx}
            sig |= {"TickLow": tick_low, "EndStop": 0, "DriveFault": 0}
            out.append((msg.frame_id, msg.encode(sig)))
        for ring, node in ((0, 1), (1, 2)):
            c = self.clamps[ring]
            msg = db.get_message_by_name(f"SimClampIn_N{node}")
            pads = sum(1 << i for i, v in enumerate(c.pads) if v and c.closed)
            out.append((msg.frame_id, msg.encode({"PadContact": pads, "ClosedSw": int(c.closed),
                                                  "OpenSw": int(c.open),
                                                  "TickLow": tick_low})))
            msg = db.get_message_by_name(f"SimUltrasonic_N{node}")
            r = self.readings[ring]
            out.append((msg.frame_id, msg.encode({
                "Us1_um": r[0][0], "Us2_um": r[1][0], "Us3_um": r[2][0],
                "Echo1": int(r[0][1]), "Echo2": int(r[1][1]), "Echo3": int(r[2][1])})))
        return out

    def apply(self, name: str, signals: dict[str, int]) -> None:
        if name.startswith("SimLegSet"):
            first = 0 if "123" in name else 3
            for i in range(3):
                self.leg_set[first + i] = signals[f"Leg{first + i + 1}Set_10um"] * 10 * UM
            self.legs_enable = bool(signals["Enable"])
        elif name.startswith("SimClampOut"):
            ring = 0 if name.endswith("N1") else 1
            self.clamps[ring].release_cmd = bool(signals["Release"])

    # ------------------------------------------------------------------ physics
    def advance(self, dt: float) -> None:
        t0 = self.t_us
        self.t_us += int(round(dt * 1e6))
        t_s = self.t_us / 1e6
        for c in self.clamps:
            rate = dt / CLAMP_TIME_S
            c.opening = min(1.0, c.opening + rate) if c.release_cmd else max(0.0, c.opening - rate)
        held = [c.holding for c in self.clamps]
        if not any(held):
            if not self.fallen:
                self.violations.append(Violation(t_s, "no ring holds: the robot falls"))
            self.fallen = True
            return
        # legs: rate-limited toward their setpoints; against two holding clamps they stall
        target = self.leg_set if self.legs_enable else self.legs
        err = target - self.legs
        err[np.abs(err) <= LEG_QUANTUM_M] = 0.0  # the drive holds within its resolution
        step = np.clip(err, -self.leg_speed_m_s * dt, self.leg_speed_m_s * dt)
        if np.max(np.abs(step)) > 0 and all(held):
            self.violations.append(Violation(t_s, "legs commanded to move with both rings clamped"))
            step[:] = 0.0
        lo, hi = self.robot.leg_min_um * UM, self.robot.leg_max_um * UM
        new_legs = np.clip(self.legs + step, lo, hi)
        if np.max(np.abs(new_legs - self.legs)) > 0:
            res = fk(self.robot, new_legs, self.rel_p, self.rel_R)
            if not (res.converged and res.same_assembly):
                self.violations.append(Violation(t_s, "forward kinematics failed: legs held"))
            else:
                self.legs = new_legs
                self.rel_p, self.rel_R = res.p, res.R
                if held[0]:  # A holds: B goes where the legs put it
                    pa, Ra = self.pose[0]
                    self.pose[1] = (pa + Ra @ self.rel_p, Ra @ self.rel_R)
                else:  # B holds: A follows
                    pb, Rb = self.pose[1]
                    Ra = Rb @ self.rel_R.T
                    self.pose[0] = (pb - Ra @ self.rel_p, Ra)
        for ring in (0, 1):
            if not self.clamps[ring].closed:
                self._update_pads(ring)
            gap = self._gap_m(ring)
            self.min_gap_m = min(self.min_gap_m, gap)
            if gap <= 0:
                self.violations.append(Violation(t_s, f"ring {'AB'[ring]} touches the structure"))
            for k, _t in self.us.schedule(ring).fired(t0, self.t_us):
                self._fire(ring, k)
        if np.any(self.legs < lo - 1e-9) or np.any(self.legs > hi + 1e-9):
            self.violations.append(Violation(t_s, "a leg outside its stroke"))

    def height_m(self, ring: int) -> float:
        """Distance along the structure of the ring from the start."""
        return self.s_hint[ring] - (self.start_s_m if ring == 0 else self.start_s_m +
                                    self.start_height_m)
