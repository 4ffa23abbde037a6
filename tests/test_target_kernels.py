"""The Cortex-M4 build under QEMU (mps2-an386) against the host build: the kernels bit for bit on
at least 10,000 vectors each, item-by-item runs with exact instruction counting, the robot record,
and the node console byte for byte.

Without arm-none-eabi-gcc or qemu-system-arm these tests are skipped with the reason shown in the
summary; under CI=true a missing toolchain is a failure.
"""

from __future__ import annotations

import logging
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ringclimb.hil.bindings.core import (
    RC_ERR_DEGENERATE,
    RC_ERR_JOINT_A,
    RC_ERR_JOINT_B,
    RC_ERR_LEG_LONG,
    RC_ERR_LEG_SHORT,
    RC_ERR_OVERFLOW,
    RC_ERR_RANGE,
    RC_ERR_SINGULAR,
    RC_OK,
    Core,
)
from ringclimb.hil.robot import Robot, evenly_spaced_robot
from ringclimb.hil.target.kernels import (
    KERNEL_KINDS,
    KernelRun,
    Kind,
    Request,
    check_spin_counts,
    compare,
    host_outputs,
    robot_words,
    run_kernels,
)
from ringclimb.hil.target.qemu import console_stack_used, run_console
from ringclimb.hil.target.vectors import kernel_vectors, spin_inputs

pytestmark = pytest.mark.target  # the Cortex-M4 build under QEMU

log = logging.getLogger(__name__)

N_VECTORS = 10_000




@pytest.fixture(scope="module")
def vectors(robot: Robot) -> dict[Kind, np.ndarray]:
    return kernel_vectors(robot, N_VECTORS, seed=50)


@pytest.fixture(scope="module")
def batch_run(build_dir: Path, core: Core, vectors: dict[Kind, np.ndarray]) -> KernelRun:
    requests = [Request(kind, inputs) for kind, inputs in vectors.items()]
    return run_kernels(requests, robot=robot_words(core), image=build_dir / "kernels.elf")


@pytest.mark.parametrize("kind", KERNEL_KINDS, ids=lambda k: k.name.lower())
def test_kernel_bit_exact_host_vs_target(
    kind: Kind, core: Core, vectors: dict[Kind, np.ndarray], batch_run: KernelRun
) -> None:
    inputs = vectors[kind]
    assert len(inputs) >= N_VECTORS
    host = host_outputs(core, kind, inputs)
    mismatch = compare(kind, inputs, host, batch_run.response(kind).outputs)
    assert mismatch is None, str(mismatch)


def test_vectors_reach_every_verdict(vectors: dict[Kind, np.ndarray], core: Core) -> None:
    """The comparison is not vacuous: every outcome of every kernel occurs in the vectors."""
    ik = host_outputs(core, Kind.IK, vectors[Kind.IK])
    ik_codes = set(ik[:, 12].tolist())
    for code in (RC_OK, RC_ERR_LEG_SHORT, RC_ERR_LEG_LONG, RC_ERR_JOINT_A, RC_ERR_JOINT_B,
                 RC_ERR_RANGE):
        assert code in ik_codes, code
    # within the joint limits the default platform is never singular (rc_ik's guard passes even
    # at cond_max = 5): the guard's refusals are exercised through rc_ik_guard alone
    guard = host_outputs(core, Kind.GUARD, vectors[Kind.GUARD])[:, 0]
    assert 0.05 < np.mean(guard == RC_ERR_SINGULAR) < 0.95
    fit_codes = set(host_outputs(core, Kind.FIT, vectors[Kind.FIT])[:, 6].tolist())
    assert {RC_OK, RC_ERR_RANGE, RC_ERR_DEGENERATE} <= fit_codes
    step = host_outputs(core, Kind.POSE_STEP, vectors[Kind.POSE_STEP])
    assert {RC_OK, RC_ERR_RANGE, RC_ERR_OVERFLOW} <= set(step[:, 12].tolist())
    assert (step[:, 12] == RC_ERR_DEGENERATE).any() or (step[:, 12] < 0).sum() >= 5
    interval = host_outputs(core, Kind.INTERVAL, vectors[Kind.INTERVAL])
    assert (interval[:, 6] != RC_OK).any() and (interval[:, 32] == RC_OK).any()


def test_target_stack_and_clock_summary(batch_run: KernelRun) -> None:
    s = batch_run.summary
    assert s.status == 0 and s.records == 1 + len(KERNEL_KINDS)
    assert 0 < s.stack_used < s.stack_size


