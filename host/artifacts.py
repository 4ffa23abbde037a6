"""Where the compiled parts are: the firmware executable and the two shared libraries.

An installed package carries them in ``ringclimb/bin/`` (built at install time by the
Makefile's rules, see ``setup.py``); a checkout has them in ``build/host/`` after ``make
firmware``.  Each can be named explicitly (``ringclimb sim --fw PATH``) or through an
environment variable, which wins over both places:

========================  ===================  ===================================
file                      variable             what uses it
========================  ===================  ===================================
``ringfw``                ``RINGCLIMB_FW``     ``ringclimb node``, ``sim``, ``soak``
``libringcore.so``        ``RINGCLIMB_CORE``   the harness's ctypes bindings
``libplantgeo.so``        ``RINGCLIMB_PLANT_LIB``  the compiled plant of ``sim``
========================  ===================  ===================================
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import ringclimb

#: ``ringclimb/bin`` of an installed package
PACKAGE_BIN = Path(ringclimb.__file__).resolve().parent / "bin"
#: ``build/host`` of a checkout (``make firmware``)
CHECKOUT_BUILD = Path(__file__).resolve().parents[1] / "build" / "host"


@dataclass(frozen=True)
class Artifact:
    """One compiled part: its file name and the variable that overrides its path."""

    file: str
    env: str
    what: str


FIRMWARE = Artifact("ringfw", "RINGCLIMB_FW", "the firmware node executable")
CORE_LIB = Artifact("libringcore.so", "RINGCLIMB_CORE", "the firmware core library")
PLANT_LIB = Artifact("libplantgeo.so", "RINGCLIMB_PLANT_LIB", "the compiled plant")
ARTIFACTS = (FIRMWARE, CORE_LIB, PLANT_LIB)


def candidates(art: Artifact) -> list[Path]:
    """Where ``art`` is looked for, in order (the variable first when it is set)."""
    env = os.environ.get(art.env)
    places = [Path(env)] if env else []
    return [*places, PACKAGE_BIN / art.file, CHECKOUT_BUILD / art.file]


def locate(art: Artifact, explicit: Path | None = None) -> Path:
    """The path of ``art``: ``explicit`` when given, else its variable when set, else the first
    place that has it, else the package's place (so that the error names where it was
    expected)."""
    if explicit is not None:
        return explicit
    env = os.environ.get(art.env)
    if env:
        return Path(env)
    found = candidates(art)
    return next((p for p in found if p.exists()), found[0])


def missing_hint(art: Artifact) -> str:
    """What to do when ``art`` is missing (one line)."""
    return (f"{art.what} ({art.file}) is not built: reinstall with a C compiler and make "
            f"present (`ringclimb doctor` checks), run `make firmware` in a checkout, or set "
            f"{art.env}")
