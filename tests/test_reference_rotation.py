"""float64 rotation helpers: Z-Y-X Euler angles, Rodrigues, Euler parameters, random rotations."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb.hil.reference.rotation import (
    axis_angle_deg,
    euler_zyx_deg,
    matrix_to_euler_zyx_deg,
    matrix_to_quat,
    matrix_to_rotvec,
    quat_to_matrix,
    random_rotations,
    random_small_rotations,
    rotation_angle_deg,
    rotvec_to_matrix,
    skew,
)

TOL = 1e-14  # dimensionless matrix entries


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_euler_zyx_matches_elementary_product_per_pose() -> None:
    rng = np.random.default_rng(1)
    ang = rng.uniform(-180, 180, size=(200, 3))
    R = euler_zyx_deg(ang[:, 0], ang[:, 1], ang[:, 2])
    assert R.shape == (200, 3, 3)
    for k, (roll, pitch, yaw) in enumerate(ang):
        ref = _rz(math.radians(yaw)) @ _ry(math.radians(pitch)) @ _rx(math.radians(roll))
        assert np.max(np.abs(R[k] - ref)) <= TOL
    assert euler_zyx_deg(10.0, 20.0, 30.0).shape == (3, 3)
    # yaw alone turns x toward y
    assert np.allclose(euler_zyx_deg(0, 0, 90) @ [1, 0, 0], [0, 1, 0], atol=TOL)


def test_euler_zyx_inverse_round_trip() -> None:
    rng = np.random.default_rng(2)
    ang = rng.uniform([-180, -89, -180], [180, 89, 180], size=(1000, 3))
    roll, pitch, yaw = matrix_to_euler_zyx_deg(euler_zyx_deg(ang[:, 0], ang[:, 1], ang[:, 2]))
    assert np.max(np.abs(np.stack([roll, pitch, yaw], 1) - ang)) <= 1e-9  # degrees


def test_rodrigues_round_trip_including_small_and_near_pi_angles() -> None:
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(600, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate(
        [rng.uniform(0, np.pi - 1e-6, 400), np.geomspace(1e-12, 1e-3, 100),
         np.pi - np.geomspace(1e-9, 1e-3, 100)]
    )
    th = axes * angles[:, None]
    R = rotvec_to_matrix(th)
    assert np.max(np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3))) <= 1e-15 * 8
    assert np.allclose(np.linalg.det(R), 1.0, atol=1e-14)
    assert np.max(np.abs(np.einsum("nij,nj->ni", R, axes) - axes)) <= 1e-15 * 8  # axis fixed
    th2 = matrix_to_rotvec(R)
    # through the quaternion (Shepperd pivoting) the vector is exact to rounding, near π too
    err = np.linalg.norm(th2 - th, axis=1)
    assert np.max(err) <= 1e-14  # rad
    assert np.max(np.abs(rotation_angle_deg(R) - np.rad2deg(angles))) <= 1e-12  # deg


def test_rodrigues_small_angle_matches_first_order() -> None:
    th = np.array([1e-9, -2e-9, 3e-9])
    assert np.max(np.abs(rotvec_to_matrix(th) - (np.eye(3) + skew(th)))) <= 1e-17 * 100


def test_quaternion_round_trip_and_matrix_form() -> None:
    rng = np.random.default_rng(4)
    q = rng.normal(size=(1000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q *= np.sign(q[:, :1])
    R = quat_to_matrix(q)
    assert np.max(np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3))) <= 1e-14
    assert np.max(np.abs(matrix_to_quat(R) - q)) <= 1e-14
    # Euler parameters of a rotation vector: e0 = cos(θ/2), e = sin(θ/2) axis
    e = matrix_to_quat(axis_angle_deg([0, 0, 1], 60.0))
    assert np.allclose(e, [math.cos(math.pi / 6), 0, 0, math.sin(math.pi / 6)], atol=TOL)


def test_random_rotations_respect_tilt_and_yaw_bounds() -> None:
    rng = np.random.default_rng(5)
    R = random_rotations(rng, 5000, 15.0, 20.0)
    tilt = np.rad2deg(np.arccos(np.clip(R[:, 2, 2], -1, 1)))
    assert tilt.max() <= 15.0 + 1e-9 and tilt.max() > 14.0
    # R = T Rz(yaw) with T the pure tilt taking z to R[:, 2]: recover yaw from T^T R
    n = R[:, :, 2]
    axis = np.cross([0.0, 0.0, 1.0], n)
    T = axis_angle_deg(axis, tilt)
    Z = np.swapaxes(T, 1, 2) @ R
    assert np.max(np.abs(Z[:, 2, :2])) <= 1e-12 and np.max(np.abs(Z[:, :2, 2])) <= 1e-12
    yaw = np.rad2deg(np.arctan2(Z[:, 1, 0], Z[:, 0, 0]))
    assert np.abs(yaw).max() <= 20.0 + 1e-9 and np.abs(yaw).max() > 19.0
    rel = random_small_rotations(rng, 100, 2.0)
    assert np.max(np.abs(rotation_angle_deg(rel) - 2.0)) <= 1e-9


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-180, 180), st.floats(-89.9, 89.9), st.floats(-180, 180),
)
def test_euler_matrix_is_proper_rotation_and_round_trips(roll: float, pitch: float,
                                                         yaw: float) -> None:
    R = euler_zyx_deg(roll, pitch, yaw)
    assert np.max(np.abs(R @ R.T - np.eye(3))) <= 1e-14
    R2 = rotvec_to_matrix(matrix_to_rotvec(R))
    assert np.max(np.abs(R2 - R)) <= 1e-14
    R3 = quat_to_matrix(matrix_to_quat(R))
    assert np.max(np.abs(R3 - R)) <= 1e-14


def test_euler_inverse_at_gimbal_lock() -> None:
    for pitch in (90.0, -90.0):
        R = euler_zyx_deg(0.0, pitch, 35.0)
        roll, p, yaw = matrix_to_euler_zyx_deg(R)
        assert abs(p - pitch) <= 1e-6 and roll == 0.0
        assert np.max(np.abs(euler_zyx_deg(roll, p, yaw) - R)) <= 1e-12
