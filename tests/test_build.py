"""What the build proves about the firmware core: no floating point, no libc, no heap."""

from __future__ import annotations

import re
import subprocess

from ringclimb.hil.bindings.core import ROOT, library_path

CORE_DIRS = [ROOT / "firmware" / "src", ROOT / "firmware" / "gen"]
ALLOWED_SYSTEM_HEADERS = {"stdint.h", "stdbool.h", "stddef.h"}


def core_sources() -> list:
    return [p for d in CORE_DIRS if d.exists() for p in sorted(d.glob("*.[ch]"))]


def test_core_includes_only_fixed_width_headers() -> None:
    for path in core_sources():
        for m in re.finditer(r"#\s*include\s*<([^>]+)>", path.read_text()):
            assert m.group(1) in ALLOWED_SYSTEM_HEADERS, f"{path.name} includes <{m.group(1)}>"


def test_core_names_no_float_type_and_no_heap_call() -> None:
    banned = re.compile(r"\b(float|double)\b|\b(malloc|calloc|realloc|free|alloca)\s*\(")
    for path in core_sources():
        code = re.sub(r"/\*.*?\*/|//[^\n]*", "", path.read_text(), flags=re.S)
        assert not banned.search(code), f"{path.name}: {banned.search(code).group(0)}"


def test_core_library_imports_nothing_but_sanitizer_runtime() -> None:
    """The core links no libc function: its undefined symbols are sanitizer hooks at most."""
    lib = library_path()
    out = subprocess.run(
        ["nm", "-D", "--undefined-only", str(lib)], capture_output=True, text=True, check=True
    ).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.strip()]
    allowed = re.compile(
        r"^(__asan_|__ubsan_|__sanitizer_|_ITM_|__gmon_start__|__cxa_finalize"
        r"|_Jv_|__stack_chk_fail)"
    )
    bad = [n for n in names if not allowed.match(n.split("@")[0])]
    assert not bad, f"core library needs {bad}"


def test_core_objects_use_no_floating_point_registers() -> None:
    """The x86 build is compiled with -mgeneral-regs-only; double-check the disassembly."""
    lib = library_path()
    dis = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", str(lib)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert not re.search(r"\b%xmm\d+|\bcvt\w*sd\b|\bfld\b|\bfstp\b", dis)
