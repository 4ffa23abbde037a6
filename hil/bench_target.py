"""Cortex-M4 figures of the firmware core: size, stack and instructions per kernel under QEMU.

``python -m hil.bench_target --out build/bench`` builds the target (``make firmware
TARGET=cortex-m4``), writes ``build/bench/target.json`` and ``instructions_per_interval.png`` and
prints the JSON.

* ``flash_bytes`` / ``ram_bytes``: the node core image ``ringcore.elf`` (vectors + code + rodata +
  .data image; static .data + .bss, the stack reserve not included).
* ``stack_bytes``: worst case painted high-water mark (the reset handler paints the stack; the
  mark is read back after running every kernel in kernels.elf and the console commands in
  ringcore.elf); also the largest -fstack-usage frame and the static call-graph bound of each
  kernel (``stack_method`` says which number is which).
* instructions: counted by QEMU with ``-icount shift=0`` (one instruction per ns of virtual time)
  and SysTick read around each call with an instruction-exact vernier (rc_cm4_clock.S); a loop
  of known length checks the counts to the instruction.  A count covers the call itself
  (argument set-up, branch, return) besides the kernel.
* ``interval_instructions_*``: one control interval (circle fit + pose update + IK with all
  checks) over a SYNTHETIC climb (straight tube, random centring offsets, reset to the start
  pose when the contour condition fails): not yet a replayed HIL run.  The replay of a recorded
  climb (issue #4) will add ``instr_per_interval_median/max``.
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hil import target as tgt
from hil.core import RC_OK, Core
from hil.robot import DEFAULT_ROBOT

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
    vectors = tgt.kernel_vectors(DEFAULT_ROBOT, n_vectors, seed=seed)
    climb = tgt.synthetic_climb(core, DEFAULT_ROBOT, n=n_intervals, seed=seed)
    loops = tgt.spin_inputs()
    requests = [tgt.Request(tgt.Kind.SPIN, loops, measure=True)]
    requests += [tgt.Request(k, v, measure=True) for k, v in vectors.items()]
    requests.append(tgt.Request(tgt.Kind.INTERVAL, climb.inputs, measure=True))
    run = tgt.run_kernels(requests, robot=tgt.robot_words(core), icount=True)
    spin = run.responses[0]
    assert spin.counts is not None
    overhead = tgt.check_spin_counts(loops, spin.counts)
    if run.summary.clock_errors:
        raise tgt.TargetError(f"{run.summary.clock_errors} inconsistent time stamps")
    mismatches = []
    by_kind: dict[tgt.Kind, tgt.Response] = {}
    for req, res in zip(requests[1:-1], run.responses[1:-1], strict=True):
        by_kind[req.kind] = res
        if (m := tgt.compare(req.kind, req.inputs, tgt.host_outputs(core, req.kind, req.inputs),
                             res.outputs)) is not None:
            mismatches.append(str(m))
    climb_res = run.responses[-1]
    if (m := tgt.compare(tgt.Kind.INTERVAL, climb.inputs, climb.outputs,
                         climb_res.outputs)) is not None:
        mismatches.append(str(m))
    return {
        "run": run, "by_kind": by_kind, "climb": climb, "climb_res": climb_res,
        "spin_overhead": overhead, "mismatches": mismatches,
    }


def counts_of(res: tgt.Response, col: int = 0) -> NDArray[np.int64]:
    assert res.counts is not None
    return res.counts[:, col]


def instruction_figures(m: dict[str, Any]) -> dict[str, Any]:
    k = m["by_kind"]
    ik = k[tgt.Kind.IK]
    ik_codes = ik.outputs[:, 12]
    ik_full = counts_of(ik)[ik_codes == RC_OK]
    ik_early = counts_of(ik)[(ik_codes != RC_OK) & (ik_codes != -2)]
    fit = k[tgt.Kind.FIT]
    fit_ok = counts_of(fit)[fit.outputs[:, 6] == RC_OK]
    step = k[tgt.Kind.POSE_STEP]
    step_ok = counts_of(step)[step.outputs[:, 12] == RC_OK]
    climb_res: tgt.Response = m["climb_res"]
    assert climb_res.counts is not None
    whole = climb_res.counts[:, 3]
    rnd = k[tgt.Kind.INTERVAL]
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
        "isqrt_instructions": _median(counts_of(k[tgt.Kind.ISQRT])),
        "sincos_instructions": _median(counts_of(k[tgt.Kind.SINCOS])),
        "euler_rotation_instructions": _median(counts_of(k[tgt.Kind.EULER])),
        "guard_instructions": _median(counts_of(k[tgt.Kind.GUARD])),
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


def stack_figures(build_dir: Path, kernels_high_water: int) -> dict[str, Any]:
    console = tgt.run_console(CONSOLE_SCRIPT, image=build_dir / "ringcore.elf")
    if console.returncode != 0:
        raise tgt.TargetError(console.describe())
    node_used = tgt.console_stack_used(console) or 0
    frames = tgt.stack_frames(build_dir / "obj" / "firmware" / "src")
    lib = tgt.asm_frames(build_dir / "kernels.lst",
                         ["__aeabi_uldivmod", "__aeabi_ldivmod", "__udivmoddi4"])
    bounds = {}
    for entry in ("rc_ik", "rc_fit_circle3", "rc_pose_step"):
        b, chain = tgt.callgraph_stack_bound(build_dir / "obj", entry, lib)
        bounds[entry] = {"bytes": b, "chain": chain}
    top = frames[0] if frames else None
    return {
        "stack_bytes": max(node_used, kernels_high_water),
        "stack_method": (
            "painted: the reset handler fills the stack with a pattern; stack_bytes is the larger "
            "high-water mark of kernels.elf after running every kernel (measured path, called "
            "from the vector harness) and of ringcore.elf after console commands (help, ik with "
            "the guard, fit, params): what was written, not a static bound.  Also given: the "
            "largest single frame from -fstack-usage and the call-graph bound of each kernel "
            "(-fcallgraph-info=su; libgcc helpers read off the disassembly)"
        ),
        "stack_painted": {"ringcore_console": node_used, "kernels_all": kernels_high_water},
        "stack_su_max_frame": {"function": top.function, "bytes": top.bytes,
                               "location": top.location} if top else None,
        "stack_callgraph_bound": bounds,
    }


def ik_profile(core: Core) -> dict[str, float]:
    """Where one full IK's instructions go (self instructions per function)."""
    poses = tgt.ik_inputs(DEFAULT_ROBOT, np.random.default_rng(3), 400)
    codes = tgt.host_outputs(core, tgt.Kind.IK, poses)[:, 12]
    sample = poses[codes == RC_OK][:4]
    prof = tgt.profile_functions(tgt.Request(tgt.Kind.IK, sample), robot=tgt.robot_words(core))
    harness = {"rc_run_ik", "rc_batch_ik", "main", "rc_sh_read", "rc_sh_write", "rc_cm4_stack_used",
               "rc_run_record", "rc_read_words", "rc_write_words"}
    return {k: round(v, 1) for k, v in prof.items() if k not in harness}


