"""``ringclimb node``: start one or both firmware nodes (``ringfw``) on a bus.

Each node's console is a pseudo-terminal whose path is printed; the command runs until Ctrl-C
(or until a node exits) and then stops every node it started.
"""

from __future__ import annotations

import argparse
import logging
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from ringclimb.host import artifacts, cliargs
from ringclimb.host.canlink import DEFAULT_CHANNEL, DEFAULT_HUB_HOST, DEFAULT_HUB_PORT

log = logging.getLogger(__name__)


def firmware_path(explicit: Path | None = None) -> Path:
    """The firmware executable: ``explicit`` (``--fw``), ``$RINGCLIMB_FW``, the installed
    package's or the checkout's build (:mod:`ringclimb.host.artifacts`)."""
    return artifacts.locate(artifacts.FIRMWARE, explicit)


def node_command(fw: Path, node: int, bus_spec: str | None, console: str,
                 params: Path | None, clock: str) -> list[str]:
    cmd = [str(fw), "--node", str(node), "--console", console, "--clock", clock]
    if bus_spec:
        cmd += ["--can", bus_spec]
    if params is not None:
        cmd += ["--params", str(params)]
    return cmd


def bus_spec_from_args(args: argparse.Namespace) -> str | None:
    if args.socketcan:
        return f"socketcan:{args.socketcan}"
    if args.no_bus:
        return None
    return f"socketcand:{args.hub_host}:{args.hub_port}:{args.bus}"


def start_nodes(args: argparse.Namespace) -> list[tuple[int, subprocess.Popen[str], str]]:
    """Start the requested nodes; returns (node, process, console path)."""
    fw = firmware_path(getattr(args, "fw", None))
    if not fw.exists():
        raise FileNotFoundError(f"{fw} not found: {artifacts.missing_hint(artifacts.FIRMWARE)}")
    nodes = (1, 2) if args.node == "both" else (int(args.node),)
    spec = bus_spec_from_args(args)
    started: list[tuple[int, subprocess.Popen[str], str]] = []
    if args.params_dir:
        args.params_dir.mkdir(parents=True, exist_ok=True)
    for n in nodes:
        params = args.params_dir / f"node{n}.params" if args.params_dir else None
        proc = subprocess.Popen(node_command(fw, n, spec, "pty", params, args.clock),
                                stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None
        first = proc.stdout.readline().strip()
        if not first.startswith("console: "):
            proc.wait(5)
            raise RuntimeError(f"node {n} did not start (exit {proc.returncode})")
        started.append((n, proc, first.split(": ", 1)[1]))
    return started


def run(args: argparse.Namespace) -> int:
    try:
        started = start_nodes(args)
    except (OSError, RuntimeError) as exc:
        print(f"ringclimb node: {exc}", file=sys.stderr)
        return 3
    spec = bus_spec_from_args(args) or "no bus"
    for n, proc, path in started:
        print(f"node {n}: pid {proc.pid}, console {path}, bus {spec}", flush=True)
    stop = {"now": False}

    def on_signal(_sig: int, _frm: Any) -> None:
        stop["now"] = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    rc = 0
    try:
        while not stop["now"]:
            for n, proc, _ in started:
                if proc.poll() is not None:
                    print(f"ringclimb node: node {n} exited with {proc.returncode}",
                          file=sys.stderr)
                    stop["now"] = True
                    rc = 1
            time.sleep(0.1)
    finally:
        for _, proc, _ in started:
            if proc.poll() is None:
                proc.terminate()
        for _, proc, _ in started:
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                proc.kill()
    return rc


def register(sub: Any) -> None:
    p = sub.add_parser("node", help="start firmware nodes on a bus",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--node", choices=["1", "2", "both"], default="both",
                   help="which ring controller(s)")
    p.add_argument("--hub-host", default=DEFAULT_HUB_HOST, help="socketcand hub host")
    p.add_argument("--hub-port", type=cliargs.port_number, default=DEFAULT_HUB_PORT,
                   help="socketcand hub port, 1-65535")
    p.add_argument("--bus", default=DEFAULT_CHANNEL, help="bus name on the hub")
    p.add_argument("--socketcan", metavar="IFACE", default=None,
                   help="use a SocketCAN interface (vcan0, can0) instead of the hub")
    p.add_argument("--no-bus", action="store_true", help="console only, no CAN")
    p.add_argument("--params-dir", type=cliargs.writable_dir, default=None, metavar="DIR",
                   help="keep each node's parameters in DIR/nodeN.params (default: in RAM)")
    p.add_argument("--clock", choices=["wall", "sim"], default="wall",
                   help="wall: a real-time node; sim: lock-step with a plant's SimTick")
    p.add_argument("--fw", type=cliargs.existing_path, default=None, metavar="PATH",
                   help="the firmware executable (default: $RINGCLIMB_FW, else the installed "
                   "package's ringclimb/bin/ringfw, else build/host/ringfw)")
    p.set_defaults(func=run)
