"""Cortex-M4 figures of the firmware core: size, stack and instructions per kernel under QEMU.

``python -m ringclimb.hil.target.bench --out build/bench [--scenario S --height H | --run DIR]``
builds the target (``make firmware TARGET=cortex-m4``), records the climb to replay
(``OUT/replay_sim``), writes ``build/bench/target.json`` and ``instructions_per_interval.png``
and prints the JSON.

* ``flash_bytes`` / ``ram_bytes``: the node core image ``ringcore.elf`` (vectors + code + rodata +
  .data image; static .data + .bss, the stack reserve not included).
* ``stack_bytes``: the node's worst painted high-water mark (the reset handler paints the stack;
  the mark is read back after replaying a recorded climb through each node in replay.elf and
  after the console commands in ringcore.elf); also kernels.elf's mark, the largest
  -fstack-usage frame and the static call-graph bound of each kernel and of rc_node_rx
  (``stack_method`` says which number is which).
* instructions: counted by QEMU with ``-icount shift=0`` (one instruction per ns of virtual time)
  and SysTick read around each call with an instruction-exact vernier (rc_cm4_clock.S); a loop
  of known length checks the counts to the instruction.  A count covers the call itself
  (argument set-up, branch, return) besides the kernel.
* ``interval_instructions_*``: one control interval (circle fit + pose update + IK with all
  checks) over a SYNTHETIC climb (straight tube, random centring offsets, reset to the start
  pose when the contour condition fails), the kernels alone.
* ``instr_per_interval_median/max``: a REPLAYED HIL run (``hil/target/replay.py``):
  ``ringclimb sim`` records a climb (default: the palm trunk, 1 m), both nodes' received frames
  go through the node core in ``replay.elf`` under QEMU (every frame they send must be identical
  to the host run's), and the instructions of every tick are counted; an interval's figure is
  everything node 1 did in the tick in which the gait started that interval (all its received
  frames, among them the ultrasonic readings and their circle fit, and the control step: gait,
  pose update, IK with its checks, the telemetry frames).  The plot
  ``instructions_per_interval.png`` shows the replayed intervals and every tick.
"""

from __future__ import annotations

import argparse
import json
import logging
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.bindings.core import RC_OK, ROOT, Core
from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.target import replay as rp
from ringclimb.hil.target.elf import (
    FLASH_BUDGET_BYTES,
    RAM_BUDGET_BYTES,
    STACK_BUDGET_BYTES,
    asm_frames,
    callgraph_stack_bound,
    image_size,
    stack_frames,
)
from ringclimb.hil.target.kernels import (
    INTERVAL_BUDGET_INSTRUCTIONS,
    KernelRun,
    Kind,
    Request,
    Response,
    check_spin_counts,
    compare,
    host_outputs,
    profile_functions,
    robot_words,
    run_kernels,
)
from ringclimb.hil.target.qemu import (
    QEMU_MACHINE,
    TargetError,
    build,
    clean_env,
    console_stack_used,
    gcc_version,
    qemu_version,
    run_console,
    toolchain_missing,
)
from ringclimb.hil.target.vectors import ik_inputs, kernel_vectors, spin_inputs, synthetic_climb

log = logging.getLogger(__name__)

CONSOLE_SCRIPT = (
    b"help\nversion\nik 0 0 450 0 0 0\nik 10 5 420 2 -3 10\nik 0 0 600 0 0 0\n"
    b"fit 150 130.5 162.25\nfit 140 140 140\nparams\nget cond_max\nbogus\n"
)


def _median(x: NDArray[np.int64]) -> int:
    return int(np.median(x)) if x.size else 0


def _stats(x: NDArray[np.int64]) -> dict[str, int]:
    if x.size == 0:
        return {"n": 0}
    return {"n": int(x.size), "median": _median(x), "min": int(x.min()), "max": int(x.max())}


