"""A recorded HIL run replayed through the node core on the emulated Cortex-M4 (replay.elf under
QEMU): every frame each node sends is identical to the host run's, and the comparison catches an
altered recording, a corrupted input and a wrong derivation of a node's inputs.

Skipped when arm-none-eabi-gcc or qemu-system-arm is missing (a failure under CI=true).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ringclimb.hil.bindings.core import ROOT
from ringclimb.hil.target import elf
from ringclimb.hil.target import replay as rp
from ringclimb.protocol.db import database

pytestmark = pytest.mark.target  # the Cortex-M4 build under QEMU

log = logging.getLogger(__name__)

CENTRING_N2 = 0x102
IK_POSE_N1 = 0x111
HEARTBEAT_N1 = 0x081
ULTRASONIC_N2 = 0x742


@pytest.fixture(scope="module")
def run_dir(build_dir: Path, ringfw: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """`ringclimb sim straight_tube --height 150`: climb 150 mm and home."""
    out = tmp_path_factory.mktemp("replay") / "sim"
    env = dict(os.environ, RINGCLIMB_FW=str(ringfw))
    proc = subprocess.run(
        [sys.executable, "-m", "ringclimb", "sim", "straight_tube", "--height", "150", "--out",
         str(out)], capture_output=True, text=True, timeout=300, cwd=ROOT, env=env, check=False,
    )  # fmt: skip
    report = json.loads((out / "report.json").read_text())
    assert proc.returncode == 0 and report["result"] == "pass", proc.stderr[-2000:]
    return out


@pytest.fixture(scope="module")
def ticks(run_dir: Path) -> list[rp.TraceTick]:
    return rp.read_trace(run_dir / "trace.log")


@pytest.fixture(scope="module")
def replays(build_dir: Path, run_dir: Path) -> dict[int, rp.NodeReplay]:
    return rp.replay_trace(run_dir, icount=True, image=build_dir / "replay.elf")


@pytest.mark.parametrize("node", [1, 2])
def test_every_frame_identical_to_the_host_run(
    node: int, ticks: list[rp.TraceTick], replays: dict[int, rp.NodeReplay]
) -> None:
    r = replays[node]
    assert r.mismatch is None, str(r.mismatch)
    assert len(r.run.ticks) == len(ticks) > 1000
    sent = sum(len(t.sent[node]) for t in ticks)
    assert r.frames_compared == sent == r.run.summary.frames_out > 5000
    assert r.run.summary.frames_in == sum(len(f) for f in rp.node_inputs(ticks, node))
    assert r.run.summary.tx_errors == 0


def test_intervals_marked_and_counted(
    ticks: list[rp.TraceTick], replays: dict[int, rp.NodeReplay]
) -> None:
    """The interval flag marks exactly the ticks in which node 1 sent an interval's telemetry
    (IkPose); every tick has an instruction count and the interval ticks cost more than the
    others."""
    run = replays[1].run
    with_ik = [t.tick for t in ticks if any(f.id == IK_POSE_N1 for f in t.sent[1])]
    marked = [t.tick for t in run.ticks if t.interval_ran]
    assert marked == with_ik and len(marked) >= 10
    assert run.summary.clock_errors == 0
    assert all(t.instr > t.instr_control > 0 for t in run.ticks)
    counts = rp.interval_counts(run)
    others = sorted(t.instr for t in run.ticks[1:] if not t.interval_ran)
    assert counts.min() > others[len(others) // 2]
    assert not any(t.interval_ran for t in replays[2].run.ticks)
    log.info("node 1: %d intervals, median %d instructions, max %d", counts.size,
             int(sorted(counts)[counts.size // 2]), int(counts.max()))


def test_an_altered_recorded_frame_is_reported(
    ticks: list[rp.TraceTick], replays: dict[int, rp.NodeReplay]
) -> None:
    k = len(ticks) // 2
    while not any(f.id == HEARTBEAT_N1 for f in ticks[k].sent[1]):
        k += 1
    altered = [dataclasses.replace(t, sent={n: list(f) for n, f in t.sent.items()})
               for t in ticks]
    frames = altered[k].sent[1]
    i = next(j for j, f in enumerate(frames) if f.id == HEARTBEAT_N1)
    original = frames[i]
    frames[i] = rp.Frame(original.id, original.data[:-1] + bytes([original.data[-1] ^ 0x01]))
    m = rp.compare(altered, replays[1].run)
    assert m is not None
    assert (m.node, m.tick, m.index) == (1, ticks[k].tick, i)
    assert m.expected == frames[i] and m.got == original
    text = str(m)
    assert f"tick {ticks[k].tick}" in text and "Heartbeat_N1" in text and str(original) in text
    # a missing frame is a mismatch too
    del frames[i]
    m = rp.compare(altered, replays[1].run)
    assert m is not None and (m.tick, m.index, m.got) == (ticks[k].tick, i, original)


def test_a_corrupted_input_frame_changes_the_output(
    build_dir: Path, ticks: list[rp.TraceTick]
) -> None:
    """One ultrasonic reading of node 2, 5 mm off, in a tick where node 2 reports its centring:
    the replay differs in that tick's first Centring_N2 frame."""
    msg = database().get_message_by_frame_id(ULTRASONIC_N2)
    k = next(j for j, t in enumerate(ticks) if j > 100 and
             any(f.id == CENTRING_N2 for f in t.sent[2]) and
             any(f.id == ULTRASONIC_N2 for f in t.inputs))
    inputs = rp.node_inputs(ticks, 2)
    frames = list(inputs[k])
    i = max(j for j, f in enumerate(frames) if f.id == ULTRASONIC_N2)
    sig = msg.decode(frames[i].data, decode_choices=False, scaling=False)
    sig["Us1_um"] += 5000
    frames[i] = rp.Frame(ULTRASONIC_N2, msg.encode(sig, scaling=False))
    inputs[k] = frames
    run = rp.run_replay(2, ticks, inputs=inputs, image=build_dir / "replay.elf")
    m = rp.compare(ticks, run)
    assert m is not None, "a corrupted reading went unnoticed"
    first_centring = next(j for j, f in enumerate(ticks[k].sent[2]) if f.id == CENTRING_N2)
    assert (m.tick, m.index) == (ticks[k].tick, first_centring)
    assert m.expected is not None and m.got is not None and m.got.id == CENTRING_N2


