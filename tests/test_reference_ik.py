"""float64 IK, homogenised Jacobian, condition number and contour check of the 6-6 platform."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb.hil.reference.ik import (
    ContourCode,
    WorkspaceSpec,
    condition_number,
    contour_check,
    ik,
    jacobian,
    leg_vectors,
    neutral_height_range,
    neutral_pose,
    random_workspace_poses,
)
from ringclimb.hil.reference.rotation import euler_zyx_deg, rot_z, rotvec_to_matrix
from ringclimb.hil.robot import DEFAULT_ROBOT, UM, Robot, evenly_spaced_robot

LEN_TOL_M = 1e-12  # float64 leg lengths of the same formula, different evaluation order


def _poses(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    return random_workspace_poses(DEFAULT_ROBOT, np.random.default_rng(seed), n)


def test_ik_matches_a_plain_per_pose_loop() -> None:
    robot = DEFAULT_ROBOT
    p, R = _poses(500, 11)
    lengths = ik(robot, p, R)
    assert lengths.shape == (500, 6)
    a = [[x * 1e-6 for x in row] for row in robot.a_um.tolist()]
    b = [[x * 1e-6 for x in row] for row in robot.b_um.tolist()]
    for k in range(len(p)):
        Rk = R[k].tolist()
        for i in range(6):
            v = [
                p[k][c] + sum(Rk[c][j] * b[i][j] for j in range(3)) - a[i][c] for c in range(3)
            ]
            assert abs(math.sqrt(sum(x * x for x in v)) - lengths[k, i]) <= LEN_TOL_M
    # a single pose gives per-leg arrays of shape (6,)
    assert ik(robot, p[0], R[0]).shape == (6,)
    assert leg_vectors(robot, p[0], R[0]).shape == (6, 3)


def test_neutral_pose_lengths_and_height_range() -> None:
    robot = DEFAULT_ROBOT
    d = np.linalg.norm((robot.b_m - robot.a_m)[:, :2], axis=1)
    # every leg spans a 40° chord: 2 · 300 mm · sin 20° = 205.2 mm (to the µm rounding)
    assert np.max(np.abs(d - 0.6 * math.sin(math.radians(20)))) <= 2 * UM
    for h in (0.32, 0.43, 0.54):
        p, R = neutral_pose(h)
        assert np.max(np.abs(ik(robot, p, R) - np.hypot(h, d))) <= LEN_TOL_M
    lo, hi = neutral_height_range(robot)
    assert abs(lo - 0.3198) <= 1e-3 and abs(hi - 0.5425) <= 1e-3
    for h, code in ((lo - 1e-6, ContourCode.TOO_SHORT), (lo + 1e-6, ContourCode.OK),
                    (hi - 1e-6, ContourCode.OK), (hi + 1e-6, ContourCode.TOO_LONG)):
        assert contour_check(robot, *neutral_pose(h)).code == code, h


def test_jacobian_matches_finite_differences_of_ik() -> None:
    robot = DEFAULT_ROBOT
    rho = robot.joint_radius_m
    p, R = _poses(40, 12)
    J = jacobian(robot, p, R)
    assert J.shape == (40, 6, 6)
    h = 1e-6  # m, and rad·ρ for the angular columns
    fd = np.zeros_like(J)
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = h
        fd[:, :, k] = (ik(robot, p + dp, R) - ik(robot, p - dp, R)) / (2 * h)
        dth = np.zeros(3)
        dth[k] = h / rho
        fd[:, :, 3 + k] = (
            ik(robot, p, rotvec_to_matrix(dth) @ R) - ik(robot, p, rotvec_to_matrix(-dth) @ R)
        ) / (2 * h)
    # central differences: truncation ~h²·|l''| ~ 1e-12, rounding ~eps·l/h ~ 1e-10
    assert np.max(np.abs(J - fd)) <= 1e-8


def test_condition_number_matches_numpy_and_flags_singular_layout() -> None:
    robot = DEFAULT_ROBOT
    p, R = _poses(200, 13)
    cond = condition_number(robot, p, R)
    assert np.allclose(cond, np.linalg.cond(jacobian(robot, p, R)), rtol=1e-12)
    # the evenly spaced layout is singular everywhere; at the neutral pose exactly
    even = evenly_spaced_robot()
    assert np.isinf(condition_number(even, *neutral_pose(0.45)))
    assert np.all(condition_number(even, p, R) > 1e12)
    # torsional singularity of the default robot: yaw 90° at the neutral height
    assert np.isinf(condition_number(robot, np.array([0, 0, 0.43]), euler_zyx_deg(0, 0, 90)))


def _contour_loop(robot: Robot, p: np.ndarray, R: np.ndarray) -> tuple[int, int]:
    """The contour check written as the firmware loops it, for one pose."""
    lmin, lmax = robot.leg_min_um * UM, robot.leg_max_um * UM
    c = math.cos(math.radians(robot.max_joint_angle_deg))
    v = leg_vectors(robot, p, R)
    lengths = [float(np.linalg.norm(x)) for x in v]
    u = [x / n for x, n in zip(v, lengths, strict=True)]
    for i in range(6):
        if lengths[i] < lmin:
            return ContourCode.TOO_SHORT, i
        if lengths[i] > lmax:
            return ContourCode.TOO_LONG, i
    for i in range(6):
        if u[i][2] < c:
            return ContourCode.JOINT_A, i
    for i in range(6):
        if float(u[i] @ R[:, 2]) < c:
            return ContourCode.JOINT_B, i
    if np.linalg.cond(jacobian(robot, p, R)) > robot.cond_max:
        return ContourCode.SINGULAR, -1
    return ContourCode.OK, -1


def test_contour_check_matches_the_loop_and_its_margins() -> None:
    # a tight cond_max so that every code occurs in the sample
    robot = dataclasses.replace(DEFAULT_ROBOT, cond_max=3.5)
    p, R = random_workspace_poses(
        robot, np.random.default_rng(14), 3000, WorkspaceSpec(max_tilt_deg=25, max_yaw_deg=40)
    )
    res = contour_check(robot, p, R)
    for k in range(len(p)):
        assert (res.code[k], res.leg[k]) == _contour_loop(robot, p[k], R[k]), k
    assert set(np.unique(res.code)) == {c.value for c in ContourCode}
    ok = (
        (res.stroke_margin_m.min(-1) >= 0) & (res.cos_a_margin.min(-1) >= 0)
        & (res.cos_b_margin.min(-1) >= 0) & (res.cond_margin >= 0)
    )
    assert np.array_equal(ok, res.ok)
    assert np.all(res.angle_a_deg[res.ok] <= robot.max_joint_angle_deg + 1e-9)


def test_contour_check_priorities_on_constructed_poses() -> None:
    robot = DEFAULT_ROBOT
    # stroke before joint angles: too short and tilted 30° → TOO_SHORT
    r = contour_check(robot, np.array([0, 0, 0.30]), euler_zyx_deg(30, 0, 0))
    assert r.code == ContourCode.TOO_SHORT
    # a sideways shift tilts the legs at A and B alike; at A first
    r = contour_check(robot, np.array([0.20, 0, 0.40]), np.eye(3))
    assert r.code == ContourCode.JOINT_A and r.cos_a_margin.min() < 0 and r.cos_b_margin.min() < 0
    # B pitched 14° and shifted back: the legs stay within A's cone and leave B's
    r = contour_check(robot, np.array([-0.04, 0.0, 0.40]), euler_zyx_deg(0, 14, 0))
    assert (r.code, r.leg) == (ContourCode.JOINT_B, 0)
    assert r.cos_a_margin.min() > 0 and r.stroke_margin_m.min() > 0
    # the evenly spaced layout at its neutral pose passes stroke and angles, then is singular
    r = contour_check(evenly_spaced_robot(), *neutral_pose(0.45))
    assert (r.code, r.leg) == (ContourCode.SINGULAR, -1) and np.isinf(r.cond)
    # batches of any leading shape
    p, R = _poses(12, 15)
    r = contour_check(robot, p.reshape(3, 4, 3), R.reshape(3, 4, 3, 3))
    assert r.code.shape == (3, 4) and r.lengths_m.shape == (3, 4, 6)


def test_random_workspace_poses_ranges_and_pass_fraction() -> None:
    robot = DEFAULT_ROBOT
    p, R = _poses(50_000, 16)
    assert np.abs(p[:, :2]).max() <= 0.060 and p[:, 2].min() >= 0.300 and p[:, 2].max() <= 0.560
    tilt = np.rad2deg(np.arccos(np.clip(R[:, 2, 2], -1, 1)))
    assert tilt.max() <= 15.0 + 1e-9
    res = contour_check(robot, p, R)
    frac = res.ok.mean()
    assert 0.25 <= frac <= 0.35, frac  # docstring: about 30 %
    # the valid workspace is far from singular: the guard never decides
    assert not np.any(res.code == ContourCode.SINGULAR)
    assert res.cond[res.ok].max() < 5.0


MIRROR = np.diag([1.0, -1.0, 1.0])
MIRROR_LEGS = [1, 0, 5, 4, 3, 2]  # α and β are symmetric about the x axis: legs pair up


@st.composite
def poses(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    f = st.floats
    p = np.array([draw(f(-0.06, 0.06)), draw(f(-0.06, 0.06)), draw(f(0.30, 0.56))])
    R = euler_zyx_deg(draw(f(-15, 15)), draw(f(-15, 15)), draw(f(-20, 20)))
    return p, R


@settings(max_examples=300, deadline=None)
@given(poses())
def test_ik_mirror_symmetry_of_the_layout(pose: tuple[np.ndarray, np.ndarray]) -> None:
    """Mirroring the pose in A's xz plane permutes the legs (exact: the µm rounding is odd)."""
    p, R = pose
    lengths = ik(DEFAULT_ROBOT, p, R)
    mirrored = ik(DEFAULT_ROBOT, MIRROR @ p, MIRROR @ R @ MIRROR)
    assert np.max(np.abs(mirrored - lengths[MIRROR_LEGS])) <= 1e-15 * 4


