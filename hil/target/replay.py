"""Replay a recorded HIL run through the node core on the emulated Cortex-M4.

``python -m ringclimb.hil.target.replay DIR`` (DIR holds the ``trace.log`` of
``ringclimb sim ... --out DIR``) derives each node's received frames from the trace, runs them
through ``replay.elf`` (``firmware/port/cortex-m4/replay_main.c``) under QEMU and compares every
frame the node sends with the frames that node sent in the recorded host run: they must be
identical, frame for frame and in order.  With ``--icount`` the image also counts the
instructions of every tick.

The trace (``hil/sim/runner.py``) is a candump log in simulated time; the frames of tick k share
its time stamp and come in a canonical order: the host and plant inputs ending with SimTick(k)
(id 0x7E0), then node 1's frames, then node 2's, each in the order sent.  A frame's sender is
its DBC transmitter.  The hub relays every frame to every other participant in order and never
echoes a node's own frames, and a node answers SimTick(k) only after its control step, so what
node n received before and with SimTick(k) is, in order:

  1. the other node's frames of tick k-1 (sent after SimTick(k-1), before tick k's inputs);
  2. the inputs of tick k, ending with SimTick(k).

A node in a lock-step run (``ringfw --clock sim``) has no other input: time comes from SimTick
(``rc_node_step`` is never called), no parameter file is given (a simulation sets its parameters
with ParamRequest frames, which are in the trace), and its console receives nothing unless a
scenario sends commands through it (``via = "console"``), which the trace does not record: such
a run cannot be replayed and :func:`check_replayable` says so.
"""

from __future__ import annotations

import argparse
import json
import logging
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ringclimb.hil.target import qemu
from ringclimb.protocol.db import NODES, database

log = logging.getLogger(__name__)

SIM_TICK = 0x7E0
STEP_DONE = {1: 0x7E1, 2: 0x7E2}

MAGIC_IN = 0x31505252  # "RRP1"
MAGIC_OUT = 0x314F5252  # "RRO1"
VERSION = 1
FLAG_MEASURE = 0x1
REC_END, REC_FRAME, REC_TICK, REC_SUMMARY = 0, 1, 2, 15
TICK_WORDS = 8
SUMMARY_WORDS = 10

# tick flags of replay_main.c
TF_INTERVAL = 0x1  # the gait started a control interval (fit, pose update, IK)
TF_FIT = 0x2  # a centring fit ran (an ultrasonic frame arrived)
TF_CLOCK_ERROR = 0x4
TF_TX_OVERFLOW = 0x8

EXIT_CODES = {2: "cannot open the input or output file", 3: "malformed input stream",
              4: "semihosting I/O failed"}


class ReplayError(RuntimeError):
    """The trace cannot be replayed, or the replay image failed."""


@dataclass(frozen=True)
class Frame:
    id: int
    data: bytes

    def __str__(self) -> str:
        return f"{self.id:03X}#{self.data.hex().upper()}"


@dataclass
class TraceTick:
    """One tick of the trace: its inputs (ending with SimTick) and each node's frames."""

    tick: int
    t_us: int
    line: int  # line of the tick's first frame in trace.log
    inputs: list[Frame] = field(default_factory=list)
    sent: dict[int, list[Frame]] = field(default_factory=lambda: {1: [], 2: []})


# ---------------------------------------------------------------------------------- the trace


def senders() -> dict[int, int]:
    """Frame id -> sending node from the DBC's transmitters (host and plant frames absent)."""
    out: dict[int, int] = {}
    for m in database().messages:
        for s in m.senders:
            if s in ("Node1", "Node2"):
                out[m.frame_id] = int(s[-1])
    return out


def _parse_line(line: str, lineno: int) -> tuple[int, Frame]:
    try:
        stamp, _iface, frame = line.split()
        secs, usecs = stamp.strip("()").split(".")
        fid, data = frame.split("#")
        t_us = int(secs) * 1_000_000 + int(usecs)
        f = Frame(int(fid, 16), bytes.fromhex(data))
    except ValueError as exc:
        raise ReplayError(f"trace line {lineno}: not a candump frame: {line!r}") from exc
    if len(f.data) > 8 or f.id > 0x7FF:
        raise ReplayError(f"trace line {lineno}: not a classic CAN frame: {line!r}")
    return t_us, f


