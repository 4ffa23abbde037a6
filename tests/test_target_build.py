"""What the Cortex-M4 build proves: no floating point, no heap, no libc beyond the port's own
mem*, the node core within its flash and RAM budgets, stack figures from -fstack-usage, the call
graph and the painted stack.

Skipped when arm-none-eabi-gcc or qemu-system-arm is missing (a failure under CI=true).
"""

from __future__ import annotations

import logging
import subprocess
from pathlib import Path

import pytest

from ringclimb.hil.bindings.core import ROOT
from ringclimb.hil.target import elf, qemu

pytestmark = pytest.mark.target  # the Cortex-M4 build under QEMU

log = logging.getLogger(__name__)

PORT = ROOT / "firmware" / "port" / "cortex-m4"




def objects(build_dir: Path) -> tuple[list[Path], list[Path]]:
    obj = build_dir / "obj" / "firmware"
    core = sorted((obj / "src").glob("*.o")) + sorted((obj / "gen").glob("*.o"))
    other = sorted((obj / "test").glob("*.o")) + sorted((obj / "port").rglob("*.o"))
    return core, other


def images(build_dir: Path) -> list[Path]:
    return [build_dir / "ringcore.elf", build_dir / "kernels.elf"]


def test_make_dispatches_target_cortex_m4(build_dir: Path) -> None:
    """`make firmware TARGET=cortex-m4` is the same (up-to-date) build."""
    proc = subprocess.run(
        ["make", "-C", str(ROOT), "-q", "firmware", "TARGET=cortex-m4"], env=qemu.clean_env(),
        capture_output=True, check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for img in images(build_dir):
        assert img.exists()
    assert (build_dir / "symbols.txt").read_text().rstrip().endswith(
        "(no float, no heap, no libc beyond the port's mem*)"
    )


def test_no_float_no_heap_no_libc(build_dir: Path) -> None:
    core, other = objects(build_dir)
    assert len(core) >= 8
    report = elf.symbol_report(core, other, images(build_dir))
    assert report.errors == []
    assert report.core_external <= {"__aeabi_ldivmod", "__aeabi_uldivmod", "__aeabi_lmul",
                                    "__aeabi_llsl", "__aeabi_llsr", "__aeabi_lasr", "memcpy",
                                    "memset", "memmove", "memcmp"}
    assert all(elf.LIBGCC_ALLOWED_RE.match(n) for n in report.libgcc_linked)
    for img in images(build_dir):
        assert elf.vfp_instructions(img) == [], img.name


def test_node_image_links_no_64_bit_division(build_dir: Path) -> None:
    """Every quotient in the node runs on the 32-bit hardware divider (rc_udiv64_32/rc_udiv64):
    libgcc's 64-bit division (100-250 instructions a call, 850 B of flash) is not linked."""
    tools = qemu.Tools.find().require()
    out = subprocess.run([str(tools.nm), str(build_dir / "ringcore.elf")], capture_output=True,
                         text=True, check=True).stdout
    names = {ln.split()[-1] for ln in out.splitlines() if ln.strip()}
    assert not names & {"__aeabi_ldivmod", "__aeabi_uldivmod", "__udivmoddi4", "__divmoddi4"}
    assert "rc_udiv64_32" in names


def test_checks_reject_float_heap_and_libc(build_dir: Path, tmp_path: Path) -> None:
    """Both the build's check script and the Python rules catch each kind of violation."""
    tools = qemu.Tools.find().require()
    src = tmp_path / "bad.c"
    src.write_text(
        "#include <stdlib.h>\n#include <stdio.h>\n"
        "float rc_bad_scale(float a, int b);\nvoid *rc_bad_alloc(void);\n"
        "int rc_bad_print(int x);\n"
        "float rc_bad_scale(float a, int b) { return a * (float)b; }\n"
        "void *rc_bad_alloc(void) { return malloc(16); }\n"
        "int rc_bad_print(int x) { return printf(\"%d\", x); }\n"
    )
    obj = tmp_path / "bad.o"
    subprocess.run(
        [str(tools.gcc), "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=soft", "-O2", "-c", str(src),
         "-o", str(obj)], check=True, env=qemu.clean_env(),
    )  # fmt: skip
    core, other = objects(build_dir)
    env = qemu.clean_env() | {"NM": str(tools.nm), "OBJDUMP": str(tools.objdump)}
    proc = subprocess.run(
        ["sh", str(PORT / "check_symbols.sh"), *map(str, [*core, obj]), "--", *map(str, other),
         "--", *map(str, images(build_dir))],
        capture_output=True, text=True, env=env, check=False,
    )  # fmt: skip
    assert proc.returncode == 1
    for word in ("floating point symbols", "heap symbols", "printf"):
        assert word in proc.stderr, (word, proc.stderr)
    report = elf.symbol_report([*core, obj], other, images(build_dir))
    text = "\n".join(report.errors)
    assert "__aeabi_fmul" in text and "malloc" in text and "printf" in text


def test_node_core_within_flash_and_ram_budgets(build_dir: Path) -> None:
    size = elf.image_size(build_dir / "ringcore.elf")
    log.info("ringcore.elf: flash %d B, static RAM %d B", size.flash, size.ram)
    assert 0 < size.flash <= elf.FLASH_BUDGET_BYTES
    assert 0 < size.ram <= elf.RAM_BUDGET_BYTES


def test_stack_usage_files_and_call_graph(build_dir: Path) -> None:
    """Every core object has its -fstack-usage file; no frame is dynamic; the kernels' static
    worst case follows from the call graph (libgcc's frames read off the disassembly)."""
    core, _ = objects(build_dir)
    for obj in core:
        assert obj.with_suffix(".su").exists(), obj
    frames = elf.stack_frames(build_dir / "obj")
    assert frames and all(f.qualifier == "static" for f in frames)
    helpers = {"__aeabi_uldivmod", "__aeabi_ldivmod", "__udivmoddi4"}
    lib = elf.asm_frames(build_dir / "kernels.lst", sorted(helpers))
    # the kernels divide through rc_udiv64; whichever libgcc helpers the image still links
    # (console and gait code) have their frames read
    assert set(lib) <= helpers
    for entry in ("rc_ik", "rc_fit_circle3", "rc_pose_step"):
        bound, chain = elf.callgraph_stack_bound(build_dir / "obj", entry, lib)
        assert chain[0] == entry and 0 < bound < 4096, (entry, bound, chain)


def test_node_stack_within_budget(build_dir: Path) -> None:
    """The painted high-water mark of the node image after console commands that run IK (with
    the guard), the circle fit and typed poses (the node's CAN path: test_target_replay.py)."""
    script = b"help\nik 0 0 450 0 0 0\nik 10 5 420 2 -3 10\nfit 150 130.5 162.25\nparams\n"
    res = qemu.run_console(script, image=build_dir / "ringcore.elf")
    assert res.returncode == 0, res.describe()
    used = qemu.console_stack_used(res)
    assert used is not None
    log.info("node stack high-water: %d bytes", used)
    assert used <= elf.STACK_BUDGET_BYTES
