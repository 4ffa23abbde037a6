"""Accuracy figures of the fixed-point core against the float64 references.

``python -m ringclimb.hil.bench.accuracy [--poses N] [--out DIR]`` writes and prints
``accuracy.json``.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import numpy as np

from ringclimb.hil.bindings.core import Core, to_q30
from ringclimb.hil.reference.circle import circle_from_readings
from ringclimb.hil.reference.ik import ik, random_workspace_poses
from ringclimb.hil.reference.readings import beam_axis_readings_um
from ringclimb.hil.reference.rotation import euler_zyx_deg
from ringclimb.hil.robot import DEFAULT_ROBOT, UM, Robot

log = logging.getLogger(__name__)
Q30 = float(1 << 30)
CHUNK = 200_000


def ik_figures(core: Core, robot: Robot, n: int, seed: int) -> dict[str, float]:
    """IK on n random workspace poses, held exactly as the firmware holds them."""
    rng = np.random.default_rng(seed)
    max_err = 0.0
    exact = 0
    for start in range(0, n, CHUNK):
        m = min(CHUNK, n - start)
        p_m, r = random_workspace_poses(robot, rng, m)
        p_um = np.rint(p_m / UM).astype(np.int64)
        r_q30 = to_q30(r)
        len_um, _, _, _ = core.ik_batch(p_um, r_q30)
        ref_um = ik(robot, p_um * UM, r_q30 / Q30) / UM
        max_err = max(max_err, float(np.abs(len_um - ref_um).max()))
        exact += int(np.sum(len_um == np.rint(ref_um)))
    return {"ik_poses": n, "ik_max_err_um": max_err, "ik_exact_fraction": exact / (6 * n)}


def ik_typed_figures(core: Core, robot: Robot, n: int, seed: int) -> dict[str, float]:
    """IK of poses typed in mm and degrees: includes the firmware's trigonometry."""
    rng = np.random.default_rng(seed)
    xyz_mm = np.round(
        np.concatenate([rng.uniform(-50, 50, (n, 2)), rng.uniform(330, 530, (n, 1))], 1), 3
    )
    ang = np.round(rng.uniform(-10, 10, (n, 3)), 6)
    udeg = np.rint(ang * 1e6).astype(np.int64)
    r_q30 = core.euler_batch(udeg)
    len_um, _, _, _ = core.ik_batch(np.rint(xyz_mm * 1000).astype(np.int64), r_q30)
    ref_um = ik(robot, xyz_mm * 1e-3, euler_zyx_deg(ang[:, 0], ang[:, 1], ang[:, 2])) / UM
    return {"ik_typed_poses": n, "ik_typed_max_err_um": float(np.abs(len_um - ref_um).max())}


def fit_figures(core: Core, robot: Robot, n: int, seed: int) -> dict[str, float]:
    """Circle fits of readings from random structures (radius 50–230 mm, centre ≤ 100 mm off)."""
    rng = np.random.default_rng(seed)
    done = 0
    max_err = 0.0
    while done < n:
        m = 2 * CHUNK
        radius = rng.uniform(0.05, 0.23, size=m)
        off = rng.uniform(0, 1, size=m) * np.minimum(0.1, 0.9 * radius)
        phi = rng.uniform(0, 2 * np.pi, size=m)
        centre = np.stack([off * np.cos(phi), off * np.sin(phi)], axis=1)
        d_um = np.rint(np.nan_to_num(beam_axis_readings_um(robot, centre, radius), nan=-1)).astype(
            np.int64
        )
        ok = np.all((d_um >= robot.sensor_min_um) & (d_um <= robot.sensor_max_um), axis=1)
        d_um = d_um[ok][: n - done]
        out, code = core.fit_batch(d_um)
        ref = circle_from_readings(robot, d_um * UM)
        good = code == 0
        want = np.stack([ref.dx, ref.dy, ref.r], axis=1)[good] / UM
        if good.any():
            max_err = max(max_err, float(np.abs(out[good, :3] - want).max()))
        done += len(d_um)
    return {"fit_cases": n, "fit_max_err_um": max_err}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=1_000_000, help="IK poses (default 1,000,000)")
    ap.add_argument("--fits", type=int, default=1_000_000, help="circle-fit cases")
    ap.add_argument("--fk", type=int, default=2_000, help="forward-kinematics cases")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    from ringclimb.hil.reference.bench import fk_figures

    core = Core()
    robot = DEFAULT_ROBOT
    t0 = time.perf_counter()
    fig: dict[str, float] = {}
    fig |= ik_figures(core, robot, args.poses, args.seed)
    fig |= ik_typed_figures(core, robot, 100_000, args.seed + 1)
    fig |= fit_figures(core, robot, args.fits, args.seed + 2)
    fig |= fk_figures(robot, args.fk, args.seed + 3)
    fig["wall_time_s"] = round(time.perf_counter() - t0, 2)
    args.out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(fig, indent=2)
    (args.out / "accuracy.json").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
