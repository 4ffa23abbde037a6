"""Hardening figures: the bus, the console and the parameter store under hostile load.

``python -m ringclimb.hil.bench.hardening [--out DIR] [--only CASE ...]`` prints (and writes
``DIR/hardening.json``) one object per case:

* ``flood``: a hub (its own process), both firmware nodes on the wall clock, a receiver that
  keeps up (a raw socketcand client in its own process) and ``clients`` python-can clients, each
  sending a burst of ``burst`` frames as fast as python-can allows, all at once.  Figures: the
  largest gap between two Heartbeat / ClampState frames of each node, by the hub's own time
  stamps (``hub_gap_ms``) and by the receiver's clock (``rx_gap_ms``), over the flood and one
  second after it; the flood frames the receiver got, lost or got out of order per sender; the
  hub's peak RSS (``VmHWM``).
* ``idle``: a receiver and node 1 on the hub, then ``idle`` connections that never send a byte;
  node 1 is killed and started again; ``restart_heartbeat_s`` is the time from the restart to
  its first heartbeat at the receiver (null: none within ``timeout_s``).
* ``console``: node 1's console (pty, machine mode); ``lines`` ``params`` commands written in one
  burst while a reader reads the replies, then ``bad_lines`` lines with a wrong CRC.  Figures:
  whole replies with a valid CRC, cut or missing ones.
* ``params``: ``ringfw --params FILE`` on every damaged store (truncated at every offset, a byte
  flipped in each bank, read-only, unreadable, missing, a directory): how many booted, and each
  outcome (the ``params=`` word of ``status``, the fault, the stderr line).

Every client talks to 127.0.0.1 only, every loop is bounded in count and time.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import multiprocessing as mp
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field
from multiprocessing.queues import Queue
from multiprocessing.synchronize import Barrier, Event
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

ROOT = Path(__file__).resolve().parents[2]
_BUS = "vcan0"
_FLOOD_BASE_ID = 0x400  #: flood client k sends id 0x400 + k (no message of the DBC)
_SEQ = struct.Struct("<IH")  # sequence number, client index
_WATCH = {0x081: "Heartbeat_N1", 0x082: "Heartbeat_N2",
          0x031: "ClampState_N1", 0x032: "ClampState_N2"}
_FRAME_RE = re.compile(rb"< frame ([0-9A-F]+) (\d+)\.(\d+) ([0-9A-F]*) >")


def firmware() -> Path:
    env = os.environ.get("RINGCLIMB_FW")
    return Path(env) if env else ROOT / "build" / "host" / "ringfw"


# ---------------------------------------------------------------------- processes
@contextlib.contextmanager
def hub_process(*extra: str) -> Iterator[tuple[subprocess.Popen[str], int]]:
    """A hub in its own process on a free loopback port: (process, port)."""
    proc = subprocess.Popen([sys.executable, "-m", "ringclimb.hil.bus.hub", "--port", "0",
                             *extra], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        if not line.startswith("listening "):
            raise RuntimeError(f"hub did not start: {line!r}")
        yield proc, int(line.rsplit(":", 1)[1])
    finally:
        stop_process(proc)


def stop_process(proc: subprocess.Popen[Any]) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


def start_node(port: int, node: int, *extra: str) -> tuple[subprocess.Popen[str], str]:
    """A wall-clock ringfw node on the hub with a pty console: (process, console path)."""
    proc = subprocess.Popen([str(firmware()), "--node", str(node), "--console", "pty",
                             "--clock", "wall", "--can", f"socketcand:127.0.0.1:{port}:{_BUS}",
                             *extra], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            text=True)
    assert proc.stdout is not None
    first = proc.stdout.readline().strip()
    if not first.startswith("console: "):
        stop_process(proc)
        raise RuntimeError(f"node {node} did not start: {first!r}")
    return proc, first.split(": ", 1)[1]


def peak_rss_mb(pid: int) -> float | None:
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    m = re.search(r"VmHWM:\s+(\d+) kB", text)
    return round(int(m.group(1)) / 1024, 1) if m else None


def raw_client(port: int, timeout: float = 5.0) -> socket.socket:
    """A socketcand rawmode client socket (blocking, handshake done)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    buf = b""
    for cmd in (None, f"< open {_BUS} >".encode(), b"< rawmode >"):
        if cmd is not None:
            s.sendall(cmd)
        while b">" not in buf:
            chunk = s.recv(4096)
            if not chunk:
                raise ConnectionError("hub closed during the handshake")
            buf += chunk
        reply, buf = buf.split(b">", 1)
        if b"error" in reply:
            raise ConnectionError(f"hub refused: {reply.decode(errors='replace')}")
    return s


