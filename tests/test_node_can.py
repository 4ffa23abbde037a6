"""End to end over the virtual CAN bus: hub + two firmware node processes + the host.

Every bad frame a node receives must be counted as a rejection and change nothing else."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import can
import cantools
import pytest

from ringclimb.hil.bus.hub import Hub, HubConfig
from ringclimb.host.canlink import CanLink
from ringclimb.host.link import CommandRefusedError, Link, ParamError
from ringclimb.host.seriallink import SerialLink
from ringclimb.protocol.db import database
from ringclimb.protocol.e2e import protect
from ringclimb.protocol.enums import AckResult, NodeState, ParamStatus, Role

BUS = "ringclimb"
ClampInputs = Callable[[can.BusABC, dict[int, bool]], None]  # the conftest fixture


@dataclass
class Rig:
    hub: Hub
    nodes: dict[int, subprocess.Popen[str]]
    link: CanLink
    raw: can.BusABC
    consoles: dict[int, str]

    def spec(self) -> str:
        return f"socketcand:127.0.0.1:{self.hub.port}:{BUS}"


def start_node(ringfw: Path, spec: str, node: int, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [str(ringfw), "--node", str(node), "--can", spec, "--console", "pty", *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def console_path(proc: subprocess.Popen[str]) -> str:
    assert proc.stdout is not None
    first = proc.stdout.readline().strip()
    assert first.startswith("console: /dev/pts/"), first
    return first.split(": ", 1)[1]


def open_raw(port: int) -> can.BusABC:
    return can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel=BUS, tcp_tune=True)


@pytest.fixture
def rig(ringfw: Path) -> Iterator[Rig]:
    hub = Hub(HubConfig(host="127.0.0.1", port=0)).start()
    spec = f"socketcand:127.0.0.1:{hub.port}:{BUS}"
    nodes = {n: start_node(ringfw, spec, n) for n in (1, 2)}
    consoles = {n: console_path(p) for n, p in nodes.items()}
    link = CanLink(open_raw(hub.port))
    raw = open_raw(hub.port)
    r = Rig(hub, nodes, link, raw, consoles)
    try:
        for n in (1, 2):
            link.status(n, timeout=5.0)
        yield r
    finally:
        link.close()
        raw.shutdown()
        for p in nodes.values():
            p.terminate()
        for p in nodes.values():
            assert p.wait(timeout=10) == 0, p.stderr.read() if p.stderr else ""
        hub.stop()


def rejected(link: CanLink, node: int) -> int:
    """The node's rejected-frame counter from a fresh Status frame."""
    link.command(node, "REPORT", timeout=2.0)
    time.sleep(0.15)
    st = link.status(node, timeout=2.0)
    return st.rejected


def test_heartbeats_decode_with_the_dbc(rig: Rig) -> None:
    db = cantools.database.load_file(str(Path(__file__).parents[1] / "protocol" / "ringclimb.dbc"))
    seen: dict[int, dict] = {}
    deadline = time.monotonic() + 3
    while len(seen) < 2 and time.monotonic() < deadline:
        msg = rig.raw.recv(0.5)
        if msg is not None and msg.arbitration_id in (0x81, 0x82):
            seen[msg.arbitration_id] = db.decode_message(msg.arbitration_id, msg.data,
                                                          scaling=False)
    assert set(seen) == {0x81, 0x82}
    assert str(seen[0x81]["Role"]) == "GAIT_MASTER" and str(seen[0x82]["Role"]) == "FOLLOWER"
    assert str(seen[0x81]["State"]) == "IDLE"


def test_commands_over_can(rig: Rig) -> None:
    link = rig.link
    ack = link.command(1, "CLIMB", 500)
    assert ack.result == AckResult.OK and ack.state == NodeState.RELEASING
    with pytest.raises(CommandRefusedError) as e:
        link.command(1, "CLIMB", 500)
    assert e.value.ack.result == AckResult.BUSY
    with pytest.raises(CommandRefusedError) as e:
        link.command(2, "CLIMB", 500)
    assert e.value.ack.result == AckResult.NOT_MASTER
    with pytest.raises(CommandRefusedError) as e:
        link.command(1, "DESCEND", 0)
    assert e.value.ack.result in (AckResult.BAD_ARG, AckResult.BUSY)
    acks = link.command_all("STOP")
    assert acks[1].ok and acks[2].ok
    assert link.command(1, "ESTOP").state == NodeState.ESTOP
    assert link.command(1, "RESUME").state == NodeState.IDLE


def heard(bus: can.BusABC, heartbeat_id: int, state: NodeState) -> None:
    """Wait for a heartbeat with that state (the other node receives it at the same time)."""
    while bus.recv(0.0) is not None:
        pass
    deadline = time.monotonic() + 5.0
    while True:
        assert time.monotonic() < deadline, f"no heartbeat 0x{heartbeat_id:X} in {state.name}"
        m = bus.recv(0.2)
        if m is not None and m.arbitration_id == heartbeat_id and m.data[0] == state:
            time.sleep(0.05)
            return