def read_trace(path: Path) -> list[TraceTick]:
    """The trace's ticks, each split into inputs and per-node frames by the documented order;
    raises ReplayError where the trace does not follow it."""
    by_id = senders()
    ticks: list[TraceTick] = []
    cur: TraceTick | None = None
    seen_tick = False
    last_node = 0
    with path.open() as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.strip()
            if not line:
                continue
            t_us, fr = _parse_line(line, lineno)
            if cur is None or t_us != cur.t_us:
                if cur is not None and not seen_tick:
                    raise ReplayError(f"trace line {cur.line}: the tick at {cur.t_us} us has no "
                                      "SimTick")
                if cur is not None and t_us < cur.t_us:
                    raise ReplayError(f"trace line {lineno}: time goes backwards")
                cur = TraceTick(-1, t_us, lineno)
                ticks.append(cur)
                seen_tick = False
                last_node = 0
            if not seen_tick:
                if fr.id in by_id:
                    raise ReplayError(f"trace line {lineno}: node {by_id[fr.id]} frame {fr} "
                                      "before the tick's SimTick")
                cur.inputs.append(fr)
                if fr.id == SIM_TICK:
                    if len(fr.data) != 8:
                        raise ReplayError(f"trace line {lineno}: SimTick of {len(fr.data)} bytes")
                    cur.tick = int.from_bytes(fr.data[:4], "little")
                    seen_tick = True
                continue
            node = by_id.get(fr.id)
            if node is None:
                raise ReplayError(f"trace line {lineno}: {fr} after SimTick is not a node's "
                                  "frame (DBC transmitter)")
            if node < last_node:
                raise ReplayError(f"trace line {lineno}: node {node} frame {fr} after node "
                                  f"{last_node}'s (the order is node 1, then node 2)")
            last_node = node
            cur.sent[node].append(fr)
    if cur is not None and not seen_tick:
        raise ReplayError(f"trace line {cur.line}: the last tick has no SimTick")
    if not ticks:
        raise ReplayError(f"{path}: empty trace")
    for t in ticks:
        for n in NODES:
            s = t.sent[n]
            if not s or s[-1].id != STEP_DONE[n]:
                raise ReplayError(f"trace line {t.line}: tick {t.tick}: node {n}'s frames do "
                                  "not end with its SimStepDone")
    return ticks


def node_inputs(ticks: Sequence[TraceTick], node: int) -> list[list[Frame]]:
    """Per tick, the frames `node` received, in order (see the module documentation)."""
    other = 2 if node == 1 else 1
    out: list[list[Frame]] = []
    prev: list[Frame] = []
    for t in ticks:
        out.append(prev + t.inputs)
        prev = t.sent[other]
    return out


def check_replayable(run_dir: Path) -> None:
    """Refuse a run whose scenario sent console commands: the trace does not hold them."""
    report = run_dir / "report.json"
    if not report.exists():
        return
    from ringclimb.hil.sim.scenario import ScenarioError, load_scenario

    name = json.loads(report.read_text()).get("scenario")
    try:
        sc = load_scenario(name)
    except (ScenarioError, OSError, TypeError) as exc:
        log.warning("scenario %r of %s not loadable (%s): console commands not checked",
                    name, report, exc)
        return
    via_console = [c.command for c in sc.commands if c.via == "console"]
    if via_console:
        raise ReplayError(f"scenario {name} sends {', '.join(via_console)} through a node's "
                          "console, which trace.log does not record: not replayable")


# ---------------------------------------------------------------------------------- the stream


