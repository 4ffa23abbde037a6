"""Hostile load: a fair hub, slots a node always gets, whole console replies, a parameter store
that always boots, duplicate nodes reported.  (The full load is ``hardening.json``, the bench.)"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from ringclimb.hil.bench import hardening as hb
from ringclimb.hil.bus.hub import AclError, Hub, HubConfig, load_acl

pytestmark = pytest.mark.skipif(not hb.firmware().exists(), reason="needs make firmware")


def _wait(pred: object, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():  # type: ignore[operator]
            return True
        time.sleep(0.02)
    return False


def _read_until(fd: int, marker: bytes, timeout: float) -> bytes:
    """Bytes from ``fd`` until ``marker`` came or ``timeout`` passed."""
    import select

    got = b""
    deadline = time.monotonic() + timeout
    while marker not in got and (left := deadline - time.monotonic()) > 0:
        if select.select([fd], [], [], left)[0]:
            chunk = os.read(fd, 4096)
            if not chunk:
                break
            got += chunk
    return got


@pytest.fixture
def hub() -> Iterator[Hub]:
    h = Hub(HubConfig(port=0, raw_grace_s=0.0, handshake_timeout_s=0.5, evict_silent_s=0.3,
                      max_clients=8, max_per_address=0)).start()
    yield h
    h.stop()


def _closed(s: socket.socket, timeout: float = 5.0) -> bytes | None:
    """What the hub sent before closing ``s`` (None: still open after ``timeout``)."""
    s.settimeout(timeout)
    got = b""
    try:
        while chunk := s.recv(4096):
            got += chunk
    except TimeoutError:
        return None
    except OSError:
        pass
    return got


@pytest.mark.slow
def test_ten_flooding_clients_do_not_delay_the_nodes_heartbeats() -> None:
    res = hb.flood(hb.FloodConfig(clients=10, burst=2000, processes=2, settle_s=0.5))
    assert res["nodes_alive"]
    # a reader that keeps up gets every frame, in each sender's order
    assert res["flood_received"] == res["frames_sent"] == 20000, res
    assert res["flood_lost"] == 0 and res["flood_reordered"] == 0
    # by the hub's own time stamps: no node frame waited behind the bursts (normal gap 100 ms)
    assert res["hub_gap_max_ms"] is not None and res["hub_gap_max_ms"] <= 250, res["hub_gap_ms"]


@pytest.mark.slow
def test_a_restarted_node_gets_in_past_126_idle_connections() -> None:
    res = hb.idle_connections(hb.IdleConfig(idle=126, timeout_s=5.0),
                              ("--max-per-address", "0"))
    assert res["restart_heartbeat_s"] is not None, res


def test_a_connection_that_never_opens_a_bus_is_closed(hub: Hub) -> None:
    s = socket.create_connection(("127.0.0.1", hub.port))
    got = _closed(s)
    assert got is not None and b"handshake timeout" in got
    assert hub.stats().timeouts == 1


def test_a_full_hub_makes_room_by_closing_the_longest_silent_client(hub: Hub) -> None:
    idle = [socket.create_connection(("127.0.0.1", hub.port)) for _ in range(8)]
    assert _wait(lambda: hub.stats().clients_now == 8)
    time.sleep(0.35)  # past evict_silent_s: the oldest silent client may give way
    newcomer = hb.raw_client(hub.port)
    newcomer.close()
    assert hub.stats().clients_evicted >= 1
    assert any(_closed(s, 0.5) is not None for s in idle)
    for s in idle:
        s.close()


def test_a_full_hub_refuses_when_every_client_is_active() -> None:
    with Hub(HubConfig(port=0, max_clients=2, evict_silent_s=30.0)) as h:
        a = hb.raw_client(h.port)
        b = hb.raw_client(h.port)
        c = socket.create_connection(("127.0.0.1", h.port))
        got = _closed(c)
        assert got is not None and b"too many clients" in got
        assert h.stats().clients_refused == 1
        a.close()
        b.close()


def test_a_second_sender_of_a_node_message_is_reported_by_name(hub: Hub) -> None:
    a, b = hb.raw_client(hub.port), hb.raw_client(hub.port)
    a.sendall(b"< send 081 8 01 01 00 00 00 00 00 00 >")
    assert _wait(lambda: hub.stats().frames_in == 1)
    b.sendall(b"< send 081 8 01 01 00 00 00 00 00 00 >")
    assert _wait(lambda: "Heartbeat_N1" in hub.duplicates())
    assert len(hub.duplicates()["Heartbeat_N1"]) == 2
    assert hub.stats().duplicate_senders == 1
    a.close()
    b.close()


def test_the_acl_refuses_what_it_does_not_allow(tmp_path: Path) -> None:
    acl = tmp_path / "acl.toml"
    acl.write_text('[[allow]]\nfrom = "127.0.0.0/8"\nids = ["HostCommand", "0x700-0x70F"]\n')
    rules = load_acl(acl)
    with Hub(HubConfig(port=0, raw_grace_s=0.0, acl=rules)) as h:
        tx, rx = hb.raw_client(h.port), hb.raw_client(h.port)
        tx.sendall(b"< send 081 1 00 >< send 010 8 00 00 00 00 00 00 00 00 >< send 705 0 >")
        rx.settimeout(5)
        got = b""
        while got.count(b"< frame") < 2:
            got += rx.recv(4096)
        assert b"frame 010 " in got and b"frame 705 " in got and b"frame 081" not in got
        assert h.stats().frames_refused == 1
        tx.settimeout(5)
        assert b"not allowed" in tx.recv(4096)


@pytest.mark.parametrize(("text", "message"), [
    ("[[allow]]\nids = ['*']\n", "'from'"),
    ("[[allow]]\nfrom = 'nowhere'\nids = ['*']\n", "no address or network"),
    ("[[allow]]\nfrom = '10.0.0.1'\nids = ['NoSuchMessage']\n", "no message name"),
    ("[[allow]]\nfrom = '10.0.0.1'\nids = ['0x7FF-0x100']\n", "no message name, id or range"),
    ("allow = 3\n", "array of tables"),
    ("[[allow\n", "not TOML"),
])
def test_a_bad_acl_file_is_one_clear_error(tmp_path: Path, text: str, message: str) -> None:
    acl = tmp_path / "acl.toml"
    acl.write_text(text)
    with pytest.raises(AclError, match=message):
        load_acl(acl)


def test_the_hub_warns_when_it_listens_beyond_loopback() -> None:
    proc = subprocess.Popen([sys.executable, "-m", "ringclimb.hil.bus.hub", "--host", "0.0.0.0",
                             "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stderr is not None and proc.stdout is not None
        assert "anyone who reaches" in proc.stderr.readline()
        assert proc.stdout.readline().startswith("listening 0.0.0.0:")
    finally:
        hb.stop_process(proc)


def test_every_console_line_of_a_burst_gets_its_whole_reply() -> None:
    proc = subprocess.Popen([str(hb.firmware()), "--node", "1", "--console", "pty"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert proc.stdout is not None
        path = proc.stdout.readline().strip().split(": ", 1)[1]
        assert hb.console_burst(path, [b"crc on\r\n"], 1, 5.0, b"ok")["whole"] == 1
        # each burst's replies are many times what the pty and the node's queue hold
        good = hb.console_burst(path, [hb.machine_line("params")] * 300, 300, 5.0, b"ok")
        assert good["whole"] == 300 and good["cut_or_bad"] == 0, good
        bad = hb.console_burst(path, [b"params*0000\r\n"] * 800, 800, 5.0, b"err crc")
        assert bad["whole"] == 800 and bad["replies"] == 800, bad
    finally:
        hb.stop_process(proc)


@pytest.mark.slow
def test_every_damaged_parameter_store_boots_with_its_outcome_named() -> None:
    res = hb.param_store(every_offset=False)
    assert res["booted"] == res["cases"], res["outcomes_by_kind"]
    named = res["named_cases"]
    for bank in (0, 1):
        other = 1 - bank
        case = named[f"flipped_bank{bank}_byte12"]
        assert case["params"] == "stored"
        assert case["step_um"].startswith("26000" if other == 1 else "25000")
        assert f"bank {bank} bad: running on bank {other}'s set" in case["stderr"][0]
    assert named["read_only"]["params"] == "stored" and "read-only" in named["read_only"][
        "stderr"][0]
    for case in ("unreadable", "missing", "directory"):
        assert named[case]["fault"] == "param_lost", named[case]
        assert "running on defaults, fault PARAM_LOST" in named[case]["stderr"][0]


def test_a_second_node_1_on_the_bus_is_reported_by_both() -> None:
    with Hub(HubConfig(port=0)) as h:
        first, _ = hb.start_node(h.port, 1)
        second = subprocess.Popen(
            [str(hb.firmware()), "--node", "1", "--console", "pty", "--can",
             f"socketcand:127.0.0.1:{h.port}:vcan0"], stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE, text=True)
        try:
            assert second.stderr is not None
            text = _read_until(second.stderr.fileno(), b"DUPLICATE_NODE", 10.0)
            assert b"another node 1 is on the bus" in text, text
            assert _wait(lambda: "Heartbeat_N1" in h.duplicates())
        finally:
            hb.stop_process(second)
            hb.stop_process(first)


def test_alive_counters_continue_across_host_processes(monkeypatch: pytest.MonkeyPatch,
                                                       tmp_path: Path) -> None:
    from ringclimb.host.canlink import CanLink

    monkeypatch.setenv("RINGCLIMB_STATE_DIR", str(tmp_path))
    with Hub(HubConfig(port=0)) as h:
        node, _ = hb.start_node(h.port, 1)
        try:
            for _ in range(4):  # each link stands for one `ringclimb` command
                link = CanLink.open(host="127.0.0.1", port=h.port, link_kwargs={"retries": 0})
                try:
                    # no retry: a rejected counter would leave the command unanswered
                    assert link.command(1, "REPORT", timeout=2.0).ok
                finally:
                    link.close()
            link = CanLink.open(host="127.0.0.1", port=h.port)
            try:
                assert link.status(1, timeout=3.0).rejected == 0
            finally:
                link.close()
        finally:
            hb.stop_process(node)


def test_canlink_reconnects_when_the_hub_comes_back() -> None:
    from ringclimb.host.canlink import CanLink

    h = Hub(HubConfig(port=0)).start()
    port = h.port
    link = CanLink.open(host="127.0.0.1", port=port, link_kwargs={"reconnect_s": 0.1})
    try:
        h.stop()
        assert _wait(lambda: not link.alive)
        h = Hub(HubConfig(port=port)).start()
        assert _wait(lambda: link.alive and link.reconnects == 1)
        link.send("HostCommand", {"Target": 1, "Command": 7, "Seq": 1, "Arg": 0})
        assert _wait(lambda: h.stats().frames_in == 1)
    finally:
        link.close()
        h.stop()


def test_a_port_that_is_no_hub_fails_within_the_timeout() -> None:
    from ringclimb.host.canlink import open_bus

    with socket.create_server(("127.0.0.1", 0)) as srv:
        port = srv.getsockname()[1]
        # python-can would wait for the greeting without end
        with pytest.raises(ConnectionError, match="not a socketcand server"):
            open_bus(host="127.0.0.1", port=port)
