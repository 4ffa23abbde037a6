"""The firmware core's layering (firmware/check_layering.py, also run by `make firmware`): no
include cycle, no uses cycle between modules, no port header, no simulation frame; and the check
itself fails on each of those."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ringclimb.hil.bindings.core import ROOT

CHECK = ROOT / "firmware" / "check_layering.py"
SRC = ROOT / "firmware" / "src"
GEN = ROOT / "firmware" / "gen"


def run_check(src: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(CHECK), "--src", str(src), "--gen", str(GEN)],
                          capture_output=True, text=True, check=False)


@pytest.fixture
def core_copy(tmp_path: Path) -> Path:
    dst = tmp_path / "src"
    shutil.copytree(SRC, dst)
    return dst


def add_include(path: Path, header: str) -> None:
    text = path.read_text()
    first = text.index("#include")
    path.write_text(f'{text[:first]}#include "{header}"\n{text[first:]}')


def test_the_core_passes() -> None:
    r = run_check(SRC)
    assert r.returncode == 0, r.stderr
    assert "check_layering: OK" in r.stdout


def test_node_uses_ring_and_not_the_reverse() -> None:
    """rc_node includes rc_ring.h; nothing of rc_ring includes rc_node.h."""
    assert '#include "rc_ring.h"' in (SRC / "rc_node.h").read_text()
    for f in ("rc_ring.c", "rc_ring.h"):
        assert '"rc_node.h"' not in (SRC / f).read_text(), f


def test_ring_source_including_the_node_header_is_a_uses_cycle(core_copy: Path) -> None:
    add_include(core_copy / "rc_ring.c", "rc_node.h")
    r = run_check(core_copy)
    assert r.returncode == 1
    assert "uses cycle" in r.stderr
    assert "rc_ring.c includes rc_node.h" in r.stderr


def test_a_cycle_through_three_modules_is_found(core_copy: Path) -> None:
    add_include(core_copy / "rc_bus.c", "rc_console.h")  # console -> node -> bus -> console
    r = run_check(core_copy)
    assert r.returncode == 1
    assert "uses cycle" in r.stderr and "rc_console" in r.stderr


def test_a_header_include_cycle_is_found(core_copy: Path) -> None:
    add_include(core_copy / "rc_types.h", "rc_proto.h")
    r = run_check(core_copy)
    assert r.returncode == 1
    assert "include cycle" in r.stderr


def test_a_commented_out_include_does_not_count(core_copy: Path) -> None:
    ring = core_copy / "rc_ring.c"
    ring.write_text('/* #include "rc_node.h" */\n// #include "rc_node.h"\n' + ring.read_text())
    assert run_check(core_copy).returncode == 0


def test_a_port_header_in_the_core_is_refused(core_copy: Path) -> None:
    add_include(core_copy / "rc_node.c", "rc_sim_io.h")
    r = run_check(core_copy)
    assert r.returncode == 1
    assert 'includes "rc_sim_io.h"' in r.stderr


def test_a_simulation_frame_in_the_core_is_refused(core_copy: Path) -> None:
    node = core_copy / "rc_node.c"
    use = "\nstatic const unsigned rc_x = RINGCLIMB_SIM_TICK_FRAME_ID;\n"
    node.write_text(node.read_text() + use)
    r = run_check(core_copy)
    assert r.returncode == 1
    assert "RINGCLIMB_SIM_TICK_FRAME_ID" in r.stderr
