"""Who may tell a node what, and when: the protocol's rules for senders and states.

A node in simulated-clock mode answers each SimTick with SimStepDone after its step, so these
tests collect exactly the frames of one step (no sleeps, no timing).  Rules (protocol/README.md,
docs/architecture.md):

- a refused host command changes nothing, is acknowledged with the reason and is counted as a
  rejected frame (Status.Rejected / LastReject / LastRejectId);
- simulation I/O (0x700-0x7EF) is taken only by a node in HIL mode, and only its own inputs;
- the clamp interlock takes ClampState only from the other node, only fresh (CRC valid, counter
  stepped, within peer_timeout_ms).
"""

from __future__ import annotations

import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import can
import pytest

from ringclimb.hil.bus.hub import Hub, HubConfig
from ringclimb.protocol.db import database, e2e_table
from ringclimb.protocol.e2e import protect
from ringclimb.protocol.enums import AckResult, NodeState

BUS = "ringclimb"
STEP_US = 20_000


class Node:
    """One ringfw process on its own hub, driven frame by frame from this test."""

    def __init__(self, ringfw: Path, node: int, clock: str) -> None:
        self.node = node
        self.clock = clock
        self.db = database()
        self.hub = Hub(HubConfig(host="127.0.0.1", port=0)).start()
        spec = f"socketcand:127.0.0.1:{self.hub.port}:{BUS}"
        self.proc = subprocess.Popen(
            [str(ringfw), "--node", str(node), "--can", spec, "--console", "stdio",
             "--clock", clock],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        )
        self.bus = can.Bus(interface="socketcand", host="127.0.0.1", port=self.hub.port,
                           channel=BUS, tcp_tune=True)
        self.counters: dict[str, int] = {}
        self.tick = 0
        self.time_us = 0
        self.seq = 0
        self._wait_connected()

    def _wait_connected(self) -> None:
        """Until the node answers on the bus (a heartbeat in wall mode, a step done in sim)."""
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            if self.clock == "sim":
                try:
                    self.step(timeout=0.5)
                    return
                except TimeoutError:
                    continue
            msg = self.bus.recv(0.5)
            if msg is not None and msg.arbitration_id == 0x80 + self.node:
                return
        raise TimeoutError("the node did not come up on the bus")

    def close(self) -> None:
        self.bus.shutdown()
        assert self.proc.stdin is not None
        self.proc.stdin.close()  # end of console input: the node exits 0
        assert self.proc.wait(timeout=10) == 0, self.proc.stderr.read() if self.proc.stderr else ""
        self.hub.stop()

    # ---------------------------------------------------------------- frames
    def frame(self, name: str, values: dict[str, int], counter: int | None = None,
              frame_id: int | None = None) -> can.Message:
        """A frame of message `name`; E2E ones protected with the next counter of this sender."""
        msg = self.db.get_message_by_name(name)
        if msg.frame_id in e2e_table(self.db):
            c = self.counters.get(name, 0) + 1 if counter is None else counter
            self.counters[name] = c
            data = protect(name, values, counter=c)
        else:
            data = bytes(msg.encode(values, strict=True, scaling=False))
        return can.Message(arbitration_id=msg.frame_id if frame_id is None else frame_id,
                           data=data, is_extended_id=False)

    def command(self, cmd: int, arg: int = 0, target: int | None = None) -> can.Message:
        self.seq = (self.seq + 1) & 0xFF
        return self.frame("HostCommand", {"Target": self.node if target is None else target,
                                          "Command": cmd, "Seq": self.seq, "Arg": arg})

    def send(self, *frames: can.Message) -> None:
        for f in frames:
            self.bus.send(f)

    def step(self, *frames: can.Message, timeout: float = 5.0) -> list[can.Message]:
        """Send frames, then one SimTick; every frame the node sent up to its SimStepDone."""
        self.send(*frames)
        self.tick += 1
        self.time_us += STEP_US
        self.send(self.frame("SimTick", {"Tick": self.tick, "Time_us": self.time_us}))
        got: list[can.Message] = []
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            msg = self.bus.recv(0.2)
            if msg is None:
                continue
            got.append(msg)
            if msg.arbitration_id == 0x7E0 + self.node and self.decode(msg)["Tick"] == self.tick:
                return got
        raise TimeoutError(f"no SimStepDone for tick {self.tick}")

    def decode(self, msg: can.Message) -> dict[str, Any]:
        return dict(self.db.decode_message(msg.arbitration_id, msg.data, decode_choices=False,
                                           scaling=False))

    def pick(self, frames: list[can.Message], name: str) -> list[dict[str, Any]]:
        fid = self.db.get_message_by_name(name).frame_id
        return [self.decode(m) for m in frames if m.arbitration_id == fid]

    def ack(self, cmd: can.Message) -> dict[str, Any]:
        """Send a command (sim clock) and return its acknowledgement."""
        acks = self.pick(self.step(cmd), f"CommandAck_N{self.node}")
        assert len(acks) == 1, acks
        return acks[0]

    def status(self) -> dict[str, Any]:
        """Status and heartbeat of the node, fresh (a REPORT command, then a step).

        After a frame with a wrong counter the node takes that counter as its reference, so the
        next REPORT may be refused too; like the host, this retries."""
        for _ in range(3):
            frames = self.step(self.command(7))
            st = self.pick(frames, f"Status_N{self.node}")
            hb = self.pick(frames, f"Heartbeat_N{self.node}")
            if st and hb:
                return {**hb[-1], **st[-1]}
        raise AssertionError("no status after three REPORT commands")