# ---------------------------------------------------------------------- the receiver
@dataclass
class RxResult:
    """What a receiver saw: watched frames' times and the flood's sequence check."""

    watched: dict[str, list[tuple[float, float]]] = field(default_factory=dict)  # hub, local
    flood_received: int = 0
    flood_lost: int = 0
    flood_reordered: int = 0
    bytes_in: int = 0


def receive(port: int, ready: Event, stop: Event, out: Queue[RxResult]) -> None:
    """Read every frame until ``stop``; record watched frames, check each flood sender's order."""
    s = raw_client(port)
    s.settimeout(0.1)
    ready.set()
    res = RxResult(watched={name: [] for name in _WATCH.values()})
    next_seq: dict[int, int] = {}
    buf = b""
    while not stop.is_set():
        try:
            chunk = s.recv(1 << 20)
        except TimeoutError:
            continue
        if not chunk:
            break
        t_local = time.time()
        res.bytes_in += len(chunk)
        buf += chunk
        cut = buf.rfind(b">") + 1
        for m in _FRAME_RE.finditer(buf, 0, cut):
            can_id = int(m.group(1), 16)
            if can_id in _WATCH:
                t_hub = int(m.group(2)) + int(m.group(3)) / 1e6
                res.watched[_WATCH[can_id]].append((t_hub, t_local))
            elif _FLOOD_BASE_ID <= can_id < _FLOOD_BASE_ID + 0x100:
                data = bytes.fromhex(m.group(4).decode())
                if len(data) != _SEQ.size:
                    continue
                seq, k = _SEQ.unpack(data)
                want = next_seq.get(k, 0)
                res.flood_received += 1
                if seq > want:
                    res.flood_lost += seq - want
                elif seq < want:
                    res.flood_reordered += 1
                next_seq[k] = max(want, seq + 1)
        buf = buf[cut:]
    s.close()
    out.put(res)


def max_gap_ms(times: list[float], t0: float, t1: float) -> float | None:
    """Largest gap between successive times within [t0, t1] (the window's ends count)."""
    inside = [t for t in times if t0 <= t <= t1]
    if not inside:
        return None
    points = [t0, *inside, t1]
    return round(max(b - a for a, b in zip(points, points[1:], strict=False)) * 1000, 1)


