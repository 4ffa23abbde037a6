"""Pose update (paper step 3) in fixed point against float64, and typed-angle rotations."""

from __future__ import annotations

import numpy as np

from ringclimb.hil.bindings.core import RC_ERR_RANGE, RC_OK, Core, to_q30
from ringclimb.hil.reference.pose import pose_step
from ringclimb.hil.reference.rotation import euler_zyx_deg, random_rotations

Q30 = float(1 << 30)


def test_pose_step_matches_float(core: Core) -> None:
    rng = np.random.default_rng(20)
    n = 50_000
    p_um = rng.integers(-200_000, 200_000, size=(n, 3))
    r = random_rotations(rng, n, 30.0, 180.0)
    r_q30 = to_q30(r)
    steps = np.stack(
        [
            rng.integers(-80_000, 80_000, n),
            rng.integers(-80_000, 80_000, n),
            rng.choice([-1, 1], n) * rng.integers(5_000, 60_000, n),
        ],
        axis=1,
    )
    op, orr, code = core.pose_step_batch(p_um, r_q30, steps)
    assert np.all(code == RC_OK)
    ref_p, ref_r = pose_step(p_um.astype(float), r_q30 / Q30, *steps.T.astype(float))
    assert np.max(np.abs(op - ref_p)) <= 0.5 + 1e-6  # positions: rounded to the µm
    # axes within 3 LSB of Q30, amplified where the old Y axis and the new Z are nearly parallel
    # (X' = Y x Z' / |Y x Z'| divides the 1-LSB rounding of Z' by |Y x Z'|)
    sin_yz = np.linalg.norm(np.cross(r_q30[:, :, 1] / Q30, ref_r[:, :, 2]), axis=1)
    err = np.max(np.abs(orr / Q30 - ref_r), axis=(1, 2))
    assert np.all(err <= 3.0 / Q30 / sin_yz)
    assert np.max(err[sin_yz > 0.5]) <= 3.0 / Q30
    # the new frame is orthonormal to Q30 precision
    rr = orr.astype(float) / Q30
    gram = np.einsum("nki,nkj->nij", rr, rr)
    assert np.max(np.abs(gram - np.eye(3))) <= 8.0 / Q30


def test_pose_step_follows_the_structure_centre(core: Core) -> None:
    """Straight-ahead steps keep the frame; a sideways shift tilts Z toward the new centre."""
    pose = core.pose([0, 0, 450_000], to_q30(np.eye(3)))
    rc, out = core.pose_step(pose, 0, 0, 30_000)
    p, r = Core.pose_arrays(out)
    assert rc == RC_OK and list(p) == [0, 0, 480_000]
    assert np.array_equal(r, to_q30(np.eye(3)))
    rc, out = core.pose_step(pose, 3_000, 0, 30_000)
    p, r = Core.pose_arrays(out)
    assert list(p) == [3_000, 0, 480_000]
    z = r[:, 2] / Q30
    assert np.allclose(z, np.array([3, 0, 30]) / np.hypot(3, 30), atol=2e-9)


def test_pose_step_rejects_out_of_range_steps(core: Core) -> None:
    pose = core.pose([0, 0, 0], to_q30(np.eye(3)))
    for args in [(2_000_000, 0, 30_000), (0, -2_000_000, 30_000), (0, 0, 1_000_001)]:
        assert core.pose_step(pose, *args)[0] == RC_ERR_RANGE
    assert core.pose_step(pose, 0, 0, 0)[0] < 0  # zero step: no direction


def test_euler_rotation_matches_float(core: Core) -> None:
    rng = np.random.default_rng(21)
    n = 100_000
    ang = rng.uniform(-720, 720, size=(n, 3))
    corners = [[a, b, c] for a in (-180, 0, 90) for b in (-90, 0, 90.0) for c in (0, 45, 180)]
    ang[: len(corners)] = np.array(corners)
    udeg = np.rint(ang * 1e6).astype(np.int64)
    got = core.euler_batch(udeg) / Q30
    want = euler_zyx_deg(udeg[:, 0] / 1e6, udeg[:, 1] / 1e6, udeg[:, 2] / 1e6)
    # each angle is held as a binary angle (2^32 per turn: ±0.8 LSB of Q30 of quantisation) and
    # each sin/cos is within 1 LSB; three angles compose to at most 5 LSB (5e-9 rad, 1.4 nm at the
    # 300 mm joint radius)
    assert np.max(np.abs(got - want)) <= 5.0 / Q30
