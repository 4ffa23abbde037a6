"""The installed package: one import package ``ringclimb`` whose parts keep their folders
(``host/``, ``hil/``, ``protocol/``), its data files, and its entry points."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from importlib.metadata import version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the repository folder of each part of the package
PARTS = {"ringclimb": "ringclimb", "ringclimb.host": "host", "ringclimb.hil": "hil",
         "ringclimb.protocol": "protocol"}


def _child_env() -> dict[str, str]:
    """The environment without the test run's sanitizer preload."""
    env = dict(os.environ)
    for key in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS"):
        env.pop(key, None)
    return env


def _source_modules() -> set[str]:
    """Every module file of the package's folders, as its path inside the wheel."""
    out = set()
    for package, folder in PARTS.items():
        base = ROOT / folder
        prefix = package.replace(".", "/")
        for path in base.rglob("*.py"):
            rel = path.relative_to(base)
            if "__pycache__" in rel.parts:
                continue
            out.add(f"{prefix}/{rel.as_posix()}")
    return out


@pytest.mark.wheel
def test_the_sdist_builds_a_platform_wheel_with_the_compiled_parts(tmp_path: Path) -> None:
    """sdist → wheel, as ``pip install ringclimb-*.tar.gz`` does: the sdist carries the C sources
    and the Makefile, the wheel one package with every module, its data, the firmware and both
    libraries (built by the Makefile's rules), tagged for the platform."""
    code = ("import sys; from setuptools import build_meta; "
            "print(build_meta.build_sdist(sys.argv[1]))")
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300, env=_child_env(),
                          check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    sdist = tmp_path / proc.stdout.strip().splitlines()[-1]
    with tarfile.open(sdist) as tar:
        tar.extractall(tmp_path / "src", filter="data")
    (src,) = (tmp_path / "src").iterdir()
    for needed in ("Makefile", "mk/plant.mk", "firmware/src/rc_node.c", "firmware/gen/ringclimb.c",
                   "firmware/port/posix/main.c", "hil/plant/native/plantstep.c", "setup.py"):
        assert (src / needed).is_file(), needed
    out = tmp_path / "wheel"
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "--no-build-isolation",
         "--quiet", "-w", str(out)],
        capture_output=True, text=True, timeout=600, env=_child_env(), check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (wheel,) = out.glob("ringclimb-*.whl")
    assert wheel.name.endswith(f"-py3-none-{sysconfig.get_platform().replace('-', '_')}.whl")
    zf = zipfile.ZipFile(wheel)
    names = set(zf.namelist())
    top = {n.split("/", 1)[0] for n in names if ".dist-info/" not in n}
    assert top == {"ringclimb"}
    missing = _source_modules() - names
    assert not missing, f"modules not in the wheel (list their packages in pyproject): {missing}"
    assert "ringclimb/protocol/ringclimb.dbc" in names
    scenarios = {f"ringclimb/hil/scenarios/{p.name}"
                 for p in (ROOT / "hil" / "scenarios").glob("*.toml")}
    assert scenarios and scenarios <= names
    for name in ("ringfw", "libringcore.so", "libplantgeo.so"):
        info = zf.getinfo(f"ringclimb/bin/{name}")
        assert info.file_size > 10_000 and (info.external_attr >> 16) & stat.S_IXUSR, name
    entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    assert "ringclimb = ringclimb.cli:main" in zf.read(entry_points).decode()
    metadata = zf.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    requires = [ln.split(": ", 1)[1] for ln in metadata.splitlines()
                if ln.startswith("Requires-Dist: ")]
    base = {r.split(">")[0].split("=")[0].strip() for r in requires if "extra ==" not in r}
    assert base == {"pyserial", "python-can", "cantools", "crc"}
    assert any(r.startswith("numpy") and 'extra == "sim"' in r for r in requires)


def test_python_m_ringclimb_is_the_command_line() -> None:
    proc = subprocess.run([sys.executable, "-m", "ringclimb", "--version"], capture_output=True,
                          text=True, timeout=60, env=_child_env(), check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"ringclimb {version('ringclimb')}"


def test_the_parts_import_from_the_installed_package() -> None:
    import ringclimb
    import ringclimb.hil.sim.scenario
    import ringclimb.host.link
    import ringclimb.protocol.db

    assert ringclimb.__version__ == version("ringclimb")
    assert Path(ringclimb.host.link.__file__).parent == ROOT / "host"
    assert ringclimb.protocol.db.DBC_PATH.is_file()
    assert ringclimb.hil.sim.scenario.list_scenarios()


def test_the_modules_named_by_string_exist() -> None:
    """The command line's optional subcommands and the benchmarks are found by module name (a
    missing module would drop its subcommands silently)."""
    import importlib.util

    from ringclimb import cli
    from ringclimb.hil.bench.__main__ import BENCHES

    for spec in cli.OPTIONAL_REGISTRARS:
        module = spec.split(":")[0]
        assert importlib.util.find_spec(module) is not None, spec
    for name, module in BENCHES.items():
        assert importlib.util.find_spec(module) is not None, (name, module)
