"""Beam-aware centring estimate (brief §3, beyond the paper), float64 reference, vectorised.

Model: sensor ``i`` sits at ``s_i = R n_i`` (``R = robot.sensor_radius_um``, ``n_i`` at 90°, 210°,
330°) and looks along ``−n_i`` with a cone of half-angle ``θ``. A wide beam returns the *nearest*
echo in its cone. For a circle (centre ``c``, radius ``r``) whose centre direction lies inside the
cone the nearest surface point is on the segment from ``s_i`` to ``c``, so

    |s_i − c| = d_i + r      (i = 1, 2, 3)

(the paper's plain fit, :mod:`hil.reference.circle`, puts the point on the beam axis instead).

Solution (derivation in ``firmware/src/rc_centring.h``): with ``e_i = d_i − mean(d)``,
``E = Σ e_i²``, ``P = e_1 e_2 e_3`` and ``T = mean(d) + r`` (so ``|s_i − c| = T + e_i``),

    k T² − 6 P T − W²/12 = 0,   k = 3R² − 2E,   W = 6R² − E,
    √3 cx = (w_2 − w_3) / (2R),   cy = (E − 3 w_1) / (6R),   w_i = 2T e_i + e_i²,

with exactly one positive root when ``k > 0``. The centre is inside sensor ``i``'s cone iff
``R − n_i·c ≥ (T + e_i) cos θ``, i.e. ``(2R² + 2T e_i + e_i² − E/3) / (2R) ≥ (T + e_i) cos θ``.

Outcome codes mirror the firmware's (``rc_types.h``, ``rc_centring.h``), checked in this order:
``RANGE`` (a reading outside the sensor range or the firmware's format limits), ``DEGENERATE``
(``k ≤ 0``: the straight-wall limit and beyond; or a radius or centre component beyond
``fit_max_radius_m``), ``BEAM`` (``r ≤ 0`` or the centre outside a cone: the model does not
apply), else ``OK``.

:func:`nearest_echo_readings_m` generates exact readings of this sensor model for a circle, also
when the centre is outside a cone (then the nearest echo lies on an edge ray of the cone).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.reference.circle import sensor_directions
from ringclimb.hil.robot import UM, Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int32]

log = logging.getLogger(__name__)

# outcome codes, equal to the firmware's return codes
OK = 0
ERR_RANGE = -2
ERR_DEGENERATE = -3
ERR_BEAM = -5

DEFAULT_HALF_ANGLE_DEG = 12.0  # brief §2
DEFAULT_FIT_MAX_RADIUS_M = 1.0  # rc_robot_t.fit_max_radius_um of the default robot
# the firmware's format limits (rc_centring.h): readings in [1, 2^19) µm, R in [2^14, 2^19) µm,
# fit_max_radius in [1, 2^21] µm; outside them every fit is RANGE
READING_LIMIT_UM = 1 << 19
SENSOR_RADIUS_MIN_UM = 1 << 14
SENSOR_RADIUS_LIMIT_UM = 1 << 19
FIT_MAX_LIMIT_UM = 1 << 21


@dataclass(frozen=True)
class BeamConfig:
    """Settings of :func:`beam_fit`."""

    half_angle_deg: float = DEFAULT_HALF_ANGLE_DEG
    fit_max_radius_m: float = DEFAULT_FIT_MAX_RADIUS_M


@dataclass(frozen=True)
class BeamFit:
    """Beam-aware estimates (leading shape ``S``), metres.

    ``dx, dy`` (structure centre in the ring frame) and ``r`` are computed wherever ``k > 0`` and
    the readings are in range, whatever the code (NaN elsewhere), so a test can see where a
    rejected solution lies. ``code`` is the outcome (module constants). ``k_rel = k / R²``
    (``> 0`` needed; ``3`` when centred), ``cone_margin`` (``S + (3,)``) is
    ``cos(angle to the axis) − cos θ`` per sensor (``≥ 0`` inside the cone).
    """

    dx: FloatArray
    dy: FloatArray
    r: FloatArray
    code: IntArray
    k_rel: FloatArray
    cone_margin: FloatArray

    @property
    def ok(self) -> NDArray[np.bool_]:
        return self.code == OK


def beam_fit(robot: Robot, readings_m: ArrayLike, config: BeamConfig | None = None) -> BeamFit:
    """Beam-aware centre and radius from readings ``(..., 3)`` m; see the module docstring."""
    cfg = config or BeamConfig()
    d = np.asarray(readings_m, dtype=np.float64)
    if d.shape[-1:] != (3,):
        raise ValueError(f"readings must have shape (..., 3), got {d.shape}")
    R = robot.sensor_radius_um * UM
    lo = max(robot.sensor_min_um, 1) * UM
    hi = min(robot.sensor_max_um, READING_LIMIT_UM - 1) * UM
    in_range = np.all((d >= lo) & (d <= hi), axis=-1)
    fm_um = cfg.fit_max_radius_m / UM
    if not (
        SENSOR_RADIUS_MIN_UM <= robot.sensor_radius_um < SENSOR_RADIUS_LIMIT_UM
        and 1 <= fm_um <= FIT_MAX_LIMIT_UM
    ):
        in_range = np.zeros(d.shape[:-1], dtype=bool)
    e = d - d.mean(axis=-1, keepdims=True)
    E = np.sum(e * e, axis=-1)
    P = np.prod(e, axis=-1)
    k = 3.0 * R * R - 2.0 * E
    W = 6.0 * R * R - E
    solvable = in_range & (k > 0)
    ks = np.where(solvable, k, 1.0)
    disc = 9.0 * P * P + np.maximum(ks, 0.0) * W * W / 12.0
    sq = np.sqrt(disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        T = np.where(P >= 0, (3.0 * P + sq) / ks, (W * W / 12.0) / (sq - 3.0 * P))
        # one Newton step on the quadratic polishes the last bits
        T = T - (ks * T * T - 6.0 * P * T - W * W / 12.0) / (2.0 * ks * T - 6.0 * P)
    T = np.where(solvable, T, np.nan)
    w = 2.0 * T[..., None] * e + e * e
    cx = (w[..., 1] - w[..., 2]) / (2.0 * np.sqrt(3.0) * R)
    cy = (E - 3.0 * w[..., 0]) / (6.0 * R)
    r = T - d.mean(axis=-1)
    t = T[..., None] + e  # sensor-to-centre distances
    front = (2.0 * R * R + 2.0 * T[..., None] * e + e * e - (E / 3.0)[..., None]) / (2.0 * R)
    with np.errstate(divide="ignore", invalid="ignore"):
        cone_margin = front / t - np.cos(np.deg2rad(cfg.half_angle_deg))
    fm = cfg.fit_max_radius_m
    degenerate = ~(k > 0) | (r > fm) | (np.abs(cx) > fm) | (np.abs(cy) > fm)
    beam = ~(r > 0) | np.any(~(front >= t * np.cos(np.deg2rad(cfg.half_angle_deg))), axis=-1)
    code = np.where(
        ~in_range,
        ERR_RANGE,
        np.where(degenerate, ERR_DEGENERATE, np.where(beam, ERR_BEAM, OK)),
    ).astype(np.int32)
    return BeamFit(dx=cx, dy=cy, r=r, code=code, k_rel=k / (R * R), cone_margin=cone_margin)


def beam_fit_um(robot: Robot, readings_um: ArrayLike, config: BeamConfig | None = None) -> BeamFit:
    """:func:`beam_fit` of readings in µm (integers, as the firmware gets them); results in m."""
    return beam_fit(robot, np.asarray(readings_um, dtype=np.float64) * UM, config)


def distance_readings_m(robot: Robot, centre_m: ArrayLike, radius_m: ArrayLike) -> FloatArray:
    """``|s_i − c| − r`` (m), shape ``(n, 3)``: the model's readings whatever the cone (the exact
    nearest-echo reading only where the centre is inside the cone)."""
    c = np.atleast_2d(np.asarray(centre_m, dtype=np.float64))
    r = np.atleast_1d(np.asarray(radius_m, dtype=np.float64))
    s = robot.sensor_radius_um * UM * sensor_directions(robot)
    return np.linalg.norm(s[None, :, :] - c[:, None, :], axis=-1) - r[:, None]


def nearest_echo_readings_m(
    robot: Robot,
    centre_m: ArrayLike,
    radius_m: ArrayLike,
    half_angle_deg: float = DEFAULT_HALF_ANGLE_DEG,
) -> FloatArray:
    """Exact readings (m) of wide-beam sensors, shape ``(n, 3)``: the distance from each sensor to
    the nearest point of the disc (centre ``c``, radius ``r``) inside its cone.

    The nearest point of a convex disc in a convex cone is the unconstrained nearest point (on the
    segment to the centre, distance ``|s − c| − r``) when the centre direction is inside the cone,
    else it lies on one of the cone's two edge rays: the first intersection of that ray with the
    circle. NaN where the cone holds no part of the disc or the sensor is inside it.
    """
    c = np.atleast_2d(np.asarray(centre_m, dtype=np.float64))
    r = np.atleast_1d(np.asarray(radius_m, dtype=np.float64))[:, None]
    n = sensor_directions(robot)
    s = robot.sensor_radius_um * UM * n
    v = c[:, None, :] - s[None, :, :]  # sensor → centre, (m, 3, 2)
    dist = np.linalg.norm(v, axis=-1)
    axis = -n[None, :, :]
    cos_to_axis = np.sum(v * axis, axis=-1) / np.where(dist > 0, dist, 1.0)
    th = np.deg2rad(half_angle_deg)
    inside = cos_to_axis >= np.cos(th)
    out = np.where(inside, dist - r, np.inf)
    for sign in (-1.0, 1.0):
        a = sign * th
        ca, sa = np.cos(a), np.sin(a)
        ax, ay = axis[..., 0], axis[..., 1]
        u = np.stack([ca * ax - sa * ay, sa * ax + ca * ay], -1)  # the axis turned by ±θ
        b = np.sum(u * v, axis=-1)
        disc = b * b - (dist * dist - r * r)
        hit = np.sqrt(np.where(disc >= 0, disc, np.nan))
        t = b - hit
        ok = ~inside & (disc >= 0) & (t >= 0)
        out = np.where(ok, np.minimum(out, np.where(ok, t, np.inf)), out)
    out = np.where(np.isfinite(out) & (dist > r), out, np.nan)
    return out


def nearest_echo_readings_um(
    robot: Robot,
    centre_m: ArrayLike,
    radius_m: ArrayLike,
    half_angle_deg: float = DEFAULT_HALF_ANGLE_DEG,
) -> FloatArray:
    return nearest_echo_readings_m(robot, centre_m, radius_m, half_angle_deg) / UM


def centre_in_cones(
    robot: Robot, centre_m: ArrayLike, half_angle_deg: float = DEFAULT_HALF_ANGLE_DEG
) -> NDArray[np.bool_]:
    """Whether each centre ``(n, 2)`` lies inside all three sensors' cones, shape ``(n,)``."""
    c = np.atleast_2d(np.asarray(centre_m, dtype=np.float64))
    n = sensor_directions(robot)
    v = c[:, None, :] - robot.sensor_radius_um * UM * n[None, :, :]
    cosang = np.sum(-v * n[None], axis=-1) / np.linalg.norm(v, axis=-1)
    return np.all(cosang >= np.cos(np.deg2rad(half_angle_deg)), axis=-1)
