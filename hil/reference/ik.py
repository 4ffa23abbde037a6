# Matrix names (R, J, L, ...) follow the maths and the firmware, hence:
# ruff: noqa: N803, N806
"""Inverse kinematics, leg Jacobian and contour checks of the 6-6 platform (float64 reference).

Conventions (shared with the firmware):

* A pose is ring B's frame in ring A's frame: position ``p`` (m) and rotation ``R`` whose columns
  are B's axes in A. Every function takes ``p`` of shape ``(..., 3)`` and ``R`` of shape
  ``(..., 3, 3)`` with broadcastable leading (batch) axes; a single pose gives per-leg arrays of
  shape ``(6,)``, ``N`` poses ``(N, 6)``.
* Leg ``i``: ``v_i = p + R b_i − a_i`` with ``a_i = robot.a_m[i]``, ``b_i = robot.b_m[i]`` (the
  integer-µm joint centres in metres); length ``l_i = |v_i|``; unit vector ``u_i = v_i / l_i``
  (from the joint on A to the joint on B).
* Homogenised leg Jacobian, row ``i = [u_i, ((R b_i) × u_i) / ρ]``, ``ρ = robot.joint_radius_m``:
  leg rates ``= J · [v; ω ρ]`` (``v`` velocity of B's origin, ``ω`` angular velocity, both in A).
  Condition number ``σ_max / σ_min`` (2-norm, SVD), ``+inf`` when singular.
* Contour check (:func:`contour_check`): per pose the first failing check, in this priority order:
  stroke (each leg in ``[leg_min, leg_max]``, inclusive), joint angle at ring A
  (``u_i · e_z ≥ cos(limit)``), joint angle at ring B (``u_i · R[:, 2] ≥ cos(limit)``), singular
  (``cond > robot.cond_max``). Within a check the lowest failing leg index wins.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.reference.rotation import random_rotations
from ringclimb.hil.robot import UM, Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

log = logging.getLogger(__name__)

# σ_min at or below this multiple of machine epsilon times σ_max counts as exactly singular
# (condition number reported as +inf): the matrix is singular to working precision.
SINGULAR_RTOL = 16.0 * np.finfo(np.float64).eps


def _as_pose(p: ArrayLike, R: ArrayLike) -> tuple[FloatArray, FloatArray]:
    p_arr = np.asarray(p, dtype=np.float64)
    r_arr = np.asarray(R, dtype=np.float64)
    if p_arr.shape[-1:] != (3,) or r_arr.shape[-2:] != (3, 3):
        raise ValueError(f"pose shapes must be (...,3) and (...,3,3), got {p_arr.shape}, "
                         f"{r_arr.shape}")
    return p_arr, r_arr


def neutral_pose(h_m: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The neutral pose ``p = (0, 0, h)``, ``R = I`` for each height (shape of ``h`` + ``(3,)``)."""
    h = np.asarray(h_m, dtype=np.float64)
    p = np.stack([np.zeros_like(h), np.zeros_like(h), h], axis=-1)
    R = np.broadcast_to(np.eye(3), h.shape + (3, 3)).copy()
    return p, R


def neutral_height_range(robot: Robot) -> tuple[float, float]:
    """Heights ``h`` (m) between which the neutral pose satisfies the stroke limits.

    At the neutral pose leg ``i`` has length ``sqrt(h² + |b_i − a_i|²)`` (joints in the ring
    planes); the range is where every leg is inside ``[leg_min, leg_max]``. For the default robot
    every leg has the same horizontal offset (a 40° chord, 205.2 mm), giving 319.8–542.5 mm.
    """
    d2 = np.sum((robot.b_m - robot.a_m)[:, :2] ** 2, axis=1)
    lo = float(np.sqrt(max((robot.leg_min_um * UM) ** 2 - d2.min(), 0.0)))
    hi2 = (robot.leg_max_um * UM) ** 2 - d2.max()
    hi = float(np.sqrt(hi2)) if hi2 > 0 else float("nan")
    return lo, hi