def _node(ringfw: Path, number: int) -> Iterator[Node]:
    n = Node(ringfw, number, "sim")
    try:
        yield n
    finally:
        n.close()


@pytest.fixture
def node1(ringfw: Path) -> Iterator[Node]:
    yield from _node(ringfw, 1)


@pytest.fixture
def node2(ringfw: Path) -> Iterator[Node]:
    yield from _node(ringfw, 2)


REJ_RANGE, REJ_STATE, REJ_TARGET, REJ_COUNTER = 4, 5, 7, 3


def test_refused_commands_are_counted_and_change_nothing(node1: Node) -> None:
    base = node1.status()
    assert base["State"] == NodeState.IDLE and base["Rejected"] == 0
    ack = node1.ack(node1.command(1, 500))  # CLIMB 500 mm: accepted
    assert ack["Result"] == AckResult.OK and ack["State"] == NodeState.RELEASING
    refusals = [  # (command, arg), the answer, the reason counted
        ((1, 500), AckResult.BUSY, REJ_STATE),          # climb: already moving
        ((4, 0), AckResult.BUSY, REJ_STATE),            # home while moving
        ((2, 0), AckResult.BAD_ARG, REJ_RANGE),         # descend 0 mm
        ((1, 20_001), AckResult.BAD_ARG, REJ_RANGE),    # beyond the largest climb
        ((6, 0), AckResult.REFUSED_STATE, REJ_STATE),   # resume while moving
    ]
    st = node1.status()
    rejected = st["Rejected"]
    # (the gait waits for the other ring's clamp meanwhile, up to its peer timeout)
    for (cmd, arg), result, reason in refusals:
        ack = node1.ack(node1.command(cmd, arg))
        assert ack["Result"] == result, (cmd, arg, ack)
        assert ack["State"] == st["State"], "a refused command changed the state"
        st = node1.status()
        assert st["Rejected"] == rejected + 1, "a refused command was not counted"
        assert st["LastReject"] == reason and st["LastRejectId"] == 0x010
        rejected += 1
    assert node1.ack(node1.command(5))["State"] == NodeState.ESTOP
    base = node1.status()["Rejected"]
    ack = node1.ack(node1.command(3))  # stop during an emergency stop
    assert ack["Result"] == AckResult.FAULT_ACTIVE
    st = node1.status()
    assert st["State"] == NodeState.ESTOP and st["Rejected"] == base + 1
    assert node1.ack(node1.command(1, 100))["Result"] == AckResult.FAULT_ACTIVE
    assert node1.status()["State"] == NodeState.ESTOP
    ack = node1.ack(node1.command(6))  # resume: back to idle, accepted, not counted
    assert ack["Result"] == AckResult.OK and ack["State"] == NodeState.IDLE
    assert node1.status()["Rejected"] == base + 2


def test_a_retry_is_answered_again_not_counted_again(node1: Node) -> None:
    rejected = node1.status()["Rejected"]
    frame = node1.command(1, 0)  # CLIMB 0 mm: bad argument
    assert node1.ack(frame)["Result"] == AckResult.BAD_ARG
    seq = node1.decode(frame)["Seq"]
    retry = node1.frame("HostCommand", {"Target": 1, "Command": 1, "Seq": seq, "Arg": 0})
    ack = node1.ack(retry)  # the same Seq, a new counter: the host did not hear the answer
    assert ack["Result"] == AckResult.BAD_ARG and ack["Seq"] == seq
    assert node1.status()["Rejected"] == rejected + 1


def test_motion_commands_only_for_the_gait_master(node2: Node) -> None:
    for cmd, arg in ((1, 500), (2, 500), (4, 0)):
        ack = node2.ack(node2.command(cmd, arg))
        assert ack["Result"] == AckResult.NOT_MASTER and ack["State"] == NodeState.IDLE
        st = node2.status()
        assert st["LastReject"] == REJ_TARGET and st["State"] == NodeState.IDLE
    assert node2.status()["Rejected"] == 3


