"""CanLink, the CLI and the monitor against a small Python fake node that speaks the DBC."""

from __future__ import annotations

import io
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import can
import pytest

from ringclimb import cli
from ringclimb.hil.bus.hub import Hub, HubConfig
from ringclimb.host.canlink import CanLink, resolve_bus_config
from ringclimb.host.link import CommandRefusedError, LinkTimeoutError, ParamError
from ringclimb.host.monitor import Monitor, MonitorOptions
from ringclimb.host.telemetry import CentringResult, Heartbeat, IkLegs, IkPose, TelemetryDecoder
from ringclimb.protocol import E2EReceiver, E2ESender, Verdict, database, protect_bytes
from ringclimb.protocol.enums import (
    AckResult,
    ClampState,
    Command,
    FaultBit,
    NodeState,
    ParamOp,
    ParamStatus,
    Role,
)

ROOT = Path(__file__).resolve().parent.parent


# ---------------------------------------------------------------------- the fake node
@dataclass
class FakeNode:
    """Answers HostCommand and ParamRequest per the DBC; sends heartbeats and status.

    Behaviour follows protocol/README.md: E2E-checked commands (rejections counted, never
    acknowledged), acks for the addressed node only, a repeated Seq re-acknowledged without
    acting again, HostCommand freshness reset after 1 s without one.
    """

    bus: can.BusABC
    node: int
    heartbeat_s: float = 0.05
    mute: bool = False  #: never acknowledge
    drop_acks: int = 0  #: swallow this many acks first (to test retries)
    state: NodeState = NodeState.IDLE
    params: dict[int, list[int]] = field(default_factory=lambda: {
        5: [30000, 5000, 60000], 9: [1, 0, 1], 12: [100, 20, 1000]})
    executed: list[tuple[Command, int]] = field(default_factory=list)
    rejected: int = 0

    def __post_init__(self) -> None:
        self.db = database()
        self._rx = E2EReceiver(self.db)
        self._tx = E2ESender(self.db)
        self._stop = threading.Event()
        self._last_cmd: tuple[int, float, bytes] | None = None
        self._last_valid_cmd = 0.0
        self._t0 = time.monotonic()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5)

    def _send(self, name: str, signals: dict[str, int]) -> None:
        msg = self.db.get_message_by_name(name)
        if "Crc" in [s.name for s in msg.signals]:
            data = self._tx.protect(name, signals)
        else:
            data = msg.encode(signals, strict=True, scaling=False)
        self.bus.send(can.Message(arbitration_id=msg.frame_id, data=data, is_extended_id=False))

    def heartbeat(self) -> None:
        self._send(f"Heartbeat_N{self.node}", {
            "State": int(self.state), "Role": 1 if self.node == 1 else 2, "Free": 0,
            "SimClock": 0, "Clamp": int(ClampState.CLOSED_CONFIRMED), "Faults": 0,
            "Uptime_s": int(time.monotonic() - self._t0), "RejectedLow": self.rejected & 0xFF,
            "IntervalLow": 0})

    def status(self) -> None:
        self._send(f"Status_N{self.node}", {
            "RxFrames": 0, "Rejected": self.rejected, "LastReject": 2 if self.rejected else 0,
            "LastRejectId": 0x10 if self.rejected else 0, "ProtocolVersion": 1})

    def _run(self) -> None:
        next_hb = 0.0
        next_status = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_hb:
                self.heartbeat()
                next_hb = now + self.heartbeat_s
            if now >= next_status:
                self.status()
                next_status = now + 0.2
            msg = self.bus.recv(0.01)
            if msg is None:
                continue
            name = None
            try:
                name = self.db.get_message_by_frame_id(msg.arbitration_id).name
            except KeyError:
                continue
            if name == "HostCommand":
                self._command(bytes(msg.data))
            elif name == "ParamRequest":
                self._param(bytes(msg.data))

    def _command(self, data: bytes) -> None:
        now = time.monotonic()
        if now - self._last_valid_cmd > 1.0:
            self._rx.reset(0x010)
        verdict = self._rx.receive((0x010, data))
        if not verdict.accepted:
            self.rejected += 1
            return
        self._last_valid_cmd = now
        v = self.db.get_message_by_name("HostCommand").decode(data, decode_choices=False,
                                                               scaling=False)
        if v["Target"] not in (self.node, 15):
            return
        seq, cmd, arg = int(v["Seq"]), Command(v["Command"]), int(v["Arg"])
        if self._last_cmd is not None and self._last_cmd[0] == seq and now - self._last_cmd[1] < 1:
            ack = self._last_cmd[2]  # a retry: answer again, do not act twice
        else:
            result = self._execute(cmd, arg)
            ack = bytes([seq, int(cmd), int(result), int(self.state)])
            self._last_cmd = (seq, now, ack)
        if self.mute:
            return
        if self.drop_acks > 0:
            self.drop_acks -= 1
            return
        self._send(f"CommandAck_N{self.node}", {"Node": self.node, "Seq": ack[0],
                                                "Command": ack[1], "Result": ack[2],
                                                "State": ack[3], "Detail": 0})

    def _execute(self, cmd: Command, arg: int) -> AckResult:
        self.executed.append((cmd, arg))
        if cmd in (Command.CLIMB, Command.DESCEND, Command.HOME):
            if self.node != 1:
                return AckResult.NOT_MASTER
            if cmd is not Command.HOME and arg <= 0:
                return AckResult.BAD_ARG
            if self.state is not NodeState.IDLE:
                return AckResult.REFUSED_STATE
            self.state = NodeState.HOMING if cmd is Command.HOME else NodeState.MOVING
            return AckResult.OK
        if cmd is Command.STOP:
            self.state = NodeState.STOPPED
            return AckResult.OK
        if cmd is Command.ESTOP:
            self.state = NodeState.ESTOP
            return AckResult.OK
        if cmd is Command.RESUME:
            if self.state not in (NodeState.STOPPED, NodeState.ESTOP):
                return AckResult.REFUSED_STATE
            self.state = NodeState.IDLE
            return AckResult.OK
        if cmd is Command.REPORT:
            self.heartbeat()
            return AckResult.OK
        return AckResult.UNKNOWN_COMMAND

    def _param(self, data: bytes) -> None:
        v = self.db.get_message_by_name("ParamRequest").decode(data, decode_choices=False,
                                                                scaling=False)
        if v["Target"] != self.node:
            return
        op, pid, value = ParamOp(v["Op"]), int(v["ParamId"]), int(v["Value"])
        status = ParamStatus.OK
        ids = sorted(self.params)
        if op is ParamOp.GET_BY_INDEX:
            if pid < len(ids):
                pid = ids[pid]
            else:
                status = ParamStatus.UNKNOWN_ID
        if status is ParamStatus.OK and pid not in self.params:
            status = ParamStatus.UNKNOWN_ID
        if status is ParamStatus.OK and op is ParamOp.SET:
            if self.state is NodeState.MOVING:
                status = ParamStatus.REFUSED_MOVING
            else:
                _, lo, hi = self.params[pid]
                if lo <= value <= hi:
                    self.params[pid][0] = value
                else:
                    status = ParamStatus.OUT_OF_RANGE
        out = self.params[pid][0] if pid in self.params else 0
        self._send(f"ParamReply_N{self.node}", {"Seq": int(v["Seq"]), "Op": int(op),
                                                 "Status": int(status), "ParamId": pid,
                                                 "Value": out})