def leg_vectors(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """``v_i = p + R b_i − a_i`` (m), shape ``(..., 6, 3)``."""
    p_arr, r_arr = _as_pose(p, R)
    rb = np.einsum("...jk,ik->...ij", r_arr, robot.b_m)
    return p_arr[..., None, :] + rb - robot.a_m


def ik(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """Leg lengths ``l_i = |p + R b_i − a_i|`` (m), shape ``(..., 6)``."""
    return np.linalg.norm(leg_vectors(robot, p, R), axis=-1)


def leg_units(robot: Robot, p: ArrayLike, R: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Leg lengths ``(..., 6)`` and unit vectors ``u_i`` ``(..., 6, 3)``."""
    v = leg_vectors(robot, p, R)
    lengths = np.linalg.norm(v, axis=-1)
    return lengths, v / lengths[..., None]


def jacobian(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """Homogenised leg Jacobian, shape ``(..., 6, 6)``: row ``i = [u_i, (R b_i × u_i) / ρ]``.

    ``dl = J · [dp; dθ ρ]`` for the multiplicative update ``R ← exp([dθ]×) R`` (``dθ`` in A).
    """
    p_arr, r_arr = _as_pose(p, R)
    _, u = leg_units(robot, p_arr, r_arr)
    rb = np.einsum("...jk,ik->...ij", r_arr, robot.b_m)
    rho = robot.joint_radius_m
    return np.concatenate([u, np.cross(rb, u) / rho], axis=-1)


def singular_values(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """Singular values of the homogenised Jacobian, descending, shape ``(..., 6)``."""
    return np.linalg.svd(jacobian(robot, p, R), compute_uv=False)


def condition_from_singular_values(s: FloatArray) -> FloatArray:
    """``σ_max / σ_min`` over the last axis; ``+inf`` where ``σ_min ≤ SINGULAR_RTOL · σ_max``."""
    smax = s[..., 0]
    smin = s[..., -1]
    singular = smin <= SINGULAR_RTOL * smax
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = smax / np.where(singular, 1.0, smin)
    return np.where(singular, np.inf, cond)


def condition_number(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """2-norm condition number of the homogenised Jacobian, ``(...)``; ``+inf`` if singular."""
    return condition_from_singular_values(singular_values(robot, p, R))


class ContourCode(IntEnum):
    """Result of the contour check, in priority order (the first failing check is reported)."""

    OK = 0
    TOO_SHORT = 1  # a leg shorter than leg_min
    TOO_LONG = 2  # a leg longer than leg_max
    JOINT_A = 3  # angle between a leg and ring A's normal above max_joint_angle_deg
    JOINT_B = 4  # angle between a leg and ring B's normal above max_joint_angle_deg
    SINGULAR = 5  # condition number above robot.cond_max (leg index −1)


# The firmware's guard (firmware/src/rc_ik.h) certifies cond < cond_max with a bound that is loose
# by up to 6^(1/16) ≈ 1.12: an oracle must accept a firmware SINGULAR verdict where the reference
# condition number lies in [cond_max / FIRMWARE_GUARD_SLACK, cond_max].
FIRMWARE_GUARD_SLACK = 6.0 ** (1.0 / 16.0)


@dataclass(frozen=True)
class ContourResult:
    """Contour check of a batch of poses (leading shape ``S``; ``S == ()`` for a single pose).

    ``code`` and ``leg`` are the verdict (``leg`` is 0-based, −1 for OK and SINGULAR). Margins are
    positive when the check passes: ``stroke_margin_m = min(l − leg_min, leg_max − l)``,
    ``cos_a_margin = u·e_z − cos(limit)``, ``cos_b_margin = u·R[:, 2] − cos(limit)``,
    ``cond_margin = cond_max − cond``.
    """

    code: IntArray  # S
    leg: IntArray  # S
    lengths_m: FloatArray  # S + (6,)
    stroke_margin_m: FloatArray  # S + (6,)
    cos_a: FloatArray  # S + (6,), u_i · e_z
    cos_b: FloatArray  # S + (6,), u_i · R[:, 2]
    cos_a_margin: FloatArray  # S + (6,)
    cos_b_margin: FloatArray  # S + (6,)
    cond: FloatArray  # S
    cond_margin: FloatArray  # S

    @property
    def ok(self) -> NDArray[np.bool_]:
        return self.code == ContourCode.OK

    @property
    def angle_a_deg(self) -> FloatArray:
        return np.rad2deg(np.arccos(np.clip(self.cos_a, -1.0, 1.0)))

    @property
    def angle_b_deg(self) -> FloatArray:
        return np.rad2deg(np.arccos(np.clip(self.cos_b, -1.0, 1.0)))


def _first_failure(fail: NDArray[np.bool_]) -> tuple[NDArray[np.bool_], IntArray]:
    """Whether any leg fails (``S``) and the lowest failing leg index (``S``, −1 if none)."""
    anyf = fail.any(axis=-1)
    idx = np.where(anyf, np.argmax(fail, axis=-1), -1)
    return anyf, idx.astype(np.int64)


def contour_check(robot: Robot, p: ArrayLike, R: ArrayLike) -> ContourResult:
    """Stroke, joint-angle and singularity checks of each pose (see the module docstring)."""
    p_arr, r_arr = _as_pose(p, R)
    lengths, u = leg_units(robot, p_arr, r_arr)
    lmin = robot.leg_min_um * UM
    lmax = robot.leg_max_um * UM
    cos_lim = float(np.cos(np.deg2rad(robot.max_joint_angle_deg)))
    cos_a = u[..., 2]
    cos_b = np.einsum("...ik,...k->...i", u, r_arr[..., :, 2])
    cond = condition_number(robot, p_arr, r_arr)

    short = lengths < lmin
    long_ = lengths > lmax
    stroke_any, stroke_leg = _first_failure(short | long_)
    a_any, a_leg = _first_failure(cos_a < cos_lim)
    b_any, b_leg = _first_failure(cos_b < cos_lim)
    singular = cond > robot.cond_max

    shape = lengths.shape[:-1]
    code = np.full(shape, ContourCode.OK, dtype=np.int64)
    leg = np.full(shape, -1, dtype=np.int64)
    # Fill from lowest to highest priority so that higher priorities overwrite.
    code = np.where(singular, ContourCode.SINGULAR, code)
    code = np.where(b_any, ContourCode.JOINT_B, code)
    leg = np.where(b_any, b_leg, leg)
    code = np.where(a_any, ContourCode.JOINT_A, code)
    leg = np.where(a_any, a_leg, leg)
    stroke_is_short = np.take_along_axis(short, np.maximum(stroke_leg, 0)[..., None], axis=-1)[
        ..., 0
    ]
    code = np.where(
        stroke_any, np.where(stroke_is_short, ContourCode.TOO_SHORT, ContourCode.TOO_LONG), code
    )
    leg = np.where(stroke_any, stroke_leg, leg)

    return ContourResult(
        code=code,
        leg=leg,
        lengths_m=lengths,
        stroke_margin_m=np.minimum(lengths - lmin, lmax - lengths),
        cos_a=cos_a,
        cos_b=cos_b,
        cos_a_margin=cos_a - cos_lim,
        cos_b_margin=cos_b - cos_lim,
        cond=cond,
        cond_margin=robot.cond_max - cond,
    )


@dataclass(frozen=True)
class WorkspaceSpec:
    """Ranges of :func:`random_workspace_poses` (metres, degrees); defaults of the brief."""

    xy_max_m: float = 0.060
    z_min_m: float = 0.300
    z_max_m: float = 0.560
    max_tilt_deg: float = 15.0
    max_yaw_deg: float = 20.0


def random_workspace_poses(
    robot: Robot, rng: np.random.Generator, n: int, spec: WorkspaceSpec | None = None
) -> tuple[FloatArray, FloatArray]:
    """``n`` poses in and around the workspace: ``p`` ``(n, 3)``, ``R`` ``(n, 3, 3)``.

    ``x, y`` uniform in ``±xy_max`` (±60 mm), ``z`` uniform in ``[z_min, z_max]`` (300–560 mm,
    which brackets the neutral range 319.8–542.5 mm of the default robot by ~20 mm at each end),
    ``R = T · Rz(yaw)`` with a tilt ``T`` of uniform azimuth and angle uniform in 0–15° and yaw
    uniform in ±20° (see :func:`hil.reference.rotation.random_rotations`).

    Measured on the default robot (10⁶ poses, seeds 0 and 1): 29.8 % pass the contour check;
    31.1 % fail as too short, 30.8 % too long (a 15° tilt moves the joints of a 300 mm ring by
    up to ±78 mm, so strongly tilted poses fit only mid-stroke), 2.0 % on the joint angle at A,
    6.4 % at B, none on the singularity guard. The condition number of the valid poses is
    2.48 (min) / 3.37 (median) / 3.85 (p99) / 3.99 (max).
    """
    spec = spec or WorkspaceSpec()
    del robot  # the ranges are in spec; kept in the signature so scenario robots can tailor it
    xy = rng.uniform(-spec.xy_max_m, spec.xy_max_m, size=(n, 2))
    z = rng.uniform(spec.z_min_m, spec.z_max_m, size=(n, 1))
    p = np.concatenate([xy, z], axis=1)
    R = random_rotations(rng, n, spec.max_tilt_deg, spec.max_yaw_deg)
    return p, R