def test_measured_item_by_item_runs_agree_and_count_exactly(
    build_dir: Path, core: Core, vectors: dict[Kind, np.ndarray]
) -> None:
    """The measured path calls the kernels one by one (not through rc_batch): same results.
    Under -icount the counts are exact: a loop of 2 n + 1 instructions steps by exactly 2."""
    subset = {kind: inputs[::25] for kind, inputs in vectors.items()}
    loops = spin_inputs()
    requests = [Request(Kind.SPIN, loops, measure=True)]
    requests += [Request(kind, inputs, measure=True) for kind, inputs in subset.items()]
    run = run_kernels(requests, robot=robot_words(core), icount=True,
                        image=build_dir / "kernels.elf")
    assert run.summary.clock_errors == 0
    assert run.summary.clock_offset != 0xFFFFFFFF
    spin = run.response(Kind.SPIN)
    assert spin.counts is not None
    overhead = check_spin_counts(loops, spin.counts)
    assert 0 <= overhead <= 8  # the call: argument, bl (and the loop's own bx)
    for kind, inputs in subset.items():
        res = run.response(kind)
        mismatch = compare(kind, inputs, host_outputs(core, kind, inputs), res.outputs)
        assert mismatch is None, str(mismatch)
        assert res.counts is not None and np.all(res.counts > 0), kind
    ik = run.response(Kind.IK)
    assert ik.counts is not None
    full = np.isin(ik.outputs[:, 12], [RC_OK, RC_ERR_SINGULAR])
    early = np.isin(ik.outputs[:, 12], [RC_ERR_LEG_SHORT, RC_ERR_LEG_LONG])
    # the singularity guard is the larger part of a full IK
    assert np.median(ik.counts[full, 0]) > 2 * np.median(ik.counts[early, 0])
    interval = run.response(Kind.INTERVAL)
    assert interval.counts is not None
    parts = interval.counts[:, :3].sum(axis=1)
    whole = interval.counts[:, 3]
    assert np.all(whole >= parts) and np.all(whole - parts < 200)  # glue between the calls


def test_robot_record_carries_modified_limits(
    build_dir: Path, vectors: dict[Kind, np.ndarray]
) -> None:
    """The target uses the host's robot struct as sent: tighter limits change the verdicts on
    both sides alike."""
    tight = Core()
    assert tight.set_limit("cond_max", 20) == RC_OK
    assert tight.set_limit("joint_angle_max_mdeg", 30_000) == RC_OK
    assert tight.set_limit("leg_max_um", 560_000) == RC_OK
    inputs = vectors[Kind.IK][:3000]
    run = run_kernels([Request(Kind.IK, inputs)], robot=robot_words(tight),
                        image=build_dir / "kernels.elf")
    host = host_outputs(tight, Kind.IK, inputs)
    mismatch = compare(Kind.IK, inputs, host, run.response(Kind.IK).outputs)
    assert mismatch is None, str(mismatch)
    default = host_outputs(Core(), Kind.IK, inputs)
    assert np.any(default[:, 12] != host[:, 12])


def test_evenly_spaced_robot_is_singular_on_target(
    build_dir: Path, vectors: dict[Kind, np.ndarray]
) -> None:
    """A robot record with evenly spaced joints: the guard refuses every pose, on both sides."""
    even = evenly_spaced_robot()
    core = Core()
    for i in range(6):
        for c in range(3):
            core.robot.a_um[i][c] = int(even.a_um[i, c])
            core.robot.b_um[i][c] = int(even.b_um[i, c])
    inputs = vectors[Kind.GUARD][:2000]
    run = run_kernels([Request(Kind.GUARD, inputs)], robot=robot_words(core),
                        image=build_dir / "kernels.elf")
    host = host_outputs(core, Kind.GUARD, inputs)
    assert compare(Kind.GUARD, inputs, host, run.response(Kind.GUARD).outputs) is None
    assert np.all(host[:, 0] != RC_OK)


CONSOLE_SCRIPT = b"""help
help ik
version
ik 0 0 450 0 0 0
ik 10.5 -3.25 430 1.5 -2 15
ik 0 0 300 0 0 0
ik 0 0 600 0 0 0
ik 200 0 360 0 0 0
ik 0 0 450 0 0 60
ik 1 2
ik 0 0 4500 0 0 0
ik x 0 450 0 0 0
fit 140 140 140
fit 150 130.5 162.25
fit 10 140 140
fit 190 340 340
get cond_max
params
bogus
\x01bad
""" + b"x" * 130 + b"\n"


def test_node_console_on_target_matches_host(build_dir: Path, ringfw: Path) -> None:
    """ringcore.elf under QEMU answers the console exactly as `ringfw --console stdio`."""
    host = subprocess.run(
        [str(ringfw), "--console", "stdio"], input=CONSOLE_SCRIPT, capture_output=True,
        timeout=30, check=True,
    )
    target = run_console(CONSOLE_SCRIPT, image=build_dir / "ringcore.elf")
    assert target.returncode == 0 and not target.timed_out, target.describe()
    host_lines = host.stdout.decode().splitlines()
    target_lines = target.stdout.decode().splitlines()
    assert len(host_lines) >= 15
    assert target_lines == host_lines
    assert console_stack_used(target) is not None