def pc_bus(port: int) -> can.BusABC:
    return can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel="vcan0",
                   tcp_tune=True)


@dataclass
class Rig:
    hub: Hub
    nodes: dict[int, FakeNode]
    link: CanLink

    @property
    def port(self) -> int:
        return self.hub.port


@pytest.fixture
def rig() -> Iterator[Rig]:
    hub = Hub(HubConfig(port=0, raw_grace_s=0.01)).start()
    nodes = {n: FakeNode(pc_bus(hub.port), n) for n in (1, 2)}
    link = CanLink.open(host="127.0.0.1", port=hub.port)
    time.sleep(0.05)
    try:
        yield Rig(hub, nodes, link)
    finally:
        link.close()
        for node in nodes.values():
            node.stop()
            node.bus.shutdown()
        hub.stop()


# ---------------------------------------------------------------------- CanLink
def test_status_from_heartbeats(rig: Rig) -> None:
    st1 = rig.link.status(1)
    st2 = rig.link.status(2)
    assert (st1.node, st1.state, st1.role, st1.clamp) == (1, NodeState.IDLE, Role.GAIT_MASTER,
                                                          ClampState.CLOSED_CONFIRMED)
    assert st2.role is Role.FOLLOWER and st2.faults == FaultBit(0)
    assert st1.age_s < 0.5
    assert "state IDLE" in st1.summary()


