# Matrix names (R, J, L, ...) follow the maths and the firmware, hence:
# ruff: noqa: N803, N806
"""Figures of the float references for ``make bench`` (the lead wires the command line)."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ringclimb.hil.reference.fk import FKConfig, fk_batch, joint_positions_b, perturb_poses
from ringclimb.hil.reference.ik import ContourCode, contour_check, ik, random_workspace_poses
from ringclimb.hil.reference.multibody import fk_multibody
from ringclimb.hil.robot import Robot

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BenchConfig:
    """How the FK bench seeds and judges its solves."""

    seed_distance_m: float = 0.01  # seed offset from the true pose
    seed_angle_deg: float = 2.0  # seed rotation from the true pose
    success_tol_m: float = 1e-6  # ring-B joint centres within this of the true pose
    multibody_poses: int = 200
    agreement_tol_m: float = 1e-12  # both solvers run to this before comparing


def valid_workspace_poses(
    robot: Robot, rng: np.random.Generator, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random workspace poses that pass the contour check (rejection sampling)."""
    ps: list[np.ndarray] = []
    Rs: list[np.ndarray] = []
    have = 0
    while have < n:
        p, R = random_workspace_poses(robot, rng, max(4 * (n - have), 64))
        ok = contour_check(robot, p, R).ok
        ps.append(p[ok])
        Rs.append(R[ok])
        have += int(ok.sum())
    return np.concatenate(ps)[:n], np.concatenate(Rs)[:n]


def fk_figures(
    robot: Robot, n: int, seed: int, config: BenchConfig | None = None
) -> dict[str, float]:
    """FK round trip over ``n`` valid random poses, seeded 1 cm / 2° away.

    Returns ``fk_median_iterations``, ``fk_p99_iterations``, ``fk_success_rate`` (converged, same
    assembly and ring-B joint centres within ``success_tol_m`` of the true pose) and
    ``multibody_vs_compact_max_err_m`` (max distance between ring-B joint centres from
    :func:`hil.reference.multibody.fk_multibody` and :func:`hil.reference.fk.fk_batch` over the
    first ``multibody_poses`` cases).
    """
    cfg = config or BenchConfig()
    rng = np.random.default_rng(seed)
    p, R = valid_workspace_poses(robot, rng, n)
    lengths = ik(robot, p, R)
    ps, Rs = perturb_poses(rng, p, R, cfg.seed_distance_m, cfg.seed_angle_deg)
    res = fk_batch(robot, lengths, ps, Rs)
    err = np.linalg.norm(
        joint_positions_b(robot, res.p, res.R) - joint_positions_b(robot, p, R), axis=-1
    ).max(axis=-1)
    success = res.converged & res.same_assembly & (err <= cfg.success_tol_m)

    m = min(cfg.multibody_poses, n)
    tight = fk_batch(robot, lengths[:m], ps[:m], Rs[:m], FKConfig(tol_m=cfg.agreement_tol_m))
    mb = fk_multibody(robot, lengths[:m], ps[:m], Rs[:m])
    pm, Rm = mb.pose
    mb_err = np.linalg.norm(
        joint_positions_b(robot, pm, Rm) - joint_positions_b(robot, tight.p, tight.R), axis=-1
    ).max()
    if not (mb.converged.all() and tight.converged.all()):
        log.warning("fk_figures: %d multibody / %d compact agreement solves did not converge",
                    int((~mb.converged).sum()), int((~tight.converged).sum()))
        mb_err = float("inf")
    return {
        "fk_median_iterations": float(np.median(res.iterations)),
        "fk_p99_iterations": float(np.percentile(res.iterations, 99)),
        "fk_success_rate": float(success.mean()),
        "multibody_vs_compact_max_err_m": float(mb_err),
    }


def workspace_figures(robot: Robot, n: int, seed: int) -> dict[str, float]:
    """Contour verdicts over ``n`` random workspace poses and the condition number of the valid
    ones: ``valid_fraction``, ``fraction_<code>`` for each failing code, ``cond_min``,
    ``cond_median``, ``cond_p99``, ``cond_max`` (the largest seen, not the threshold)."""
    rng = np.random.default_rng(seed)
    p, R = random_workspace_poses(robot, rng, n)
    res = contour_check(robot, p, R)
    out = {"valid_fraction": float(res.ok.mean())}
    for code in ContourCode:
        if code != ContourCode.OK:
            out[f"fraction_{code.name.lower()}"] = float(np.mean(res.code == code))
    cond = res.cond[res.ok]
    if cond.size:
        out |= {
            "cond_min": float(cond.min()),
            "cond_median": float(np.median(cond)),
            "cond_p99": float(np.percentile(cond, 99)),
            "cond_max": float(cond.max()),
        }
    return out
