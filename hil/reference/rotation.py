# Matrix names (R, J, L, ...) follow the maths and the firmware, hence:
# ruff: noqa: N803, N806
"""Rotations for the float64 references (numpy, vectorised over leading axes).

Conventions (shared with the firmware, brief §2):

* A rotation matrix ``R`` has as columns the axes of the rotated frame expressed in the reference
  frame (for a pose: ring B's axes in ring A's frame).
* Angles typed by a person are intrinsic Z-Y-X in degrees: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
* Rotation vectors (Rodrigues) ``θ = angle · axis`` in radians; ``exp([θ]×)`` is
  :func:`rotvec_to_matrix`. The FK update is left-multiplicative, ``R ← exp([δθ]×) R``, so ``δθ``
  is expressed in the reference (ring A) frame.
* Euler parameters (unit quaternions) are scalar first, ``e = (e0, e1, e2, e3)``, and map to a
  matrix with the homogeneous quadratic form of Haug,
  ``A(e) = (e0² − eᵀe) I + 2 e eᵀ + 2 e0 [e]×`` (vector part ``e = (e1, e2, e3)``), which equals the
  usual rotation matrix for unit ``e``; :mod:`hil.reference.multibody` differentiates this form.

Every function accepts any number of leading (batch) axes: ``(3,)`` → ``(3, 3)``,
``(N, 3)`` → ``(N, 3, 3)`` and so on.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# Below this rotation angle (rad) the Rodrigues coefficients switch to their Taylor series.
_SMALL_ANGLE_RAD = 1e-4


def skew(v: ArrayLike) -> FloatArray:
    """The cross-product matrix ``[v]×`` (``[v]× w = v × w``), shape ``(..., 3, 3)``."""
    v = np.asarray(v, dtype=np.float64)
    z = np.zeros(v.shape[:-1], dtype=np.float64)
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [
            np.stack([z, -w, y], axis=-1),
            np.stack([w, z, -x], axis=-1),
            np.stack([-y, x, z], axis=-1),
        ],
        axis=-2,
    )


def rot_x(angle_rad: ArrayLike) -> FloatArray:
    """Rotation about x by ``angle_rad`` (any shape ``S`` → ``S + (3, 3)``)."""
    a = np.asarray(angle_rad, dtype=np.float64)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2
    )


def rot_y(angle_rad: ArrayLike) -> FloatArray:
    """Rotation about y by ``angle_rad`` (any shape ``S`` → ``S + (3, 3)``)."""
    a = np.asarray(angle_rad, dtype=np.float64)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def rot_z(angle_rad: ArrayLike) -> FloatArray:
    """Rotation about z by ``angle_rad`` (any shape ``S`` → ``S + (3, 3)``)."""
    a = np.asarray(angle_rad, dtype=np.float64)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


def euler_zyx_deg(roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike) -> FloatArray:
    """``R = Rz(yaw) · Ry(pitch) · Rx(roll)`` from degrees (intrinsic Z-Y-X).

    Inputs broadcast against each other; scalars give ``(3, 3)``, arrays of shape ``(N,)`` give
    ``(N, 3, 3)``.
    """
    r, p, y = np.broadcast_arrays(
        np.deg2rad(np.asarray(roll, dtype=np.float64)),
        np.deg2rad(np.asarray(pitch, dtype=np.float64)),
        np.deg2rad(np.asarray(yaw, dtype=np.float64)),
    )
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def matrix_to_euler_zyx_deg(R: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Inverse of :func:`euler_zyx_deg`: ``(roll, pitch, yaw)`` in degrees, pitch in [−90°, 90°].

    At gimbal lock (|pitch| = 90°) roll is set to 0 and the whole rotation about z goes to yaw.
    """
    R = np.asarray(R, dtype=np.float64)
    sp = np.clip(-R[..., 2, 0], -1.0, 1.0)
    pitch = np.arcsin(sp)
    cp = np.hypot(R[..., 0, 0], R[..., 1, 0])
    lock = cp < 1e-12
    yaw_lock = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    yaw = np.where(lock, yaw_lock, np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    roll = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    return np.rad2deg(roll), np.rad2deg(pitch), np.rad2deg(yaw)


def rotvec_to_matrix(theta: ArrayLike) -> FloatArray:
    """Rodrigues: ``exp([θ]×) = I + sin|θ|/|θ| [θ]× + (1 − cos|θ|)/|θ|² [θ]×²``, ``(..., 3, 3)``."""
    th = np.asarray(theta, dtype=np.float64)
    a2 = np.einsum("...i,...i->...", th, th)
    a = np.sqrt(a2)
    small = a < _SMALL_ANGLE_RAD
    safe_a = np.where(small, 1.0, a)
    c1 = np.where(small, 1.0 - a2 / 6.0 + a2 * a2 / 120.0, np.sin(safe_a) / safe_a)
    c2 = np.where(small, 0.5 - a2 / 24.0 + a2 * a2 / 720.0, (1.0 - np.cos(safe_a)) / (safe_a**2))
    K = skew(th)
    eye = np.broadcast_to(np.eye(3), K.shape)
    return eye + c1[..., None, None] * K + c2[..., None, None] * (K @ K)


def matrix_to_quat(R: ArrayLike) -> FloatArray:
    """Unit Euler parameters ``(e0, e1, e2, e3)`` of a rotation matrix, with ``e0 ≥ 0``.

    Shepperd's method: the largest of the four diagonal combinations is used as the pivot, so the
    result is accurate for every rotation, including angles near π.
    """
    R = np.asarray(R, dtype=np.float64)
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    tr = m00 + m11 + m22
    # 4·e_k² for k = 0..3
    d = np.stack([1.0 + tr, 1.0 + 2 * m00 - tr, 1.0 + 2 * m11 - tr, 1.0 + 2 * m22 - tr], axis=-1)
    k = np.argmax(d, axis=-1)
    s21 = R[..., 2, 1] - R[..., 1, 2]
    s02 = R[..., 0, 2] - R[..., 2, 0]
    s10 = R[..., 1, 0] - R[..., 0, 1]
    a01 = R[..., 0, 1] + R[..., 1, 0]
    a02 = R[..., 0, 2] + R[..., 2, 0]
    a12 = R[..., 1, 2] + R[..., 2, 1]
    # 4·e_k·e_j for each pivot k (rows) and component j (columns)
    cand = np.stack(
        [
            np.stack([d[..., 0], s21, s02, s10], axis=-1),
            np.stack([s21, d[..., 1], a01, a02], axis=-1),
            np.stack([s02, a01, d[..., 2], a12], axis=-1),
            np.stack([s10, a02, a12, d[..., 3]], axis=-1),
        ],
        axis=-2,
    )
    row = np.take_along_axis(cand, k[..., None, None], axis=-2)[..., 0, :]
    dk = np.take_along_axis(d, k[..., None], axis=-1)[..., 0]
    q = row / (2.0 * np.sqrt(dk))[..., None]
    q = q * np.where(q[..., 0] < 0.0, -1.0, 1.0)[..., None]
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_to_matrix(e: ArrayLike) -> FloatArray:
    """``A(e) = (e0² − eᵀe) I + 2 e eᵀ + 2 e0 [e]×`` (a rotation for unit ``e``), ``(..., 3, 3)``.
    """
    e = np.asarray(e, dtype=np.float64)
    e0 = e[..., 0]
    v = e[..., 1:]
    vv = np.einsum("...i,...i->...", v, v)
    eye = np.eye(3)
    return (
        (e0 * e0 - vv)[..., None, None] * eye
        + 2.0 * v[..., :, None] * v[..., None, :]
        + 2.0 * e0[..., None, None] * skew(v)
    )


def matrix_to_rotvec(R: ArrayLike) -> FloatArray:
    """Inverse Rodrigues: rotation vector of angle in [0, π], shape ``(..., 3)``.

    Computed through the unit quaternion (``θ = 2 atan2(|e|, e0) · e/|e|``), accurate near 0 and π.
    """
    q = matrix_to_quat(R)
    v = q[..., 1:]
    n = np.linalg.norm(v, axis=-1)
    ang = 2.0 * np.arctan2(n, q[..., 0])
    small = n < 1e-12
    # For tiny angles θ ≈ 2 e / e0 (e0 ≈ 1).
    scale = np.where(small, 2.0 / np.where(small, q[..., 0], 1.0), ang / np.where(small, 1.0, n))
    return v * scale[..., None]


def rotation_angle_deg(R: ArrayLike) -> FloatArray:
    """Rotation angle of ``R`` in degrees, in [0, 180] (accurate for small angles)."""
    return np.rad2deg(np.linalg.norm(matrix_to_rotvec(R), axis=-1))


def axis_angle_deg(axis: ArrayLike, angle_deg: ArrayLike) -> FloatArray:
    """Rotation about ``axis`` (normalised here) by ``angle_deg``; broadcasting, ``(..., 3, 3)``."""
    ax = np.asarray(axis, dtype=np.float64)
    ax = ax / np.linalg.norm(ax, axis=-1, keepdims=True)
    ang = np.deg2rad(np.asarray(angle_deg, dtype=np.float64))
    return rotvec_to_matrix(ax * ang[..., None])


def random_unit_vectors(rng: np.random.Generator, n: int) -> FloatArray:
    """``n`` directions uniform on the unit sphere, shape ``(n, 3)``."""
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def random_rotations(
    rng: np.random.Generator, n: int, max_tilt_deg: float, max_yaw_deg: float
) -> FloatArray:
    """``n`` rotations ``R = T · Rz(yaw)``, shape ``(n, 3, 3)``.

    ``T`` tilts about a horizontal axis of uniform azimuth by an angle uniform in
    ``[0, max_tilt_deg]``, so the angle between the rotated z axis ``R[:, 2]`` and z is exactly
    the tilt; ``yaw`` is uniform in ``[−max_yaw_deg, max_yaw_deg]`` (the twist about the rotated
    frame's own normal).
    """
    az = rng.uniform(0.0, 2.0 * np.pi, size=n)
    axis = np.stack([np.cos(az), np.sin(az), np.zeros(n)], axis=1)
    tilt = rng.uniform(0.0, max_tilt_deg, size=n)
    yaw = rng.uniform(-max_yaw_deg, max_yaw_deg, size=n)
    return axis_angle_deg(axis, tilt) @ rot_z(np.deg2rad(yaw))


def random_small_rotations(rng: np.random.Generator, n: int, angle_deg: float) -> FloatArray:
    """``n`` rotations by exactly ``angle_deg`` about uniformly random axes, ``(n, 3, 3)``."""
    return axis_angle_deg(random_unit_vectors(rng, n), np.full(n, angle_deg))