def test_replayed_command_is_neither_acked_nor_executed(node1: Node) -> None:
    estop = node1.command(5)
    assert node1.ack(estop)["State"] == NodeState.ESTOP
    assert node1.ack(node1.command(6))["State"] == NodeState.IDLE  # resume
    before = node1.status()
    frames = node1.step(estop)  # the ESTOP again: its counter is behind
    assert not node1.pick(frames, "CommandAck_N1")
    st = node1.status()
    assert st["State"] == NodeState.IDLE, "a replayed ESTOP was executed"
    # the replay, and maybe the REPORT after it (the replay became the counter's reference)
    assert st["Rejected"] in (before["Rejected"] + 1, before["Rejected"] + 2)
    assert st["LastReject"] == REJ_COUNTER


def test_sim_node_takes_only_its_own_inputs(node1: Node) -> None:
    closed = {"PadContact": 7, "ClosedSw": 1, "OpenSw": 0, "TickLow": 0}
    node1.step(node1.frame("SimClampIn_N2", closed))  # ring B's clamp input: not ours
    assert node1.status()["Clamp"] == 0  # UNKNOWN
    node1.step(node1.frame("SimClampIn_N1", closed))
    assert node1.status()["Clamp"] == 3  # CLOSED_CONFIRMED


def test_wall_clock_node_ignores_the_plants_time(ringfw: Path) -> None:
    """A wall-clock node does not answer SimTick (its time is its own) but still takes its
    I/O from the sim range: the POSIX port has no other clamp, leg or sensor wiring."""
    n = Node(ringfw, 1, "wall")
    try:
        closed = {"PadContact": 7, "ClosedSw": 1, "OpenSw": 0, "TickLow": 0}
        n.send(n.frame("SimClampIn_N1", closed),
               n.frame("SimTick", {"Tick": 1, "Time_us": 20000}))
        deadline = time.monotonic() + 1.5
        beats: list[dict[str, Any]] = []
        while time.monotonic() < deadline:
            msg = n.bus.recv(0.1)
            assert msg is None or msg.arbitration_id != 0x7E1, "a wall-clock node answered a tick"
            if msg is not None and msg.arbitration_id == 0x81:
                beats.append(n.decode(msg))
        assert len(beats) >= 5
        assert beats[-1]["Clamp"] != 0, "the clamp input was not taken"
        assert all(b["RejectedLow"] == 0 for b in beats)
    finally:
        n.close()


def clamp_state(n: Node, name: str, state: int, counter: int | None = None,
                frame_id: int | None = None) -> can.Message:
    return n.frame(name, {"State": state, "PadContact": 7 if state == 3 else 0,
                          "ClosedSw": 1 if state == 3 else 0, "OpenSw": 0, "Release": 0,
                          "ReqSeq": 0, "TimeInState_ms": 0}, counter=counter, frame_id=frame_id)


def released(n: Node, frames: list[can.Message]) -> bool:
    outs = n.pick(frames, "SimClampOut_N2")
    assert outs, "no clamp output in the step"
    return bool(outs[-1]["Release"])


def test_interlock_takes_clamp_state_only_from_the_other_node_and_only_fresh(
        node2: Node) -> None:
    n = node2
    open_req = {"Request": 2, "Seq": 1}
    n.step(n.frame("ClampRequest_N1", open_req))  # initial: a reference only
    # ring A's state under node 2's own identifier (and data id): not the other node's word
    own = [n.frame("ClampState_N2", {"State": 3, "PadContact": 7, "ClosedSw": 1, "OpenSw": 0,
                                     "Release": 0, "ReqSeq": 0, "TimeInState_ms": 0})
           for _ in range(2)]
    assert not released(n, n.step(n.frame("ClampRequest_N1", open_req), *own))
    # the other node's first frame is only a reference: not yet evidence
    assert not released(n, n.step(n.frame("ClampRequest_N1", open_req),
                                  clamp_state(n, "ClampState_N1", 3)))
    # the next in sequence is: ring B may open
    assert released(n, n.step(n.frame("ClampRequest_N1", open_req),
                              clamp_state(n, "ClampState_N1", 3)))
    # a ring A that is no longer confirmed closed closes ring B again
    assert not released(n, n.step(n.frame("ClampRequest_N1", open_req),
                                  clamp_state(n, "ClampState_N1", 4)))
    assert released(n, n.step(n.frame("ClampRequest_N1", open_req),
                              clamp_state(n, "ClampState_N1", 3)))
    # a frame that skipped counters is rejected: no evidence, and the old one ages out
    jump = n.counters["ClampState_N1"] + 6
    rejected = n.status()["Rejected"]
    frames = []
    for _ in range(30):  # 600 ms > peer_timeout_ms (200)
        frames = n.step(n.frame("ClampRequest_N1", open_req),
                        clamp_state(n, "ClampState_N1", 3, counter=jump))
    assert not released(n, frames), "released on a stale clamp state"
    assert n.status()["Rejected"] >= rejected + 1
