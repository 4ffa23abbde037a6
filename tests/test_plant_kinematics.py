"""The free ring goes where its legs put it: the plant's FK against the float64 IK and FK."""

# ruff: noqa: N806

from __future__ import annotations

import numpy as np
import pytest

from ringclimb.hil.plant import Plant, PlantConfig
from ringclimb.hil.plant.kinematics import PoseSolver, swapped
from ringclimb.hil.plant.structures import Bend, StraightTube
from ringclimb.hil.reference.bench import valid_workspace_poses
from ringclimb.hil.reference.fk import fk, joint_positions_b
from ringclimb.hil.reference.ik import ik
from ringclimb.hil.reference.rotation import (
    euler_zyx_deg,
    random_small_rotations,
    rotation_angle_deg,
)
from ringclimb.hil.robot import DEFAULT_ROBOT

ROBOT = DEFAULT_ROBOT


def test_fast_solver_agrees_with_the_reference_fk() -> None:
    rng = np.random.default_rng(7)
    p, R = valid_workspace_poses(ROBOT, rng, 300)
    L = ik(ROBOT, p, R)
    seed_p = p + rng.normal(scale=5e-4, size=p.shape)
    seed_R = random_small_rotations(rng, 300, 0.1) @ R
    fast = PoseSolver(ROBOT)
    for i in range(300):
        a = fast.solve(L[i], seed_p[i], seed_R[i])
        b = fk(ROBOT, L[i], seed_p[i], seed_R[i])
        assert a.ok and bool(b.ok)
        assert np.max(np.abs(a.p - b.p)) < 1e-12
        assert np.max(np.abs(a.R - b.R)) < 1e-12
        err = np.linalg.norm(joint_positions_b(ROBOT, a.p, a.R) - joint_positions_b(ROBOT, p[i],
                                                                                    R[i]), axis=1)
        assert err.max() < 1e-9


def test_swapped_robot_gives_the_same_legs_for_the_inverse_pose() -> None:
    rng = np.random.default_rng(8)
    p, R = valid_workspace_poses(ROBOT, rng, 100)
    Rt = np.swapaxes(R, 1, 2)
    pa = -np.einsum("nij,nj->ni", Rt, p)
    assert np.allclose(ik(swapped(ROBOT), pa, Rt), ik(ROBOT, p, R), atol=1e-15)
    s = PoseSolver(swapped(ROBOT)).solve(ik(ROBOT, p[0], R[0]), pa[0] + 1e-3, Rt[0])
    assert s.ok and np.allclose(s.p, pa[0], atol=1e-10)


def test_solver_reports_failures_instead_of_jumping() -> None:
    solver = PoseSolver(ROBOT)
    p, R = np.array([0.0, 0.0, 0.45]), np.eye(3)
    L = ik(ROBOT, p, R)
    far = solver.solve(L + 0.05, p, R)  # legs 50 mm longer in one step
    assert not far.ok and "too far" in far.reason
    assert np.array_equal(far.p, p)
    bad = solver.solve(np.full(6, 5.0), p, R)
    assert not bad.ok


@pytest.mark.parametrize("solver", ["fast", "reference"])
def test_plant_places_ring_b_by_fk_from_ik_lengths(solver: str) -> None:
    """Release B, command the IK lengths of a known pose of B in A: B ends there to 1e-9 m."""
    plant = Plant(StraightTube(), PlantConfig(fk_solver=solver))
    L0 = plant.legs.position_m.copy()
    for _ in range(31):
        plant.step(0.02, L0, (False, True))
    target_p = np.array([0.004, -0.003, 0.40])
    target_R = euler_zyx_deg(1.0, -0.8, 2.0)
    L = ik(ROBOT, target_p, target_R)  # float: no quantisation, to test the placement itself
    for _ in range(200):
        plant.step(0.02, L, (False, True))
    p, R = plant.truth().b_in_a
    assert np.max(np.abs(p - target_p)) < 1e-9
    assert float(rotation_angle_deg(R @ target_R.T)) < 1e-7
    assert np.allclose(plant.legs.position_m, L, atol=0)
    assert plant.monitor.count == 0
    # ring A did not move
    pA, RA = plant.pose(0)
    assert np.allclose(pA, [0, 0, 0.5], atol=1e-15) and np.allclose(RA, np.eye(3), atol=1e-15)


def test_plant_places_ring_a_by_fk_from_ring_b() -> None:
    """B clamped, A released: the pose of A in B follows the swapped joint sets."""
    plant = Plant(Bend())
    L0 = plant.legs.position_m.copy()
    for _ in range(31):
        plant.step(0.02, L0, (True, False))
    pB0, RB0 = plant.pose(1)
    a_in_b_p = np.array([0.002, 0.001, -0.39])
    a_in_b_R = euler_zyx_deg(-0.5, 0.7, -1.0)
    L = ik(swapped(ROBOT), a_in_b_p, a_in_b_R)
    for _ in range(200):
        plant.step(0.02, L, (True, False))
    p, R = plant.truth().a_in_b
    assert np.max(np.abs(p - a_in_b_p)) < 1e-9
    assert float(rotation_angle_deg(R @ a_in_b_R.T)) < 1e-7
    assert plant.relative_pose()[0] == pytest.approx(p)  # only B holds: the pose of A in B
    pB, RB = plant.pose(1)
    assert np.array_equal(pB, pB0) and np.array_equal(RB, RB0)


def test_ring_axes_stay_orthonormal_over_many_role_changes() -> None:
    plant = Plant(StraightTube())
    L0 = plant.legs.position_m.copy()
    hi = ik(ROBOT, np.array([0.001, 0.0, 0.45]), np.eye(3))
    for cycle in range(6):
        free = 1 if cycle % 2 == 0 else 0
        rel = [False, False]
        rel[free] = True
        target = hi if free == 1 else L0
        for _ in range(31):
            plant.step(0.02, plant.legs.position_m.copy(), tuple(rel))
        for _ in range(250):
            plant.step(0.02, target, tuple(rel))
        for _ in range(31):
            plant.step(0.02, target, (False, False))
    for r in range(2):
        _, R = plant.pose(r)
        assert np.max(np.abs(R.T @ R - np.eye(3))) < 1e-14
    assert plant.monitor.count == 0
