"""Argument types of the command line: each checks a value before anything is sent or started
and says in one line what is wrong with it (``argparse`` turns the ``ArgumentTypeError`` into a
usage error, exit code 2)."""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Callable
from pathlib import Path

MAX_PORT = 65535


def _number(text: str, kind: type[int] | type[float], what: str) -> float:
    try:
        value = kind(text)
    except ValueError:
        noun = "an integer" if kind is int else "a number"
        raise argparse.ArgumentTypeError(f"{what} must be {noun}, not {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{what} must be a finite number, not {text!r}")
    return value


def positive_int(what: str) -> Callable[[str], int]:
    """An integer > 0 (``what`` names it in the message)."""
    def parse(text: str) -> int:
        value = int(_number(text, int, what))
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{what} must be positive, not {value}")
        return value
    parse.__name__ = what.replace(" ", "_")
    return parse


def non_negative_int(what: str) -> Callable[[str], int]:
    """An integer >= 0."""
    def parse(text: str) -> int:
        value = int(_number(text, int, what))
        if value < 0:
            raise argparse.ArgumentTypeError(f"{what} must be 0 or more, not {value}")
        return value
    parse.__name__ = what.replace(" ", "_")
    return parse


def positive_float(what: str) -> Callable[[str], float]:
    """A finite number > 0."""
    def parse(text: str) -> float:
        value = float(_number(text, float, what))
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{what} must be positive, not {text}")
        return value
    parse.__name__ = what.replace(" ", "_")
    return parse


def port_number(text: str) -> int:
    """A TCP port, 1..65535."""
    value = int(_number(text, int, "port"))
    if not 1 <= value <= MAX_PORT:
        raise argparse.ArgumentTypeError(f"port must be 1-{MAX_PORT}, not {value}")
    return value


def port_or_any(text: str) -> int:
    """A TCP port to listen on: 1..65535, or 0 for any free port."""
    value = int(_number(text, int, "port"))
    if not 0 <= value <= MAX_PORT:
        raise argparse.ArgumentTypeError(f"port must be 1-{MAX_PORT} (0: any free port), not "
                                         f"{value}")
    return value


def int_range(what: str, lo: int, hi: int) -> Callable[[str], int]:
    """An integer in lo..hi."""
    def parse(text: str) -> int:
        value = int(_number(text, int, what))
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{what} must be {lo}-{hi}, not {value}")
        return value
    parse.__name__ = what.replace(" ", "_")
    return parse


def _first_existing(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def writable_dir(text: str) -> Path:
    """A folder that exists and is writable, or can be created (not created here)."""
    if not text:
        raise argparse.ArgumentTypeError("the output folder must not be empty")
    path = Path(text)
    base = _first_existing(path)
    if base == path.absolute() and not base.is_dir():
        raise argparse.ArgumentTypeError(f"{text} exists and is not a folder")
    if not base.is_dir():
        raise argparse.ArgumentTypeError(f"cannot create folder {text}: {base} is not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"cannot write to {text}: {base} is not writable")
    return path


def writable_file(text: str) -> Path:
    """A file that can be written: it is writable, or its folder exists and is writable."""
    if not text:
        raise argparse.ArgumentTypeError("the file name must not be empty")
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder, not a file")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise argparse.ArgumentTypeError(f"cannot write to {text}")
        return path
    parent = path.absolute().parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"cannot create {text}: {parent} is not a writable "
                                         "folder")
    return path


def existing_path(text: str) -> Path:
    """A path that exists (a serial port, a file to read)."""
    path = Path(text)
    if not text or not path.exists():
        raise argparse.ArgumentTypeError(f"{text or '(empty)'} does not exist")
    return path
