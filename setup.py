"""The compiled parts of the package, built at install time by the Makefile's own rules.

Everything else about the package is in ``pyproject.toml``.  Building a wheel (``pip install
PATH``, ``pip install ringclimb-*.tar.gz``, ``pip wheel``) runs ``make firmware-host`` with the
build folder under setuptools' temporary folder and puts ``ringfw``, ``libringcore.so`` and
``libplantgeo.so`` into ``ringclimb/bin/`` of the wheel, which is then tagged for this platform.
The Makefile stays the one definition of the compiler flags.  Without ``make`` or a C compiler
the wheel is built without them (a warning says so; ``ringclimb doctor`` tells what is missing)
unless ``RINGCLIMB_NATIVE=require``.  An editable install (``make venv``) builds nothing: it
uses the checkout's ``build/host``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

ROOT = Path(__file__).resolve().parent
NATIVE = ("ringfw", "libringcore.so", "libplantgeo.so")


def _missing_tools() -> list[str]:
    cc = os.environ.get("CC", "cc")
    return [tool for tool in ("make", cc) if shutil.which(tool) is None]


class BuildPyWithNative(build_py):
    """build_py, then the firmware and the libraries into ``ringclimb/bin``."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        missing = _missing_tools()
        if missing:
            msg = (f"ringclimb: {' and '.join(missing)} not found: the firmware and the compiled "
                   "plant are not built (install a C compiler and make, then reinstall)")
            if os.environ.get("RINGCLIMB_NATIVE") == "require":
                raise SystemExit(msg)
            print(f"WARNING: {msg}", file=sys.stderr)
            return
        tmp = Path(self.get_finalized_command("build").build_temp).resolve() / "native"
        jobs = str(os.cpu_count() or 1)
        cmd = ["make", "-C", str(ROOT), "--no-print-directory", "-j", jobs, f"BUILD={tmp}",
               f"PYTHON_SYS={sys.executable}", "firmware-host"]
        print(" ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True)
        dest = Path(self.build_lib) / "ringclimb" / "bin"
        dest.mkdir(parents=True, exist_ok=True)
        for name in NATIVE:
            shutil.copy2(tmp / "host" / name, dest / name)


class BinaryDistribution(Distribution):
    """The wheel holds executables and shared libraries: a platform wheel."""

    def has_ext_modules(self) -> bool:
        return True


class PlatformWheel(bdist_wheel):
    """Tagged for the platform only: no Python extension, so any Python 3 of it."""

    def get_tag(self) -> tuple[str, str, str]:
        _python, _abi, plat = super().get_tag()
        return "py3", "none", plat


setup(distclass=BinaryDistribution,
      cmdclass={"build_py": BuildPyWithNative, "bdist_wheel": PlatformWheel})
