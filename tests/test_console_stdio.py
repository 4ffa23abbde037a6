"""The firmware's console on stdin/stdout: commands, replies, and garbage that must not hurt it."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
from crc import Calculator, Crc16
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb.hil.reference.circle import circle_from_readings
from ringclimb.hil.reference.ik import contour_check
from ringclimb.hil.reference.rotation import euler_zyx_deg
from ringclimb.hil.robot import UM, Robot

TYPED_TOL_UM = 2.0
CRC16 = Calculator(Crc16.IBM_3740)


def run_console(ringfw: Path, text: bytes, timeout: float = 30.0) -> list[str]:
    proc = subprocess.run(
        [str(ringfw), "--console", "stdio"], input=text, capture_output=True, timeout=timeout
    )
    assert proc.returncode == 0, proc.stderr.decode(errors="replace")
    return proc.stdout.decode("ascii").splitlines()


def test_help_and_unknown(ringfw: Path) -> None:
    out = run_console(ringfw, b"help\nbogus 1 2\n\n   \nIK 0 0 450 0 0 0\nhelp ik\nhelp nope\n")
    assert len(out) == 5
    assert out[0].startswith("ok commands: help ik fit ")
    assert out[1].startswith("err unknown command 'bogus'")
    assert out[2].startswith("err unknown command 'IK'")
    assert out[3] == "ok usage: ik <x_mm> <y_mm> <z_mm> <roll_deg> <pitch_deg> <yaw_deg>"
    assert out[4].startswith("err unknown command 'nope'")


def test_typed_poses_within_2um(ringfw: Path, robot: Robot) -> None:
    rng = np.random.default_rng(40)
    n = 3000
    xyz = np.round(
        np.concatenate([rng.uniform(-40, 40, (n, 2)), rng.uniform(330, 530, (n, 1))], 1), 3
    )
    ang = np.round(rng.uniform(-8, 8, (n, 3)), 4)
    lines = [
        f"ik {x:.3f} {y:.3f} {z:.3f} {a:.4f} {b:.4f} {c:.4f}"
        for (x, y, z), (a, b, c) in zip(xyz, ang, strict=True)
    ]
    out = run_console(ringfw, ("\n".join(lines) + "\n").encode())
    assert len(out) == n
    r = euler_zyx_deg(ang[:, 0], ang[:, 1], ang[:, 2])
    ref = contour_check(robot, xyz * 1e-3, r)
    n_ok = 0
    for i, line in enumerate(out):
        if line.startswith("ok legs_um="):
            legs = np.array([int(v) for v in line.split("=", 1)[1].split(",")])
            assert np.abs(legs - ref.lengths_m[i] / UM).max() <= TYPED_TOL_UM, line
            assert ref.code[i] == 0
            n_ok += 1
        else:
            assert line.startswith("err "), line
            assert ref.code[i] != 0 or ref.cond[i] > robot.cond_max / 1.12, (lines[i], line)
    assert n_ok > n // 10


def test_ik_errors_name_the_check_and_leg(ringfw: Path) -> None:
    out = run_console(
        ringfw,
        b"ik 0 0 300 0 0 0\nik 0 0 560 0 0 0\nik 150 0 400 0 0 0\nik 0 0 450 0 35 0\n"
        b"ik 0 0 450 0 0 90\n",
    )
    assert re.fullmatch(r"err leg_too_short leg=1 len_um=\d+ min_um=380000", out[0])
    assert re.fullmatch(r"err leg_too_long leg=1 len_um=\d+ max_um=580000", out[1])
    assert re.fullmatch(r"err joint_angle_[ab] leg=[1-6] max_deg=40\.000", out[2])
    assert re.fullmatch(r"err (joint_angle_[ab] leg=[1-6] max_deg=40\.000|leg_too_\w+ .*)", out[3])
    assert out[4].startswith("err "), out[4]


def test_fit_matches_reference(ringfw: Path, robot: Robot) -> None:
    rng = np.random.default_rng(41)
    d = np.round(rng.uniform(60, 220, (2000, 3)), 3)
    out = run_console(ringfw, "".join(f"fit {a} {b} {c}\n" for a, b, c in d).encode())
    ref = circle_from_readings(robot, d * 1e-3)
    for i, line in enumerate(out):
        m = re.fullmatch(r"ok dx_um=(-?\d+) dy_um=(-?\d+) r_um=(\d+)", line)
        assert m, line
        got = np.array([int(g) for g in m.groups()], float)
        want = np.array([ref.dx[i], ref.dy[i], ref.r[i]]) / UM
        assert np.abs(got - want).max() <= 1.0


def test_malformed_lines(ringfw: Path) -> None:
    cases = {
        b"ik 1 2 3\n": "err usage: ik",
        b"ik 1 2 3 4 5 x\n": "err bad_number arg=6",
        b"ik 1e3 0 450 0 0 0\n": "err bad_number arg=1",
        b"ik 0 0 2000.001 0 0 0\n": "err out_of_range arg=3",
        b"ik 0 0 450 0 0 1e9\n": "err bad_number arg=6",
        b"ik 0 0 450 0 0 99999\n": "err out_of_range arg=6",
        b"ik - 0 450 0 0 0\n": "err bad_number arg=1",
        b"ik 1.2.3 0 450 0 0 0\n": "err bad_number arg=1",
        b"fit 100 100\n": "err usage: fit",
        b"fit 100 100 19.999\n": "err reading_out_of_range sensor=3",
        b"fit 100 100 400.001\n": "err reading_out_of_range sensor=3",
        b"fit 190 340 340\n": "err degenerate",
        b"fit a b c\n": "err bad_number arg=1",
        b"a b c d e f g h i j\n": "err too_many_arguments",
        b"ik 0 0 450 0 0 0 \x01\n": "err bad_character",
        b"x" * 500 + b"\n": "err line_too_long max=120",
        b"help extra words\n": "err usage: help",
    }
    text = b"".join(cases)
    out = run_console(ringfw, text)
    assert len(out) == len(cases)
    for (inp, want), got in zip(cases.items(), out, strict=True):
        assert got.startswith(want), (inp[:40], got)


def test_line_editing_and_terminators(ringfw: Path) -> None:
    out = run_console(ringfw, b"fiX\x08t 140 140 140\r\nfit 140 140 1400\x7f\r\nhelp\rhelp")
    assert out[0] == "ok dx_um=0 dy_um=0 r_um=100000"
    assert out[1] == "ok dx_um=0 dy_um=0 r_um=100000"
    assert out[2].startswith("ok commands:")
    assert len(out) == 3  # an unterminated last line is not executed


@settings(max_examples=60, deadline=None)
@given(st.binary(min_size=0, max_size=4000))
def test_random_bytes_never_hurt_the_console(ringfw: Path, data: bytes) -> None:
    # the garbage may have switched machine mode on ("crc on"): leave it, then ask
    crc_off = b"crc off*%04X" % CRC16.checksum(b"crc off")
    out = run_console(ringfw, data + b"\n" + crc_off + b"\nfit 140 140 140\n")
    assert out[-1] == "ok dx_um=0 dy_um=0 r_um=100000"
    assert all(line.startswith(("ok", "err")) for line in out)