def test_the_peer_frames_are_part_of_a_nodes_input(
    build_dir: Path, ticks: list[rp.TraceTick]
) -> None:
    """Without the other node's frames of the previous tick, node 1's replay differs (its clamp
    interlock and counters depend on them): the derivation of the inputs matters."""
    only_bus_inputs = [list(t.inputs) for t in ticks]
    run = rp.run_replay(1, ticks, inputs=only_bus_inputs, image=build_dir / "replay.elf")
    assert rp.compare(ticks, run) is not None


def test_malformed_trace_and_stream_are_rejected(build_dir: Path, tmp_path: Path) -> None:
    bad = tmp_path / "trace.log"
    bad.write_text("(0.020000) vcan0 081#0101000000000000\n(0.020000) vcan0 7E0#0100000020"
                   "4E0000\n")
    with pytest.raises(rp.ReplayError, match="before the tick's SimTick"):
        rp.read_trace(bad)
    bad.write_text("(0.020000) vcan0 7E0#01000000204E0000\n(0.020000) vcan0 7E1#0100000001\n")
    with pytest.raises(rp.ReplayError, match="node 2's frames do not end with its SimStepDone"):
        rp.read_trace(bad)
    tick = rp.TraceTick(1, 20_000, 1, [rp.Frame(0x7E0, bytes(8))])
    long_frame = [[rp.Frame(0x7E0, bytes(9))]]
    with pytest.raises(rp.ReplayError, match="malformed input stream"):
        rp.run_replay(1, [tick], inputs=long_frame, image=build_dir / "replay.elf")


def test_console_commands_make_a_run_not_replayable(tmp_path: Path) -> None:
    (tmp_path / "report.json").write_text(json.dumps({"scenario": "console_commands"}))
    with pytest.raises(rp.ReplayError, match="console"):
        rp.check_replayable(tmp_path)


def test_painted_stack_within_the_static_bound(
    build_dir: Path, replays: dict[int, rp.NodeReplay]
) -> None:
    """The painted high-water mark of node 1 (the gait master: IK with the guard) is at most the
    call-graph bound of rc_sim_io_rx (every received frame: the simulation I/O and SimTick to
    the node's I/O and control step, the rest to rc_node_rx) plus the replay loop's frame, and
    near it: the replay went down the deepest chain."""
    lib = elf.asm_frames(build_dir / "replay.lst", ["__aeabi_uldivmod", "__aeabi_ldivmod",
                                                    "__udivmoddi4"])
    # indirect calls: the I/O output hook (rc_io_port_t.out) and the HAL's callbacks
    bound, chain = elf.callgraph_stack_bound(
        build_dir / "obj", "rc_sim_io_rx", lib,
        {"rc_ring_out": ["rc_sim_io_out"], "*": ["rc_hal_can_send", "rc_hal_params_store"]})
    main = next(f.bytes for f in elf.stack_frames(build_dir / "obj" / "firmware" / "port")
                if f.location.startswith("firmware/port/cortex-m4/replay_main.c")
                and f.function == "main")
    used = replays[1].run.summary.stack_used
    log.info("node 1: painted %d B, bound %d + %d B: %s", used, bound, main, " -> ".join(chain))
    assert "rc_ik" in chain
    assert 0.9 * (bound + main) <= used <= bound + main


def test_node_stack_within_budget_over_a_replayed_climb(
    replays: dict[int, rp.NodeReplay]
) -> None:
    """The painted high-water mark of the node image after replaying a whole climb and homing."""
    for node, r in replays.items():
        log.info("node %d: stack high-water %d B", node, r.run.summary.stack_used)
        assert 0 < r.run.summary.stack_used <= elf.STACK_BUDGET_BYTES, node
