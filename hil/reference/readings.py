"""Ideal ultrasonic readings of a circular cross-section (paper's beam-axis model, float64).

Sensor ``i`` sits at ``s e_i`` (``s`` = sensor radius, ``e_i`` its direction) and looks along
``-e_i``.  The first surface point on the beam of a circle (centre ``c``, radius ``r``) is at
``rho e_i`` with ``rho = c·e_i + sqrt((c·e_i)² − |c|² + r²)``; the reading is ``s − rho``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.reference.circle import sensor_directions
from ringclimb.hil.robot import UM, Robot


def beam_axis_readings_m(
    robot: Robot, centre_m: ArrayLike, radius_m: ArrayLike
) -> NDArray[np.float64]:
    """Readings (m) of the three sensors, shape ``(n, 3)``; NaN where a beam misses the circle."""
    c = np.atleast_2d(np.asarray(centre_m, dtype=np.float64))
    r = np.atleast_1d(np.asarray(radius_m, dtype=np.float64))
    e = sensor_directions(robot)
    ce = c @ e.T
    cc = np.sum(c * c, axis=1)[:, None]
    disc = ce**2 - cc + r[:, None] ** 2
    rho = ce + np.sqrt(np.where(disc >= 0, disc, np.nan))
    return robot.sensor_radius_um * UM - rho


def beam_axis_readings_um(
    robot: Robot, centre_m: ArrayLike, radius_m: ArrayLike
) -> NDArray[np.float64]:
    return beam_axis_readings_m(robot, centre_m, radius_m) / UM
