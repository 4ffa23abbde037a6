"""Static figures of the Cortex-M4 images, read off the build: sizes against the node's budgets,
stack frames and the worst-case stack of a call graph, and the symbol rules (no floating point,
no heap, no libc or libgcc symbol outside the allowed lists; the same rules as
``firmware/port/cortex-m4/check_symbols.sh``, independently in Python).
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ringclimb.hil.target.qemu import TargetError, Tools, clean_env

# the node's budgets
FLASH_BUDGET_BYTES = 32 * 1024
RAM_BUDGET_BYTES = 8 * 1024
STACK_BUDGET_BYTES = 2 * 1024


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
