"""Oracles: every result the firmware reports is recomputed in float64 and compared.

* IK: each interval's IkPose set (the pose fed to IK, exactly as held: µm and Q30) and IkLegs
  set (the lengths commanded, 1/256 µm) → float64 IK of that pose with the phase's joint sets.
* Centring: each Centring set (the three readings used and the fit at 1/256 µm) → the float64
  fit of the same readings (the plain circumcircle, or the beam-aware estimate when the set says
  so).

The phase frame convention is the firmware's (firmware/src/rc_gait.h): while ring B moves, the
pose is B in A with legs from A's joints a_i to B's joints b_i; while ring A moves it is A' in B'
(both frames turned by pi about x), with joints F b_i on the fixed ring and F a_i on the moving
one, F = diag(1, -1, -1).  F b_i is the joint at angle -beta_i, so the phase robot is the robot
with (alpha, beta) -> (-beta, -alpha).
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass, field

import numpy as np

from ringclimb.hil.reference.circle import circle_from_readings
from ringclimb.hil.reference.ik import ik
from ringclimb.hil.robot import UM, Robot
from ringclimb.host.telemetry import CentringResult, IkLegs, IkPose
from ringclimb.protocol.enums import FitMethod, FitStatus, IkVerdict, PoseFrame

log = logging.getLogger(__name__)
Q30 = float(1 << 30)
IK_TOL_UM = 1.0
FIT_TOL_UM = 1.0


def phase_robot(robot: Robot, frame: PoseFrame) -> Robot:
    """The joint sets IK uses in a phase (see the module docstring)."""
    if frame == PoseFrame.B_IN_A:
        return robot
    return dataclasses.replace(
        robot,
        alpha_deg=tuple(-b for b in robot.beta_deg),
        beta_deg=tuple(-a for a in robot.alpha_deg),
    )


@dataclass
class OracleStats:
    """Running maxima and counts of the comparisons; violations beyond tolerance are listed."""

    ik_checked: int = 0
    ik_max_err_um: float = 0.0
    fit_checked: int = 0
    fit_max_err_um: float = 0.0
    failures: list[str] = field(default_factory=list)


@dataclass
class Oracles:
    robot: Robot
    stats: OracleStats = field(default_factory=OracleStats)
    _poses: dict[int, IkPose] = field(default_factory=dict)
    _legs: dict[int, IkLegs] = field(default_factory=dict)

    def feed(self, obj: object, sim_time_s: float) -> None:
        """Give every decoded telemetry object; completed pairs are checked at once."""
        if isinstance(obj, IkPose):
            self._poses[obj.interval] = obj
            self._pair(obj.interval, sim_time_s)
        elif isinstance(obj, IkLegs):
            self._legs[obj.interval] = obj
            self._pair(obj.interval, sim_time_s)
        elif isinstance(obj, CentringResult):
            self.check_centring(obj, sim_time_s)

    def _pair(self, interval: int, t: float) -> None:
        pose = self._poses.get(interval)
        legs = self._legs.get(interval)
        if pose is None or legs is None:
            return
        del self._poses[interval], self._legs[interval]
        self.check_ik(pose, legs, t)

    def check_ik(self, pose: IkPose, legs: IkLegs, t: float) -> float:
        if pose.verdict != IkVerdict.OK or legs.verdict != IkVerdict.OK:
            return 0.0  # refused candidates carry no commanded lengths
        probot = phase_robot(self.robot, pose.frame)
        p = np.asarray(pose.pos_um, dtype=np.float64) * UM
        r = np.asarray(pose.rot_q30, dtype=np.float64).reshape(3, 3) / Q30
        want_um = ik(probot, p, r) / UM
        got_um = np.asarray(legs.legs_q8, dtype=np.float64) / 256.0
        err = float(np.max(np.abs(got_um - want_um)))
        self.stats.ik_checked += 1
        self.stats.ik_max_err_um = max(self.stats.ik_max_err_um, err)
        if err > IK_TOL_UM:
            self.stats.failures.append(
                f"t={t:.3f}s interval {pose.interval}: IK off by {err:.3f} um")
        return err

    def check_centring(self, c: CentringResult, t: float) -> float:
        if c.fit_status != FitStatus.OK:
            return 0.0
        d_m = np.asarray(c.readings_um, dtype=np.float64) * UM
        if c.method == FitMethod.BEAM_AWARE:
            from ringclimb.hil.reference.beam import beam_fit  # the beam-aware reference

            ref = beam_fit(self.robot, d_m)
        else:
            ref = circle_from_readings(self.robot, d_m)
        want = np.array([float(ref.dx), float(ref.dy), float(ref.r)]) / UM
        got = np.array([c.dx_q8, c.dy_q8, c.radius_q8], dtype=np.float64) / 256.0
        err = float(np.max(np.abs(got - want)))
        self.stats.fit_checked += 1
        self.stats.fit_max_err_um = max(self.stats.fit_max_err_um, err)
        if err > FIT_TOL_UM:
            self.stats.failures.append(
                f"t={t:.3f}s node {c.node} centring off by {err:.3f} um")
        return err