def test_command_ack_and_refusal(rig: Rig) -> None:
    ack = rig.link.climb(120)
    assert ack.ok and ack.node == 1 and ack.state is NodeState.MOVING
    assert rig.nodes[1].executed == [(Command.CLIMB, 120)]
    with pytest.raises(CommandRefusedError) as err:
        rig.link.climb(10)
    assert err.value.ack.result is AckResult.REFUSED_STATE
    ack = rig.link.command(1, "descend", 5, check=False)
    assert ack.result is AckResult.REFUSED_STATE
    with pytest.raises(CommandRefusedError, match="not the gait master"):
        rig.link.command(2, Command.CLIMB, 10)
    assert rig.link.stop().ok
    acks = rig.link.command_all(Command.RESUME, check=False)  # node 2 was never stopped
    assert acks[1].result is AckResult.OK and acks[1].state is NodeState.IDLE
    assert acks[2].result is AckResult.REFUSED_STATE
    with pytest.raises(CommandRefusedError):
        rig.link.command_all(Command.RESUME)


def test_broadcast_stop_reaches_both(rig: Rig) -> None:
    acks = rig.link.command_all(Command.ESTOP)
    assert set(acks) == {1, 2}
    assert all(a.state is NodeState.ESTOP for a in acks.values())
    with pytest.raises(ValueError):
        rig.link.command(15, Command.STOP)


def test_bad_argument_is_refused(rig: Rig) -> None:
    with pytest.raises(CommandRefusedError, match="distance must be 1..20000 mm"):
        rig.link.climb(0)
    with pytest.raises(ValueError):
        rig.link.command(1, "fly")
    with pytest.raises(ValueError):
        rig.link.command(1, Command.NONE)  # outside the DBC range


def test_timeout_when_node_is_silent(rig: Rig) -> None:
    rig.nodes[2].mute = True
    t0 = time.monotonic()
    with pytest.raises(LinkTimeoutError, match="node\\(s\\) 2"):
        rig.link.command(2, Command.STOP, timeout=0.4)
    assert 0.35 < time.monotonic() - t0 < 1.5
    # the node acted once per attempt? no: the retry carries the same Seq, it acts once
    assert rig.nodes[2].executed == [(Command.STOP, 0)]


def test_retry_after_lost_ack_acts_once(rig: Rig) -> None:
    rig.nodes[1].drop_acks = 1
    ack = rig.link.command(1, Command.STOP, timeout=1.0)
    assert ack.ok
    assert rig.nodes[1].executed == [(Command.STOP, 0)]


def test_status_timeout(rig: Rig) -> None:
    rig.nodes[2].stop()
    time.sleep(0.6)
    with pytest.raises(LinkTimeoutError, match="heartbeat"):
        rig.link.status(2, timeout=0.3)


def test_params(rig: Rig) -> None:
    assert rig.link.param_get(1, "step_um") == 30000
    assert rig.link.param_set(1, "step_um", 45000) == 45000
    assert rig.link.param_get(1, 5) == 45000
    assert rig.link.param_get(1, "0x5") == 45000
    with pytest.raises(ParamError) as err:
        rig.link.param_set(1, "step_um", 70000)
    assert err.value.status is ParamStatus.OUT_OF_RANGE
    with pytest.raises(ParamError, match="UNKNOWN_ID"):
        rig.link.param_get(1, 4242)
    with pytest.raises(ParamError, match="UNKNOWN_ID"):
        rig.link.param_get(1, "no_such_param")
    assert rig.link.param_list(2) == [(5, 30000), (9, 1), (12, 100)]
    rig.link.climb(10)
    with pytest.raises(ParamError, match="REFUSED_MOVING"):
        rig.link.param_set(1, "heartbeat_ms", 200)


