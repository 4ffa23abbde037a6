"""The Cortex-M4 target's tools: the cross toolchain and the emulator, the build of the images,
and one image run in QEMU to its semihosting exit.

The target images (``firmware/port/cortex-m4``, built by ``make firmware TARGET=cortex-m4`` into
``build/cortex-m4/``) run on ``qemu-system-arm -M mps2-an386`` with semihosting: ``kernels.elf``
(kernel records, :mod:`hil.target.kernels`), ``ringcore.elf`` (the node core image; its console
on the emulator's stdin/stdout, :func:`run_console`) and ``replay.elf`` (a recorded HIL run
through the node core, :mod:`hil.target.replay`).
"""

from __future__ import annotations

import logging
import os
import re
import shutil
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ringclimb.hil.bindings.core import ROOT as PROJECT_ROOT

log = logging.getLogger(__name__)

BUILD_DIR = PROJECT_ROOT / "build" / "cortex-m4"
QEMU_MACHINE = "mps2-an386"
EXIT_FAULT = 125  # rc_cm4_layout.h


class TargetError(RuntimeError):
    """The target build or an emulated run failed."""


# ---------------------------------------------------------------------------------- tools


@dataclass(frozen=True)
class Tools:
    """The cross toolchain and emulator, as found on PATH (None when missing)."""

    gcc: str | None
    nm: str | None
    objdump: str | None
    size: str | None
    qemu: str | None

    @classmethod
    def find(cls, prefix: str = "arm-none-eabi-", qemu: str = "qemu-system-arm") -> Tools:
        return cls(
            gcc=shutil.which(prefix + "gcc"),
            nm=shutil.which(prefix + "nm"),
            objdump=shutil.which(prefix + "objdump"),
            size=shutil.which(prefix + "size"),
            qemu=shutil.which(qemu),
        )

    def missing(self) -> list[str]:
        names = {
            "gcc": "arm-none-eabi-gcc",
            "nm": "arm-none-eabi-nm",
            "objdump": "arm-none-eabi-objdump",
            "size": "arm-none-eabi-size",
            "qemu": "qemu-system-arm",
        }
        return [names[k] for k in names if getattr(self, k) is None]

    def require(self) -> Tools:
        miss = self.missing()
        if miss:
            raise TargetError(missing_reason(miss))
        return self


def missing_reason(missing: Sequence[str]) -> str:
    return (
        f"Cortex-M4 target tools missing: {', '.join(missing)} — install the Debian packages "
        "gcc-arm-none-eabi, libnewlib-arm-none-eabi and qemu-system-arm (.ci/run does)"
    )


def toolchain_missing() -> str | None:
    """None when the target can be built and emulated here, else the reason why not."""
    miss = Tools.find().missing()
    return missing_reason(miss) if miss else None


def clean_env() -> dict[str, str]:
    """The environment for child processes: no sanitizer preload (the test run loads ASan into
    Python, which must not leak into make or QEMU) and no parent make's job server."""
    env = dict(os.environ)
    for key in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS", "MAKEFLAGS", "MFLAGS", "MAKELEVEL"):
        env.pop(key, None)
    return env


def build(root: Path = PROJECT_ROOT, timeout_s: float = 600.0) -> Path:
    """``make firmware-cortex-m4`` (a no-op when up to date); returns the build directory."""
    Tools.find().require()
    cmd = ["make", "-C", str(root), "--no-print-directory", "firmware-cortex-m4"]
    log.info("building the target: %s", " ".join(cmd))
    proc = subprocess.run(
        cmd, capture_output=True, text=True, env=clean_env(), timeout=timeout_s, check=False
    )
    if proc.returncode != 0:
        raise TargetError(
            f"target build failed ({proc.returncode}):\n"
            f"{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
        )
    return root / "build" / "cortex-m4"


# ---------------------------------------------------------------------------------- QEMU


@dataclass(frozen=True)
class QemuResult:
    returncode: int
    stdout: bytes
    stderr: bytes
    wall_s: float
    timed_out: bool

    def describe(self) -> str:
        if self.timed_out:
            what = "timed out"
        elif b"Lockup" in self.stderr:
            what = "locked up (a fault while entering a fault handler: a stack overflow?)"
        elif self.returncode == EXIT_FAULT:
            what = "took a fault"
        else:
            what = f"exited {self.returncode}"
        tail = (self.stdout[-1500:] + b"\n" + self.stderr[-1500:]).decode(errors="replace")
        return f"target {what}:\n{tail}"


def qemu_command(
    image: Path, semihost_args: Sequence[str] = (), icount: bool = False, qemu: str | None = None
) -> list[str]:
    sh = "enable=on,target=native" + "".join(f",arg={a}" for a in semihost_args)
    cmd = [
        qemu or "qemu-system-arm",
        "-M", QEMU_MACHINE,
        "-nographic", "-monitor", "none", "-serial", "none",
        "-semihosting-config", sh,
        "-kernel", str(image),
    ]  # fmt: skip
    if icount:
        # 1 ns of virtual time per instruction, no real-time sleeping: SysTick counts instructions
        cmd += ["-icount", "shift=0,sleep=off"]
    return cmd


def run_qemu(
    image: Path,
    *,
    semihost_args: Sequence[str] = (),
    stdin: bytes = b"",
    icount: bool = False,
    cwd: Path | None = None,
    timeout_s: float = 120.0,
) -> QemuResult:
    """Run one image to its semihosting exit."""
    tools = Tools.find().require()
    if not image.exists():
        raise TargetError(f"{image} not found: run `make firmware TARGET=cortex-m4`")
    cmd = qemu_command(image, semihost_args, icount, tools.qemu)
    log.debug("qemu: %s", " ".join(cmd))
    t0 = time.monotonic()
    try:
        proc = subprocess.run(
            cmd, input=stdin, capture_output=True, cwd=cwd, env=clean_env(), timeout=timeout_s,
            check=False,
        )
    except subprocess.TimeoutExpired as exc:
        return QemuResult(-1, exc.stdout or b"", exc.stderr or b"", time.monotonic() - t0, True)
    return QemuResult(proc.returncode, proc.stdout, proc.stderr, time.monotonic() - t0, False)


def qemu_version() -> str:
    tools = Tools.find().require()
    out = subprocess.run(
        [str(tools.qemu), "--version"], capture_output=True, text=True, env=clean_env(),
        check=True,
    ).stdout
    return out.splitlines()[0].strip() if out else "unknown"


def gcc_version() -> str:
    tools = Tools.find().require()
    out = subprocess.run(
        [str(tools.gcc), "--version"], capture_output=True, text=True, env=clean_env(), check=True
    ).stdout
    return out.splitlines()[0].strip() if out else "unknown"


def run_console(text: bytes, image: Path | None = None, timeout_s: float = 60.0) -> QemuResult:
    """Feed console input to ringcore.elf; its replies are the result's stdout."""
    return run_qemu(image or BUILD_DIR / "ringcore.elf", stdin=text, timeout_s=timeout_s)


def console_stack_used(res: QemuResult) -> int | None:
    m = re.search(rb"ringcore: stack_used=(\d+)", res.stderr)
    return int(m.group(1)) if m else None