# ---------------------------------------------------------------------- flood senders
def flood_worker(port: int, first: int, count: int, burst: int, ready: Barrier,
                 done: Queue[int], release: Event) -> None:
    """``count`` python-can clients (one thread each) send ``burst`` frames at once, and stay
    connected until ``release`` (a socket closed with unread input is reset, and the reset
    discards what the hub has not read yet)."""
    import can

    logging.getLogger("can").setLevel(logging.CRITICAL)
    def connect() -> can.BusABC:
        # python-can fails its handshake when a frame shares a read with the '< ok >' (the
        # hub's rawmode grace is short on a loaded machine): try again
        for _ in range(10):
            try:
                return can.Bus(interface="socketcand", host="127.0.0.1", port=port,
                               channel=_BUS, tcp_tune=True)
            except can.CanError:
                continue
        raise RuntimeError("python-can could not connect to the hub")

    buses = [connect() for _ in range(count)]
    sent = [0] * count

    def blast(i: int) -> None:
        k = first + i
        for seq in range(burst):
            try:
                buses[i].send(can.Message(arbitration_id=_FLOOD_BASE_ID + k,
                                          is_extended_id=False, data=_SEQ.pack(seq, k)))
            except (can.CanError, OSError):
                return
            sent[i] += 1

    ready.wait(60)
    threads = [threading.Thread(target=blast, args=(i,)) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    done.put(sum(sent))
    release.wait(300)
    for b in buses:
        with contextlib.suppress(Exception):
            b.shutdown()


@dataclass(frozen=True)
class FloodConfig:
    clients: int = 50
    burst: int = 3000
    processes: int = 2  #: the clients are spread over this many processes
    settle_s: float = 1.0  #: measured this long before and after the flood


def flood(cfg: FloodConfig, hub_args: Sequence[str] = ()) -> dict[str, Any]:
    ctx = mp.get_context("spawn")
    with hub_process(*hub_args) as (hub, port):
        nodes = [start_node(port, n) for n in (1, 2)]
        try:
            ready, stop = ctx.Event(), ctx.Event()
            rxq: Queue[RxResult] = ctx.Queue()
            rx = ctx.Process(target=receive, args=(port, ready, stop, rxq))
            rx.start()
            ready.wait(10)
            time.sleep(cfg.settle_s)  # the nodes' heartbeats before the flood
            procs = max(1, min(cfg.processes, cfg.clients))
            go = ctx.Barrier(procs + 1)
            done: Queue[int] = ctx.Queue()
            release = ctx.Event()
            workers = []
            first = 0
            for p in range(procs):
                n = cfg.clients // procs + (1 if p < cfg.clients % procs else 0)
                w = ctx.Process(target=flood_worker,
                                args=(port, first, n, cfg.burst, go, done, release))
                w.start()
                workers.append(w)
                first += n
            go.wait(120)
            t0 = time.time()
            sent = sum(done.get(timeout=300) for _ in workers)
            t_sent = time.time()
            # let the hub deliver what it has, then a settle period of normal traffic
            deadline = time.time() + 60
            while time.time() < deadline:
                before = time.time()
                time.sleep(0.5)
                if _hub_idle(hub.pid, before):
                    break
            t_drained = time.time()
            release.set()
            for w in workers:
                w.join(30)
            time.sleep(cfg.settle_s)
            t1 = time.time()
            stop.set()
            res = rxq.get(timeout=60)
            rx.join(10)
            rss = peak_rss_mb(hub.pid)
            nodes_alive = all(p.poll() is None for p, _ in nodes)
        finally:
            for p, _ in nodes:
                stop_process(p)
    hub_gap = {n: max_gap_ms([h for h, _ in v], t0, t1) for n, v in res.watched.items()}
    rx_gap = {n: max_gap_ms([loc for _, loc in v], t0, t1) for n, v in res.watched.items()}
    return {
        "clients": cfg.clients, "burst": cfg.burst, "frames_sent": sent,
        "send_s": round(t_sent - t0, 2), "drain_s": round(t_drained - t0, 2),
        "hub_gap_ms": hub_gap, "rx_gap_ms": rx_gap,
        "hub_gap_max_ms": _max(hub_gap.values()), "rx_gap_max_ms": _max(rx_gap.values()),
        "flood_received": res.flood_received, "flood_lost": res.flood_lost,
        "flood_reordered": res.flood_reordered, "hub_peak_rss_mb": rss,
        "nodes_alive": nodes_alive,
    }


def _max(values: Any) -> float | None:
    vals = [v for v in values if v is not None]
    return max(vals) if len(vals) == len(_WATCH) else None


def _hub_idle(pid: int, since: float) -> bool:
    """The hub used less than 5 % of a CPU since ``since`` (its backlog is delivered)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return True
    ticks = int(fields[11]) + int(fields[12])
    tck = os.sysconf("SC_CLK_TCK")
    prev = _hub_idle.__dict__.setdefault("prev", {})
    last = prev.get(pid)
    prev[pid] = (ticks, time.time())
    if last is None:
        return False
    used = (ticks - last[0]) / tck
    return used < 0.05 * (time.time() - last[1])


# ---------------------------------------------------------------------- idle connections
@dataclass(frozen=True)
class IdleConfig:
    idle: int = 126
    timeout_s: float = 5.0


def idle_connections(cfg: IdleConfig, hub_args: Sequence[str] = ()) -> dict[str, Any]:
    with hub_process(*hub_args) as (_hub, port):
        rx = raw_client(port)
        node, _ = start_node(port, 1)
        idle: list[socket.socket] = []
        try:
            if _wait_heartbeat(rx, 5.0) is None:
                raise RuntimeError("node 1 sends no heartbeat")
            for _ in range(cfg.idle):
                idle.append(socket.create_connection(("127.0.0.1", port), timeout=5))
            time.sleep(0.3)  # the hub has accepted them
            stop_process(node)
            # the slot node 1 left is taken too, as a client that keeps connecting would
            extra = 0
            while extra < 8:
                s = socket.create_connection(("127.0.0.1", port), timeout=5)
                idle.append(s)
                extra += 1
                time.sleep(0.05)
                if _refused(s):
                    break
            t0 = time.monotonic()
            node, _ = start_node(port, 1)
            _drain(rx)
            got = _wait_heartbeat(rx, cfg.timeout_s)
            dt = None if got is None else round(got - t0, 3)
            refused = sum(1 for s in idle if _refused(s))
        finally:
            stop_process(node)
            for s in idle:
                s.close()
            rx.close()
    return {"idle": cfg.idle, "idle_after_node_stopped": extra,
            "restart_heartbeat_s": dt, "timeout_s": cfg.timeout_s,
            "idle_closed_by_hub": refused}


def _drain(s: socket.socket) -> None:
    s.settimeout(0.0)
    with contextlib.suppress(BlockingIOError, TimeoutError):
        while s.recv(1 << 16):
            pass


def _wait_heartbeat(s: socket.socket, timeout: float) -> float | None:
    deadline = time.monotonic() + timeout
    buf = b""
    while (left := deadline - time.monotonic()) > 0:
        s.settimeout(left)
        try:
            chunk = s.recv(1 << 16)
        except TimeoutError:
            return None
        if not chunk:
            return None
        buf += chunk
        if b"< frame 081 " in buf:
            return time.monotonic()
        buf = buf[-64:]
    return None


def _refused(s: socket.socket) -> bool:
    """The hub closed this connection (or refused it)."""
    s.settimeout(0.0)
    try:
        data = s.recv(4096)
    except (BlockingIOError, TimeoutError):
        return False
    except OSError:
        return True
    return data == b"" or b"error" in data


# ---------------------------------------------------------------------- the console
def crc16(text: bytes) -> int:
    """CRC-16/IBM-3740 (the console's machine mode)."""
    from crc import Calculator, Crc16

    return int(Calculator(Crc16.IBM_3740).checksum(text))


def machine_line(text: str) -> bytes:
    b = text.encode()
    return b + f"*{crc16(b):04X}\r\n".encode()


def reply_ok(line: bytes) -> bool:
    """A whole machine-mode reply: text, '*', four hex digits, the CRC of the text."""
    if len(line) < 5 or line[-5:-4] != b"*":
        return False
    try:
        return int(line[-4:], 16) == crc16(line[:-5])
    except ValueError:
        return False


@dataclass(frozen=True)
class ConsoleConfig:
    lines: int = 3000
    bad_lines: int = 20000
    quiet_s: float = 3.0  #: the reader stops after this long without a byte


def console_burst(path: str, lines: list[bytes], expect: int, quiet_s: float,
                  prefix: bytes) -> dict[str, int]:
    """Write ``lines`` in one burst to a pty console while reading; count replies."""
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
    import termios
    import tty

    tty.setraw(fd, termios.TCSANOW)
    buf = bytearray()
    data = b"".join(lines)

    def writer() -> None:
        view = memoryview(data)
        while view:
            n = os.write(fd, view[:4096])
            view = view[n:]

    import select

    t = threading.Thread(target=writer)
    t.start()
    last = time.monotonic()
    lines_in = 0
    while lines_in < expect and time.monotonic() - last < quiet_s:
        r, _, _ = select.select([fd], [], [], 0.2)
        if not r:
            continue
        try:
            chunk = os.read(fd, 1 << 16)
        except OSError:
            break
        last = time.monotonic()
        buf.extend(chunk)
        lines_in += chunk.count(b"\n")
    t.join()
    os.close(fd)
    got = [ln.rstrip(b"\r") for ln in bytes(buf).split(b"\n")[:-1]]
    whole = sum(1 for g in got if reply_ok(g) and g.startswith(prefix))
    return {"sent": len(lines), "replies": len(got), "whole": whole,
            "cut_or_bad": sum(1 for g in got if not reply_ok(g)),
            "missing": max(0, len(lines) - len(got))}


def console(cfg: ConsoleConfig) -> dict[str, Any]:
    proc = subprocess.Popen([str(firmware()), "--node", "1", "--console", "pty"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert proc.stdout is not None
        path = proc.stdout.readline().strip().split(": ", 1)[1]
        switch = console_burst(path, [b"crc on\r\n"], 1, cfg.quiet_s, b"ok")
        if switch["whole"] != 1:
            raise RuntimeError(f"machine mode not entered: {switch}")
        good = console_burst(path, [machine_line("params")] * cfg.lines, cfg.lines,
                             cfg.quiet_s, b"ok")
        bad_line = b"params*0000\r\n"
        bad = console_burst(path, [bad_line] * cfg.bad_lines, cfg.bad_lines, cfg.quiet_s,
                            b"err")
    finally:
        stop_process(proc)
    return {"params_burst": good, "bad_crc_burst": bad}


# ---------------------------------------------------------------------- the parameter store
STORE_SIZE = 8192


def store_cases(tmp: Path, every_offset: bool = True) -> Iterator[tuple[str, Path]]:
    """(name, path) for every damaged store; the base store has two valid banks (bank 0 the
    older set, step_um 25000; bank 1 the newer, 26000)."""
    base = make_store(tmp / "base.params")
    offsets = range(STORE_SIZE) if every_offset else sorted(
        {*range(0, 200), *range(4090, 4300), *range(0, STORE_SIZE, 97)})
    for off in offsets:
        p = tmp / f"trunc{off}.params"
        p.write_bytes(base[:off])
        yield f"truncated_at_{off}", p
    for bank in (0, 1):
        for off in (0, 8, 12, 20, 60):
            p = tmp / f"flip{bank}_{off}.params"
            b = bytearray(base)
            b[bank * 4096 + off] ^= 0x10
            p.write_bytes(bytes(b))
            yield f"flipped_bank{bank}_byte{off}", p
    ro = tmp / "readonly.params"
    ro.write_bytes(base)
    ro.chmod(0o444)
    yield "read_only", ro
    un = tmp / "unreadable.params"
    un.write_bytes(base)
    un.chmod(0)
    yield "unreadable", un
    yield "missing", tmp / "nodir" / "missing.params"
    d = tmp / "adir.params"
    d.mkdir()
    yield "directory", d


def make_store(path: Path) -> bytes:
    """A store written by ringfw: step_um set twice, so both banks hold a valid set."""
    for value in (25000, 26000):
        text = path.with_suffix(".txt")
        text.write_text(f"step_um={value}\n")
        subprocess.run([str(firmware()), "--params", str(path), "--params-import", str(text),
                        "--params-export", str(path.with_suffix(".out"))], check=True,
                       capture_output=True, timeout=30)
    return path.read_bytes()


_PARAMS_RE = re.compile(r"params=(\S+)")
_FAULT_RE = re.compile(r"(?<![\w])fault=(\S+)")


def _as_nobody() -> None:
    os.setgid(65534)
    os.setuid(65534)


def boot_store(path: Path, unprivileged: bool = False) -> dict[str, Any]:
    """Boot ringfw on a store (console on stdin): exit code, status words, stderr.

    ``unprivileged``: run it as user 65534 when this process is root (file modes bind only
    other users), so a read-only or unreadable file is one for ringfw."""
    drop = unprivileged and os.geteuid() == 0
    try:
        r = subprocess.run([str(firmware()), "--params", str(path), "--console", "stdio"],
                           input="status\nget step_um\n", capture_output=True, text=True,
                           timeout=30, preexec_fn=_as_nobody if drop else None)
    except subprocess.TimeoutExpired:
        return {"booted": False, "outcome": "hang"}
    lines = r.stdout.splitlines()
    status = next((ln for ln in lines if "state=" in ln), "")
    pm = _PARAMS_RE.search(status)
    fm = _FAULT_RE.search(status)
    step = next((ln.split("=", 1)[1] for ln in lines if ln.startswith("ok step_um=")), None)
    return {"booted": r.returncode == 0 and bool(status),
            "params": pm.group(1) if pm else None, "fault": fm.group(1) if fm else None,
            "step_um": step, "stderr": r.stderr.strip().splitlines()[-1:] or [""]}


def param_store(every_offset: bool = True) -> dict[str, Any]:
    outcomes: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix="rc-hard-") as td:
        tmp = Path(td)
        try:
            tmp.chmod(0o755)
            for name, path in store_cases(tmp, every_offset):
                outcomes[name] = boot_store(path, name in ("read_only", "unreadable"))
        finally:
            for p in tmp.iterdir():
                with contextlib.suppress(OSError):
                    p.chmod(0o755 if p.is_dir() else 0o644)
    booted = sum(1 for o in outcomes.values() if o["booted"])
    kinds: dict[str, int] = {}
    for o in outcomes.values():
        key = f"{o.get('params')}/{o.get('fault')}" if o["booted"] else "no boot"
        kinds[key] = kinds.get(key, 0) + 1
    named = {k: v for k, v in outcomes.items() if not k.startswith("truncated_at_")}
    trunc_refused = sum(1 for k, o in outcomes.items()
                        if k.startswith("truncated_at_") and not o["booted"])
    return {"cases": len(outcomes), "booted": booted, "outcomes_by_kind": kinds,
            "truncations_not_booted": trunc_refused, "named_cases": named}


# ---------------------------------------------------------------------- main
CASES = ("flood", "idle", "console", "params")


def run(cases: Sequence[str], hub_args: Sequence[str] = ()) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for case in cases:
        log.info("hardening: %s", case)
        if case == "flood":
            out["flood"] = flood(FloodConfig(), hub_args) | {"config": asdict(FloodConfig())}
        elif case == "idle":
            out["idle"] = idle_connections(IdleConfig(), hub_args)
        elif case == "console":
            out["console"] = console(ConsoleConfig())
        elif case == "params":
            out["params"] = param_store()
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ringclimb.hil.bench.hardening",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=None, help="write DIR/hardening.json")
    ap.add_argument("--only", nargs="*", choices=CASES, default=list(CASES))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    figures = run(args.only)
    text = json.dumps(figures, indent=2)
    print(text)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "hardening.json").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
