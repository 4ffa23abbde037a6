"""Bus figures: frames per second through the hub and one-way latency, python-can to python-can.

``python -m ringclimb.hil.bench.bus [--out FILE]`` prints (and optionally writes) JSON::

    {"hub_frames_per_s_python": ..., "latency_p50_ms": ..., "latency_p99_ms": ..., ...}

Setup: the hub runs in its own process (``python -m ringclimb.hil.bus.hub --port 0``), the sender
and the receiver are two more processes, each with a stock python-can ``socketcand`` bus
(``tcp_tune=True``), all on this machine.

* Throughput: the sender sends frames (8 data bytes: a sequence number and a timestamp) as fast
  as python-can allows for ``duration_s``; the receiver counts what arrives. The figure is
  frames received divided by the time between the first and the last one; lost and reordered
  frames are counted too (both must be 0).
* Latency: the sender paces ``latency_rate_hz`` frames per second carrying
  ``time.monotonic_ns()`` (one clock for every process of the machine); the receiver takes the
  difference on reception. p50/p99/max in ms (``latency_*``).
* Latency under load: the same while sustaining ``loaded_rate_hz`` (20,000) frames per second
  for ``loaded_s``, sent in 1 ms bursts (``loaded_latency_*``).
"""

from __future__ import annotations

import argparse
import json
import logging
import multiprocessing as mp
import os
import select
import struct
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.queues import Queue
from pathlib import Path
from typing import Any

import can

log = logging.getLogger(__name__)

_DATA_ID = 0x100
_END_ID = 0x7FF
_PAYLOAD = struct.Struct("<IL")  # sequence number, low 32 bits of monotonic_ns // 1000 (µs)
_LAT = struct.Struct("<Q")


@dataclass(frozen=True)
class BenchConfig:
    duration_s: float = 3.0
    latency_samples: int = 3000
    latency_rate_hz: float = 1000.0
    loaded_rate_hz: float = 20000.0
    loaded_s: float = 2.0
    channel: str = "bench"


def _bus(port: int, channel: str) -> can.BusABC:
    # python-can logs a warning whenever one of its 1024-byte reads splits a message
    logging.getLogger("can.interfaces.socketcand").setLevel(logging.ERROR)
    return can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel=channel,
                   tcp_tune=True)


def _paced(bus: can.BusABC, frame_id: int, rate_hz: float, count: int) -> None:
    """Send ``count`` timestamped frames at ``rate_hz``, in bursts of at most 1 ms."""
    burst = max(1, int(rate_hz / 1000))
    period = burst / rate_hz
    t_next = time.monotonic()
    sent = 0
    while sent < count:
        t_next += period
        delay = t_next - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # no busy-waiting: the hub and the receiver need the CPUs
        for _ in range(min(burst, count - sent)):
            bus.send(can.Message(arbitration_id=frame_id, is_extended_id=False,
                                 data=_LAT.pack(time.monotonic_ns())))
            sent += 1
    bus.send(can.Message(arbitration_id=_END_ID, is_extended_id=False, data=b"\x00"))


def _latencies(bus: can.BusABC, frame_id: int, timeout: float) -> list[int]:
    lat_ns: list[int] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = bus.recv(1.0)
        if m is None:
            continue
        t = time.monotonic_ns()
        if m.arbitration_id == _END_ID:
            break
        if m.arbitration_id == frame_id:
            lat_ns.append(t - _LAT.unpack(bytes(m.data))[0])
    return sorted(lat_ns)


def _percentiles(lat_ns: list[int], prefix: str) -> dict[str, Any]:
    if not lat_ns:
        return {}

    def pct(p: float) -> float:
        return round(lat_ns[min(len(lat_ns) - 1, int(p * len(lat_ns)))] / 1e6, 4)

    return {f"{prefix}samples": len(lat_ns), f"{prefix}p50_ms": pct(0.50),
            f"{prefix}p99_ms": pct(0.99), f"{prefix}max_ms": round(lat_ns[-1] / 1e6, 4)}