def measure(core: Core, n_vectors: int, n_intervals: int, seed: int) -> dict[str, Any]:
    """Run every kernel item by item under -icount and collect the counts."""
    vectors = kernel_vectors(DEFAULT_ROBOT, n_vectors, seed=seed)
    climb = synthetic_climb(core, DEFAULT_ROBOT, n=n_intervals, seed=seed)
    loops = spin_inputs()
    requests = [Request(Kind.SPIN, loops, measure=True)]
    requests += [Request(k, v, measure=True) for k, v in vectors.items()]
    requests.append(Request(Kind.INTERVAL, climb.inputs, measure=True))
    run = run_kernels(requests, robot=robot_words(core), icount=True)
    spin = run.responses[0]
    assert spin.counts is not None
    overhead = check_spin_counts(loops, spin.counts)
    if run.summary.clock_errors:
        raise TargetError(f"{run.summary.clock_errors} inconsistent time stamps")
    mismatches = []
    by_kind: dict[Kind, Response] = {}
    for req, res in zip(requests[1:-1], run.responses[1:-1], strict=True):
        by_kind[req.kind] = res
        if (m := compare(req.kind, req.inputs, host_outputs(core, req.kind, req.inputs),
                             res.outputs)) is not None:
            mismatches.append(str(m))
    climb_res = run.responses[-1]
    if (m := compare(Kind.INTERVAL, climb.inputs, climb.outputs,
                         climb_res.outputs)) is not None:
        mismatches.append(str(m))
    return {
        "run": run, "by_kind": by_kind, "climb": climb, "climb_res": climb_res,
        "spin_overhead": overhead, "mismatches": mismatches,
    }


def counts_of(res: Response, col: int = 0) -> NDArray[np.int64]:
    assert res.counts is not None
    return res.counts[:, col]


def instruction_figures(m: dict[str, Any]) -> dict[str, Any]:
    k = m["by_kind"]
    ik = k[Kind.IK]
    ik_codes = ik.outputs[:, 12]
    ik_full = counts_of(ik)[ik_codes == RC_OK]
    ik_early = counts_of(ik)[(ik_codes != RC_OK) & (ik_codes != -2)]
    fit = k[Kind.FIT]
    fit_ok = counts_of(fit)[fit.outputs[:, 6] == RC_OK]
    step = k[Kind.POSE_STEP]
    step_ok = counts_of(step)[step.outputs[:, 12] == RC_OK]
    climb_res: Response = m["climb_res"]
    assert climb_res.counts is not None
    whole = climb_res.counts[:, 3]
    rnd = k[Kind.INTERVAL]
    assert rnd.counts is not None
    return {
        "ik_instructions": _median(ik_full),
        "ik_instructions_max": int(ik_full.max()) if ik_full.size else 0,
        "ik_instructions_detail": {
            "full (all contour checks and the singularity guard)": _stats(ik_full),
            "early exit (stroke or joint-angle limit)": _stats(ik_early),
        },
        "fit_instructions": _median(fit_ok),
        "fit_instructions_max": int(fit_ok.max()) if fit_ok.size else 0,
        "pose_update_instructions": _median(step_ok),
        "pose_update_instructions_max": int(step_ok.max()) if step_ok.size else 0,
        "isqrt_instructions": _median(counts_of(k[Kind.ISQRT])),
        "sincos_instructions": _median(counts_of(k[Kind.SINCOS])),
        "euler_rotation_instructions": _median(counts_of(k[Kind.EULER])),
        "guard_instructions": _median(counts_of(k[Kind.GUARD])),
        "interval_instructions_median": _median(whole),
        "interval_instructions_max": int(whole.max()),
        "interval_parts_median": {
            "fit": _median(climb_res.counts[:, 0]),
            "pose_update": _median(climb_res.counts[:, 1]),
            "ik": _median(climb_res.counts[:, 2]),
        },
        "interval_source": (
            f"synthetic climb: {len(whole)} consecutive intervals, ring B stepping 30 mm up a "
            "straight 100 mm tube with random centring offsets (sigma 2 mm), reset to the start "
            f"pose after each contour failure ({int(m['climb'].reset_after.sum())} resets); "
            "not a replayed HIL run"
        ),
        "interval_random_vectors": _stats(rnd.counts[:, 3]),
        "vectors_per_kernel": {kind.name.lower(): int(len(r.outputs)) for kind, r in k.items()},
    }


