"""The virtual CAN hub: socketcand protocol, relaying, robustness, logging, bus timing."""

from __future__ import annotations

import os
import re
import select
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import can
import pytest

from ringclimb.hil.bus.hub import Hub, HubConfig, arbitration_key, frame_bits, frame_time_s
from ringclimb.protocol import database

ROOT = Path(__file__).resolve().parent.parent
FRAME_RE = re.compile(rb"< frame ([0-9A-F]{3}|[0-9A-F]{8}) (\d+)\.(\d{6}) ((?:[0-9A-F]{2})*) >")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


class Raw:
    """A hand-driven socketcand client."""

    def __init__(self, port: int, bus: str | None = "vcan0", raw: bool = True) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=5)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buf = b""
        assert self.msg() == b"< hi >"
        if bus is not None:
            self.send(f"< open {bus} >")
            assert self.msg() == b"< ok >"
            if raw:
                self.send("< rawmode >")
                assert self.msg() == b"< ok >"

    def send(self, data: str | bytes) -> None:
        self.sock.sendall(data.encode() if isinstance(data, str) else data)

    def msg(self, timeout: float = 3.0) -> bytes | None:
        """Next complete message (leading padding stripped), None on timeout or EOF."""
        deadline = time.monotonic() + timeout
        while True:
            gt = self.buf.find(b">")
            if gt >= 0:
                out, self.buf = self.buf[: gt + 1].strip(), self.buf[gt + 1 :]
                return out
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            ready, _, _ = select.select([self.sock], [], [], remaining)
            if not ready:
                return None
            try:
                chunk = self.sock.recv(65536)
            except ConnectionResetError:
                return None
            if not chunk:
                return None
            self.buf += chunk

    def reply(self, timeout: float = 3.0) -> bytes | None:
        """Next message that is not a relayed frame (the client may be on a busy bus)."""
        deadline = time.monotonic() + timeout
        while True:
            m = self.msg(max(deadline - time.monotonic(), 0.0))
            if m is None or not m.startswith(b"< frame "):
                return m

    def frames(self, n: int, timeout: float = 5.0) -> list[tuple[int, float, bytes]]:
        out: list[tuple[int, float, bytes]] = []
        deadline = time.monotonic() + timeout
        while len(out) < n:
            m = self.msg(max(0.0, deadline - time.monotonic()))
            if m is None:
                break
            fm = FRAME_RE.fullmatch(m)
            assert fm is not None, m
            out.append((int(fm.group(1), 16), float(fm.group(2) + b"." + fm.group(3)),
                        bytes.fromhex(fm.group(4).decode())))
        return out

    def closed(self, timeout: float = 3.0) -> bool:
        """True if the hub closed this connection (EOF) within timeout."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            ready, _, _ = select.select([self.sock], [], [], 0.1)
            if ready:
                try:
                    chunk = self.sock.recv(65536)
                except ConnectionResetError:
                    return True
                if not chunk:
                    return True
                self.buf += chunk
        return False

    def close(self) -> None:
        self.sock.close()


def pc_bus(port: int, channel: str = "vcan0") -> can.BusABC:
    return can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel=channel,
                   tcp_tune=True)


@pytest.fixture
def hub() -> Iterator[Hub]:
    h = Hub(HubConfig(port=0, raw_grace_s=0.02)).start()
    try:
        yield h
    finally:
        h.stop()


def test_binds_loopback_by_default() -> None:
    h = Hub(HubConfig(port=0))
    h.bind()
    try:
        assert h._listener is not None
        assert h._listener.getsockname()[0] == "127.0.0.1"
        assert HubConfig().host == "127.0.0.1" and HubConfig().port == 29536
    finally:
        h.stop()  # closes the sockets of a hub that was only bound
    assert h._listener is not None and h._listener.fileno() == -1


def test_relay_format_and_no_echo(hub: Hub) -> None:
    a, b, c = Raw(hub.port), Raw(hub.port), Raw(hub.port)
    time.sleep(0.05)
    a.send("< send 123 3 1 f2 AB >")
    for client in (b, c):
        m = client.msg()
        assert m is not None
        fm = FRAME_RE.fullmatch(m)
        assert fm is not None, m
        assert fm.group(1) == b"123" and fm.group(4) == b"01F2AB"
        assert abs(float(fm.group(2) + b"." + fm.group(3)) - time.time()) < 5
    a.send("< send 1ABCDEF0 0 >")
    assert b.frames(1)[0][:3:2] == (0x1ABCDEF0, b"")
    assert a.msg(0.3) is None  # never echoed to the sender
    for x in (a, b, c):
        x.close()


def test_python_can_send_recv(hub: Hub) -> None:
    a, b = pc_bus(hub.port), pc_bus(hub.port)
    try:
        time.sleep(0.05)
        sent = []
        for dlc in range(9):
            sent.append(can.Message(arbitration_id=0x100 + dlc, data=bytes(range(dlc)),
                                    is_extended_id=False))
            sent.append(can.Message(arbitration_id=0x1FFFFF00 + dlc, data=bytes([0xFF] * dlc),
                                    is_extended_id=True))
        sent.append(can.Message(arbitration_id=0x7FF, data=b"\x00", is_extended_id=False))
        for m in sent:
            a.send(m)
        got = [b.recv(2.0) for _ in sent]
        for s, g in zip(sent, got, strict=True):
            assert g is not None
            assert (g.arbitration_id, g.is_extended_id, bytes(g.data), g.dlc) == (
                s.arbitration_id, s.is_extended_id, bytes(s.data), s.dlc)
        assert a.recv(0.2) is None
        # and the other way round
        b.send(can.Message(arbitration_id=0x42, data=b"hi", is_extended_id=False))
        back = a.recv(2.0)
        assert back is not None and back.arbitration_id == 0x42 and bytes(back.data) == b"hi"
    finally:
        a.shutdown()
        b.shutdown()


def test_order_kept_for_every_receiver(hub: Hub) -> None:
    tx = pc_bus(hub.port)
    rx1, rx2 = Raw(hub.port), Raw(hub.port)
    try:
        time.sleep(0.05)
        n = 3000
        for i in range(n):
            tx.send(can.Message(arbitration_id=0x200 + (i % 7), data=i.to_bytes(4, "little"),
                                is_extended_id=False))
        for rx in (rx1, rx2):
            got = rx.frames(n, timeout=120)  # returns at the last frame; a busy machine is slow
            assert [int.from_bytes(d, "little") for _, _, d in got] == list(range(n))
            assert [fid for fid, _, _ in got] == [0x200 + (i % 7) for i in range(n)]
    finally:
        tx.shutdown()
        rx1.close()
        rx2.close()


def test_buses_are_isolated(hub: Hub) -> None:
    x1, x2 = Raw(hub.port, "busx"), Raw(hub.port, "busx")
    y1, y2 = Raw(hub.port, "busy"), Raw(hub.port, "busy")
    time.sleep(0.05)
    x1.send("< send 001 1 11 >")
    y1.send("< send 002 1 22 >")
    assert x2.frames(1)[0][2] == b"\x11"
    assert y2.frames(1)[0][2] == b"\x22"
    assert x2.msg(0.3) is None and y2.msg(0.01) is None
    assert x1.msg(0.01) is None and y1.msg(0.01) is None
    for c in (x1, x2, y1, y2):
        c.close()


def test_bcm_mode_send_and_echo(hub: Hub) -> None:
    rx = Raw(hub.port)
    bcm = Raw(hub.port, raw=False)
    time.sleep(0.05)
    bcm.send("< send 0AA 2 de ad >")
    assert rx.frames(1)[0][::2] == (0x0AA, b"\xde\xad")
    rx.send("< send 0BB 0 >")
    assert bcm.msg(0.3) is None  # not in raw mode: receives nothing
    bcm.send("< echo >")
    assert bcm.msg() == b"< echo >"
    rx.send("< bcmmode >")
    assert rx.msg() == b"< ok >"
    bcm.send("< send 0AA 0 >")
    assert rx.msg(0.3) is None
    rx.close()
    bcm.close()


MALFORMED = [
    b"hello\n",
    b"< >",
    b"< send 123 >",
    b"< send 123 9 1 2 3 4 5 6 7 8 9 >",
    b"< send 123 2 1 >",
    b"< send 123 1 1 2 >",
    b"< send XYZ 1 00 >",
    b"< send 800 0 >",
    b"< send 1234 0 >",
    b"< send 3FFFFFFF 0 >",
    b"< send 123 1 100 >",
    b"< send 123 1 0x1 >",
    b"< send 123 1 +1 >",
    b"< send 123 A >",
    b"< send 1_2 0 >",
    b"< frobnicate >",
    b"< open other >",
    b"< sendrtr 123 0 >",
    b"< send 123 1 \xff >",
    b"\x00\x01\x02\xfe",
    b"< send < frame 123 0.0 00 >",
]


def test_malformed_input_is_answered_and_harmless(hub: Hub) -> None:
    tx, rx = pc_bus(hub.port), pc_bus(hub.port)
    time.sleep(0.05)
    n = 1500
    received: list[int] = []
    done = threading.Event()

    def sender() -> None:
        for i in range(n):
            tx.send(can.Message(arbitration_id=0x321, data=i.to_bytes(2, "little"),
                                is_extended_id=False))
            if i % 10 == 0:
                time.sleep(0.001)

    others: list[int] = []

    def receiver() -> None:
        while len(received) < n or not others:
            m = rx.recv(5.0)
            if m is None:
                break
            if m.arbitration_id == 0x321:
                received.append(int.from_bytes(m.data, "little"))
            else:
                others.append(m.arbitration_id)
        done.set()

    threads = [threading.Thread(target=sender), threading.Thread(target=receiver)]
    for t in threads:
        t.start()
    try:
        bad = Raw(hub.port)
        for line in MALFORMED:
            bad.send(line)
            m = bad.reply()
            assert m is not None and m.startswith(b"< error "), (line, m)
        # a valid frame from the same client still works afterwards
        bad.send("< send 7F0 1 01 >")
        # before any bus is open, sending is refused
        fresh = Raw(hub.port, bus=None)
        fresh.send("< send 123 0 >")
        assert (fresh.msg() or b"").startswith(b"< error ")
        fresh.send("< rawmode >")
        assert (fresh.msg() or b"").startswith(b"< error ")
        # an overlong message: error, then the hub hangs up
        long = Raw(hub.port)
        long.send(b"< send 123 8 " + b"00 " * 200)
        assert (long.reply() or b"").startswith(b"< error ")
        assert long.closed()
        # garbage without any '>' forever: bounded too
        junk = Raw(hub.port)
        junk.send(b"<" + b"x" * 5000)
        assert junk.closed()
        # abrupt disconnects, mid-message and right after the handshake
        for chunk in (b"< send 12", b"< send 123 1 ", b"", b"< open vca"):
            s = socket.create_connection(("127.0.0.1", hub.port))
            s.sendall(chunk)
            s.close()
        s = socket.create_connection(("127.0.0.1", hub.port))
        s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\0\0\0\0\0\0\0")
        s.sendall(b"< open vcan0 >< rawmode >< send 1")
        s.close()  # RST
        for c in (bad, fresh, junk):
            c.close()
    finally:
        for t in threads:
            t.join(30)
    tx.shutdown()
    rx.shutdown()
    assert done.is_set()
    assert received == list(range(n))
    assert others == [0x7F0]  # the misbehaving client's one valid frame


def test_slow_reader_is_dropped_not_waited_for() -> None:
    h = Hub(HubConfig(port=0, max_out_bytes=64 * 1024, raw_grace_s=0.0)).start()
    try:
        slow = Raw(h.port)  # never reads a frame
        tx, rx = Raw(h.port), Raw(h.port)
        n = 60000
        batch = b"".join(b"< send 111 2 %x %x >" % (i & 0xFF, i >> 8 & 0xFF) for i in range(n))
        tx.send(batch)
        got = rx.frames(n, timeout=120)  # returns at the last frame; a busy machine is slow
        assert len(got) == n
        assert [d[0] | d[1] << 8 for _, _, d in got] == [i & 0xFFFF for i in range(n)]
        assert h.stats().disconnects_forced == 1
        assert slow.closed(5.0)
        for c in (slow, tx, rx):
            c.close()
    finally:
        h.stop()


def test_python_can_connects_while_traffic_flows(hub: Hub) -> None:
    tx = Raw(hub.port)
    stop = threading.Event()

    def flood() -> None:
        i = 0
        while not stop.is_set():
            tx.send(b"< send 100 1 %x >" % (i & 0xFF) * 20)
            i += 1
            time.sleep(0.0005)

    t = threading.Thread(target=flood)
    t.start()
    try:
        for _ in range(8):
            bus = pc_bus(hub.port)  # would fail if a frame shared a segment with '< ok >'
            m = bus.recv(2.0)
            assert m is not None and m.arbitration_id == 0x100
            bus.shutdown()
    finally:
        stop.set()
        t.join()
        tx.close()


def test_candump_log_and_cantools_decode(tmp_path: Path) -> None:
    log = tmp_path / "bus.log"
    db = database()
    hb = db.get_message_by_name("Heartbeat_N1")
    data = hb.encode({"State": 1, "Role": 1, "Free": 0, "SimClock": 1, "Clamp": 3, "Faults": 0,
                      "Uptime_s": 12, "RejectedLow": 0, "IntervalLow": 4}, scaling=False)
    with Hub(HubConfig(port=0, log_path=log)) as h:
        a = pc_bus(h.port)
        a.send(can.Message(arbitration_id=hb.frame_id, data=data, is_extended_id=False))
        a.send(can.Message(arbitration_id=0x1234567, data=b"\x01", is_extended_id=True))
        a.send(can.Message(arbitration_id=0x7F1, data=b"", is_extended_id=False))
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and log.read_text().count("\n") < 3:
            time.sleep(0.02)  # the log is flushed after every batch, while the hub runs
        a.shutdown()
    lines = log.read_text().splitlines()
    assert len(lines) == 3
    assert re.fullmatch(r"\(\d+\.\d{6}\) vcan0 081#" + data.hex().upper(), lines[0])
    assert re.fullmatch(r"\(\d+\.\d{6}\) vcan0 01234567#01", lines[1])
    assert re.fullmatch(r"\(\d+\.\d{6}\) vcan0 7F1#", lines[2])
    out = subprocess.run([sys.executable, "-m", "cantools", "decode", "--single-line",
                          str(ROOT / "protocol" / "ringclimb.dbc")], input=log.read_text(),
                         capture_output=True, text=True, check=True).stdout
    assert "Heartbeat_N1(" in out and "State: IDLE" in out and "Clamp: CLOSED_CONFIRMED" in out
    # python-can reads it too
    frames = list(can.LogReader(str(log)))
    assert [f.arbitration_id for f in frames] == [0x081, 0x1234567, 0x7F1]


def test_python_can_logger_records(tmp_path: Path) -> None:
    out = tmp_path / "logger.log"
    with Hub(HubConfig(port=0)) as h:
        proc = subprocess.Popen(
            [sys.executable, "-m", "can.logger", "-i", "socketcand", "-c", "vcan0",
             "--bus-kwargs", "host=127.0.0.1", f"port={h.port}", "tcp_tune=True",
             "-f", str(out)],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=_env())
        try:
            assert proc.stdout is not None
            line = proc.stdout.readline()
            assert line.startswith("Connected to"), line
            a = pc_bus(h.port)
            for i in range(9):
                a.send(can.Message(arbitration_id=0x300 + i, data=bytes([i] * i),
                                   is_extended_id=False))
            time.sleep(0.5)
            a.shutdown()
        finally:
            proc.send_signal(signal.SIGINT)
            proc.wait(10)
    frames = list(can.LogReader(str(out)))
    assert [(f.arbitration_id, bytes(f.data)) for f in frames] == [
        (0x300 + i, bytes([i] * i)) for i in range(9)]


def test_frame_bits_and_keys() -> None:
    assert frame_bits(8) == 135 and frame_bits(0) == 55
    assert frame_bits(8, extended=True) == 160 and frame_bits(0, extended=True) == 80
    assert frame_time_s(8, 500_000) == pytest.approx(270e-6)
    keys = [arbitration_key(0x100, False), arbitration_key(0x100 << 18 | 5, True),
            arbitration_key(0x101, False), arbitration_key(0x7FF, False)]
    assert keys == sorted(keys)
    with pytest.raises(ValueError):
        frame_bits(9)


def test_bitrate_pacing() -> None:
    bitrate = 250_000
    n = 300
    with Hub(HubConfig(port=0, bitrate=bitrate, raw_grace_s=0.0)) as h:
        tx, rx = Raw(h.port), Raw(h.port)
        t0 = time.monotonic()
        tx.send(b"".join(b"< send 123 8 %x 0 0 0 0 0 0 %x >" % (i & 0xFF, i >> 8)
                         for i in range(n)))
        got = rx.frames(n, timeout=10)
        elapsed = time.monotonic() - t0
        tx.close()
        rx.close()
    t_frame = 135 / bitrate
    assert len(got) == n
    assert [d[0] | d[7] << 8 for _, _, d in got] == list(range(n))
    assert elapsed >= (n - 1) * t_frame  # never faster than the bus
    assert elapsed < n * t_frame * 3 + 1.0
    stamps = [ts for _, ts, _ in got]
    gaps = [b - a for a, b in zip(stamps, stamps[1:], strict=False)]
    assert min(gaps) >= t_frame - 2e-6  # the hub's timestamps are the bus's
    assert stamps[-1] - stamps[0] == pytest.approx((n - 1) * t_frame, abs=1e-4)


def test_bitrate_arbitration_lowest_id_first() -> None:
    with Hub(HubConfig(port=0, bitrate=5_000, raw_grace_s=0.0)) as h:
        a, b, rx = Raw(h.port), Raw(h.port), Raw(h.port)
        a.send("< send 500 8 0 0 0 0 0 0 0 0 >")  # occupies the bus for 27 ms
        time.sleep(0.003)
        a.send("< send 300 1 1 >< send 300 1 2 >< send 04000005 1 3 >< send 300 1 4 >")
        b.send("< send 100 1 5 >< send 101 1 6 >< send 100 1 7 >")
        got = rx.frames(8, timeout=5)
        for c in (a, b, rx):
            c.close()
    order = [(fid, d[0] if d else None) for fid, _, d in got]
    assert order == [(0x500, 0), (0x100, 5), (0x100, 7), (0x04000005, 3), (0x101, 6),
                     (0x300, 1), (0x300, 2), (0x300, 4)]


def test_bitrate_backpressure_loses_nothing() -> None:
    with Hub(HubConfig(port=0, bitrate=1_000_000, max_pending=32, raw_grace_s=0.0)) as h:
        tx, rx = Raw(h.port), Raw(h.port)
        n = 1000
        tx.send(b"".join(b"< send 200 2 %x %x >" % (i & 0xFF, i >> 8) for i in range(n)))
        got = rx.frames(n, timeout=10)
        tx.close()
        rx.close()
    assert [d[0] | d[1] << 8 for _, _, d in got] == list(range(n))


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
@pytest.mark.parametrize("entry", [["-m", "ringclimb.hil.bus.hub"], ["-m", "ringclimb", "hub"]])
def test_cli_hub_clean_shutdown(tmp_path: Path, sig: int, entry: list[str]) -> None:
    log = tmp_path / "hub.log"
    proc = subprocess.Popen([sys.executable, *entry, "--port", "0", "--log", str(log)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env())
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("listening 127.0.0.1:"), line
        port = int(line.rsplit(":", 1)[1])
        a, b = Raw(port), Raw(port)
        time.sleep(0.1)
        a.send("< send 055 1 aa >")
        assert b.frames(1)[0][0] == 0x055
        proc.send_signal(sig)
        assert proc.wait(10) == 0
        assert b.closed(2.0)
        a.close()
        b.close()
        assert log.read_text().strip().endswith("vcan0 055#AA")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_cli_hub_rejects_bad_bitrate_and_busy_port() -> None:
    env = _env()
    r = subprocess.run([sys.executable, "-m", "ringclimb.hil.bus.hub", "--port", "0",
                        "--bitrate", "5"], capture_output=True, text=True, env=env, timeout=20)
    assert r.returncode == 2
    with Hub(HubConfig(port=0)) as h:
        r = subprocess.run([sys.executable, "-m", "ringclimb.hil.bus.hub", "--port", str(h.port)],
                           capture_output=True, text=True, env=env, timeout=20)
        assert r.returncode == 3 and "cannot listen" in r.stderr
