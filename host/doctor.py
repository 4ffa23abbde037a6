"""``ringclimb doctor``: what this installation has, what is missing, and how to get it.

Checks the compiled parts (the firmware and the two libraries: where they were found), the
[sim] extra, the tools that build them (a C compiler, make), the Cortex-M4 toolchain and QEMU
(target build and its tests), clang with libFuzzer (fuzz harnesses), SocketCAN in the kernel
(and its CAN interfaces), and whether a hub listens on the default address.  One line per
check: ``ok``, ``missing`` or ``note``, what was found, and for a missing part what to do.
Exit code 0 when everything ``ringclimb sim`` and ``ringclimb node`` need is there, else 1.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import socket
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ringclimb import __version__
from ringclimb.host import artifacts
from ringclimb.host.canlink import DEFAULT_HUB_HOST, DEFAULT_HUB_PORT

APT = "apt-get install"


@dataclass(frozen=True)
class Check:
    """One finding: ``ok`` (present), ``missing`` (with what to do) or ``note``."""

    status: str
    what: str
    detail: str
    required: bool = False

    def line(self) -> str:
        return f"{self.status:<8}{self.what}: {self.detail}"


def _tool_version(tool: str) -> str:
    try:
        out = subprocess.run([tool, "--version"], capture_output=True, text=True, timeout=10,
                             check=False).stdout
    except (OSError, subprocess.SubprocessError):
        return ""
    return out.splitlines()[0].strip() if out else ""


def check_tool(what: str, tool: str, install: str, required: bool = False) -> Check:
    path = shutil.which(tool)
    if path is None:
        return Check("missing", what, f"{tool} not found: {install}", required)
    version = _tool_version(tool)
    return Check("ok", what, f"{path}" + (f" ({version})" if version else ""), required)


def check_artifacts() -> list[Check]:
    out = []
    for art in artifacts.ARTIFACTS:
        path = artifacts.locate(art)
        if path.exists():
            out.append(Check("ok", art.file, str(path), True))
        else:
            out.append(Check("missing", art.file, artifacts.missing_hint(art), True))
    return out


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except ImportError:
        return False


def check_sim_extra() -> Check:
    missing = [m for m in ("numpy", "matplotlib", "tqdm") if not _importable(m)]
    if missing:
        return Check("missing", "[sim] extra", f"{', '.join(missing)} not installed (needed by "
                     "sim and soak): pip install 'ringclimb[sim]'")
    return Check("ok", "[sim] extra", "numpy, matplotlib, tqdm")


def check_socketcan() -> Check:
    family = getattr(socket, "AF_CAN", None)
    if family is None:
        return Check("note", "SocketCAN", "not in this Python build: use the hub (ringclimb hub)")
    try:
        sock = socket.socket(family, socket.SOCK_RAW, socket.CAN_RAW)
    except OSError as exc:
        return Check("note", "SocketCAN", f"not available ({exc.strerror or exc}): use the hub "
                     "(ringclimb hub), or on Linux `modprobe can_raw vcan`")
    sock.close()
    net = Path("/sys/class/net")
    ifaces = sorted(p.name for p in net.iterdir()
                    if (p / "type").is_file() and (p / "type").read_text().strip() == "280") \
        if net.is_dir() else []
    if not ifaces:
        return Check("note", "SocketCAN", "available, no CAN interface: `ip link add dev vcan0 "
                     "type vcan && ip link set up vcan0` (or connect an adapter)")
    return Check("ok", "SocketCAN", f"interfaces {', '.join(ifaces)}")


def check_hub(host: str = DEFAULT_HUB_HOST, port: int = DEFAULT_HUB_PORT) -> Check:
    try:
        with socket.create_connection((host, port), timeout=0.5):
            pass
    except OSError:
        return Check("note", "hub", f"none listening on {host}:{port} (start one: ringclimb hub)")
    return Check("ok", "hub", f"listening on {host}:{port}")


def checks() -> list[Check]:
    cc = os.environ.get("CC", "cc")
    found = [
        Check("ok", "ringclimb", f"{__version__} in {Path(__file__).resolve().parents[1]} "
              f"(Python {sys.version.split()[0]})"),
        *check_artifacts(),
        check_sim_extra(),
        check_tool("C compiler", cc, f"{APT} gcc (needed to build the compiled parts at install)"),
        check_tool("make", "make", f"{APT} make (needed to build the compiled parts at install)"),
        check_tool("Cortex-M4 compiler", "arm-none-eabi-gcc",
                   f"{APT} gcc-arm-none-eabi libnewlib-arm-none-eabi (target build only)"),
        check_tool("QEMU", "qemu-system-arm", f"{APT} qemu-system-arm (target tests only)"),
        check_tool("clang", "clang", f"{APT} clang (fuzz harnesses only)"),
        check_socketcan(),
        check_hub(),
    ]
    return found


def run(_args: argparse.Namespace) -> int:
    found = checks()
    for c in found:
        print(c.line())
    bad = [c for c in found if c.required and c.status != "ok"]
    return 1 if bad else 0


def register(sub: Any) -> None:
    p = sub.add_parser("doctor", help="what this installation has and what is missing",
                       description=__doc__)
    p.set_defaults(func=run)