def _sender(port: int, cfg: BenchConfig, ready: Any, go: Any) -> None:
    bus = _bus(port, cfg.channel)
    try:
        ready.wait()
        go.wait()
        # phase 1: throughput
        seq = 0
        end = time.monotonic() + cfg.duration_s
        msg = can.Message(arbitration_id=_DATA_ID, is_extended_id=False, dlc=8)
        while True:
            now = time.monotonic()
            if now >= end:
                break
            for _ in range(64):
                msg.data = bytearray(_PAYLOAD.pack(seq, (time.monotonic_ns() // 1000) & 0xFFFFFFFF))
                bus.send(msg)
                seq += 1
        bus.send(can.Message(arbitration_id=_END_ID, is_extended_id=False,
                             data=_PAYLOAD.pack(seq, 0)))
        time.sleep(0.5)
        # phase 2: latency at a low rate; phase 3: latency while sustaining a high rate
        _paced(bus, _DATA_ID + 1, cfg.latency_rate_hz, cfg.latency_samples)
        time.sleep(0.3)
        _paced(bus, _DATA_ID + 2, cfg.loaded_rate_hz, int(cfg.loaded_rate_hz * cfg.loaded_s))
    finally:
        time.sleep(0.2)
        bus.shutdown()


def _receiver(port: int, cfg: BenchConfig, ready: Any, out: Queue[dict[str, Any]]) -> None:
    bus = _bus(port, cfg.channel)
    result: dict[str, Any] = {}
    try:
        time.sleep(0.2)  # past the hub's raw-mode grace period
        ready.wait()
        count = lost = reordered = 0
        expect = 0
        t_first = t_last = 0.0
        deadline = time.monotonic() + cfg.duration_s + 30.0
        while time.monotonic() < deadline:
            m = bus.recv(1.0)
            if m is None:
                continue
            if m.arbitration_id == _END_ID:
                break
            if m.arbitration_id != _DATA_ID:
                continue
            now = time.monotonic()
            if count == 0:
                t_first = now
            t_last = now
            count += 1
            seq, _ = _PAYLOAD.unpack(bytes(m.data))
            if seq > expect:
                lost += seq - expect
            elif seq < expect:
                reordered += 1
            expect = max(expect, seq + 1)
        span = t_last - t_first
        result["frames"] = count
        result["lost"] = lost
        result["reordered"] = reordered
        result["hub_frames_per_s_python"] = round(count / span, 1) if span > 0 else 0.0
        lat = _latencies(bus, _DATA_ID + 1, cfg.latency_samples / cfg.latency_rate_hz + 30.0)
        result.update(_percentiles(lat, "latency_"))
        lat = _latencies(bus, _DATA_ID + 2, cfg.loaded_s + 30.0)
        result.update(_percentiles(lat, "loaded_latency_"))
        result["loaded_rate_hz"] = cfg.loaded_rate_hz
    finally:
        out.put(result)
        bus.shutdown()


def _start_hub() -> tuple[subprocess.Popen[str], int]:
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.Popen([sys.executable, "-m", "ringclimb.hil.bus.hub", "--port", "0"],
                            stdout=subprocess.PIPE, text=True, env=env)
    assert proc.stdout is not None
    ready, _, _ = select.select([proc.stdout], [], [], 10.0)
    line = proc.stdout.readline() if ready else ""
    if not line.startswith("listening "):
        proc.kill()
        raise RuntimeError(f"hub did not start: {line!r}")
    return proc, int(line.rsplit(":", 1)[1])


def bus_figures(config: BenchConfig | None = None, port: int | None = None) -> dict[str, Any]:
    """Measure the hub (started here unless ``port`` names a running one). See module doc."""
    cfg = config or BenchConfig()
    hub: subprocess.Popen[str] | None = None
    if port is None:
        hub, port = _start_hub()
    ctx = mp.get_context("spawn")
    ready = ctx.Barrier(2)
    go = ctx.Event()
    out: Queue[dict[str, Any]] = ctx.Queue()
    rx = ctx.Process(target=_receiver, args=(port, cfg, ready, out), daemon=True)
    tx = ctx.Process(target=_sender, args=(port, cfg, ready, go), daemon=True)
    try:
        rx.start()
        tx.start()
        time.sleep(0.5)
        go.set()
        result = out.get(timeout=cfg.duration_s + cfg.latency_samples / cfg.latency_rate_hz
                         + cfg.loaded_s + 90.0)
        tx.join(10)
        rx.join(10)
    finally:
        for p in (tx, rx):
            if p.is_alive():
                p.kill()
        if hub is not None:
            hub.terminate()
            try:
                hub.wait(10)
            except subprocess.TimeoutExpired:
                hub.kill()
    result["duration_s"] = cfg.duration_s
    result["latency_rate_hz"] = cfg.latency_rate_hz
    return result


def firmware_figures(port: int, requests: int = 4000, window: int = 16) -> dict[str, Any]:
    """Frames per second and round trips between python-can and a firmware node (`ringfw`).

    The host sends ParamRequest GET frames to node 1 and the node answers each with a
    ParamReply; ``window`` requests are kept in flight.  ``fw_frames_per_s`` counts both
    directions; ``fw_rtt_*`` is request-to-reply time (twice a one-way trip plus the node's
    handling).
    """
    from ringclimb.protocol.db import database

    root = Path(__file__).resolve().parents[2]
    fw = Path(os.environ.get("RINGCLIMB_FW", root / "build" / "host" / "ringfw"))
    db = database()
    req = db.get_message_by_name("ParamRequest")
    reply_id = db.get_message_by_name("ParamReply_N1").frame_id
    node = subprocess.Popen(
        [str(fw), "--node", "1", "--console", "pty", "--can",
         f"socketcand:127.0.0.1:{port}:fwbench"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    bus = _bus(port, "fwbench")
    try:
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:  # wait for the node's first heartbeat
            msg = bus.recv(0.2)
            if msg is not None and msg.arbitration_id == 0x081:
                break
        else:
            raise RuntimeError("firmware node did not come up on the bus")
        sent_at: dict[int, int] = {}
        rtts: list[float] = []
        seq = 0
        t0 = time.perf_counter()
        while len(rtts) < requests:
            while len(sent_at) < window and seq < requests + window:
                s8 = seq & 0xFF
                data = req.encode({"Target": 1, "Op": 0, "Seq": s8, "ParamId": 4, "Value": 0},
                                  scaling=False)
                sent_at[s8] = time.perf_counter_ns()
                bus.send(can.Message(arbitration_id=req.frame_id, data=data,
                                     is_extended_id=False))
                seq += 1
            msg = bus.recv(1.0)
            if msg is None:
                raise RuntimeError("firmware node stopped answering")
            if msg.arbitration_id == reply_id:
                t_sent = sent_at.pop(msg.data[0], None)
                if t_sent is not None:
                    rtts.append((time.perf_counter_ns() - t_sent) / 1e6)
        elapsed = time.perf_counter() - t0
    finally:
        bus.shutdown()
        node.terminate()
        node.wait(10)
    rtts.sort()
    return {
        "fw_requests": len(rtts),
        "fw_frames_per_s": round(2 * len(rtts) / elapsed, 1),
        "fw_rtt_p50_ms": round(rtts[len(rtts) // 2], 3),
        "fw_rtt_p99_ms": round(rtts[int(len(rtts) * 0.99)], 3),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ringclimb.hil.bench.bus", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=3.0, help="throughput phase, s")
    parser.add_argument("--samples", type=int, default=3000, help="latency samples")
    parser.add_argument("--rate", type=float, default=1000.0, help="latency frames per s")
    parser.add_argument("--port", type=int, default=None, help="use a running hub")
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    figures = bus_figures(BenchConfig(args.duration, args.samples, args.rate), args.port)
    from ringclimb.hil.bus.hub import Hub, HubConfig

    with Hub(HubConfig(host="127.0.0.1", port=0)).start() as hub:
        figures |= firmware_figures(hub.port)
    text = json.dumps(figures, indent=2, sort_keys=True)
    sys.stdout.write(text + "\n")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
