"""Fixed-point IK and contour condition against the float64 reference.

Every comparison runs the reference on exactly the pose the firmware holds (position in µm,
rotation in Q30), so the only differences are the firmware's own arithmetic.
"""

from __future__ import annotations

import numpy as np
import pytest

from ringclimb.hil.bindings.core import (
    RC_ERR_JOINT_A,
    RC_ERR_JOINT_B,
    RC_ERR_LEG_LONG,
    RC_ERR_LEG_SHORT,
    RC_ERR_SINGULAR,
    RC_OK,
    Core,
    to_q30,
)
from ringclimb.hil.reference.ik import (
    ContourCode,
    condition_number,
    contour_check,
    ik,
    random_workspace_poses,
)
from ringclimb.hil.reference.rotation import euler_zyx_deg, random_rotations
from ringclimb.hil.robot import UM, Robot, evenly_spaced_robot

Q30 = float(1 << 30)
TOL_UM = 1.0
GUARD_LOOSENESS = 6.0 ** (1.0 / 16.0)  # documented in rc_ik.h

FW_TO_REF = {
    RC_OK: ContourCode.OK,
    RC_ERR_LEG_SHORT: ContourCode.TOO_SHORT,
    RC_ERR_LEG_LONG: ContourCode.TOO_LONG,
    RC_ERR_JOINT_A: ContourCode.JOINT_A,
    RC_ERR_JOINT_B: ContourCode.JOINT_B,
    RC_ERR_SINGULAR: ContourCode.SINGULAR,
}