def encode_stream(node: int, ticks: Sequence[TraceTick], inputs: Sequence[Sequence[Frame]],
                  measure: bool) -> bytes:
    words: list[int] = [MAGIC_IN, VERSION, node, FLAG_MEASURE if measure else 0]
    for t, frames in zip(ticks, inputs, strict=True):
        for fr in frames:
            d = fr.data.ljust(8, b"\0")
            words += [REC_FRAME | len(fr.data) << 8, fr.id, int.from_bytes(d[:4], "little"),
                      int.from_bytes(d[4:8], "little")]
        words += [REC_TICK, t.tick & 0xFFFFFFFF, 0, 0]
    words += [REC_END, 0, 0, 0]
    return np.array(words, dtype="<u4").tobytes()


@dataclass(frozen=True)
class ReplayTick:
    tick: int
    frames: list[Frame]
    instr: int  # every rc_node_rx call of the tick
    instr_control: int  # of those, the SimTick frame's (the control step)
    flags: int
    interval: int  # the node's interval counter after the tick
    state: int

    @property
    def interval_ran(self) -> bool:
        return bool(self.flags & TF_INTERVAL)


@dataclass(frozen=True)
class ReplaySummary:
    status: int
    ticks: int
    frames_in: int
    frames_out: int
    stack_size: int
    stack_used: int  # painted high-water mark (bytes)
    clock_offset: int
    clock_errors: int
    tx_errors: int
    rx_rejected: int


@dataclass(frozen=True)
class ReplayRun:
    node: int
    ticks: list[ReplayTick]
    summary: ReplaySummary
    qemu: qemu.QemuResult
    measured: bool


