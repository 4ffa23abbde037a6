"""The Cortex-M4 build under emulation: build the images, run them in QEMU, exchange kernel vectors.

The target images (``firmware/port/cortex-m4``, built by ``make firmware TARGET=cortex-m4`` into
``build/cortex-m4/``) run on ``qemu-system-arm -M mps2-an386`` with semihosting:

* ``kernels.elf`` reads a file of *records* (one kernel and a batch of input vectors each), runs the
  core's kernels and writes a file of result records (:func:`run_kernels`).  The same vectors go
  through the host build (:func:`host_outputs`, via :class:`hil.bindings.core.Core`), and the two
  must agree bit for bit.  A record may ask for instruction counts (``measure``): the image then
  times each call with SysTick, which under ``-icount shift=0`` counts exactly one instruction per
  ns (see ``firmware/port/cortex-m4/rc_cm4_clock.S``).
* ``ringcore.elf`` is the node core image; its console runs on the emulator's stdin/stdout
  (:func:`run_console`).
* ``replay.elf`` replays one node's received frames of a recorded HIL run through the node core
  (:mod:`hil.target.replay`).

The vector generators mirror the distributions of ``tests/test_core_*.py`` (random poses, readings
and angles, plus the edges those tests sweep: limits, degenerate inputs, wrap-around, format
bounds).
"""

from __future__ import annotations

import enum
import logging
import os
import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.bindings.core import RC_OK, Core, to_q30
from ringclimb.hil.bindings.core import ROOT as PROJECT_ROOT
from ringclimb.hil.reference.circle import sensor_directions
from ringclimb.hil.reference.ik import random_workspace_poses
from ringclimb.hil.reference.rotation import euler_zyx_deg, random_rotations
from ringclimb.hil.robot import UM, Robot

log = logging.getLogger(__name__)

I32 = NDArray[np.int32]
BUILD_DIR = PROJECT_ROOT / "build" / "cortex-m4"
QEMU_MACHINE = "mps2-an386"

MAGIC_IN = 0x31564B52  # "RKV1"
MAGIC_OUT = 0x314F4B52  # "RKO1"
FORMAT_VERSION = 1
FLAG_MEASURE = 0x1
EXIT_FAULT = 125  # rc_cm4_layout.h
ROBOT_WORDS = 46

# node budgets of issue #5
FLASH_BUDGET_BYTES = 32 * 1024
RAM_BUDGET_BYTES = 8 * 1024
STACK_BUDGET_BYTES = 2 * 1024
INTERVAL_BUDGET_INSTRUCTIONS = 5000


class TargetError(RuntimeError):
    """The target build or an emulated run failed."""


class Kind(enum.IntEnum):
    """Record kinds of kernels_main.c."""

    END = 0
    ROBOT = 1
    ISQRT = 2
    SINCOS = 3
    EULER = 4
    FIT = 5
    POSE_STEP = 6
    IK = 7
    INTERVAL = 8
    SPIN = 9
    GUARD = 10
    SUMMARY = 15


@dataclass(frozen=True)
class KernelSpec:
    """Words per item of a record kind: inputs, results, and instruction counts when measured."""

    in_words: int
    out_words: int
    counts: tuple[str, ...]
    # rough instructions per item, to size the emulator timeout
    cost: int


SPECS: dict[Kind, KernelSpec] = {
    Kind.ISQRT: KernelSpec(2, 2, ("isqrt",), 1_500),
    Kind.SINCOS: KernelSpec(1, 2, ("sincos",), 500),
    Kind.EULER: KernelSpec(6, 9, ("euler",), 3_000),
    Kind.FIT: KernelSpec(3, 7, ("fit",), 4_000),
    Kind.POSE_STEP: KernelSpec(15, 13, ("pose_step",), 6_000),
    Kind.IK: KernelSpec(12, 14, ("ik",), 40_000),
    Kind.INTERVAL: KernelSpec(16, 34, ("fit", "pose_step", "ik", "interval"), 100_000),
    Kind.SPIN: KernelSpec(1, 0, ("spin",), 0),
    Kind.GUARD: KernelSpec(12, 1, ("guard",), 25_000),
}

KERNEL_KINDS = (Kind.ISQRT, Kind.SINCOS, Kind.EULER, Kind.FIT, Kind.POSE_STEP, Kind.IK,
                Kind.GUARD, Kind.INTERVAL)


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


# ---------------------------------------------------------------------------------- records


@dataclass(frozen=True)
class Request:
    """One record: a kernel and its input vectors ((n, in_words) int32; unsigned and 64-bit
    values as their 32-bit words, low word first)."""

    kind: Kind
    inputs: I32
    measure: bool = False


@dataclass(frozen=True)
class Response:
    kind: Kind
    outputs: I32  # (n, out_words)
    counts: NDArray[np.int64] | None  # (n, len(spec.counts)) when measured


@dataclass(frozen=True)
class Summary:
    stack_size: int
    stack_used: int
    clock_offset: int  # UINT32_MAX: the empty measurement was not constant (no -icount)
    clock_errors: int
    records: int
    status: int


@dataclass(frozen=True)
class KernelRun:
    responses: list[Response]
    summary: Summary
    qemu: QemuResult

    def response(self, kind: Kind, measure: bool | None = None) -> Response:
        for r in self.responses:
            if r.kind == kind and (measure is None or (r.counts is not None) == measure):
                return r
        raise KeyError(kind)


def robot_words(core: Core) -> I32:
    """The host's robot definition as the 46 words of rc_robot_t."""
    words = np.frombuffer(bytes(core.robot), dtype="<i4").astype(np.int32)
    if words.shape != (ROBOT_WORDS,):
        raise TargetError(f"rc_robot_t has {words.size} words, the target expects {ROBOT_WORDS}")
    return words


