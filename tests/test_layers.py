"""The package's parts import in one direction: ringclimb.protocol ← ringclimb.host ← ringclimb.hil
← ringclimb.cli, and so do the rooms of ringclimb.hil.  The host library never imports the simulator
(nor numpy or matplotlib); every import names its module absolutely, from ringclimb; no part takes
another part's private names.  Imports are read with ``ast`` (also those inside functions), so a
deferred import counts as much as one at the top."""

from __future__ import annotations

import ast
import functools
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the parts, lowest first: a part may import itself and the parts before it
LAYERS = ("ringclimb.protocol", "ringclimb.host", "ringclimb.hil", "ringclimb.cli")
FOLDERS = {"ringclimb.protocol": "protocol", "ringclimb.host": "host", "ringclimb.hil": "hil"}
#: the top-level modules of the ringclimb folder and the part each belongs to
TOP_MODULES = {"__init__": "ringclimb", "__main__": "ringclimb.cli", "cli": "ringclimb.cli"}
OLD_NAMES = ("host", "hil", "protocol")
#: the rooms of ringclimb.hil, lowest first (hil/__init__.py lists them): a room may import
#: itself and the rooms before it
ROOMS = ("robot", "reference", "bindings", "plant", "bus", "sim", "campaign", "target",
         "bench")


@dataclass(frozen=True)
class Import:
    module: str  # the importing module
    target: str  # the module imported (for ``from X import y``: X.y when that is a module)
    names: tuple[str, ...]  # the names a ``from`` import takes
    line: int
    level: int  # > 0 for a relative import


def module_files() -> dict[str, Path]:
    """Every module of the package: dotted name -> file."""
    out: dict[str, Path] = {}
    for package, folder in FOLDERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([package, *parts])] = path
    for name in TOP_MODULES:
        out["ringclimb" if name == "__init__" else f"ringclimb.{name}"] = (
            ROOT / "ringclimb" / f"{name}.py")
    return out


def imports(module: str, path: Path) -> list[Import]:
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [Import(module, a.name, (), node.lineno, 0) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = tuple(a.name for a in node.names)
            out.append(Import(module, node.module or "", names, node.lineno, node.level))
    return out


def part_of(name: str) -> str | None:
    """The part a ringclimb module belongs to (None outside the package)."""
    if name == "ringclimb":
        return "ringclimb"
    for part in LAYERS:
        if name == part or name.startswith(part + "."):
            return part
    return None


@functools.cache
def _all_imports() -> tuple[Import, ...]:
    return tuple(imp for mod, path in module_files().items() for imp in imports(mod, path))


def test_every_import_is_absolute_from_ringclimb() -> None:
    bad = [f"{i.module}:{i.line} {'.' * i.level}{i.target}" for i in _all_imports()
           if i.level or i.target.split(".")[0] in OLD_NAMES]
    assert not bad, bad


def test_the_parts_import_in_one_direction() -> None:
    order = {part: k for k, part in enumerate(LAYERS)}
    order["ringclimb"] = -1  # the package itself: its version only
    bad = []
    for imp in _all_imports():
        src, dst = part_of(imp.module), part_of(imp.target)
        if dst is None or src is None:
            continue
        if order[dst] > order[src]:
            bad.append(f"{imp.module}:{imp.line} imports {imp.target} ({src} must not use {dst})")
    assert not bad, "\n".join(bad)


def room_of(name: str) -> str | None:
    parts = name.split(".")
    return parts[2] if len(parts) > 2 and parts[:2] == ["ringclimb", "hil"] else None


def test_the_rooms_of_the_harness_import_in_one_direction() -> None:
    modules = module_files()
    rooms = {room_of(m) for m in modules} - {None}
    assert rooms == set(ROOMS), "a room is missing from ROOMS (and from hil/__init__.py)"
    order = {room: k for k, room in enumerate(ROOMS)}
    bad = []
    for imp in _all_imports():
        src, dst = room_of(imp.module), room_of(imp.target)
        if src is None or dst is None:
            continue
        if order[dst] > order[src]:
            bad.append(f"{imp.module}:{imp.line} imports {imp.target} (room {src} must not use "
                       f"{dst})")
    assert not bad, "\n".join(bad)


def test_no_part_takes_another_parts_private_names() -> None:
    bad = [f"{i.module}:{i.line} from {i.target} import {n}"
           for i in _all_imports() if part_of(i.target) not in (None, part_of(i.module))
           for n in i.names if n.startswith("_") and not n.startswith("__")]
    assert not bad, bad


def test_the_host_library_imports_without_the_simulator() -> None:
    """Every module of ringclimb.host and ringclimb.protocol imported in a fresh interpreter:
    no ringclimb.hil module, no numpy, no matplotlib comes with them."""
    mods = sorted(m for m in module_files()
                  if part_of(m) in ("ringclimb.host", "ringclimb.protocol"))
    code = ("import importlib, json, sys\n"
            f"for m in {mods!r}:\n"
            "    importlib.import_module(m)\n"
            "print(json.dumps(sorted(sys.modules)))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=False, cwd=ROOT / "tests")
    assert proc.returncode == 0, proc.stderr
    loaded = json.loads(proc.stdout)
    assert set(mods) <= set(loaded)
    unwanted = [m for m in loaded if m.startswith(("ringclimb.hil", "ringclimb.cli"))
                or m.split(".")[0] in ("numpy", "matplotlib")]
    assert not unwanted, unwanted
