"""``ringclimb console PORT``: talk to a node's serial console.

Interactive on a terminal (line editing and history from readline), or one command per input
line when standard input is a pipe (each reply printed on its own line).  With ``--crc`` the
console is driven in machine mode: each command gets its CRC-16 and each reply's CRC is checked
and removed before it is printed.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from typing import Any

import serial

from ringclimb.host import cliargs
from ringclimb.host.link import LinkError, LinkTimeoutError
from ringclimb.host.seriallink import skip_echo, strip_crc, with_crc


def _readline(port: serial.SerialBase, timeout: float) -> str:
    port.timeout = timeout
    raw = port.readline()
    if not raw.endswith(b"\n"):
        raise LinkTimeoutError(f"no reply within {timeout:g} s")
    return raw.decode("ascii", errors="replace").rstrip("\r\n")


def exchange(port: serial.SerialBase, line: str, crc: bool, timeout: float) -> str:
    port.reset_input_buffer()
    port.write((with_crc(line) if crc else line).encode("ascii", errors="replace") + b"\r")
    reply = _readline(port, timeout) if crc else skip_echo(lambda: _readline(port, timeout), line)
    return strip_crc(reply) if crc else reply


def run(args: argparse.Namespace) -> int:
    try:
        port = serial.serial_for_url(args.port, baudrate=args.baudrate, timeout=args.timeout)
    except (serial.SerialException, OSError, ValueError) as exc:
        print(f"ringclimb console: cannot open {args.port}: {exc}", file=sys.stderr)
        return 3
    interactive = sys.stdin.isatty()
    if interactive:
        with contextlib.suppress(ImportError):
            import readline  # noqa: F401  (line editing and history for input())
        print(f"connected to {args.port}; 'help' lists the commands, Ctrl-D quits")
    rc = 0
    try:
        if args.crc:
            reply = exchange(port, "crc on", False, args.timeout)
            strip_crc(reply)
        while True:
            try:
                line = input("> " if interactive else "")
            except EOFError:
                break
            if not line.strip():
                continue
            try:
                print(exchange(port, line, args.crc, args.timeout), flush=True)
            except LinkError as exc:
                print(f"ringclimb console: {exc}", file=sys.stderr)
                rc = 3
                if not interactive:
                    break
    except KeyboardInterrupt:
        pass
    except LinkError as exc:
        print(f"ringclimb console: {exc}", file=sys.stderr)
        rc = 3
    finally:
        if args.crc:
            with contextlib.suppress(LinkError, serial.SerialException, OSError):
                exchange(port, "crc off", True, args.timeout)
        port.close()
    return rc


def register(sub: Any) -> None:
    p = sub.add_parser("console", help="talk to a node's serial console",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("port", help="serial port, e.g. /dev/pts/3 (as printed by the node)")
    p.add_argument("--baudrate", type=cliargs.positive_int("baud rate"), default=115200,
                   help="serial speed (a pty ignores it)")
    p.add_argument("--timeout", type=cliargs.positive_float("timeout"), default=2.0,
                   help="seconds to wait for a reply")
    p.add_argument("--crc", action="store_true", help="machine mode (CRC on every line)")
    p.set_defaults(func=run)