def test_parameters_over_can(rig: Rig, clamp_inputs: ClampInputs) -> None:
    link = rig.link
    clamp_inputs(rig.raw, {1: True, 2: True})
    assert link.param_get(1, "step_um") == 30000
    assert link.param_set(2, "step_um", 42000) == 42000
    assert link.param_get(2, "step_um") == 42000
    assert link.param_get(1, "step_um") == 30000
    with pytest.raises(ParamError):
        link.param_set(1, "step_um", 1)
    with pytest.raises(ParamError):
        link.param_get(1, 999)
    link.command(1, "CLIMB", 100)
    with pytest.raises(ParamError) as e:
        link.param_set(1, "step_um", 40000)  # refused while moving
    assert e.value.status == ParamStatus.REFUSED_MOVING
    assert link.param_get(1, "step_um") == 30000
    link.command(1, "STOP")


def test_parameter_writes_need_the_robot_idle_with_both_rings_clamped(
    rig: Rig, clamp_inputs: ClampInputs
) -> None:
    link = rig.link
    # both nodes idle, but no clamp confirmed yet (and the nodes hear each other)
    for n in (1, 2):
        with pytest.raises(ParamError) as e:
            link.param_set(n, "heartbeat_ms", 90)
        assert e.value.status == ParamStatus.REFUSED_UNCLAMPED
    clamp_inputs(rig.raw, {1: True, 2: True})
    assert link.param_set(1, "heartbeat_ms", 90) == 90
    assert link.param_set(2, "heartbeat_ms", 90) == 90
    # ring B opens: neither node accepts a write, and nothing changes
    clamp_inputs(rig.raw, {2: False})
    for n in (1, 2):
        with pytest.raises(ParamError) as e:
            link.param_set(n, "heartbeat_ms", 80)
        assert e.value.status == ParamStatus.REFUSED_UNCLAMPED
        assert link.param_get(n, "heartbeat_ms") == 90
    clamp_inputs(rig.raw, {2: True})
    assert link.param_set(2, "heartbeat_ms", 80) == 80
    # node 1 e-stopped: the robot is not idle, for node 2 either
    link.command(1, "ESTOP")
    heard(rig.raw, 0x81, NodeState.ESTOP)  # node 2 has node 1's heartbeat
    for n in (1, 2):
        with pytest.raises(ParamError) as e:
            link.param_set(n, "heartbeat_ms", 70)
        assert e.value.status == ParamStatus.REFUSED_MOVING
    link.command(1, "RESUME")
    heard(rig.raw, 0x81, NodeState.IDLE)
    assert link.param_set(2, "heartbeat_ms", 70) == 70
    # the console says the same
    serial_link = SerialLink(rig.consoles)
    try:
        clamp_inputs(rig.raw, {1: False})
        with pytest.raises(ParamError) as e:
            serial_link.param_set(1, "heartbeat_ms", 60)
        assert e.value.status == ParamStatus.REFUSED_UNCLAMPED
    finally:
        serial_link.close()


def send_raw(bus: can.BusABC, frame_id: int, data: bytes) -> None:
    bus.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False))


