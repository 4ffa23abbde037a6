"""Kernel records on the Cortex-M4: the core's kernels run under QEMU and on the host build, and
compared bit for bit.

``kernels.elf`` reads a file of *records* (one kernel and a batch of input vectors each), runs
the core's kernels and writes a file of result records (:func:`run_kernels`).  The same vectors
go through the host build (:func:`host_outputs`, via :class:`hil.bindings.core.Core`), and the
two must agree bit for bit (:func:`compare`).  A record may ask for instruction counts
(``measure``): the image then times each call with SysTick, which under ``-icount shift=0``
counts exactly one instruction per ns (see ``firmware/port/cortex-m4/rc_cm4_clock.S``;
:func:`check_spin_counts` proves it); :func:`profile_functions` splits a record's instructions
by function.  The input vectors come from :mod:`hil.target.vectors`.
"""

from __future__ import annotations

import enum
import logging
import subprocess
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.bindings.core import RC_OK, Core
from ringclimb.hil.target.qemu import (
    BUILD_DIR,
    QemuResult,
    TargetError,
    Tools,
    clean_env,
    qemu_command,
    run_qemu,
)

log = logging.getLogger(__name__)

I32 = NDArray[np.int32]

MAGIC_IN = 0x31564B52  # "RKV1"
MAGIC_OUT = 0x314F4B52  # "RKO1"
FORMAT_VERSION = 1
FLAG_MEASURE = 0x1
ROBOT_WORDS = 46

# the node's budget of instructions for one control interval
INTERVAL_BUDGET_INSTRUCTIONS = 5000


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


# ---------------------------------------------------------------------------------- host side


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