def test_e2e_failures_are_counted_and_dropped(rig: Rig) -> None:
    raw = pc_bus(rig.port)
    try:
        time.sleep(0.05)
        db = database()
        ack_msg = db.get_message_by_name("CommandAck_N1")
        good = E2ESender().protect("CommandAck_N1", {"Node": 1, "Seq": 1, "Command": 3,
                                                     "Result": 0, "State": 7, "Detail": 0})
        bad = bytes([good[0] ^ 1]) + good[1:]
        before = rig.link.counters.rejected_e2e
        raw.send(can.Message(arbitration_id=ack_msg.frame_id, data=bad, is_extended_id=False))
        raw.send(can.Message(arbitration_id=ack_msg.frame_id, data=good[:5],
                             is_extended_id=False))
        deadline = time.monotonic() + 2
        while rig.link.counters.rejected_e2e < before + 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert rig.link.counters.rejected_e2e == before + 2
        # a corrupted command is not acted on by the node, and not acknowledged
        cmd = E2ESender().protect("HostCommand", {"Target": 1, "Command": 3, "Seq": 9,
                                                  "Arg": 0})
        raw.send(can.Message(arbitration_id=0x010, data=cmd[:1] + bytes([cmd[1] ^ 0x10]) + cmd[2:],
                             is_extended_id=False))
        time.sleep(0.2)
        assert rig.nodes[1].executed == [] and rig.nodes[1].rejected == 1
        assert rig.link.status(1).rejected == 1  # the node reports it (Status.Rejected)
    finally:
        raw.shutdown()


def _centring_frames(node: int, interval: int, values: list[int]) -> list[bytes]:
    msg = database().get_message_by_name(f"Centring_N{node}")
    names = ["Dx_q8", "Dy_q8", "Radius_q8", "Us1_um", "Us2_um", "Us3_um"]
    return [msg.encode({"Interval": interval, "Index": i, names[i]: values[i], "FitStatus": 0,
                        "Method": 1, "Valid": 7, "Used": 7}, scaling=False) for i in range(6)]


def test_telemetry_sets_are_assembled(rig: Rig) -> None:
    raw = pc_bus(rig.port)
    try:
        time.sleep(0.05)
        got: list[CentringResult] = []
        rig.link.add_listener(lambda t: got.append(t) if isinstance(t, CentringResult) else None)
        frames = _centring_frames(2, 7, [256, -512, 25600000, 140000, 150000, 160000])
        stale = _centring_frames(2, 6, [1, 1, 1, 1, 1, 1])
        # an incomplete set of interval 6, then the full set of interval 7
        for data in stale[:3] + frames:
            raw.send(can.Message(arbitration_id=0x102, data=data, is_extended_id=False))
        res = rig.link.wait_for(lambda t: isinstance(t, CentringResult), 2.0)
        assert isinstance(res, CentringResult)
        assert (res.node, res.interval, res.dx_um, res.dy_um, res.radius_um) == (
            2, 7, 1.0, -2.0, 100000.0)
        assert res.readings_um == (140000, 150000, 160000)
        time.sleep(0.1)
        assert len(got) == 1
    finally:
        raw.shutdown()