def stack_figures(build_dir: Path, kernels_high_water: int,
                  replay: dict[int, rp.NodeReplay]) -> dict[str, Any]:
    console = run_console(CONSOLE_SCRIPT, image=build_dir / "ringcore.elf")
    if console.returncode != 0:
        raise TargetError(console.describe())
    node_used = console_stack_used(console) or 0
    frames = stack_frames(build_dir / "obj" / "firmware" / "src")
    lib = asm_frames(build_dir / "kernels.lst",
                         ["__aeabi_uldivmod", "__aeabi_ldivmod", "__udivmoddi4"])
    bounds = {}
    for entry in ("rc_ik", "rc_fit_circle3", "rc_pose_step"):
        b, chain = callgraph_stack_bound(build_dir / "obj", entry, lib)
        bounds[entry] = {"bytes": b, "chain": chain}
    hal = ["rc_hal_can_send", "rc_hal_params_store"]
    b, chain = callgraph_stack_bound(build_dir / "obj", "rc_node_rx", lib, hal)
    bounds["rc_node_rx"] = {"bytes": b, "chain": chain}
    top = frames[0] if frames else None
    replayed = {f"replay_node{n}": r.run.summary.stack_used for n, r in replay.items()}
    return {
        "stack_bytes": max(node_used, *replayed.values()),
        "stack_method": (
            "painted: the reset handler fills the stack with a pattern and the high-water mark "
            "is read back at the end; stack_bytes is the worst of replay.elf after replaying a "
            "recorded climb through each node (the node core as the bus drives it, plus the "
            "replay loop's own frame) and of ringcore.elf after console commands (help, ik with "
            "the guard, fit, params): what was written, not a static bound.  Also given: "
            "kernels.elf after every kernel (the vector harness, not the node), the largest "
            "single frame from -fstack-usage and the call-graph bound of each kernel and of "
            "rc_node_rx (-fcallgraph-info=su; libgcc helpers read off the disassembly; the "
            "HAL callbacks of replay.elf for the indirect calls)"
        ),
        "stack_painted": {"ringcore_console": node_used, **replayed,
                          "kernels_all": kernels_high_water},
        "stack_su_max_frame": {"function": top.function, "bytes": top.bytes,
                               "location": top.location} if top else None,
        "stack_callgraph_bound": bounds,
    }


def ik_profile(core: Core) -> dict[str, float]:
    """Where one full IK's instructions go (self instructions per function)."""
    poses = ik_inputs(DEFAULT_ROBOT, np.random.default_rng(3), 400)
    codes = host_outputs(core, Kind.IK, poses)[:, 12]
    sample = poses[codes == RC_OK][:4]
    prof = profile_functions(Request(Kind.IK, sample), robot=robot_words(core))
    harness = {"rc_run_ik", "rc_batch_ik", "main", "rc_sh_read", "rc_sh_write", "rc_cm4_stack_used",
               "rc_run_record", "rc_read_words", "rc_write_words"}
    return {k: round(v, 1) for k, v in prof.items() if k not in harness}