def test_bad_frames_are_counted_and_never_acted_on(rig: Rig) -> None:
    link, raw = rig.link, rig.raw
    before = rejected(link, 1)
    good = protect("HostCommand", {"Target": 1, "Command": 5, "Seq": 7, "Arg": 0}, counter=3)
    # bad CRC (an ESTOP that must not happen)
    bad_crc = bytes([good[0] ^ 0x01]) + good[1:]
    send_raw(raw, 0x010, bad_crc)
    # wrong length
    send_raw(raw, 0x010, good[:7])
    # bit flips anywhere in the payload
    for bit in range(8, 64, 7):
        flipped = bytearray(good)
        flipped[bit // 8] ^= 1 << (bit % 8)
        send_raw(raw, 0x010, bytes(flipped))
    # a parameter request of the wrong length
    send_raw(raw, 0x060, bytes([1, 0, 0]))
    time.sleep(0.3)
    after = rejected(link, 1)
    assert after - before >= 2 + 8 + 1
    assert link.status(1).state == NodeState.IDLE, "a rejected ESTOP changed the state"


def test_stale_counter_is_rejected(rig: Rig) -> None:
    link, raw = rig.link, rig.raw
    frame = protect("HostCommand", {"Target": 2, "Command": 5, "Seq": 9, "Arg": 0}, counter=5)
    send_raw(raw, 0x010, frame)  # accepted: ESTOP node 2
    time.sleep(0.2)
    assert link.status(2).state == NodeState.ESTOP
    link.command(2, "RESUME")
    before = rejected(link, 2)
    send_raw(raw, 0x010, frame)  # replayed frame: the counter did not move
    time.sleep(0.2)
    assert rejected(link, 2) > before
    assert link.status(2).state == NodeState.IDLE, "a replayed ESTOP was acted on"


def test_garbage_on_the_bus_does_not_hurt(rig: Rig) -> None:
    raw = rig.raw
    db = database()
    for frame_id in range(0x000, 0x7FF, 37):
        for length in (0, 3, 8):
            send_raw(raw, frame_id, bytes((frame_id + i) & 0xFF for i in range(length)))
    time.sleep(0.5)
    for n in (1, 2):
        st = rig.link.status(n, timeout=2.0)
        assert st.state == NodeState.IDLE
    assert rig.link.param_get(1, "cond_max") == 10
    assert db is not None


def test_nodes_reconnect_after_the_hub_restarts(ringfw: Path) -> None:
    hub = Hub(HubConfig(host="127.0.0.1", port=0)).start()
    port = hub.port
    spec = f"socketcand:127.0.0.1:{port}:{BUS}"
    node = start_node(ringfw, spec, 1)
    try:
        link = CanLink(open_raw(port))
        link.status(1, timeout=5.0)
        link.close()
        hub.stop()
        time.sleep(0.5)
        assert node.poll() is None, "the node died with the hub"
        hub = Hub(HubConfig(host="127.0.0.1", port=port)).start()
        link = CanLink(open_raw(port))
        st = link.status(1, timeout=5.0)
        assert st.state == NodeState.IDLE
        link.close()
    finally:
        node.terminate()
        assert node.wait(timeout=10) == 0
        hub.stop()


def test_sim_clock_answers_each_tick(ringfw: Path) -> None:
    hub = Hub(HubConfig(host="127.0.0.1", port=0)).start()
    spec = f"socketcand:127.0.0.1:{hub.port}:{BUS}"
    nodes = [start_node(ringfw, spec, n, "--clock", "sim") for n in (1, 2)]
    raw = open_raw(hub.port)
    db = database()
    tick_msg = db.get_message_by_name("SimTick")
    try:
        time.sleep(0.5)  # let both nodes connect
        done: dict[int, list[int]] = {1: [], 2: []}
        heartbeats = 0
        for tick in range(1, 21):
            send_raw(
                raw, tick_msg.frame_id, tick_msg.encode({"Tick": tick, "Time_us": tick * 20_000},
                                                          scaling=False)
            )
            deadline = time.monotonic() + 2
            got: set[int] = set()
            while got != {1, 2} and time.monotonic() < deadline:
                msg = raw.recv(0.2)
                if msg is None:
                    continue
                if msg.arbitration_id in (0x7E1, 0x7E2):
                    n = msg.arbitration_id - 0x7E0
                    d = db.decode_message(msg.arbitration_id, msg.data, scaling=False)
                    if d["Tick"] == tick:
                        done[n].append(tick)
                        got.add(n)
                elif msg.arbitration_id in (0x81, 0x82):
                    heartbeats += 1
            assert got == {1, 2}, f"tick {tick}: step done from {got}"
        assert done[1] == list(range(1, 21)) and done[2] == list(range(1, 21))
        # 20 ticks of 20 ms = 400 ms of simulated time: heartbeats every 100 ms, no more
        assert 6 <= heartbeats <= 12
    finally:
        raw.shutdown()
        for p in nodes:
            p.terminate()
            assert p.wait(timeout=10) == 0
        hub.stop()


@pytest.mark.parametrize("transport", ["can", "serial"])
def test_one_interface_for_both_transports(rig: Rig, transport: str,
                                           clamp_inputs: ClampInputs) -> None:
    """The same calls drive the nodes over CAN and over their consoles."""
    link: Link = rig.link if transport == "can" else SerialLink(rig.consoles)
    try:
        st = link.status(1)
        assert st.node == 1 and st.role == Role.GAIT_MASTER and st.state == NodeState.IDLE
        assert link.status(2).role == Role.FOLLOWER
        clamp_inputs(rig.raw, {1: True, 2: True})
        assert link.param_set(1, "step_um", 25000) == 25000
        assert link.param_get(1, "step_um") == 25000
        with pytest.raises(ParamError):
            link.param_set(1, "step_um", 99)
        with pytest.raises(ParamError):
            link.param_get(1, "no_such_param")
        assert link.climb(250).state == NodeState.RELEASING
        with pytest.raises(CommandRefusedError) as e:
            link.climb(250)
        assert e.value.ack.result == AckResult.BUSY
        with pytest.raises(CommandRefusedError) as e:
            link.command(2, "CLIMB", 10)
        assert e.value.ack.result == AckResult.NOT_MASTER
        assert link.command(1, "ESTOP").state == NodeState.ESTOP
        assert link.command(1, "RESUME").state == NodeState.IDLE
        # heartbeats are periodic: the status catches up within a heartbeat period
        deadline = time.monotonic() + 2.0
        while link.status(1).state != NodeState.IDLE:
            assert time.monotonic() < deadline, "status never showed the resumed node"
            time.sleep(0.05)
    finally:
        if transport == "serial":
            link.close()