def decode_output(data: bytes, node: int) -> tuple[list[ReplayTick], ReplaySummary]:
    w = np.frombuffer(data[: len(data) // 4 * 4], dtype="<u4").astype(np.int64)
    if w.size < 4 or w[0] != MAGIC_OUT or w[1] != VERSION:
        raise ReplayError("replay output has no valid header")
    if w[2] != node:
        raise ReplayError(f"replay output is for node {w[2]}, expected {node}")
    pos = 4
    ticks: list[ReplayTick] = []
    while pos < w.size:
        kind = int(w[pos])
        if kind == REC_SUMMARY:
            n = int(w[pos + 2]) if pos + 2 < w.size else 0
            s = w[pos + 3: pos + 3 + n]
            if n != SUMMARY_WORDS or s.size != n:
                raise ReplayError("replay output: truncated summary")
            return ticks, ReplaySummary(int(w[pos + 1]), *(int(v) for v in s[:9]))
        if kind != REC_TICK or pos + TICK_WORDS > w.size:
            raise ReplayError(f"replay output: bad record {kind} at word {pos}")
        _, tick, n_out, instr, ctrl, flags, interval, state = (int(v) for v in
                                                               w[pos: pos + TICK_WORDS])
        pos += TICK_WORDS
        body = w[pos: pos + 4 * n_out].reshape(-1, 4) if n_out else np.zeros((0, 4), np.int64)
        if body.shape[0] != n_out:
            raise ReplayError("replay output truncated in a tick record")
        pos += 4 * n_out
        frames = []
        for fid, ln, lo, hi in body:
            raw = int(lo).to_bytes(4, "little") + int(hi).to_bytes(4, "little")
            frames.append(Frame(int(fid), raw[: int(ln)]))
        ticks.append(ReplayTick(tick, frames, instr, ctrl, flags, interval, state))
    raise ReplayError("replay output has no summary (the run stopped early)")


def run_replay(node: int, ticks: Sequence[TraceTick], *, icount: bool = False,
               inputs: Sequence[Sequence[Frame]] | None = None, image: Path | None = None,
               timeout_s: float | None = None) -> ReplayRun:
    """Run node `node`'s received frames (from the trace, or `inputs` per tick) through
    replay.elf under QEMU."""
    if node not in NODES:
        raise ValueError("node must be 1 or 2")
    image = (image or qemu.BUILD_DIR / "replay.elf").resolve()
    inputs = node_inputs(ticks, node) if inputs is None else inputs
    stream = encode_stream(node, ticks, inputs, icount)
    if timeout_s is None:
        timeout_s = 60.0 + 0.01 * len(ticks)
    with tempfile.TemporaryDirectory(prefix="rc_replay_") as tmp:
        work = Path(tmp)
        (work / "in.bin").write_bytes(stream)
        res = qemu.run_qemu(image, semihost_args=("replay.elf", "in.bin", "out.bin"),
                           icount=icount, cwd=work, timeout_s=timeout_s)
        out = (work / "out.bin").read_bytes() if (work / "out.bin").exists() else b""
    if res.timed_out or res.returncode not in (0, *EXIT_CODES):
        raise ReplayError(f"node {node}: {res.describe()}")
    if res.returncode != 0 and len(out) <= 16:
        raise ReplayError(f"node {node}: replay image: {EXIT_CODES[res.returncode]} (exit "
                          f"{res.returncode})")
    got, summary = decode_output(out, node)
    if res.returncode != 0 or summary.status != 0:
        why = EXIT_CODES.get(summary.status or res.returncode, "failed")
        raise ReplayError(f"node {node}: replay image: {why} (status {summary.status}, exit "
                          f"{res.returncode})")
    if len(got) != len(ticks):
        raise ReplayError(f"node {node}: {len(got)} ticks replayed of {len(ticks)}")
    if icount and summary.clock_errors:
        raise ReplayError(f"node {node}: {summary.clock_errors} inconsistent instruction counts")
    for t in got:
        if t.flags & TF_TX_OVERFLOW:
            raise ReplayError(f"node {node}: tick {t.tick}: the image dropped a frame sent")
    log.info("node %d: %d ticks, %d frames in, %d out, stack high-water %d of %d B, %.1f s",
             node, summary.ticks, summary.frames_in, summary.frames_out, summary.stack_used,
             summary.stack_size, res.wall_s)
    return ReplayRun(node, got, summary, res, icount)


# ---------------------------------------------------------------------------------- comparison


@dataclass(frozen=True)
class Mismatch:
    node: int
    tick: int
    line: int  # trace line of the tick
    index: int  # position among the node's frames of the tick
    expected: Frame | None
    got: Frame | None

    def __str__(self) -> str:
        def name(f: Frame | None) -> str:
            if f is None:
                return "(no frame)"
            try:
                return f"{f} ({database().get_message_by_frame_id(f.id).name})"
            except KeyError:
                return str(f)

        return (f"node {self.node}, tick {self.tick} (trace line {self.line}), frame "
                f"{self.index}: expected {name(self.expected)}, got {name(self.got)}")


def compare(ticks: Sequence[TraceTick], run: ReplayRun) -> Mismatch | None:
    """The first frame where the replay differs from the node's frames in the trace."""
    for t, r in zip(ticks, run.ticks, strict=True):
        if r.tick != t.tick & 0xFFFFFFFF:
            raise ReplayError(f"replay tick {r.tick} where the trace has {t.tick}")
        exp = t.sent[run.node]
        for i in range(max(len(exp), len(r.frames))):
            e = exp[i] if i < len(exp) else None
            g = r.frames[i] if i < len(r.frames) else None
            if e != g:
                return Mismatch(run.node, t.tick, t.line, i, e, g)
    return None


@dataclass(frozen=True)
class NodeReplay:
    run: ReplayRun
    mismatch: Mismatch | None
    frames_compared: int


def replay_trace(trace: Path, nodes: Iterable[int] = NODES, *, icount: bool = False,
                 image: Path | None = None) -> dict[int, NodeReplay]:
    """Replay each node of a recorded run and compare its frames with the trace."""
    run_dir = trace.parent if trace.is_file() else trace
    path = trace if trace.is_file() else trace / "trace.log"
    check_replayable(run_dir)
    ticks = read_trace(path)
    out = {}
    for n in nodes:
        run = run_replay(n, ticks, icount=icount, image=image)
        out[n] = NodeReplay(run, compare(ticks, run), sum(len(t.sent[n]) for t in ticks))
    return out


# ---------------------------------------------------------------------------------- figures


def interval_counts(run: ReplayRun) -> np.ndarray:
    """Instructions of every tick in which a control interval ran, in order."""
    if not run.measured:
        raise ReplayError("the replay was not run with instruction counting")
    return np.array([t.instr for t in run.ticks if t.interval_ran], dtype=np.int64)


def profile_tick(node: int, ticks: Sequence[TraceTick], index: int,
                 image: Path | None = None) -> dict[str, int]:
    """Instructions per function (self, not including callees) that node `node` spends in the
    tick ticks[index]: QEMU's execution trace (one instruction per translation block) of the
    replay up to and including that tick, minus the trace up to the tick before.  Slow (a log
    line per instruction): meant for a tick early in a run."""
    image = (image or qemu.BUILD_DIR / "replay.elf").resolve()
    tools = qemu.Tools.find().require()
    inputs = node_inputs(ticks, node)

    def trace(n: int) -> dict[str, int]:
        with tempfile.TemporaryDirectory(prefix="rc_rprof_") as tmp:
            work = Path(tmp)
            (work / "in.bin").write_bytes(encode_stream(node, ticks[:n], inputs[:n], False))
            cmd = qemu.qemu_command(image, ("replay.elf", "in.bin", "out.bin"), False, tools.qemu)
            cmd += ["-singlestep", "-d", "exec,nochain", "-D", str(work / "exec.log")]
            proc = subprocess.run(cmd, cwd=work, env=qemu.clean_env(), capture_output=True,
                                  timeout=1800, check=False)
            if proc.returncode != 0:
                raise ReplayError(f"profile run failed: {proc.stderr[-2000:]!r}")
            counts: dict[str, int] = {}
            with (work / "exec.log").open() as f:
                for line in f:
                    if line.startswith("Trace"):
                        name = line.rsplit(" ", 1)[-1].strip()
                        counts[name] = counts.get(name, 0) + 1
            return counts

    full = trace(index + 1)
    before = trace(index)
    diff = {k: v - before.get(k, 0) for k, v in full.items()}
    return {k: v for k, v in sorted(diff.items(), key=lambda kv: -kv[1]) if v > 0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a `ringclimb sim --out` folder or its trace.log")
    ap.add_argument("--node", type=int, choices=NODES, action="append",
                    help="replay only this node (repeatable; default both)")
    ap.add_argument("--icount", action="store_true", help="count instructions per tick")
    ap.add_argument("--profile-tick", type=int, default=None, metavar="K",
                    help="instead: instructions per function of the (first) --node in tick K")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    missing = qemu.toolchain_missing()
    if missing:
        log.error("%s", missing)
        return 2
    try:
        qemu.build()
        if args.profile_tick is not None:
            path = args.run / "trace.log" if args.run.is_dir() else args.run
            ticks = read_trace(path)
            index = next((i for i, t in enumerate(ticks) if t.tick == args.profile_tick), None)
            if index is None:
                raise ReplayError(f"no tick {args.profile_tick} in {path}")
            prof = profile_tick((args.node or [1])[0], ticks, index)
            print(json.dumps({"total": sum(prof.values()), "self_by_function": prof}, indent=2))
            return 0
        result = replay_trace(args.run, args.node or NODES, icount=args.icount)
    except (ReplayError, qemu.TargetError) as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    report: dict[str, object] = {}
    for n, r in result.items():
        s = r.run.summary
        entry: dict[str, object] = {
            "identical": r.mismatch is None, "ticks": s.ticks, "frames_in": s.frames_in,
            "frames_compared": r.frames_compared, "stack_bytes_painted": s.stack_used,
            "first_mismatch": None if r.mismatch is None else str(r.mismatch),
        }
        if args.icount:
            c = interval_counts(r.run)
            entry["intervals"] = int(c.size)
            if c.size:
                entry["instr_per_interval_median"] = int(np.median(c))
                entry["instr_per_interval_max"] = int(c.max())
            entry["instr_per_tick_max"] = max(t.instr for t in r.run.ticks)
        report[f"node{n}"] = entry
    print(json.dumps(report, indent=2))
    return 0 if all(r.mismatch is None for r in result.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