def test_decoder_ik_sets() -> None:
    db = database()
    dec = TelemetryDecoder(db)
    pose = db.get_message_by_name("IkPose_N1")
    names = [s.name for s in pose.signals if s.multiplexer_ids]
    values = list(range(-6, 7))
    out = []
    for i, name in enumerate(sorted(names, key=lambda n: pose.get_signal_by_name(n)
                                    .multiplexer_ids[0])):
        data = pose.encode({"Interval": 3, "Index": i, name: values[i], "Verdict": 0,
                            "Frame": 1}, scaling=False)
        out += dec.decode(pose.frame_id, data)
    assert len(out) == 1 and isinstance(out[0], IkPose)
    assert out[0].pos_um == (-6, -5, -4) and out[0].rot_q30 == tuple(range(-3, 6))
    assert out[0].step_um == 6
    legs = db.get_message_by_name("IkLegs_N1")
    res = []
    for i in range(6):
        res += dec.decode(legs.frame_id, legs.encode({"Interval": 9, "Index": i,
                                                      f"Leg{i + 1}_q8": 1000 * i,
                                                      "Verdict": 2, "LimitMask": 4},
                                                     scaling=False))
    assert isinstance(res[0], IkLegs) and res[0].legs_q8 == tuple(1000 * i for i in range(6))
    with pytest.raises(KeyError):
        dec.decode(0x3FF, bytes(8))
    with pytest.raises(ValueError):
        dec.decode(0x081, bytes(3))


def test_canlink_over_python_can_virtual_bus() -> None:
    """Any python-can bus works: the same link over python-can's in-process virtual bus."""
    node_bus = can.Bus(interface="virtual", channel="rc-virtual")
    node = FakeNode(node_bus, 1)
    link = CanLink(can.Bus(interface="virtual", channel="rc-virtual"))
    try:
        assert link.status(1).state is NodeState.IDLE
        assert link.climb(3).ok
    finally:
        link.close()
        node.stop()
        node_bus.shutdown()


def test_dead_bus_is_noticed() -> None:
    hub = Hub(HubConfig(port=0)).start()
    link = CanLink.open(host="127.0.0.1", port=hub.port)
    hub.stop()
    deadline = time.monotonic() + 5
    while link.alive and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not link.alive
    with pytest.raises(Exception, match="bus gone"):
        link.command(1, Command.STOP, timeout=0.2)
    link.close()


def test_bus_config_resolution(monkeypatch: pytest.MonkeyPatch) -> None:
    for var in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_BITRATE", "CAN_CONFIG"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setattr(can.util, "CONFIG_FILES", [])
    monkeypatch.setattr(can, "rc", {})
    cfg = resolve_bus_config()
    assert (cfg["interface"], cfg["host"], cfg["port"], cfg["channel"], cfg["tcp_tune"]) == (
        "socketcand", "127.0.0.1", 29536, "vcan0", True)
    cfg = resolve_bus_config(host="localhost", port=1234, channel="b2")
    assert (cfg["host"], cfg["port"], cfg["channel"]) == ("localhost", 1234, "b2")
    monkeypatch.setenv("CAN_INTERFACE", "virtual")
    monkeypatch.setenv("CAN_CHANNEL", "envchan")
    cfg = resolve_bus_config()
    assert (cfg["interface"], cfg["channel"]) == ("virtual", "envchan")
    cfg = resolve_bus_config("socketcand", port=5)
    assert cfg["interface"] == "socketcand" and cfg["port"] == 5
    with pytest.raises(can.CanInterfaceNotImplementedError):
        resolve_bus_config("nonsense")


# ---------------------------------------------------------------------- CLI and monitor
def test_cli_status_commands_params(rig: Rig, capsys: pytest.CaptureFixture[str]) -> None:
    hub = ["--port", str(rig.port)]
    assert cli.main(["status", *hub]) == 0
    out = capsys.readouterr().out
    assert "node 1, state IDLE" in out and "node 2, state IDLE" in out
    assert cli.main(["climb", "50", *hub]) == 0
    assert "node 1: CLIMB OK, state MOVING" in capsys.readouterr().out
    assert cli.main(["climb", "50", *hub]) == 1
    assert "not allowed in state" in capsys.readouterr().err
    assert cli.main(["stop", *hub]) == 0
    out = capsys.readouterr().out
    assert "node 1: STOP OK" in out and "node 2: STOP OK" in out
    assert cli.main(["param", "get", "step_um", *hub]) == 0
    assert "step_um = 30000" in capsys.readouterr().out
    with pytest.raises(SystemExit) as refused:  # checked before anything is sent
        cli.main(["param", "set", "step_um", "99999", *hub])
    assert refused.value.code == 2
    assert "out of range: 5000..60000 um" in capsys.readouterr().err
    assert cli.main(["param", "list", "--node", "2", *hub]) == 0
    assert "centring_beam = 1  (id 9)" in capsys.readouterr().out
    rig.nodes[2].mute = True
    assert cli.main(["home", "--node", "2", "--timeout", "0.3", *hub]) == 3
    assert "no acknowledgement" in capsys.readouterr().err


