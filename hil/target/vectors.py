"""Input vectors of the kernel records: random ones plus the edges, and a synthetic climb.

The generators mirror the distributions of ``tests/test_core_*.py`` (random poses, readings and
angles, plus the edges those tests sweep: limits, degenerate inputs, wrap-around, format bounds);
:func:`kernel_vectors` gives every kernel's.  :func:`synthetic_climb` chains control intervals
up a straight tube, computed with the host core, for the target to recompute.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.bindings.core import RC_OK, Core, to_q30
from ringclimb.hil.reference.circle import sensor_directions
from ringclimb.hil.reference.ik import random_workspace_poses
from ringclimb.hil.reference.rotation import euler_zyx_deg, random_rotations
from ringclimb.hil.robot import UM, Robot
from ringclimb.hil.target.kernels import I32, Kind, host_outputs


def _u64_words(x: NDArray[np.uint64]) -> I32:
    return np.ascontiguousarray(x, dtype="<u8").view("<i4").reshape(-1, 2).astype(np.int32)


def _i64_words(x: NDArray[np.int64], per_item: int) -> I32:
    a = np.ascontiguousarray(x, dtype="<i8").reshape(-1, per_item)
    return a.view("<i4").reshape(a.shape[0], 2 * per_item).astype(np.int32)


# ---------------------------------------------------------------------------------- vectors


def tube_readings_um(
    robot: Robot, centre_um: NDArray[np.floating], radius_um: NDArray[np.floating]
) -> NDArray[np.int64]:
    """Readings (µm, rounded) of the three beams hitting a circle of the given centre (n, 2) and
    radius (n,) in the ring plane, as tests/test_core_fit.py computes them (nearest root)."""
    e = sensor_directions(robot)  # (3, 2)
    s = robot.sensor_radius_um * UM
    c = np.asarray(centre_um, float) * UM
    r = np.asarray(radius_um, float) * UM
    ce = c @ e.T  # (n, 3)
    cc = np.sum(c**2, axis=1)[:, None]
    rho = ce + np.sqrt(np.maximum(ce**2 - cc + r[:, None] ** 2, 0.0))
    return np.rint((s - rho) / UM).astype(np.int64)


def isqrt_inputs(rng: np.random.Generator, n: int) -> I32:
    edges = [0, 1, 2, 3, 4, 5, 8, 9, 15, 16, 17, (1 << 32) - 1, 1 << 32, 1 << 62, (1 << 63) - 1,
             1 << 63, (1 << 64) - 1]
    for r in [1, 2, 1000, 65535, 65536, 1 << 31, (1 << 32) - 2, (1 << 32) - 1]:
        edges += [v for v in (r * r - 1, r * r, r * r + 1, r * r + r, r * r + r + 1) if v < 1 << 64]
    hi = rng.integers(0, 1 << 32, size=n, dtype=np.uint64)
    lo = rng.integers(0, 1 << 32, size=n, dtype=np.uint64)
    bits = rng.integers(1, 65, size=n).astype(np.uint64)
    x = ((hi << np.uint64(32)) | lo) >> (np.uint64(64) - bits)
    return _u64_words(np.concatenate([x, np.array(edges, dtype=np.uint64)]))


def sincos_inputs(rng: np.random.Generator, n: int) -> I32:
    random = rng.integers(0, 1 << 32, size=n, dtype=np.uint64)
    edges = [((k << 29) + d) % (1 << 32) for k in range(16) for d in (-2, -1, 0, 1, 2)]
    sweep = np.arange(0, 1 << 32, (1 << 32) // 4096, dtype=np.uint64)
    bam = np.concatenate([random, np.array(edges + [(1 << 32) - 1], np.uint64), sweep])
    return bam.astype(np.uint32).view(np.int32).reshape(-1, 1)


def euler_inputs(rng: np.random.Generator, n: int) -> I32:
    ang = rng.uniform(-720, 720, size=(n, 3))
    corners = [[a, b, c] for a in (-180, 0, 90) for b in (-90, 0, 90.0) for c in (0, 45, 180)]
    ang[: len(corners)] = np.array(corners)
    udeg = np.rint(ang * 1e6).astype(np.int64)
    big = rng.integers(-(10**15), 10**15, size=(max(1, n // 20), 3), dtype=np.int64)
    i64 = np.iinfo(np.int64)
    extremes = np.array(
        [[i64.min, i64.max, 0], [i64.max, i64.min, -1], [360_000_000, -360_000_000, 180_000_000],
         [-180_000_000, 359_999_999, 1], [720_000_001, -1, -720_000_001]],
        dtype=np.int64,
    )  # fmt: skip
    return _i64_words(np.concatenate([udeg, big, extremes]), 3)


def fit_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """3/4 readings of structures (radius 50–230 mm, centre up to 100 mm off), 1/4 arbitrary
    readings in range, then out-of-range, collinear and nearly collinear triples and a sweep
    across the degeneracy boundary (tests/test_core_fit.py)."""
    m = 2 * n
    radius = rng.uniform(50_000, 230_000, size=m)
    off = rng.uniform(0, 1, size=m) * np.minimum(100_000, 0.9 * radius)
    phi = rng.uniform(0, 2 * np.pi, size=m)
    centre = np.stack([off * np.cos(phi), off * np.sin(phi)], axis=1)
    d = tube_readings_um(robot, centre, radius)
    keep = np.all((d >= robot.sensor_min_um) & (d <= robot.sensor_max_um), axis=1)
    geo = d[keep][: 3 * n // 4]
    arb = rng.integers(robot.sensor_min_um, robot.sensor_max_um + 1, size=(n - len(geo), 3))
    lo, hi, s = robot.sensor_min_um, robot.sensor_max_um, robot.sensor_radius_um
    edges: list[list[int]] = [[140_000] * 3, [lo] * 3, [hi] * 3]
    for bad in (lo - 1, hi + 1, 0, -1, -(2**31), 2**31 - 1):
        for k in range(3):
            row = [150_000, 150_000, 150_000]
            row[k] = bad
            edges.append(row)
    for c in (10_000, 50_000, 80_000):
        col = [s - c, s + 2 * c, s + 2 * c]
        edges.append(col)
        edges += [[col[0] + eps, col[1], col[2]] for eps in (-3, -1, 1, 3)]
    steps = np.unique(np.round(np.geomspace(1, 200_000, 400)).astype(np.int64))
    c = 50_000
    sweep = np.stack(
        [np.full_like(steps, s - c), s + 2 * c - steps, np.full_like(steps, s + 2 * c)], 1
    )
    sweep = sweep[(sweep >= lo).all(1) & (sweep <= hi).all(1)]
    table = np.concatenate([geo, arb, np.array(edges, np.int64), sweep])
    return table.astype(np.int32)


def pose_step_inputs(rng: np.random.Generator, n: int) -> I32:
    """Random poses (±200 mm, tilt ≤ 30°, any yaw) and steps as tests/test_core_pose.py, then
    out-of-range and zero steps, overflowing positions and near-degenerate cross products."""
    p = rng.integers(-200_000, 200_000, size=(n, 3))
    r = to_q30(random_rotations(rng, n, 30.0, 180.0)).reshape(n, 9)
    steps = np.stack(
        [rng.integers(-80_000, 80_000, n), rng.integers(-80_000, 80_000, n),
         rng.choice([-1, 1], n) * rng.integers(5_000, 60_000, n)],
        axis=1,
    )  # fmt: skip
    eye = to_q30(np.eye(3)).reshape(9)
    edge_rows: list[list[int]] = []
    for step in ([2_000_000, 0, 30_000], [0, -2_000_000, 30_000], [0, 0, 1_000_001],
                 [0, 0, 0], [0, 0, 30_000], [3_000, 0, 30_000], [0, 1_000_000, 1],
                 [0, -1_000_000, 0], [1_000_000, 1_000_000, -1_000_000], [0, 0, -30_000]):
        edge_rows.append([0, 0, 450_000, *eye, *step])
    big = 2**31 - 10
    edge_rows.append([big, 0, 0, *eye, 1_000_000, 0, 30_000])  # p overflows int32
    edge_rows.append([-big, -big, -big, *eye, -1_000_000, -1_000_000, -1_000_000])
    table = np.concatenate([p, r, steps], axis=1)
    return np.concatenate([table, np.array(edge_rows, np.int64)]).astype(np.int32)


def _held(p_m: NDArray[np.floating], r: NDArray[np.floating]) -> NDArray[np.int64]:
    p_um = np.rint(np.asarray(p_m) / UM).astype(np.int64)
    r_q30 = np.clip(to_q30(r), -(1 << 30), 1 << 30).reshape(-1, 9)
    return np.concatenate([p_um, r_q30], axis=1)


def ik_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """Workspace poses (tests/test_core_ik.py's generator), any rotation at up to ±2 m, near-
    singular poses, sweeps across the stroke limits, the joint-angle limit and a yaw sweep into
    singularity, and poses outside the format (|p| > 2 m, R entries > 1)."""
    n_ws = n * 7 // 10
    n_ext = n // 10
    n_sing = n - n_ws - n_ext
    parts = [_held(*random_workspace_poses(robot, rng, n_ws))]
    parts.append(_held(rng.uniform(-2.0, 2.0, size=(n_ext, 3)),
                       random_rotations(rng, n_ext, 180.0, 180.0)))
    p_sing = np.concatenate(
        [rng.uniform(-0.1, 0.1, (n_sing, 2)), rng.uniform(0.25, 0.6, (n_sing, 1))], axis=1
    )
    parts.append(_held(p_sing, random_rotations(rng, n_sing, 40.0, 180.0)))
    eye = to_q30(np.eye(3)).reshape(1, 9)
    horiz = float(np.linalg.norm((robot.b_m - robot.a_m)[:, :2], axis=1).max())
    for limit in (robot.leg_min_um, robot.leg_max_um):
        z0 = int(np.sqrt((limit * UM) ** 2 - horiz**2) / UM)
        z = np.arange(z0 - 5, z0 + 6)
        parts.append(np.concatenate(
            [np.zeros((len(z), 2), np.int64), z[:, None], np.repeat(eye, len(z), 0)], axis=1))
    x = np.arange(0, 250_001, 500)
    parts.append(np.concatenate(
        [x[:, None], np.zeros((len(x), 1), np.int64), np.full((len(x), 1), 360_000),
         np.repeat(eye, len(x), 0)], axis=1))  # fmt: skip
    yaw = np.linspace(-120.0, 120.0, 481)
    parts.append(_held(np.broadcast_to([0.0, 0.0, 0.45], (len(yaw), 3)),
                       euler_zyx_deg(0.0, 0.0, yaw)))
    bad_r = eye.copy()
    bad_r[0, 0] = (1 << 30) + 1
    outside = [[2_000_001, 0, 0, *eye[0]], [0, -2_000_001, 0, *eye[0]],
               [0, 0, 2**31 - 1, *eye[0]], [0, 0, 450_000, *bad_r[0]]]
    parts.append(np.array(outside, np.int64))
    return np.concatenate(parts).astype(np.int32)


def guard_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """The singularity guard alone (rc_ik_guard), as tests/test_core_ik.py drives it: a yaw sweep
    through singularity and random poses near and far from it, plus out-of-format poses."""
    n_far = n // 2
    p_near = np.concatenate(
        [rng.uniform(-0.1, 0.1, (n - n_far, 2)), rng.uniform(0.25, 0.6, (n - n_far, 1))], axis=1
    )
    parts = [_held(p_near, random_rotations(rng, n - n_far, 40.0, 180.0))]
    parts.append(_held(*random_workspace_poses(robot, rng, n_far)))
    yaw = np.linspace(-120.0, 120.0, 961)
    parts.append(_held(np.broadcast_to([0.0, 0.0, 0.45], (len(yaw), 3)),
                       euler_zyx_deg(0.0, 0.0, yaw)))
    eye = to_q30(np.eye(3)).reshape(9)
    parts.append(np.array([[2_000_001, 0, 0, *eye], [0, 0, 0, *eye], [0, 0, 1_000, *eye]],
                          np.int64))
    return np.concatenate(parts).astype(np.int32)


def interval_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """Random control intervals: a workspace pose, readings of a structure off-centre by up to
    20 mm (1 in 20 with a reading out of range, so the fit fails), a step of 5–60 mm up or down."""
    pose = _held(*random_workspace_poses(robot, rng, n))
    radius = rng.uniform(50_000, 200_000, size=n)
    off = rng.uniform(0, 20_000, size=n)
    phi = rng.uniform(0, 2 * np.pi, size=n)
    d = tube_readings_um(robot, np.stack([off * np.cos(phi), off * np.sin(phi)], 1), radius)
    d[rng.uniform(size=n) < 0.05, 0] = robot.sensor_max_um + 1
    delta = rng.choice([-1, 1], n) * rng.integers(5_000, 60_001, n)
    return np.concatenate([pose, d, delta[:, None]], axis=1).astype(np.int32)


def kernel_vectors(robot: Robot, n: int = 10_000, seed: int = 50) -> dict[Kind, I32]:
    """At least n input vectors for each kernel (random ones plus the edge cases)."""
    rng = np.random.default_rng(seed)
    return {
        Kind.ISQRT: isqrt_inputs(rng, n),
        Kind.SINCOS: sincos_inputs(rng, n),
        Kind.EULER: euler_inputs(rng, n),
        Kind.FIT: fit_inputs(robot, rng, n),
        Kind.POSE_STEP: pose_step_inputs(rng, n),
        Kind.IK: ik_inputs(robot, rng, n),
        Kind.GUARD: guard_inputs(robot, rng, n),
        Kind.INTERVAL: interval_inputs(robot, rng, n),
    }


def spin_inputs(loops: Sequence[int] = (1, 2, 3, 10, 100, 1_000, 12_345, 100_000)) -> I32:
    return np.array(loops, np.int32).reshape(-1, 1)


# ---------------------------------------------------------------------------------- synthetic climb


@dataclass(frozen=True)
class ClimbSequence:
    """Consecutive control intervals of a synthetic climb (no plant, no gait)."""

    inputs: I32  # (n, 16) interval records
    outputs: I32  # (n, 34) host results
    reset_after: NDArray[np.bool_]  # contour failed: the next interval starts from the start pose


def synthetic_climb(
    core: Core,
    robot: Robot,
    n: int = 240,
    seed: int = 7,
    start_height_um: int = 340_000,
    step_um: int = 30_000,
    tube_radius_um: int = 100_000,
    offset_sigma_um: float = 2_000.0,
) -> ClimbSequence:
    """Ring B steps `step_um` at a time up a straight vertical tube (ring A fixed, tube axis =
    A's z axis).  Each interval: the readings of the tube's cross-section as ring B sees it (its
    centre where the axis crosses B's plane, plus a random centring offset), the circle fit, the
    pose update by the fitted offset, the IK; when the contour condition fails (or the step
    does), the next interval starts again from the start pose (where a real gait would clamp and
    swap rings).  Computed with the host core; the target recomputes every interval."""
    rng = np.random.default_rng(seed)
    eye = to_q30(np.eye(3)).reshape(9)
    start = np.array([0, 0, start_height_um, *eye], np.int64)
    pose = start.copy()
    rows: list[I32] = []
    outs: list[I32] = []
    resets: list[bool] = []
    for _ in range(n):
        p_m = pose[:3] * UM
        R = pose[3:].reshape(3, 3) / float(1 << 30)
        # the axis (0, 0, t) in B's frame: q(t) = R^T ((0,0,t) - p); choose t with q_z = 0
        rt = R.T
        t = (rt[2] @ p_m) / rt[2, 2]
        q = rt @ (np.array([0.0, 0.0, t]) - p_m)
        centre_um = q[:2] / UM + rng.normal(0.0, offset_sigma_um, size=2)
        d = tube_readings_um(robot, centre_um[None, :], np.array([float(tube_radius_um)]))[0]
        row = np.concatenate([pose, d, [step_um]]).astype(np.int32)
        out = host_outputs(core, Kind.INTERVAL, row[None, :])[0]
        rows.append(row)
        outs.append(out)
        failed = out[19] != RC_OK or out[32] != RC_OK
        resets.append(bool(failed))
        pose = start.copy() if failed else out[7:19].astype(np.int64)
    return ClimbSequence(np.array(rows, np.int32), np.array(outs, np.int32), np.array(resets))