@settings(max_examples=300, deadline=None)
@given(poses())
def test_ik_threefold_symmetry_to_the_micrometre(pose: tuple[np.ndarray, np.ndarray]) -> None:
    """Turning the pose by 120° about A's z shifts the legs by two; exact up to the µm rounding of
    the joint centres (each off its ideal place by ≤ 0.5 µm per axis)."""
    p, R = pose
    Z = rot_z(math.radians(120))
    lengths = ik(DEFAULT_ROBOT, p, R)
    turned = ik(DEFAULT_ROBOT, Z @ p, Z @ R @ Z.T)
    assert np.max(np.abs(turned - np.roll(lengths, 2))) <= 3 * UM


@settings(max_examples=300, deadline=None)
@given(poses())
def test_ik_invariant_under_swapping_the_rings(pose: tuple[np.ndarray, np.ndarray]) -> None:
    """A in B's frame is (−Rᵀp, Rᵀ); with the rings' joints swapped the legs are the same."""
    p, R = pose
    robot = DEFAULT_ROBOT
    swapped = dataclasses.replace(robot, alpha_deg=robot.beta_deg, beta_deg=robot.alpha_deg)
    lengths = ik(robot, p, R)
    assert np.max(np.abs(ik(swapped, -R.T @ p, R.T) - lengths)) <= 1e-15 * 4