def replay_source(out: Path, scenario: str, height_mm: float) -> Path:
    """`ringclimb sim SCENARIO --height H --out OUT/replay_sim` (the host build); its folder."""
    run = out / "replay_sim"
    env = clean_env()
    env.setdefault("RINGCLIMB_FW", str(ROOT / "build" / "host" / "ringfw"))
    cmd = [sys.executable, "-m", "ringclimb", "sim", scenario, "--height", str(height_mm),
           "--out", str(run)]
    log.info("recording the climb to replay: %s", " ".join(cmd[2:]))
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=1800,
                          check=False)
    if proc.returncode not in (0, 1) or not (run / "trace.log").exists():
        raise TargetError(f"ringclimb sim failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return run


def replay_figures(run_dir: Path, replay: dict[int, rp.NodeReplay]) -> dict[str, Any]:
    n1 = replay[1].run
    counts = rp.interval_counts(n1)
    control = np.array([t.instr_control for t in n1.ticks if t.interval_ran], dtype=np.int64)
    report = json.loads((run_dir / "report.json").read_text())
    run = (f"ringclimb sim {report['scenario']} --height {report['target_height_mm']:g} (seed "
           f"{report['seed']}, sim result {report['result']}, {report['sim_time_s']} s "
           "simulated)")
    per_node = {}
    for n, r in replay.items():
        # tick 1 carries the scenario's parameter set (ParamRequest frames): shown apart
        t = np.array([x.instr for x in r.run.ticks[1:]], dtype=np.int64)
        per_node[f"node{n}"] = {
            "ticks": len(r.run.ticks), "frames_in": r.run.summary.frames_in,
            "frames_compared": r.frames_compared, "identical": r.mismatch is None,
            "first_mismatch": None if r.mismatch is None else str(r.mismatch),
            "instr_per_tick_median": _median(t), "instr_per_tick_max": int(t.max()),
            "instr_first_tick_with_parameters": r.run.ticks[0].instr,
        }
    return {
        "instr_per_interval_median": _median(counts),
        "instr_per_interval_max": int(counts.max()) if counts.size else 0,
        "instr_per_interval_control_step": _stats(control),
        "replay_intervals": int(counts.size),
        "replay_identical": all(r.mismatch is None for r in replay.values()),
        "replay_nodes": per_node,
        "replay_run": run,
        "replay_source": (
            f"{run}: trace.log replayed through both nodes of replay.elf; an interval's "
            "count is everything node 1 did in the tick in which the gait started it (received "
            "frames with the circle fit, gait, pose update, IK with all checks, telemetry); "
            "control_step is the SimTick frame's part of it"
        ),
    }


def plot(replay: dict[int, rp.NodeReplay], source: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n1 = replay[1].run
    iv = [t for t in n1.ticks if t.interval_ran]
    x = np.arange(len(iv))
    whole = np.array([t.instr for t in iv])
    ctrl = np.array([t.instr_control for t in iv])
    budget = INTERVAL_BUDGET_INSTRUCTIONS
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 7.5), height_ratios=[3, 2])
    ax.bar(x, ctrl, width=0.8, color="#c44e52", label="control step (gait, pose update, IK "
           "+ checks, telemetry)")
    ax.bar(x, whole - ctrl, width=0.8, bottom=ctrl, color="#4c72b0",
           label="received frames (circle fit, E2E checks)")
    ax.axhline(budget, color="orange", ls="--", label=f"budget {budget}")
    ax.set_xlabel("control interval (node 1, in climbing order)")
    ax.set_ylabel("instructions in the interval's tick")
    ax.set_title(f"Instructions per control interval — replayed HIL run on the Cortex-M4 "
                 f"(QEMU -icount)\n{source}", fontsize=9)
    ax.set_xlim(-1, max(len(iv), 1))
    ax.set_ylim(0, 1.15 * max(float(whole.max()) if whole.size else 0.0, budget))
    ax.legend(loc="upper right", fontsize=8)
    for n, r in replay.items():
        ax2.plot([t.tick for t in r.run.ticks[1:]], [t.instr for t in r.run.ticks[1:]], lw=0.5,
                 label=f"node {n}, every tick", color="#4c72b0" if n == 1 else "#55a868")
    ax2.plot([t.tick for t in iv], whole, "r.", ms=4, label="node 1, interval ticks")
    ax2.axhline(budget, color="orange", ls="--")
    ax2.set_xlabel("tick (one control period each; tick 1, the scenario's parameter set, left "
                   "out)")
    ax2.set_ylabel("instructions per tick")
    ax2.set_yscale("log")
    ax2.legend(loc="upper right", fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def bench(out: Path, n_vectors: int = 10_000, n_intervals: int = 240, seed: int = 50,
          profile: bool = True, scenario: str = "palm_trunk", height_mm: float = 1000.0,
          run_dir: Path | None = None) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    build_dir = build()
    run_dir = run_dir or replay_source(out, scenario, height_mm)
    replay = rp.replay_trace(run_dir, icount=True, image=build_dir / "replay.elf")
    core = Core()
    node = image_size(build_dir / "ringcore.elf")
    kernels = image_size(build_dir / "kernels.elf")
    replay_img = image_size(build_dir / "replay.elf")
    m = measure(core, n_vectors, n_intervals, seed)
    run: KernelRun = m["run"]
    result: dict[str, Any] = {
        "flash_bytes": node.flash,
        "ram_bytes": node.ram,
    }
    result.update(stack_figures(build_dir, run.summary.stack_used, replay))
    result.update(instruction_figures(m))
    rep = replay_figures(run_dir, replay)
    result.update(rep)
    result["budgets"] = {
        "flash_bytes": FLASH_BUDGET_BYTES, "ram_bytes": RAM_BUDGET_BYTES,
        "stack_bytes": STACK_BUDGET_BYTES,
        "interval_instructions_median": INTERVAL_BUDGET_INSTRUCTIONS,
        "instr_per_interval_median": INTERVAL_BUDGET_INSTRUCTIONS,
    }
    result["within_budget"] = {
        "flash_bytes": node.flash <= FLASH_BUDGET_BYTES,
        "ram_bytes": node.ram <= RAM_BUDGET_BYTES,
        "stack_bytes": result["stack_bytes"] <= STACK_BUDGET_BYTES,
        "interval_instructions_median":
            result["interval_instructions_median"] <= INTERVAL_BUDGET_INSTRUCTIONS,
        "instr_per_interval_median":
            result["instr_per_interval_median"] <= INTERVAL_BUDGET_INSTRUCTIONS,
    }
    if profile:
        result["ik_profile_self_instructions"] = ik_profile(core)
    mismatches = m["mismatches"] + [str(r.mismatch) for r in replay.values() if r.mismatch]
    result["bit_exact_host_vs_target"] = not mismatches
    result["mismatches"] = mismatches
    result["images"] = {
        "ringcore.elf": {"flash": node.flash, "data": node.data, "bss": node.bss,
                         "stack_reserved": node.stack_reserved},
        "kernels.elf": {"flash": kernels.flash, "data": kernels.data, "bss": kernels.bss,
                        "stack_reserved": kernels.stack_reserved},
        "replay.elf": {"flash": replay_img.flash, "data": replay_img.data, "bss": replay_img.bss,
                       "stack_reserved": replay_img.stack_reserved},
    }
    result["instruction_counting"] = {
        "method": "qemu -icount shift=0 (1 instruction per ns) + SysTick (25 MHz) read with an "
                  "instruction-exact vernier around each call",
        "check": f"rc_cm4_spin(n) measured as exactly 2n + {m['spin_overhead']} for every n",
        "counts_include": "the call: argument set-up, branch and return",
        "skipped_it_instructions_count": True,
    }
    result["toolchain"] = {"gcc": gcc_version(), "qemu": qemu_version(),
                           "machine": QEMU_MACHINE, "flags": "-mcpu=cortex-m4 -mthumb "
                           "-mfloat-abi=soft -O2 -ffunction-sections -fdata-sections"}
    plot(replay, rep["replay_run"], out / "instructions_per_interval.png")
    (out / "target.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    ap.add_argument("--vectors", type=int, default=10_000, help="vectors per kernel")
    ap.add_argument("--intervals", type=int, default=240, help="synthetic climb intervals")
    ap.add_argument("--no-profile", action="store_true", help="skip the IK trace profile")
    ap.add_argument("--scenario", default="palm_trunk", help="climb to record and replay")
    ap.add_argument("--height", type=float, default=1000.0, help="its height (mm)")
    ap.add_argument("--run", type=Path, default=None,
                    help="replay this `ringclimb sim --out` folder instead of recording one")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    missing = toolchain_missing()
    if missing:
        log.error("%s", missing)
        return 2
    result = bench(args.out, args.vectors, args.intervals, profile=not args.no_profile,
                   scenario=args.scenario, height_mm=args.height, run_dir=args.run)
    print(json.dumps(result, indent=2))
    return 0 if result["bit_exact_host_vs_target"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
