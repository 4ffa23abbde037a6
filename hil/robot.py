"""The robot definition shared by every reference and simulator (brief §2).

Lengths are metres in the float64 references. Joint centres are defined as integer micrometres,
rounded from the nominal radius and angles, because that is the geometry the fixed-point firmware
holds: references and firmware then describe the same machine to the last micrometre.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

UM = 1e-6  # metres per micrometre

DEFAULT_ALPHA_DEG = (-10.0, 10.0, 110.0, 130.0, 230.0, 250.0)
DEFAULT_BETA_DEG = (-50.0, 50.0, 70.0, 170.0, 190.0, 290.0)
SENSOR_ANGLES_DEG = (90.0, 210.0, 330.0)


def joint_positions_um(radius_um: int, angles_deg: tuple[float, ...]) -> NDArray[np.int64]:
    """Joint centres in a ring's plane, rounded to whole micrometres (shape (n, 3))."""
    a = np.deg2rad(np.asarray(angles_deg, dtype=np.float64))
    xy = np.rint(radius_um * np.stack([np.cos(a), np.sin(a)], axis=1)).astype(np.int64)
    return np.concatenate([xy, np.zeros((len(a), 1), dtype=np.int64)], axis=1)


@dataclass(frozen=True)
class Robot:
    """Geometry and limits of the 6-6 climbing platform (default robot of the brief)."""

    ring_radius_um: int = 300_000
    alpha_deg: tuple[float, ...] = DEFAULT_ALPHA_DEG
    beta_deg: tuple[float, ...] = DEFAULT_BETA_DEG
    leg_min_um: int = 380_000
    leg_max_um: int = 580_000
    leg_speed_um_s: int = 25_000
    max_joint_angle_deg: float = 40.0
    ring_inner_radius_um: int = 240_000
    sensor_radius_um: int = 240_000
    sensor_angles_deg: tuple[float, ...] = SENSOR_ANGLES_DEG
    sensor_min_um: int = 20_000
    sensor_max_um: int = 400_000
    # Singularity guard threshold: valid workspace poses of the default robot reach at most ~4.0;
    # its twist singularity lies at yaw ±90°, beyond the joint-angle limits.
    cond_max: float = field(default=10.0)

    @property
    def a_um(self) -> NDArray[np.int64]:
        """Joint centres on ring A in A's frame, µm, shape (6, 3)."""
        return joint_positions_um(self.ring_radius_um, self.alpha_deg)

    @property
    def b_um(self) -> NDArray[np.int64]:
        """Joint centres on ring B in B's frame, µm, shape (6, 3)."""
        return joint_positions_um(self.ring_radius_um, self.beta_deg)

    @property
    def a_m(self) -> NDArray[np.float64]:
        return self.a_um.astype(np.float64) * UM

    @property
    def b_m(self) -> NDArray[np.float64]:
        return self.b_um.astype(np.float64) * UM

    @property
    def joint_radius_m(self) -> float:
        return self.ring_radius_um * UM


DEFAULT_ROBOT = Robot()


def evenly_spaced_robot() -> Robot:
    """A layout with joints evenly spaced on both rings: singular at every pose (brief §2)."""
    ang = tuple(60.0 * i for i in range(6))
    return Robot(alpha_deg=ang, beta_deg=ang)
