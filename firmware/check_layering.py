#!/usr/bin/env python3
"""The firmware core's layering rules, checked on its sources (run by `make firmware` and by
tests/test_layering.py; the standard library only).

A module is a file stem of firmware/src: rc_node.c and rc_node.h are the module rc_node (a module
may be a header alone, as rc_io).  Module M uses module N when M's .c or .h includes N.h with
`#include "N.h"`.

  1. No include cycle: the graph of `#include "..."` between the core's files has no cycle.
  2. No uses cycle: the uses graph of the modules has no cycle, so that the dependencies between
     modules run one way.  In particular no .c file includes the header of a module that
     includes (directly or through others) the .c file's own header: rc_ring.c including
     rc_node.h while rc_node.h includes rc_ring.h, or rc_node.c includes rc_ring.h, is a cycle.
  3. The core includes with quotes only its own headers and the generated protocol headers
     (firmware/gen); never a port's.
  4. The core names no frame of the simulation range (RINGCLIMB_SIM_*): the simulation's I/O is a
     port's implementation of rc_io.h (firmware/port/sim).

Usage: check_layering.py [--src DIR] [--gen DIR]   (defaults: firmware/src, firmware/gen next to
this script).  Prints what it checked; exits 1 with one line per violation.
"""
from __future__ import annotations

import argparse
import itertools
import re
import sys
from pathlib import Path

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)
SIM_NAME = re.compile(r"\bRINGCLIMB_SIM_\w*")


def strip_comments(text: str) -> str:
    """The text without C comments (kept line for line), so commented-out code does not count."""
    def blank(m: re.Match[str]) -> str:
        return re.sub(r"[^\n]", " ", m.group(0))
    return re.sub(r"/\*.*?\*/|//[^\n]*", blank, text, flags=re.DOTALL)


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph as a closed path [a, b, ..., a], or None."""
    WHITE, GREY, BLACK = 0, 1, 2
    color = dict.fromkeys(graph, WHITE)
    for root in sorted(graph):
        if color[root] != WHITE:
            continue
        stack: list[tuple[str, list[str]]] = [(root, sorted(graph[root]))]
        path = [root]
        color[root] = GREY
        while stack:
            node, todo = stack[-1]
            if not todo:
                stack.pop()
                path.pop()
                color[node] = BLACK
                continue
            nxt = todo.pop(0)
            if color.get(nxt, BLACK) == GREY:
                return path[path.index(nxt):] + [nxt]
            if color.get(nxt) == WHITE:
                color[nxt] = GREY
                path.append(nxt)
                stack.append((nxt, sorted(graph[nxt])))
    return None


def check(src: Path, gen: Path) -> tuple[list[str], list[str]]:
    """(violations, summary lines) for the core in src."""
    files = sorted(p for p in src.iterdir() if p.suffix in (".c", ".h"))
    own = {p.name for p in files}
    generated = {p.name for p in gen.iterdir()} if gen.is_dir() else set()
    errors: list[str] = []
    includes: dict[str, set[str]] = {}
    for p in files:
        text = strip_comments(p.read_text(encoding="utf-8"))
        names = INCLUDE.findall(text)
        includes[p.name] = {n for n in names if n in own}
        for n in names:
            if n not in own and n not in generated:
                errors.append(f"{src.name}/{p.name}: includes \"{n}\", not a core or generated "
                              "header (rule 3)")
        for m in sorted(set(SIM_NAME.findall(text))):
            errors.append(f"{src.name}/{p.name}: names the simulation frame {m} (rule 4)")

    cycle = find_cycle(includes)
    if cycle:
        errors.append("include cycle (rule 1): " + " -> ".join(cycle))

    modules: dict[str, set[str]] = {}
    for name, incs in includes.items():
        m = Path(name).stem
        modules.setdefault(m, set()).update(Path(h).stem for h in incs if Path(h).stem != m)
    cycle = find_cycle(modules)
    if cycle:
        via = []
        for a, b in itertools.pairwise(cycle):
            who = sorted(f for f in (f"{a}.c", f"{a}.h") if f"{b}.h" in includes.get(f, set()))
            via.append(f"{'/'.join(who)} includes {b}.h")
        errors.append("uses cycle (rule 2): " + " -> ".join(cycle) + " (" + "; ".join(via) + ")")

    edges = sum(len(v) for v in modules.values())
    summary = [f"{len(files)} files, {len(modules)} modules, {edges} uses between modules"]
    return errors, summary


def main(argv: list[str] | None = None) -> int:
    here = Path(__file__).resolve().parent
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--src", type=Path, default=here / "src")
    ap.add_argument("--gen", type=Path, default=here / "gen")
    args = ap.parse_args(argv)
    errors, summary = check(args.src, args.gen)
    for e in errors:
        print(f"check_layering: {e}", file=sys.stderr)
    if errors:
        return 1
    print(f"check_layering: OK ({'; '.join(summary)}: no include or uses cycle, no port header, "
          "no simulation frame in the core)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