def test_cli_no_hub(capsys: pytest.CaptureFixture[str]) -> None:
    hub = Hub(HubConfig(port=0))
    hub.bind()
    port = hub.port
    hub.stop()  # closes the listening socket: nothing listens on that port now
    t0 = time.monotonic()
    code = cli.main(["status", "--port", str(port), "--node", "1", "--timeout", "0.2"])
    assert code == 3 and time.monotonic() - t0 < 3
    assert "no socketcand server" in capsys.readouterr().err


def test_monitor_decodes(rig: Rig) -> None:
    out = io.StringIO()
    bus = pc_bus(rig.port)
    raw = pc_bus(rig.port)
    try:
        time.sleep(0.05)
        for data in _centring_frames(1, 2, [512, 256, 2560000, 1, 2, 3]):
            raw.send(can.Message(arbitration_id=0x101, data=data, is_extended_id=False))
        good = protect_bytes(0x31, database().get_message_by_name("ClampState_N1").encode({
            "Crc": 0, "Counter": 0, "State": 3, "PadContact": 7, "ClosedSw": 1, "OpenSw": 0,
            "Release": 0, "ReqSeq": 0, "TimeInState_ms": 5}, scaling=False), 0)
        raw.send(can.Message(arbitration_id=0x031, data=good, is_extended_id=False))
        raw.send(can.Message(arbitration_id=0x031, data=good, is_extended_id=False))
        raw.send(can.Message(arbitration_id=0x3AB, data=b"\x01\x02", is_extended_id=False))
        Monitor(bus, out, MonitorOptions(duration_s=1.0)).run()
    finally:
        bus.shutdown()
        raw.shutdown()
    text = out.getvalue()
    assert re.search(r"081 Heartbeat_N1 +State=IDLE Role=GAIT_MASTER", text)
    assert "--- Centring_N1 interval 2: dx +0.0020 mm dy +0.0010 mm r 10.0000 mm" in text
    assert re.search(r"031 ClampState_N1 +Crc=\d+ Counter=0 State=CLOSED_CONFIRMED", text)
    assert "e2e initial" in text and "e2e repeated" in text
    assert "3AB ?" in text


def test_monitor_only_filter_and_count(rig: Rig) -> None:
    out = io.StringIO()
    bus = pc_bus(rig.port)
    try:
        n = Monitor(bus, out, MonitorOptions(only=("Status_*",), count=30)).run()
    finally:
        bus.shutdown()
    assert n == 30
    lines = out.getvalue().splitlines()
    assert lines and all("Status_N" in line for line in lines)


def test_monitor_cli_ctrl_c_exits_cleanly(rig: Rig) -> None:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.Popen([sys.executable, "-m", "ringclimb", "monitor", "--port",
                             str(rig.port)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()  # a heartbeat or status line: it is running
        assert "_N" in line
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=10)
        assert proc.returncode == 0, err
        assert "Traceback" not in err
    finally:
        if proc.poll() is None:
            proc.kill()


def test_heartbeat_type() -> None:
    dec = TelemetryDecoder()
    msg = database().get_message_by_name("Heartbeat_N2")
    data = msg.encode({"State": 8, "Role": 2, "Free": 1, "SimClock": 1, "Clamp": 5,
                       "Faults": 0x401, "Uptime_s": 9, "RejectedLow": 3, "IntervalLow": 200},
                      scaling=False)
    (hb,) = dec.decode(msg.frame_id, data)
    assert isinstance(hb, Heartbeat)
    assert hb.state is NodeState.ESTOP and hb.clamp is ClampState.FAULT and hb.free
    assert hb.faults == FaultBit.PEER_TIMEOUT | FaultBit.ESTOP
    assert Verdict.INITIAL.accepted and not Verdict.BAD_CRC.accepted