def plot(m: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res: tgt.Response = m["climb_res"]
    assert res.counts is not None
    c = res.counts
    x = np.arange(len(c))
    fig, ax = plt.subplots(figsize=(11, 4.5))
    ax.bar(x, c[:, 0], width=1.0, label="circle fit", color="#4c72b0")
    ax.bar(x, c[:, 1], width=1.0, bottom=c[:, 0], label="pose update", color="#55a868")
    ax.bar(x, c[:, 2], width=1.0, bottom=c[:, 0] + c[:, 1], label="IK + contour checks + guard",
           color="#c44e52")
    ax.plot(x, c[:, 3], "k.", ms=2, label="whole interval (timed in one)")
    ax.axhline(tgt.INTERVAL_BUDGET_INSTRUCTIONS, color="orange", ls="--",
               label=f"budget {tgt.INTERVAL_BUDGET_INSTRUCTIONS} (median)")
    resets = np.flatnonzero(m["climb"].reset_after)
    for r in resets:
        ax.axvline(r + 0.5, color="grey", lw=0.5, alpha=0.5)
    ax.set_xlabel("control interval (grey lines: contour condition failed, reset to start pose)")
    ax.set_ylabel("instructions (Cortex-M4, QEMU -icount)")
    ax.set_title("Instructions per control interval — SYNTHETIC climb (straight tube, random "
                 "centring offsets; not a replayed HIL run)", fontsize=10)
    ax.set_xlim(-1, len(c))
    ax.set_ylim(0, 1.3 * max(float(c[:, 3].max()), tgt.INTERVAL_BUDGET_INSTRUCTIONS))
    ax.legend(loc="upper right", fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def bench(out: Path, n_vectors: int = 10_000, n_intervals: int = 240, seed: int = 50,
          profile: bool = True) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    build_dir = tgt.build()
    core = Core()
    node = tgt.image_size(build_dir / "ringcore.elf")
    kernels = tgt.image_size(build_dir / "kernels.elf")
    m = measure(core, n_vectors, n_intervals, seed)
    run: tgt.KernelRun = m["run"]
    result: dict[str, Any] = {
        "flash_bytes": node.flash,
        "ram_bytes": node.ram,
    }
    result.update(stack_figures(build_dir, run.summary.stack_used))
    result.update(instruction_figures(m))
    result["budgets"] = {
        "flash_bytes": tgt.FLASH_BUDGET_BYTES, "ram_bytes": tgt.RAM_BUDGET_BYTES,
        "stack_bytes": tgt.STACK_BUDGET_BYTES,
        "interval_instructions_median": tgt.INTERVAL_BUDGET_INSTRUCTIONS,
    }
    result["within_budget"] = {
        "flash_bytes": node.flash <= tgt.FLASH_BUDGET_BYTES,
        "ram_bytes": node.ram <= tgt.RAM_BUDGET_BYTES,
        "stack_bytes": result["stack_bytes"] <= tgt.STACK_BUDGET_BYTES,
        "interval_instructions_median":
            result["interval_instructions_median"] <= tgt.INTERVAL_BUDGET_INSTRUCTIONS,
    }
    if profile:
        result["ik_profile_self_instructions"] = ik_profile(core)
    result["bit_exact_host_vs_target"] = not m["mismatches"]
    result["mismatches"] = m["mismatches"]
    result["images"] = {
        "ringcore.elf": {"flash": node.flash, "data": node.data, "bss": node.bss,
                         "stack_reserved": node.stack_reserved},
        "kernels.elf": {"flash": kernels.flash, "data": kernels.data, "bss": kernels.bss,
                        "stack_reserved": kernels.stack_reserved},
    }
    result["instruction_counting"] = {
        "method": "qemu -icount shift=0 (1 instruction per ns) + SysTick (25 MHz) read with an "
                  "instruction-exact vernier around each call",
        "check": f"rc_cm4_spin(n) measured as exactly 2n + {m['spin_overhead']} for every n",
        "counts_include": "the call: argument set-up, branch and return",
        "skipped_it_instructions_count": True,
    }
    result["toolchain"] = {"gcc": tgt.gcc_version(), "qemu": tgt.qemu_version(),
                           "machine": tgt.QEMU_MACHINE, "flags": "-mcpu=cortex-m4 -mthumb "
                           "-mfloat-abi=soft -O2 -ffunction-sections -fdata-sections"}
    plot(m, out / "instructions_per_interval.png")
    (out / "target.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    ap.add_argument("--vectors", type=int, default=10_000, help="vectors per kernel")
    ap.add_argument("--intervals", type=int, default=240, help="synthetic climb intervals")
    ap.add_argument("--no-profile", action="store_true", help="skip the IK trace profile")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    missing = tgt.toolchain_missing()
    if missing:
        log.error("%s", missing)
        return 2
    result = bench(args.out, args.vectors, args.intervals, profile=not args.no_profile)
    print(json.dumps(result, indent=2))
    return 0 if result["bit_exact_host_vs_target"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
