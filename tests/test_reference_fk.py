"""Compact 6-DOF forward kinematics (Newton–Raphson) against the IK, and its assembly check."""

from __future__ import annotations

import time

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb.hil.reference.bench import valid_workspace_poses
from ringclimb.hil.reference.fk import (
    FKConfig,
    det_sign,
    fk,
    fk_batch,
    joint_positions_b,
    perturb_poses,
    same_assembly,
)
from ringclimb.hil.reference.ik import contour_check, ik
from ringclimb.hil.reference.rotation import euler_zyx_deg, rotation_angle_deg
from ringclimb.hil.robot import DEFAULT_ROBOT

POSE_TOL_M = 1e-8  # ring-B joint centres after convergence to 1e-9 m on the legs (cond ≤ 4)
MIRROR_Z = np.diag([1.0, 1.0, -1.0])


def _joint_error(p: np.ndarray, R: np.ndarray, p_ref: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    d = joint_positions_b(DEFAULT_ROBOT, p, R) - joint_positions_b(DEFAULT_ROBOT, p_ref, R_ref)
    return np.linalg.norm(d, axis=-1).max(axis=-1)


def test_fk_round_trip_2000_poses_seeded_1cm_2deg_away() -> None:
    robot = DEFAULT_ROBOT
    rng = np.random.default_rng(21)
    p, R = valid_workspace_poses(robot, rng, 3000)
    lengths = ik(robot, p, R)
    ps, Rs = perturb_poses(rng, p, R, 0.01, 2.0)
    assert np.allclose(np.linalg.norm(ps - p, axis=1), 0.01, atol=1e-12)
    assert np.allclose(rotation_angle_deg(Rs @ np.swapaxes(R, 1, 2)), 2.0, atol=1e-9)
    res = fk_batch(robot, lengths, ps, Rs)
    err = _joint_error(res.p, res.R, p, R)
    success = res.converged & res.same_assembly & (err <= POSE_TOL_M)
    assert success.mean() >= 0.999, success.mean()
    assert np.median(res.iterations) <= 4
    assert np.all(res.residual[res.converged] < 1e-9)
    # the returned pose really has the commanded legs
    assert np.max(np.abs(ik(robot, res.p, res.R) - lengths)[res.converged]) < 1e-9


def test_fk_10000_solves_well_under_30_s() -> None:
    robot = DEFAULT_ROBOT
    rng = np.random.default_rng(22)
    p, R = valid_workspace_poses(robot, rng, 10_000)
    ps, Rs = perturb_poses(rng, p, R, 0.01, 2.0)
    t0 = time.perf_counter()
    res = fk_batch(robot, ik(robot, p, R), ps, Rs)
    assert time.perf_counter() - t0 < 30.0
    assert res.ok.mean() >= 0.999


def test_fk_single_matches_batch_and_exact_seed_takes_no_step() -> None:
    robot = DEFAULT_ROBOT
    rng = np.random.default_rng(23)
    p, R = valid_workspace_poses(robot, rng, 20)
    lengths = ik(robot, p, R)
    ps, Rs = perturb_poses(rng, p, R, 0.01, 2.0)
    batch = fk_batch(robot, lengths, ps, Rs)
    for k in range(0, 20, 5):
        one = fk(robot, lengths[k], ps[k], Rs[k])
        assert one.iterations == batch.iterations[k] and bool(one.ok)
        assert np.max(np.abs(one.p - batch.p[k])) <= 1e-15
    exact = fk(robot, lengths[0], p[0], R[0])
    assert exact.iterations == 0 and exact.converged and exact.same_assembly


def test_fk_flags_newton_crossing_a_singularity() -> None:
    """Constructed wrong-assembly case near the torsional singularity (yaw ≈ 90°).

    The true pose (z 430 mm, yaw 89°) and its partner beyond the singularity (yaw ≈ 91°) have the
    same six legs. From a seed on the true pose's side (z 400 mm, yaw 88°, det J of the same sign),
    Newton converges to the partner: only 2.4 cm and 3° away from the seed, so the distance bounds
    pass, but det J changes sign, and the result is flagged.
    """
    robot = DEFAULT_ROBOT
    p_true, R_true = np.array([0.0, 0.0, 0.43]), euler_zyx_deg(0, 0, 89)
    p_seed, R_seed = np.array([0.0, 0.0, 0.40]), euler_zyx_deg(0, 0, 88)
    assert det_sign(robot, p_seed, R_seed) == det_sign(robot, p_true, R_true)
    res = fk(robot, ik(robot, p_true, R_true), p_seed, R_seed)
    assert res.converged
    assert _joint_error(res.p, res.R, p_true, R_true) > 1e-3  # a different configuration
    assert np.linalg.norm(res.p - p_seed) < 0.1
    assert rotation_angle_deg(res.R @ R_seed.T) < 20.0
    assert det_sign(robot, res.p, res.R) != det_sign(robot, p_seed, R_seed)
    assert not res.same_assembly and not res.ok


def test_same_assembly_rejects_mirror_image_and_far_seeds() -> None:
    robot = DEFAULT_ROBOT
    p, R = np.array([0.02, -0.01, 0.45]), euler_zyx_deg(3, -2, 10)
    pm, Rm = MIRROR_Z @ p, MIRROR_Z @ R @ MIRROR_Z
    # the mirror image through ring A's plane has the same legs and the opposite det J
    assert np.max(np.abs(ik(robot, pm, Rm) - ik(robot, p, R))) <= 1e-15
    assert det_sign(robot, pm, Rm) == -det_sign(robot, p, R)
    assert not same_assembly(robot, p, R, pm, Rm)
    assert same_assembly(robot, p, R, p + 0.05, euler_zyx_deg(3, -2, 25))
    assert not same_assembly(robot, p, R, p + [0, 0, 0.101], R)  # 10 cm bound
    assert not same_assembly(robot, p, R, p, euler_zyx_deg(3, -2, 31))  # 20° bound
    # Newton from a seed below ring A lands on the mirror image: converged, but not accepted
    res = fk(robot, ik(robot, p, R), np.array([0.02, -0.01, -0.10]), R)
    assert res.converged and res.p[2] < 0 and not res.same_assembly
    # a stale seed 25 cm below the pose: converged to the right pose, but not certifiable
    res = fk(robot, ik(robot, p, R), np.array([0.02, -0.01, 0.20]), R)
    assert res.converged and np.max(np.abs(res.p - p)) < 1e-9 and not res.same_assembly


def test_fk_unreachable_lengths_do_not_converge() -> None:
    robot = DEFAULT_ROBOT
    # legs 1 and 2 meet ring B 104 mm apart and ring A 459 mm apart: 1.5 m and 0.38 m is
    # impossible by the triangle inequality
    lengths = np.array([0.45, 1.5, 0.38, 0.45, 0.45, 0.45])
    res = fk(robot, lengths, np.array([0.0, 0.0, 0.43]), np.eye(3), FKConfig(max_iter=20))
    assert not res.converged and not res.ok and res.iterations <= 20


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-0.06, 0.06), st.floats(-0.06, 0.06), st.floats(0.33, 0.53),
    st.floats(-10, 10), st.floats(-10, 10), st.floats(-20, 20),
    st.floats(0.0, 0.02), st.floats(0.0, 4.0), st.integers(0, 2**32 - 1),
)
def test_fk_inverts_ik(x: float, y: float, z: float, roll: float, pitch: float, yaw: float,
                       dist: float, ang: float, seed: int) -> None:
    robot = DEFAULT_ROBOT
    p, R = np.array([x, y, z]), euler_zyx_deg(roll, pitch, yaw)
    if not contour_check(robot, p, R).ok:
        return
    ps, Rs = perturb_poses(np.random.default_rng(seed), p[None], R[None], dist, ang)
    res = fk(robot, ik(robot, p, R), ps[0], Rs[0])
    assert res.ok and res.iterations <= 6
    assert _joint_error(res.p, res.R, p, R) <= POSE_TOL_M