def encode_records(robot: I32 | None, requests: Iterable[Request]) -> bytes:
    parts: list[bytes] = [np.array([MAGIC_IN, FORMAT_VERSION], "<u4").tobytes()]
    if robot is not None:
        parts.append(np.array([Kind.ROBOT, 0, 1, ROBOT_WORDS], "<u4").tobytes())
        parts.append(np.asarray(robot, "<i4").tobytes())
    for req in requests:
        spec = SPECS[req.kind]
        inputs = np.ascontiguousarray(req.inputs, dtype="<i4")
        if inputs.ndim != 2 or inputs.shape[1] != spec.in_words:
            raise ValueError(f"{req.kind.name}: inputs must be (n, {spec.in_words})")
        flags = FLAG_MEASURE if req.measure else 0
        parts.append(np.array([req.kind, flags, inputs.shape[0], spec.in_words], "<u4").tobytes())
        parts.append(inputs.tobytes())
    parts.append(np.array([Kind.END, 0, 0, 0], "<u4").tobytes())
    return b"".join(parts)


def decode_records(data: bytes, requests: Sequence[Request]) -> tuple[list[Response], Summary]:
    words = np.frombuffer(data[: len(data) // 4 * 4], dtype="<u4")
    if words.size < 2 or words[0] != MAGIC_OUT or words[1] != FORMAT_VERSION:
        raise TargetError("target output has no valid header")
    pos = 2
    responses: list[Response] = []
    summary: Summary | None = None
    pending = list(requests)
    while pos + 4 <= words.size:
        kind, status, n, item_words = (int(v) for v in words[pos : pos + 4])
        pos += 4
        body = words[pos : pos + n * item_words]
        if body.size != n * item_words:
            raise TargetError(f"target output truncated in a record of kind {kind}")
        pos += n * item_words
        if kind == Kind.SUMMARY:
            s = body.astype(np.int64)
            summary = Summary(int(s[0]), int(s[1]), int(s[2]), int(s[3]), int(s[4]), status)
            break
        if status != 0:
            raise TargetError(f"target refused a record of kind {kind}: status {status}")
        if kind == Kind.ROBOT:
            continue
        if not pending or pending[0].kind != kind:
            raise TargetError(f"unexpected result record of kind {kind}")
        req = pending.pop(0)
        spec = SPECS[req.kind]
        table = body.view("<i4").reshape(n, item_words).astype(np.int32)
        if req.measure:
            counts = table[:, spec.out_words :].view(np.uint32).astype(np.int64)
            responses.append(Response(req.kind, table[:, : spec.out_words].copy(), counts))
        else:
            responses.append(Response(req.kind, table.copy(), None))
    if summary is None:
        raise TargetError("target output has no summary record (the run stopped early)")
    return responses, summary


def run_kernels(
    requests: Sequence[Request],
    *,
    robot: I32 | None = None,
    icount: bool = False,
    image: Path | None = None,
    timeout_s: float | None = None,
) -> KernelRun:
    """Run the records through kernels.elf under QEMU and return its results."""
    image = image or BUILD_DIR / "kernels.elf"
    if timeout_s is None:
        work = sum(SPECS[r.kind].cost * len(r.inputs) * (2 if r.measure else 1) for r in requests)
        timeout_s = 30.0 + work / 20e6  # QEMU runs ~100-300 M instructions/s here
    with tempfile.TemporaryDirectory(prefix="rc_kv_") as tmp:
        work_dir = Path(tmp)
        (work_dir / "in.bin").write_bytes(encode_records(robot, requests))
        res = run_qemu(
            image.resolve(),
            semihost_args=("kernels.elf", "in.bin", "out.bin"),
            icount=icount,
            cwd=work_dir,
            timeout_s=timeout_s,
        )
        out_path = work_dir / "out.bin"
        data = out_path.read_bytes() if out_path.exists() else b""
    if res.returncode != 0 or res.timed_out:
        raise TargetError(res.describe())
    responses, summary = decode_records(data, requests)
    if summary.status != 0:
        raise TargetError(f"target stopped with status {summary.status}")
    log.info(
        "target ran %d records in %.2f s (stack high-water %d of %d bytes)",
        summary.records, res.wall_s, summary.stack_used, summary.stack_size,
    )
    return KernelRun(responses, summary, res)


def profile_functions(
    request: Request, *, robot: I32 | None = None, image: Path | None = None
) -> dict[str, float]:
    """Instructions per item spent in each function (self, not including callees) for one
    record, from QEMU's execution trace with one instruction per translation block
    (``-singlestep -d exec,nochain``): the trace of the record minus the trace of an empty
    record, divided by the items.  Slow (a log line per instruction): use a few items."""
    image = (image or BUILD_DIR / "kernels.elf").resolve()
    tools = Tools.find().require()
    n = len(request.inputs)
    if n == 0:
        raise ValueError("profile needs at least one item")

    def trace(req: Request) -> dict[str, int]:
        with tempfile.TemporaryDirectory(prefix="rc_prof_") as tmp:
            work = Path(tmp)
            (work / "in.bin").write_bytes(encode_records(robot, [req]))
            cmd = qemu_command(image, ("kernels.elf", "in.bin", "out.bin"), False, tools.qemu)
            cmd += ["-singlestep", "-d", "exec,nochain", "-D", str(work / "trace.log")]
            proc = subprocess.run(cmd, cwd=work, env=clean_env(), capture_output=True,
                                  timeout=600, check=False)
            if proc.returncode != 0:
                raise TargetError(f"profile run failed: {proc.stderr[-2000:]!r}")
            counts: dict[str, int] = {}
            with (work / "trace.log").open() as f:
                for line in f:
                    if line.startswith("Trace"):
                        name = line.rsplit(" ", 1)[-1].strip()
                        counts[name] = counts.get(name, 0) + 1
            return counts

    full = trace(request)
    empty = trace(Request(request.kind, request.inputs[:0], request.measure))
    per_item = {k: (v - empty.get(k, 0)) / n for k, v in full.items()}
    return {k: v for k, v in sorted(per_item.items(), key=lambda kv: -kv[1]) if v > 0}


def run_console(text: bytes, image: Path | None = None, timeout_s: float = 60.0) -> QemuResult:
    """Feed console input to ringcore.elf; its replies are the result's stdout."""
    return run_qemu(image or BUILD_DIR / "ringcore.elf", stdin=text, timeout_s=timeout_s)


def console_stack_used(res: QemuResult) -> int | None:
    m = re.search(rb"ringcore: stack_used=(\d+)", res.stderr)
    return int(m.group(1)) if m else None


# ---------------------------------------------------------------------------------- host side


def _u64_words(x: NDArray[np.uint64]) -> I32:
    return np.ascontiguousarray(x, dtype="<u8").view("<i4").reshape(-1, 2).astype(np.int32)


def _i64_words(x: NDArray[np.int64], per_item: int) -> I32:
    a = np.ascontiguousarray(x, dtype="<i8").reshape(-1, per_item)
    return a.view("<i4").reshape(a.shape[0], 2 * per_item).astype(np.int32)


def _words_u64(w: I32) -> NDArray[np.uint64]:
    return np.ascontiguousarray(w, dtype="<i4").view("<u8").reshape(-1)


def _words_i64(w: I32, per_item: int) -> NDArray[np.int64]:
    return np.ascontiguousarray(w, dtype="<i4").view("<i8").reshape(-1, per_item)


def _fit_table(core: Core, d_um: I32) -> I32:
    out, code = core.fit_batch(d_um)
    return np.concatenate([out, code[:, None]], axis=1).astype(np.int32)


def _pose_step_table(core: Core, p: I32, r: I32, step: I32) -> I32:
    op, orr, code = core.pose_step_batch(p, r, step)
    return np.concatenate([op, orr.reshape(-1, 9), code[:, None]], axis=1).astype(np.int32)


def _ik_table(core: Core, p: I32, r: I32) -> I32:
    len_um, len_q8, code, leg = core.ik_batch(p, r)
    return np.concatenate([len_um, len_q8, code[:, None], leg[:, None]], axis=1).astype(np.int32)


def host_outputs(core: Core, kind: Kind, inputs: I32) -> I32:
    """What the host build computes for the same record (same layout as the target's results)."""
    w = np.asarray(inputs, dtype=np.int32)
    if kind == Kind.ISQRT:
        x = _words_u64(w)
        root = core.isqrt_batch(x)
        floor = np.array([core.isqrt_floor(int(v)) for v in x], dtype=np.uint32)
        return np.stack([root, floor], axis=1).view(np.int32)
    if kind == Kind.SINCOS:
        s, c = core.sincos_batch(w[:, 0].view(np.uint32))
        return np.stack([s, c], axis=1).astype(np.int32)
    if kind == Kind.EULER:
        return core.euler_batch(_words_i64(w, 3)).reshape(-1, 9).astype(np.int32)
    if kind == Kind.FIT:
        return _fit_table(core, w)
    if kind == Kind.POSE_STEP:
        return _pose_step_table(core, w[:, 0:3], w[:, 3:12], w[:, 12:15])
    if kind == Kind.IK:
        return _ik_table(core, w[:, 0:3], w[:, 3:12])
    if kind == Kind.INTERVAL:
        fit = _fit_table(core, w[:, 12:15])
        ok = fit[:, 6] == RC_OK
        step = np.stack(
            [np.where(ok, fit[:, 0], 0), np.where(ok, fit[:, 1], 0), w[:, 15]], axis=1
        ).astype(np.int32)
        pose = _pose_step_table(core, w[:, 0:3], w[:, 3:12], step)
        ik = _ik_table(core, pose[:, 0:3], pose[:, 3:12])
        return np.concatenate([fit, pose, ik], axis=1).astype(np.int32)
    if kind == Kind.GUARD:
        codes = [core.guard(core.pose(row[0:3], row[3:12])) for row in w]
        return np.array(codes, np.int32).reshape(-1, 1)
    if kind == Kind.SPIN:
        return np.zeros((len(w), 0), np.int32)
    raise ValueError(f"no host computation for {kind!r}")


@dataclass(frozen=True)
class Mismatch:
    kind: Kind
    count: int
    total: int
    examples: list[str] = field(default_factory=list)

    def __str__(self) -> str:
        head = f"{self.kind.name}: {self.count} of {self.total} items differ host vs target"
        return "\n  ".join([head, *self.examples])


def compare(kind: Kind, inputs: I32, host: I32, target: I32, limit: int = 5) -> Mismatch | None:
    """None when host and target agree bit for bit, else the first differing items."""
    if host.shape != target.shape:
        return Mismatch(kind, len(inputs), len(inputs), [f"shapes {host.shape} vs {target.shape}"])
    bad = np.flatnonzero(np.any(host != target, axis=1))
    if bad.size == 0:
        return None
    examples = [
        f"item {i}: in={inputs[i].tolist()} host={host[i].tolist()} target={target[i].tolist()}"
        for i in bad[:limit]
    ]
    return Mismatch(kind, int(bad.size), len(inputs), examples)


# ---------------------------------------------------------------------------------- vectors


def tube_readings_um(
    robot: Robot, centre_um: NDArray[np.floating], radius_um: NDArray[np.floating]
) -> NDArray[np.int64]:
    """Readings (µm, rounded) of the three beams hitting a circle of the given centre (n, 2) and
    radius (n,) in the ring plane, as tests/test_core_fit.py computes them (nearest root)."""
    e = sensor_directions(robot)  # (3, 2)
    s = robot.sensor_radius_um * UM
    c = np.asarray(centre_um, float) * UM
    r = np.asarray(radius_um, float) * UM
    ce = c @ e.T  # (n, 3)
    cc = np.sum(c**2, axis=1)[:, None]
    rho = ce + np.sqrt(np.maximum(ce**2 - cc + r[:, None] ** 2, 0.0))
    return np.rint((s - rho) / UM).astype(np.int64)


def isqrt_inputs(rng: np.random.Generator, n: int) -> I32:
    edges = [0, 1, 2, 3, 4, 5, 8, 9, 15, 16, 17, (1 << 32) - 1, 1 << 32, 1 << 62, (1 << 63) - 1,
             1 << 63, (1 << 64) - 1]
    for r in [1, 2, 1000, 65535, 65536, 1 << 31, (1 << 32) - 2, (1 << 32) - 1]:
        edges += [v for v in (r * r - 1, r * r, r * r + 1, r * r + r, r * r + r + 1) if v < 1 << 64]
    hi = rng.integers(0, 1 << 32, size=n, dtype=np.uint64)
    lo = rng.integers(0, 1 << 32, size=n, dtype=np.uint64)
    bits = rng.integers(1, 65, size=n).astype(np.uint64)
    x = ((hi << np.uint64(32)) | lo) >> (np.uint64(64) - bits)
    return _u64_words(np.concatenate([x, np.array(edges, dtype=np.uint64)]))


def sincos_inputs(rng: np.random.Generator, n: int) -> I32:
    random = rng.integers(0, 1 << 32, size=n, dtype=np.uint64)
    edges = [((k << 29) + d) % (1 << 32) for k in range(16) for d in (-2, -1, 0, 1, 2)]
    sweep = np.arange(0, 1 << 32, (1 << 32) // 4096, dtype=np.uint64)
    bam = np.concatenate([random, np.array(edges + [(1 << 32) - 1], np.uint64), sweep])
    return bam.astype(np.uint32).view(np.int32).reshape(-1, 1)


def euler_inputs(rng: np.random.Generator, n: int) -> I32:
    ang = rng.uniform(-720, 720, size=(n, 3))
    corners = [[a, b, c] for a in (-180, 0, 90) for b in (-90, 0, 90.0) for c in (0, 45, 180)]
    ang[: len(corners)] = np.array(corners)
    udeg = np.rint(ang * 1e6).astype(np.int64)
    big = rng.integers(-(10**15), 10**15, size=(max(1, n // 20), 3), dtype=np.int64)
    i64 = np.iinfo(np.int64)
    extremes = np.array(
        [[i64.min, i64.max, 0], [i64.max, i64.min, -1], [360_000_000, -360_000_000, 180_000_000],
         [-180_000_000, 359_999_999, 1], [720_000_001, -1, -720_000_001]],
        dtype=np.int64,
    )  # fmt: skip
    return _i64_words(np.concatenate([udeg, big, extremes]), 3)


def fit_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """3/4 readings of structures (radius 50–230 mm, centre up to 100 mm off), 1/4 arbitrary
    readings in range, then out-of-range, collinear and nearly collinear triples and a sweep
    across the degeneracy boundary (tests/test_core_fit.py)."""
    m = 2 * n
    radius = rng.uniform(50_000, 230_000, size=m)
    off = rng.uniform(0, 1, size=m) * np.minimum(100_000, 0.9 * radius)
    phi = rng.uniform(0, 2 * np.pi, size=m)
    centre = np.stack([off * np.cos(phi), off * np.sin(phi)], axis=1)
    d = tube_readings_um(robot, centre, radius)
    keep = np.all((d >= robot.sensor_min_um) & (d <= robot.sensor_max_um), axis=1)
    geo = d[keep][: 3 * n // 4]
    arb = rng.integers(robot.sensor_min_um, robot.sensor_max_um + 1, size=(n - len(geo), 3))
    lo, hi, s = robot.sensor_min_um, robot.sensor_max_um, robot.sensor_radius_um
    edges: list[list[int]] = [[140_000] * 3, [lo] * 3, [hi] * 3]
    for bad in (lo - 1, hi + 1, 0, -1, -(2**31), 2**31 - 1):
        for k in range(3):
            row = [150_000, 150_000, 150_000]
            row[k] = bad
            edges.append(row)
    for c in (10_000, 50_000, 80_000):
        col = [s - c, s + 2 * c, s + 2 * c]
        edges.append(col)
        edges += [[col[0] + eps, col[1], col[2]] for eps in (-3, -1, 1, 3)]
    steps = np.unique(np.round(np.geomspace(1, 200_000, 400)).astype(np.int64))
    c = 50_000
    sweep = np.stack(
        [np.full_like(steps, s - c), s + 2 * c - steps, np.full_like(steps, s + 2 * c)], 1
    )
    sweep = sweep[(sweep >= lo).all(1) & (sweep <= hi).all(1)]
    table = np.concatenate([geo, arb, np.array(edges, np.int64), sweep])
    return table.astype(np.int32)


def pose_step_inputs(rng: np.random.Generator, n: int) -> I32:
    """Random poses (±200 mm, tilt ≤ 30°, any yaw) and steps as tests/test_core_pose.py, then
    out-of-range and zero steps, overflowing positions and near-degenerate cross products."""
    p = rng.integers(-200_000, 200_000, size=(n, 3))
    r = to_q30(random_rotations(rng, n, 30.0, 180.0)).reshape(n, 9)
    steps = np.stack(
        [rng.integers(-80_000, 80_000, n), rng.integers(-80_000, 80_000, n),
         rng.choice([-1, 1], n) * rng.integers(5_000, 60_000, n)],
        axis=1,
    )  # fmt: skip
    eye = to_q30(np.eye(3)).reshape(9)
    edge_rows: list[list[int]] = []
    for step in ([2_000_000, 0, 30_000], [0, -2_000_000, 30_000], [0, 0, 1_000_001],
                 [0, 0, 0], [0, 0, 30_000], [3_000, 0, 30_000], [0, 1_000_000, 1],
                 [0, -1_000_000, 0], [1_000_000, 1_000_000, -1_000_000], [0, 0, -30_000]):
        edge_rows.append([0, 0, 450_000, *eye, *step])
    big = 2**31 - 10
    edge_rows.append([big, 0, 0, *eye, 1_000_000, 0, 30_000])  # p overflows int32
    edge_rows.append([-big, -big, -big, *eye, -1_000_000, -1_000_000, -1_000_000])
    table = np.concatenate([p, r, steps], axis=1)
    return np.concatenate([table, np.array(edge_rows, np.int64)]).astype(np.int32)


def _held(p_m: NDArray[np.floating], r: NDArray[np.floating]) -> NDArray[np.int64]:
    p_um = np.rint(np.asarray(p_m) / UM).astype(np.int64)
    r_q30 = np.clip(to_q30(r), -(1 << 30), 1 << 30).reshape(-1, 9)
    return np.concatenate([p_um, r_q30], axis=1)


def ik_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """Workspace poses (tests/test_core_ik.py's generator), any rotation at up to ±2 m, near-
    singular poses, sweeps across the stroke limits, the joint-angle limit and a yaw sweep into
    singularity, and poses outside the format (|p| > 2 m, R entries > 1)."""
    n_ws = n * 7 // 10
    n_ext = n // 10
    n_sing = n - n_ws - n_ext
    parts = [_held(*random_workspace_poses(robot, rng, n_ws))]
    parts.append(_held(rng.uniform(-2.0, 2.0, size=(n_ext, 3)),
                       random_rotations(rng, n_ext, 180.0, 180.0)))
    p_sing = np.concatenate(
        [rng.uniform(-0.1, 0.1, (n_sing, 2)), rng.uniform(0.25, 0.6, (n_sing, 1))], axis=1
    )
    parts.append(_held(p_sing, random_rotations(rng, n_sing, 40.0, 180.0)))
    eye = to_q30(np.eye(3)).reshape(1, 9)
    horiz = float(np.linalg.norm((robot.b_m - robot.a_m)[:, :2], axis=1).max())
    for limit in (robot.leg_min_um, robot.leg_max_um):
        z0 = int(np.sqrt((limit * UM) ** 2 - horiz**2) / UM)
        z = np.arange(z0 - 5, z0 + 6)
        parts.append(np.concatenate(
            [np.zeros((len(z), 2), np.int64), z[:, None], np.repeat(eye, len(z), 0)], axis=1))
    x = np.arange(0, 250_001, 500)
    parts.append(np.concatenate(
        [x[:, None], np.zeros((len(x), 1), np.int64), np.full((len(x), 1), 360_000),
         np.repeat(eye, len(x), 0)], axis=1))  # fmt: skip
    yaw = np.linspace(-120.0, 120.0, 481)
    parts.append(_held(np.broadcast_to([0.0, 0.0, 0.45], (len(yaw), 3)),
                       euler_zyx_deg(0.0, 0.0, yaw)))
    bad_r = eye.copy()
    bad_r[0, 0] = (1 << 30) + 1
    outside = [[2_000_001, 0, 0, *eye[0]], [0, -2_000_001, 0, *eye[0]],
               [0, 0, 2**31 - 1, *eye[0]], [0, 0, 450_000, *bad_r[0]]]
    parts.append(np.array(outside, np.int64))
    return np.concatenate(parts).astype(np.int32)


def guard_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """The singularity guard alone (rc_ik_guard), as tests/test_core_ik.py drives it: a yaw sweep
    through singularity and random poses near and far from it, plus out-of-format poses."""
    n_far = n // 2
    p_near = np.concatenate(
        [rng.uniform(-0.1, 0.1, (n - n_far, 2)), rng.uniform(0.25, 0.6, (n - n_far, 1))], axis=1
    )
    parts = [_held(p_near, random_rotations(rng, n - n_far, 40.0, 180.0))]
    parts.append(_held(*random_workspace_poses(robot, rng, n_far)))
    yaw = np.linspace(-120.0, 120.0, 961)
    parts.append(_held(np.broadcast_to([0.0, 0.0, 0.45], (len(yaw), 3)),
                       euler_zyx_deg(0.0, 0.0, yaw)))
    eye = to_q30(np.eye(3)).reshape(9)
    parts.append(np.array([[2_000_001, 0, 0, *eye], [0, 0, 0, *eye], [0, 0, 1_000, *eye]],
                          np.int64))
    return np.concatenate(parts).astype(np.int32)


def interval_inputs(robot: Robot, rng: np.random.Generator, n: int) -> I32:
    """Random control intervals: a workspace pose, readings of a structure off-centre by up to
    20 mm (1 in 20 with a reading out of range, so the fit fails), a step of 5–60 mm up or down."""
    pose = _held(*random_workspace_poses(robot, rng, n))
    radius = rng.uniform(50_000, 200_000, size=n)
    off = rng.uniform(0, 20_000, size=n)
    phi = rng.uniform(0, 2 * np.pi, size=n)
    d = tube_readings_um(robot, np.stack([off * np.cos(phi), off * np.sin(phi)], 1), radius)
    d[rng.uniform(size=n) < 0.05, 0] = robot.sensor_max_um + 1
    delta = rng.choice([-1, 1], n) * rng.integers(5_000, 60_001, n)
    return np.concatenate([pose, d, delta[:, None]], axis=1).astype(np.int32)


def kernel_vectors(robot: Robot, n: int = 10_000, seed: int = 50) -> dict[Kind, I32]:
    """At least n input vectors for each kernel (random ones plus the edge cases)."""
    rng = np.random.default_rng(seed)
    return {
        Kind.ISQRT: isqrt_inputs(rng, n),
        Kind.SINCOS: sincos_inputs(rng, n),
        Kind.EULER: euler_inputs(rng, n),
        Kind.FIT: fit_inputs(robot, rng, n),
        Kind.POSE_STEP: pose_step_inputs(rng, n),
        Kind.IK: ik_inputs(robot, rng, n),
        Kind.GUARD: guard_inputs(robot, rng, n),
        Kind.INTERVAL: interval_inputs(robot, rng, n),
    }


def spin_inputs(loops: Sequence[int] = (1, 2, 3, 10, 100, 1_000, 12_345, 100_000)) -> I32:
    return np.array(loops, np.int32).reshape(-1, 1)


def check_spin_counts(loops: I32, counts: NDArray[np.int64]) -> int:
    """The counts of rc_cm4_spin(n) (exactly 2 n + 1 instructions plus a constant call overhead)
    must step by exactly 2 per loop; returns the overhead, raises TargetError otherwise."""
    n = loops[:, 0].astype(np.int64)
    c = counts[:, 0]
    overhead = c - 2 * n
    if np.any(overhead != overhead[0]) or np.any(c == 0):
        raise TargetError(
            "instruction counts are not exact (is QEMU running with -icount shift=0?): "
            f"loops={n.tolist()} counts={c.tolist()}"
        )
    return int(overhead[0])


# ---------------------------------------------------------------------------------- synthetic climb


@dataclass(frozen=True)
class ClimbSequence:
    """Consecutive control intervals of a synthetic climb (no plant, no gait)."""

    inputs: I32  # (n, 16) interval records
    outputs: I32  # (n, 34) host results
    reset_after: NDArray[np.bool_]  # contour failed: the next interval starts from the start pose


def synthetic_climb(
    core: Core,
    robot: Robot,
    n: int = 240,
    seed: int = 7,
    start_height_um: int = 340_000,
    step_um: int = 30_000,
    tube_radius_um: int = 100_000,
    offset_sigma_um: float = 2_000.0,
) -> ClimbSequence:
    """Ring B steps `step_um` at a time up a straight vertical tube (ring A fixed, tube axis =
    A's z axis).  Each interval: the readings of the tube's cross-section as ring B sees it (its
    centre where the axis crosses B's plane, plus a random centring offset), the circle fit, the
    pose update by the fitted offset, the IK; when the contour condition fails (or the step
    does), the next interval starts again from the start pose (where a real gait would clamp and
    swap rings).  Computed with the host core; the target recomputes every interval."""
    rng = np.random.default_rng(seed)
    eye = to_q30(np.eye(3)).reshape(9)
    start = np.array([0, 0, start_height_um, *eye], np.int64)
    pose = start.copy()
    rows: list[I32] = []
    outs: list[I32] = []
    resets: list[bool] = []
    for _ in range(n):
        p_m = pose[:3] * UM
        R = pose[3:].reshape(3, 3) / float(1 << 30)
        # the axis (0, 0, t) in B's frame: q(t) = R^T ((0,0,t) - p); choose t with q_z = 0
        rt = R.T
        t = (rt[2] @ p_m) / rt[2, 2]
        q = rt @ (np.array([0.0, 0.0, t]) - p_m)
        centre_um = q[:2] / UM + rng.normal(0.0, offset_sigma_um, size=2)
        d = tube_readings_um(robot, centre_um[None, :], np.array([float(tube_radius_um)]))[0]
        row = np.concatenate([pose, d, [step_um]]).astype(np.int32)
        out = host_outputs(core, Kind.INTERVAL, row[None, :])[0]
        rows.append(row)
        outs.append(out)
        failed = out[19] != RC_OK or out[32] != RC_OK
        resets.append(bool(failed))
        pose = start.copy() if failed else out[7:19].astype(np.int64)
    return ClimbSequence(np.array(rows, np.int32), np.array(outs, np.int32), np.array(resets))


# ---------------------------------------------------------------------------------- static figures


@dataclass(frozen=True)
class ImageSize:
    """Sizes from the ELF's section headers (bytes)."""

    flash: int  # vectors + code + rodata + the .data image
    data: int
    bss: int
    stack_reserved: int

    @property
    def ram(self) -> int:
        """Static RAM: .data + .bss (the stack reserve not included)."""
        return self.data + self.bss


def image_size(elf: Path) -> ImageSize:
    tools = Tools.find().require()
    out = subprocess.run(
        [str(tools.size), "-A", str(elf)], capture_output=True, text=True, env=clean_env(),
        check=True,
    ).stdout
    sec: dict[str, int] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1].isdigit():
            sec[parts[0]] = int(parts[1])
    flash = sec.get(".vectors", 0) + sec.get(".text", 0) + sec.get(".data", 0)
    return ImageSize(flash, sec.get(".data", 0), sec.get(".bss", 0), sec.get(".stack", 0))


@dataclass(frozen=True)
class StackFrame:
    function: str
    bytes: int
    qualifier: str  # static, dynamic, bounded
    location: str


def stack_frames(obj_dir: Path) -> list[StackFrame]:
    """Every function's frame from the -fstack-usage files under obj_dir, largest first."""
    frames: list[StackFrame] = []
    for su in sorted(obj_dir.rglob("*.su")):
        for line in su.read_text().splitlines():
            parts = line.split("\t")
            if len(parts) != 3:
                continue
            loc, size, qual = parts
            frames.append(StackFrame(loc.rsplit(":", 1)[-1], int(size), qual, loc))
    return sorted(frames, key=lambda f: -f.bytes)


_CI_NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
_CI_SIZE = re.compile(r"\\n(\d+) bytes \((\w+)")
_CI_EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def callgraph_stack_bound(
    obj_dir: Path,
    entry: str,
    extra_frames: dict[str, int] | None = None,
    indirect: Sequence[str] | Mapping[str, Sequence[str]] = (),
) -> tuple[int, list[str]]:
    """Worst-case stack of `entry` and its callees from the -fcallgraph-info=su files: the
    largest sum of frames along any call chain (as a list of functions).  extra_frames supplies
    functions compiled elsewhere (libgcc helpers, assembly); `indirect` names every function an
    indirect call may reach (an image's HAL callbacks: the bound is the worst of them), or maps
    the calling function's name to them ("*": any other caller).  Raises TargetError on an
    indirect call without targets, a recursion or a function without a figure below
    `entry`."""
    frames: dict[str, int] = {}  # "file:function" -> bytes
    calls: dict[str, set[str]] = {}
    for ci in sorted(obj_dir.rglob("*.ci")):
        text = ci.read_text()
        for m in _CI_NODE.finditer(text):
            size = _CI_SIZE.search(m.group(2))
            if size:
                frames[m.group(1)] = int(size.group(1))
        for m in _CI_EDGE.finditer(text):
            calls.setdefault(m.group(1), set()).add(m.group(2))
    by_name: dict[str, list[str]] = {}
    for title in frames:
        by_name.setdefault(title.rsplit(":", 1)[-1], []).append(title)
    extra = dict(extra_frames or {})
    memo: dict[str, tuple[int, list[str]]] = {}

    def short(title: str) -> str:
        return title.rsplit(":", 1)[-1]

    def caller(path: tuple[str, ...]) -> str:
        return short(path[-1]) if path else "the entry"

    def worst(node: str, path: tuple[str, ...]) -> tuple[int, list[str]]:
        if node == "__indirect_call":
            targets = (indirect.get(caller(path), indirect.get("*", ()))
                       if isinstance(indirect, Mapping) else indirect)
            if not targets:
                raise TargetError(f"indirect call below {caller(path)}: no static bound")
            return max((worst(t, (*path, node)) for t in targets), key=lambda r: r[0])
        if node in path:
            raise TargetError(f"recursion through {short(node)}")
        if node in memo:
            return memo[node]
        if node not in frames:
            # an external reference: every definition of that name (static twins: the largest)
            defs = by_name.get(node, [])
            if defs:
                result = max((worst(d, path) for d in defs), key=lambda r: r[0])
            elif node in extra:
                result = (extra[node], [node])
            else:
                raise TargetError(f"no stack figure for {node} (called from {caller(path)})")
            memo[node] = result
            return result
        best: tuple[int, list[str]] = (0, [])
        for callee in sorted(calls.get(node, ())):
            cand = worst(callee, (*path, node))
            if cand[0] > best[0]:
                best = cand
        memo[node] = (frames[node] + best[0], [short(node), *best[1]])
        return memo[node]

    return worst(entry, ())


_FN_HEAD = re.compile(r"^[0-9a-f]+ <([^>]+)>:$")
_PUSH = re.compile(r"\t(?:push|stmdb)(?:\.w)?\t(?:sp!, )?\{([^}]*)\}")
_SUB_SP = re.compile(r"\tsub(?:\.w)?\tsp, (?:sp, )?#(\d+)")
_PRE_DEC = re.compile(r"\tstr[a-z]*(?:\.w)?\t[^\[]*\[sp, #-(\d+)\]!")
_BL = re.compile(r"\tbl(?:x)?\t[0-9a-f]+ <([^>+]+)>")


def asm_frames(lst: Path, names: Iterable[str]) -> dict[str, int]:
    """Worst-case stack of library or assembly functions read off a disassembly: registers
    pushed, `sub sp`, pre-decrementing stores, plus the worst of the listed functions they call
    (straight-line prologues only; enough for libgcc's division helpers)."""
    want = set(names)
    own: dict[str, int] = {}
    callees: dict[str, set[str]] = {}
    current: str | None = None
    for line in lst.read_text().splitlines():
        m = _FN_HEAD.match(line)
        if m:
            current = m.group(1) if m.group(1) in want else None
            if current:
                own[current] = 0
                callees[current] = set()
            continue
        if current is None:
            continue
        if p := _PUSH.search(line):
            regs = 0
            for part in p.group(1).split(","):
                part = part.strip()
                if "-" in part:
                    a, b = (int(x.strip().lstrip("r")) for x in part.split("-"))
                    regs += b - a + 1
                elif part:
                    regs += 1
            own[current] += 4 * regs
        if sub := _SUB_SP.search(line):
            own[current] += int(sub.group(1))
        if dec := _PRE_DEC.search(line):
            own[current] += int(dec.group(1))
        if bl := _BL.search(line):
            callees[current].add(bl.group(1))

    def inclusive(fn: str, depth: int = 0) -> int:
        if depth > len(want):
            raise TargetError(f"recursion through {fn}")
        below = [inclusive(c, depth + 1) for c in callees.get(fn, ()) if c in own]
        return own[fn] + max(below, default=0)

    return {fn: inclusive(fn) for fn in own}


# ---------------------------------------------------------------------------------- symbols

FLOAT_RE = re.compile(
    r"^__aeabi_([fd][a-z0-9]*|[iu]l?2[fd]|ul2[fd]|l2[fd])$|^__[a-z]+[sdtxh]f[0-9]$"
    r"|^__(float|fix)[a-z]*$|^(sqrt|sin|cos|tan|atan2|atan|acos|asin|exp|log|pow|fabs|floor|ceil"
    r"|round|fmod|hypot)f?$"
)
HEAP_RE = re.compile(
    r"^_?(malloc|free|calloc|realloc|reallocf|memalign|aligned_alloc|posix_memalign|valloc|pvalloc"
    r"|sbrk|_sbrk|_sbrk_r|_malloc_r|_free_r|_calloc_r|_realloc_r|__malloc_lock|__malloc_unlock)$"
)
INT_HELPERS = (
    r"__aeabi_(ldivmod|uldivmod|lmul|llsl|llsr|lasr|lcmp|ulcmp|idiv|uidiv|idivmod|uidivmod)"
)
CORE_EXTERNAL_RE = re.compile(rf"^({INT_HELPERS}|memcpy|memset|memmove|memcmp)$")
LIBGCC_ALLOWED_RE = re.compile(
    rf"^({INT_HELPERS}|__aeabi_(ldiv0|idiv0)|__(u?divmoddi4|u?divdi3|u?moddi3|u?divsi3|u?modsi3"
    r"|clz[sd]i2|ctz[sd]i2|muldi3|ashldi3|ashrdi3|lshrdi3|cmpdi2|ucmpdi2|negdi2)"
    r"|__gnu_u?ldivmod_helper)$"
)
LINKER_SYMBOLS = {
    "__stack_size", "__stack_bottom", "__stack_top", "__flash_budget", "__ram_budget",
    "__flash_used", "__ram_used", "__data_start", "__data_end", "__data_load", "__bss_start",
    "__bss_end",
}  # fmt: skip


@dataclass(frozen=True)
class SymbolReport:
    errors: list[str]
    core_external: set[str]
    libgcc_linked: set[str]


def _nm(args: Sequence[str]) -> list[list[str]]:
    tools = Tools.find().require()
    out = subprocess.run(
        [str(tools.nm), *args], capture_output=True, text=True, env=clean_env(), check=True
    ).stdout
    return [line.split() for line in out.splitlines() if line.strip() and not line.endswith(":")]


def symbol_report(
    core_objs: Sequence[Path], other_objs: Sequence[Path], images: Sequence[Path]
) -> SymbolReport:
    """The rules of check_symbols.sh, independently in Python."""
    errors: list[str] = []
    files = [str(p) for p in (*core_objs, *other_objs, *images)]
    names = {parts[-1] for parts in _nm(["-A", *files])}
    if bad := sorted(n for n in names if FLOAT_RE.match(n)):
        errors.append(f"floating point symbols: {bad}")
    if bad := sorted(n for n in names if HEAP_RE.match(n)):
        errors.append(f"heap symbols: {bad}")
    core = [str(p) for p in core_objs]
    undef = {parts[-1] for parts in _nm(["-u", *core]) if len(parts) >= 2}
    defined = {parts[2] for parts in _nm(["--defined-only", "-g", *core]) if len(parts) >= 3}
    core_ext = undef - defined
    if bad := sorted(n for n in core_ext if not CORE_EXTERNAL_RE.match(n)):
        errors.append(f"core objects need {bad}")
    ours = {
        parts[2]
        for parts in _nm(["--defined-only", "-g", *core, *map(str, other_objs)])
        if len(parts) >= 3
    }
    linked: set[str] = set()
    for img in images:
        if _nm(["-u", str(img)]):
            errors.append(f"{img.name} has undefined symbols")
        img_syms = {
            parts[2] for parts in _nm(["--defined-only", "-g", str(img)]) if len(parts) >= 3
        }
        foreign = img_syms - ours - LINKER_SYMBOLS
        if bad := sorted(n for n in foreign if not LIBGCC_ALLOWED_RE.match(n)):
            errors.append(f"{img.name} links foreign symbols {bad}")
        linked |= foreign
    return SymbolReport(errors, core_ext, linked)


_VFP_MNEMONIC = re.compile(r"v[a-z0-9]+(\.[a-z0-9]+)* *")


def vfp_instructions(image: Path) -> list[str]:
    """Floating-point instructions in an image's disassembly (Thumb mnemonics starting with v).

    An instruction line is ``addr:<TAB>mnemonic<TAB>operands``; a table in flash prints as
    ``addr:<TAB>ascii-dump`` with no operand field and is not an instruction, whatever it spells
    (the same rule as check_symbols.sh)."""
    tools = Tools.find().require()
    out = subprocess.run(
        [str(tools.objdump), "-d", "--no-show-raw-insn", str(image)], capture_output=True,
        text=True, env=clean_env(), check=True,
    ).stdout
    return [ln for ln in out.splitlines()
            if len(f := ln.split("\t")) >= 3 and _VFP_MNEMONIC.fullmatch(f[1])]