def held_pose(
    p_m: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Quantise float poses as the firmware holds them; return (p_um, r_q30, p_m', r')."""
    p_um = np.rint(p_m / UM).astype(np.int64)
    r_q30 = to_q30(r)
    return p_um, r_q30, p_um * UM, r_q30 / Q30


def fw_codes(code: np.ndarray) -> np.ndarray:
    return np.vectorize(lambda c: int(FW_TO_REF[int(c)]))(code)


def test_robot_definitions_agree(core: Core, robot: Robot) -> None:
    assert np.array_equal(core.a_um(), robot.a_um)
    assert np.array_equal(core.b_um(), robot.b_um)
    assert core.robot.leg_min_um == robot.leg_min_um
    assert core.robot.leg_max_um == robot.leg_max_um
    assert core.robot.joint_angle_max_mdeg == round(robot.max_joint_angle_deg * 1000)
    assert core.robot.cond_max == robot.cond_max
    assert core.robot.sensor_radius_um == robot.sensor_radius_um


def test_ik_100k_random_poses(core: Core, robot: Robot) -> None:
    rng = np.random.default_rng(30)
    n = 100_000
    p_m, r = random_workspace_poses(robot, rng, n)
    p_um, r_q30, p_h, r_h = held_pose(p_m, r)
    len_um, len_q8, code, leg = core.ik_batch(p_um, r_q30)
    ref = contour_check(robot, p_h, r_h)
    ref_um = ref.lengths_m / UM
    err = np.abs(len_um - ref_um)
    assert err.max() <= TOL_UM, err.max()
    assert np.abs(len_q8 / 256.0 - ref_um).max() <= 0.01
    assert np.mean(len_um == np.rint(ref_um)) >= 0.99

    # verdicts: identical wherever the pose is not within rounding of a limit
    cos_tol = 1e-8
    clear = (
        np.all(np.abs(ref.stroke_margin_m) > 1e-8, axis=1)
        & np.all(np.abs(ref.cos_a_margin) > cos_tol, axis=1)
        & np.all(np.abs(ref.cos_b_margin) > cos_tol, axis=1)
        & ~((ref.cond > robot.cond_max / GUARD_LOOSENESS) & (ref.cond <= robot.cond_max))
    )
    assert clear.mean() > 0.999
    got = fw_codes(code)
    assert np.array_equal(got[clear], ref.code[clear])
    assert np.array_equal(leg[clear], ref.leg[clear])
    # the whole mix of verdicts is exercised
    for c in (
        ContourCode.OK,
        ContourCode.TOO_SHORT,
        ContourCode.TOO_LONG,
        ContourCode.JOINT_A,
        ContourCode.JOINT_B,
    ):
        assert np.sum(got == c) > 100, c
    # never accept what the reference refuses, never refuse a valid pose outside the guard band
    assert not np.any((got == ContourCode.OK) & (ref.code != ContourCode.OK))
    valid = (ref.code == ContourCode.OK) & (ref.cond < robot.cond_max / GUARD_LOOSENESS)
    assert np.all(got[valid] == ContourCode.OK)


def test_ik_extreme_positions_and_rotations(core: Core, robot: Robot) -> None:
    """Any rotation and positions up to the 2 m format limit: lengths stay exact."""
    rng = np.random.default_rng(31)
    n = 20_000
    p_m = rng.uniform(-2.0, 2.0, size=(n, 3))
    r = random_rotations(rng, n, 180.0, 180.0)
    p_um, r_q30, p_h, r_h = held_pose(p_m, r)
    r_q30 = np.clip(r_q30, -(1 << 30), 1 << 30)
    len_um, _, _, _ = core.ik_batch(p_um, r_q30)
    ref_um = ik(robot, p_h, r_q30 / Q30) / UM
    assert np.abs(len_um - ref_um).max() <= TOL_UM


def neutral(z_um: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p = np.stack([np.zeros_like(z_um), np.zeros_like(z_um), z_um], axis=1)
    r = np.broadcast_to(to_q30(np.eye(3)), (len(z_um), 3, 3))
    return p, r


def test_stroke_limits_exact_at_the_boundary(core: Core, robot: Robot) -> None:
    """Sweep the neutral height across both stroke limits µm by µm."""
    a, b = robot.a_m, robot.b_m
    horiz = np.linalg.norm((b - a)[:, :2], axis=1).max()  # all legs are alike here
    for limit, code in ((robot.leg_min_um, RC_ERR_LEG_SHORT), (robot.leg_max_um, RC_ERR_LEG_LONG)):
        z0 = np.sqrt((limit * UM) ** 2 - horiz**2) / UM
        z = np.arange(int(z0) - 5, int(z0) + 6)
        p, r = neutral(z)
        len_um, len_q8, got, _ = core.ik_batch(p, r)
        ref = contour_check(robot, p * UM, r / Q30)
        lens = ref.lengths_m / UM
        inside = np.all((lens >= robot.leg_min_um) & (lens <= robot.leg_max_um), axis=1)
        assert not np.any((got == RC_OK) & ~inside), "firmware accepted a leg outside the stroke"
        assert np.any(got == RC_OK) and np.any(got == code)


def test_joint_angle_limit_sweep(core: Core, robot: Robot) -> None:
    """Shift ring B sideways until legs lean past 40°: verdicts flip where the reference's do."""
    x_um = np.arange(0, 250_001, 50)
    p = np.stack([x_um, np.zeros_like(x_um), np.full_like(x_um, 360_000)], axis=1)
    r = np.broadcast_to(to_q30(np.eye(3)), (len(x_um), 3, 3))
    _, _, got, leg = core.ik_batch(p, r)
    ref = contour_check(robot, p * UM, r / Q30)
    clear = np.all(np.abs(ref.cos_a_margin) > 1e-8, 1) & np.all(np.abs(ref.cos_b_margin) > 1e-8, 1)
    assert np.array_equal(fw_codes(got)[clear], ref.code[clear])
    assert np.any(got == RC_ERR_JOINT_A) or np.any(got == RC_ERR_JOINT_B)


def test_joint_angle_limit_is_configurable(core: Core) -> None:
    pose = core.pose([40_000, 0, 450_000], to_q30(np.eye(3)))
    assert core.ik(pose).code == RC_OK
    try:
        assert core.set_limit("joint_angle_max_mdeg", 20_000) == RC_OK
        res = core.ik(pose)
        assert res.code in (RC_ERR_JOINT_A, RC_ERR_JOINT_B)
        assert core.set_limit("joint_angle_max_mdeg", 95_000) < 0  # out of its domain
    finally:
        core.set_limit("joint_angle_max_mdeg", 40_000)


def test_singularity_guard_is_conservative_on_a_yaw_sweep(core: Core, robot: Robot) -> None:
    """Twisting ring B about its axis drives the platform into singularity; the guard must refuse
    before the reference's condition number reaches cond_max, and not much earlier."""
    yaw = np.linspace(-120.0, 120.0, 4801)
    r_f = euler_zyx_deg(0.0, 0.0, yaw)
    p_m = np.broadcast_to(np.array([0.0, 0.0, 0.45]), (len(yaw), 3))
    p_um, r_q30, p_h, r_h = held_pose(p_m, r_f)
    cond = condition_number(robot, p_h, r_h)
    verdict = np.array([core.guard(core.pose(p_um[i], r_q30[i])) for i in range(len(yaw))])
    ok = verdict == RC_OK
    assert np.all(cond[ok] < robot.cond_max)
    assert np.all(ok[cond < robot.cond_max / GUARD_LOOSENESS])
    assert np.any(~ok) and np.any(ok), "the sweep must cross the threshold"


def test_singularity_guard_random_poses_near_and_far(core: Core, robot: Robot) -> None:
    rng = np.random.default_rng(32)
    n = 20_000
    p_m = np.concatenate([rng.uniform(-0.1, 0.1, (n, 2)), rng.uniform(0.25, 0.6, (n, 1))], axis=1)
    r = random_rotations(rng, n, 40.0, 180.0)
    p_um, r_q30, p_h, r_h = held_pose(p_m, r)
    cond = condition_number(robot, p_h, r_h)
    verdict = np.array([core.guard(core.pose(p_um[i], r_q30[i])) for i in range(n)])
    ok = verdict == RC_OK
    assert np.all(cond[ok] < robot.cond_max)
    assert np.all(ok[cond < robot.cond_max / GUARD_LOOSENESS])
    assert 0.01 < ok.mean() < 0.999


@pytest.mark.parametrize("cond_max", [5, 20, 200, 1000])
def test_singularity_guard_any_threshold(core: Core, robot: Robot, cond_max: int) -> None:
    rng = np.random.default_rng(cond_max)
    n = 3000
    p_m = np.concatenate([rng.uniform(-0.1, 0.1, (n, 2)), rng.uniform(0.3, 0.55, (n, 1))], axis=1)
    r = random_rotations(rng, n, 30.0, 180.0)
    p_um, r_q30, p_h, r_h = held_pose(p_m, r)
    cond = condition_number(robot, p_h, r_h)
    try:
        core.set_limit("cond_max", cond_max)
        ok = np.array([core.guard(core.pose(p_um[i], r_q30[i])) == RC_OK for i in range(n)])
    finally:
        core.set_limit("cond_max", int(robot.cond_max))
    assert np.all(cond[ok] < cond_max)
    assert np.all(ok[cond < cond_max / GUARD_LOOSENESS])


@pytest.mark.parametrize(
    ("offset_m", "tilt_deg", "yaw_deg"), [(0.01, 3.0, 10.0), (0.02, 5.0, 60.0), (0.1, 25.0, 180.0)]
)
def test_singularity_guard_refuses_at_the_threshold_just_below_the_condition(
    core: Core, robot: Robot, offset_m: float, tilt_deg: float, yaw_deg: float
) -> None:
    """Each pose against the largest integer threshold its condition number reaches (cond_max =
    floor(cond) <= cond): the guard must refuse it, whichever of its stages would decide (small
    tilts, as in a climb, are where the coarse first stage decides), and accept it with a
    threshold comfortably above."""
    rng = np.random.default_rng(34)
    n = 3000
    p_m = np.concatenate(
        [rng.uniform(-offset_m, offset_m, (n, 2)), rng.uniform(0.3, 0.55, (n, 1))], axis=1
    )
    r = random_rotations(rng, n, tilt_deg, yaw_deg)
    p_um, r_q30, p_h, r_h = held_pose(p_m, r)
    cond = condition_number(robot, p_h, r_h)
    sel = np.flatnonzero((cond >= 2.0) & (cond < 500.0))
    assert sel.size > 500
    below = np.floor(cond[sel]).astype(int)
    refused = np.zeros(sel.size, bool)
    accepted_above = np.zeros(sel.size, bool)
    saved = core.robot.cond_max
    try:
        for c in np.unique(below):
            idx = np.flatnonzero(below == c)
            core.robot.cond_max = int(c)
            refused[idx] = [
                core.guard(core.pose(p_um[sel[i]], r_q30[sel[i]])) == RC_ERR_SINGULAR for i in idx
            ]
            core.robot.cond_max = min(1000, int(2 * c + 2))
            accepted_above[idx] = [
                core.guard(core.pose(p_um[sel[i]], r_q30[sel[i]])) == RC_OK for i in idx
            ]
    finally:
        core.robot.cond_max = saved
    assert np.all(refused), cond[sel][~refused]
    assert np.all(accepted_above), cond[sel][~accepted_above]


def test_evenly_spaced_layout_is_always_singular(core: Core) -> None:
    even = evenly_spaced_robot()
    saved_a, saved_b = core.a_um(), core.b_um()
    try:
        for i in range(6):
            for c in range(3):
                core.robot.a_um[i][c] = int(even.a_um[i, c])
                core.robot.b_um[i][c] = int(even.b_um[i, c])
        rng = np.random.default_rng(33)
        p_m, r = random_workspace_poses(even, rng, 2000)
        p_um, r_q30, _, _ = held_pose(p_m, r)
        verdict = [core.guard(core.pose(p_um[i], r_q30[i])) for i in range(len(p_um))]
        assert all(v == RC_ERR_SINGULAR for v in verdict)
    finally:
        for i in range(6):
            for c in range(3):
                core.robot.a_um[i][c] = int(saved_a[i, c])
                core.robot.b_um[i][c] = int(saved_b[i, c])


def test_ik_rejects_poses_outside_the_format(core: Core) -> None:
    eye = to_q30(np.eye(3))
    for p in ([2_000_001, 0, 0], [0, -2_000_001, 0], [0, 0, 2**31 - 1]):
        assert core.ik(core.pose(p, eye)).code < 0
    bad = eye.copy()
    bad[0, 0] = (1 << 30) + 1
    assert core.ik(core.pose([0, 0, 450_000], bad)).code < 0
