"""The paper's 91-coordinate multibody model: constraints, analytic φ_q, Newton FK, rank test."""

from __future__ import annotations

import numpy as np

from ringclimb.hil.reference.bench import valid_workspace_poses
from ringclimb.hil.reference.fk import FKConfig, fk_batch, joint_positions_b, perturb_poses
from ringclimb.hil.reference.ik import ik, random_workspace_poses
from ringclimb.hil.reference.multibody import (
    N_CONSTRAINTS,
    N_COORDS,
    N_DRIVING,
    N_KINEMATIC,
    N_NORMALISATION,
    constraint_jacobian,
    constraints,
    cylinder_body,
    euler_jacobian,
    fk_multibody,
    jacobian_singular_values,
    pose_from_q,
    q_from_pose,
    rank_deficient,
    rod_body,
    solve,
)
from ringclimb.hil.reference.rotation import euler_zyx_deg, quat_to_matrix
from ringclimb.hil.robot import DEFAULT_ROBOT, evenly_spaced_robot

AGREE_TOL_M = 1e-9


def test_counts_are_square() -> None:
    assert (N_KINEMATIC, N_DRIVING, N_NORMALISATION) == (72, 6, 13)
    assert N_COORDS == N_CONSTRAINTS == 91
    assert [cylinder_body(i) for i in range(6)] == [1, 3, 5, 7, 9, 11]
    assert [rod_body(i) for i in range(6)] == [2, 4, 6, 8, 10, 12]


def test_ik_configuration_satisfies_every_constraint() -> None:
    robot = DEFAULT_ROBOT
    p, R = random_workspace_poses(robot, np.random.default_rng(31), 100)
    q, lengths = q_from_pose(robot, p, R)
    assert q.shape == (100, 91) and np.allclose(lengths, ik(robot, p, R), atol=0, rtol=0)
    assert np.max(np.abs(constraints(robot, q, lengths))) <= 1e-15 * 8
    p2, R2 = pose_from_q(q)
    assert np.max(np.abs(p2 - p)) == 0 and np.max(np.abs(R2 - R)) <= 1e-15 * 4
    # cylinders sit on ring A's joints, rods on ring B's, cylinder and rod axes along the leg
    rb = joint_positions_b(robot, p, R)
    qq = q.reshape(100, 13, 7)
    for i in range(6):
        c, r = cylinder_body(i), rod_body(i)
        assert np.max(np.abs(qq[:, c, :3] - robot.a_m[i])) == 0
        assert np.max(np.abs(qq[:, r, :3] - rb[:, i])) <= 1e-15
        axis = quat_to_matrix(qq[:, c, 3:])[:, :, 2]
        v = rb[:, i] - robot.a_m[i]
        assert np.max(np.abs(axis - v / lengths[:, i : i + 1])) <= 1e-15 * 4


def test_euler_jacobian_matches_finite_differences() -> None:
    rng = np.random.default_rng(32)
    e = rng.normal(size=4)  # not normalised: the form is differentiated exactly everywhere
    s = rng.normal(size=3)
    G = euler_jacobian(e, s)
    h = 1e-6
    fd = np.stack(
        [(quat_to_matrix(e + h * d) @ s - quat_to_matrix(e - h * d) @ s) / (2 * h)
         for d in np.eye(4)],
        axis=1,
    )
    assert np.max(np.abs(G - fd)) <= 1e-9  # quadratic form: central differences are exact
    # Euler's theorem for the homogeneous quadratic form: G e = 2 A(e) s
    assert np.max(np.abs(G @ e - 2 * quat_to_matrix(e) @ s)) <= 1e-14


def test_constraint_jacobian_matches_finite_differences() -> None:
    robot = DEFAULT_ROBOT
    p, R = random_workspace_poses(robot, np.random.default_rng(33), 3)
    q, lengths = q_from_pose(robot, p, R)
    # off the constraint manifold too: perturb every coordinate
    q = q + np.random.default_rng(34).normal(scale=1e-2, size=q.shape)
    Jq = constraint_jacobian(robot, q)
    assert Jq.shape == (3, 91, 91)
    h = 1e-6
    eye = np.eye(91)
    for k in range(3):
        fd = np.stack(
            [(constraints(robot, q[k] + h * d, lengths[k]) - constraints(robot, q[k] - h * d,
                                                                          lengths[k])) / (2 * h)
             for d in eye],
            axis=1,
        )
        # constraints are polynomials of degree ≤ 4 in q: truncation ~h² ~ 1e-12, rounding ~1e-10
        assert np.max(np.abs(Jq[k] - fd)) <= 1e-8


def test_multibody_fk_agrees_with_compact_fk() -> None:
    robot = DEFAULT_ROBOT
    rng = np.random.default_rng(35)
    p, R = valid_workspace_poses(robot, rng, 60)
    lengths = ik(robot, p, R)
    ps, Rs = perturb_poses(rng, p, R, 0.01, 2.0)
    mb = fk_multibody(robot, lengths, ps, Rs)
    assert mb.converged.all() and np.median(mb.iterations) <= 5
    compact = fk_batch(robot, lengths, ps, Rs, FKConfig(tol_m=1e-12))
    assert compact.converged.all()
    pm, Rm = mb.pose
    d = joint_positions_b(robot, pm, Rm) - joint_positions_b(robot, compact.p, compact.R)
    assert np.linalg.norm(d, axis=-1).max() <= AGREE_TOL_M
    d = joint_positions_b(robot, pm, Rm) - joint_positions_b(robot, p, R)
    assert np.linalg.norm(d, axis=-1).max() <= AGREE_TOL_M
    # the converged q is a consistent configuration with the commanded legs
    assert np.max(np.abs(constraints(robot, mb.q, lengths))) < 1e-12
    assert np.max(np.abs(ik(robot, pm, Rm) - lengths)) < 1e-12


def test_multibody_solve_single_case() -> None:
    robot = DEFAULT_ROBOT
    p, R = np.array([0.01, -0.02, 0.45]), euler_zyx_deg(4, -3, 12)
    q0, _ = q_from_pose(robot, np.array([0.0, 0.0, 0.44]), np.eye(3))
    res = solve(robot, ik(robot, p, R), q0)
    assert res.q.shape == (91,) and bool(res.converged) and res.residual < 1e-12
    pm, Rm = res.pose
    assert np.max(np.abs(pm - p)) <= 1e-12 and np.max(np.abs(Rm - R)) <= 1e-12


def test_rank_evenly_spaced_layout_singular_at_every_pose() -> None:
    even = evenly_spaced_robot()
    p, R = random_workspace_poses(even, np.random.default_rng(36), 100)
    assert np.all(rank_deficient(even, p, R))
    s = jacobian_singular_values(even, p, R)
    assert np.max(s[:, -1] / s[:, 0]) <= 1e-14  # zero to rounding


def test_rank_default_robot_full_at_every_valid_pose() -> None:
    robot = DEFAULT_ROBOT
    p, R = valid_workspace_poses(robot, np.random.default_rng(37), 300)
    assert not np.any(rank_deficient(robot, p, R))
    s = jacobian_singular_values(robot, p, R)
    assert np.min(s[:, -1] / s[:, 0]) >= 1e-3  # eight orders above the rank tolerance
    # near and at the torsional singularity (yaw 90°, neutral height)
    z = np.array([0.0, 0.0, 0.43])
    assert not rank_deficient(robot, z, euler_zyx_deg(0, 0, 89.99))
    assert rank_deficient(robot, z, euler_zyx_deg(0, 0, 90))
