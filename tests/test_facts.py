"""Each protocol fact has one definition; every copy agrees with it, and a changed definition
leaves no copy stale unnoticed.

- value tables and fault bits: ``protocol/ringclimb.dbc`` → ``firmware/gen/rc_proto_enums.h``,
  ``protocol/enums.py`` (generated), the console's names (``rc_node_*_name``, checked here);
- parameters: ``protocol/params.toml`` → ``firmware/gen/rc_params_table.h`` (generated),
  ``protocol.params`` / ``host.params`` (read at run time);
- struct layouts: the C headers → the ctypes structures of ``hil/`` (checked against the test
  library's layout table, ``firmware/test/rc_layout.c``).
"""

from __future__ import annotations

import ast
import ctypes as ct
import enum
import importlib
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from cantools.database.can.c_source import camel_to_snake_case

from ringclimb.hil.bindings.core import ROOT, Core
from ringclimb.host.params import PARAM_IDS
from ringclimb.host.seriallink import _CLAMP_NAMES
from ringclimb.host.telemetry import FaultReport, TelemetryDecoder
from ringclimb.protocol import generate as gen
from ringclimb.protocol.db import DBC_PATH, database
from ringclimb.protocol.enums import (
    SIGNAL_ENUMS,
    AckResult,
    ClampState,
    FaultBit,
    FaultCode,
    NodeState,
    RejectReason,
)
from ringclimb.protocol.params import PARAMS_PATH, ParamTableError, load_params, param_table

CC = shutil.which("cc") or shutil.which("gcc")
CORE_FLAGS = [
    "-std=c11", "-Wall", "-Wextra", "-Werror", "-Wconversion", "-Wshadow", "-Wdouble-promotion",
    "-Wundef", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wvla", "-ffreestanding",
    "-fno-builtin", "-nostdinc", "-isystem", str(ROOT / "firmware" / "include-freestanding"),
    f"-I{ROOT / 'firmware' / 'src'}", f"-I{ROOT / 'firmware' / 'gen'}", "-mgeneral-regs-only",
]


def _sites(message_signal: str) -> tuple[str, str]:
    message, signal = message_signal.split(".")
    return message, signal


# ---------------------------------------------------------------------- value tables


def test_every_value_table_has_a_c_and_python_name() -> None:
    tables = gen.value_tables(database())
    assert [t.spec.py_name for t in tables] == [s.py_name for s in gen.ENUMS]
    for table in tables:
        for base, signal in table.spec.signals:
            assert SIGNAL_ENUMS[(base, signal)].__name__ == table.spec.py_name


def test_value_table_ranges_accept_every_named_value() -> None:
    """A value added to a table must also be inside its signal's DBC range (the firmware checks
    received values with the generated ``*_is_in_range``); only the low end may exclude a value
    (HostCommand.Command does not accept NONE)."""
    for msg in database().messages:
        for sig in msg.signals:
            if sig.choices:
                values = sorted(int(k) for k in sig.choices)
                assert sig.maximum == values[-1], (msg.name, sig.name)
                assert sig.minimum is not None and values[0] <= sig.minimum, (msg.name, sig.name)


def test_c_constants_match_the_dbc(tmp_path: Path) -> None:
    """The firmware's constants (rc_proto.h) have the DBC's values, and equal cantools' CHOICE
    macros of every signal that carries the table (the core uses both)."""
    if CC is None:
        pytest.skip("no C compiler")
    db = database()
    lines = ['#include "rc_proto.h"', '#include "ringclimb.h"', ""]
    checked = 0
    for table in gen.value_tables(db):
        spec = table.spec
        lines.append(f"_Static_assert(sizeof({spec.c_type}) == sizeof(int), \"{spec.c_type}\");")
        for site in table.where:
            message, signal = _sites(site)
            sig = db.get_message_by_name(message).get_signal_by_name(signal)
            macro = (f"RINGCLIMB_{camel_to_snake_case(message).upper()}_"
                     f"{camel_to_snake_case(signal).upper()}")
            for value, name in sorted((int(k), str(v)) for k, v in sig.choices.items()):
                c = f"{spec.c_prefix}{name}"
                lines.append(f'_Static_assert({c} == {value}, "{c}");')
                choice = f"{macro}_{camel_to_snake_case(name).upper()}_CHOICE"
                lines.append(f'_Static_assert({c} == {choice}, "{c} {site}");')
                checked += 1
        if table.dense:
            n = len(table.values)
            lines.append(f'_Static_assert({spec.c_prefix}COUNT == {n}u, "{spec.c_prefix}COUNT");')
    for bit, name in gen.fault_bits(db):
        lines.append(f'_Static_assert(RC_FAULT_{name} == 1u << {bit}, "RC_FAULT_{name}");')
    src = tmp_path / "enums.c"
    src.write_text("\n".join(lines) + "\n", encoding="ascii")
    run = subprocess.run([CC, *CORE_FLAGS, "-fsyntax-only", str(src)], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    assert checked > 150


def test_fault_codes_have_names() -> None:
    """Every DBC fault code has a Python name and is reachable by it, also from a decoded frame."""
    db = database()
    decoder = TelemetryDecoder(db)
    for node in (1, 2):
        msg = db.get_message_by_name(f"FaultReport_N{node}")
        choices = msg.get_signal_by_name("Code").choices
        assert choices
        for value, name in ((int(k), str(v)) for k, v in choices.items()):
            assert FaultCode[name] == value and FaultCode(value).name == name
            values = {"Node": node, "Active": 1, "Code": value, "Count": 1, "Detail": 0}
            data = msg.encode(values, strict=True, scaling=False)
            (report,) = decoder.decode(msg.frame_id, bytes(data))
            assert isinstance(report, FaultReport) and report.code is FaultCode[name]
    assert {c.name for c in FaultCode} == {str(v) for v in choices.values()}


def test_fault_bits_match_the_dbc_comment() -> None:
    bits = gen.fault_bits(database())
    assert [(b, n) for b, n in bits] == [(m.value.bit_length() - 1, m.name) for m in FaultBit]


@pytest.mark.parametrize(("function", "enum_cls"), [
    ("rc_node_state_name", NodeState),
    ("rc_node_clamp_name", ClampState),
    ("rc_node_result_name", AckResult),
    ("rc_node_reject_name", RejectReason),
])
def test_console_names_cover_the_value_tables(core: Core, function: str,
                                              enum_cls: type[enum.IntEnum]) -> None:
    """The console's name tables (rc_node.c) name every value of their DBC table, in the words
    the host's console parser (host.seriallink) reads back, and nothing beyond it."""
    fn = getattr(core.lib, function)
    fn.restype, fn.argtypes = ct.c_char_p, [ct.c_int]
    for member in enum_cls:
        word = fn(int(member)).decode()
        parsed = _CLAMP_NAMES.get(word) if enum_cls is ClampState else None
        assert (parsed or enum_cls[word.upper()]) == member, (function, member, word)
    assert fn(len(enum_cls)) == b"?"


# ---------------------------------------------------------------------- parameters


def _layouts(core: Core) -> dict[str, tuple[int, dict[str, tuple[int, int]]]]:
    """C struct name → (sizeof, field → (offsetof, sizeof)), from the test library."""
    lib = core.lib
    lib.rc_layout_count.restype = ct.c_uint32
    lib.rc_layout_count.argtypes = []
    u32p, strp = ct.POINTER(ct.c_uint32), ct.POINTER(ct.c_char_p)
    lib.rc_layout_get.restype = ct.c_int
    lib.rc_layout_get.argtypes = [ct.c_uint32, strp, u32p, strp, u32p, u32p]
    out: dict[str, tuple[int, dict[str, tuple[int, int]]]] = {}
    t, f = ct.c_char_p(), ct.c_char_p()
    tsize, off, size = ct.c_uint32(), ct.c_uint32(), ct.c_uint32()
    args = (ct.byref(t), ct.byref(tsize), ct.byref(f), ct.byref(off), ct.byref(size))
    count = int(lib.rc_layout_count())
    for i in range(count):
        assert lib.rc_layout_get(i, *args) == 0
        assert t.value is not None and f.value is not None
        entry = out.setdefault(t.value.decode(), (tsize.value, {}))
        assert entry[0] == tsize.value
        entry[1][f.value.decode()] = (off.value, size.value)
    assert lib.rc_layout_get(count, *args) == -1
    return out


def test_firmware_parameter_table_is_params_toml(core: Core) -> None:
    """The compiled table (rc_params.c, generated header) holds exactly params.toml: read
    through rc_param_def with the C layout of rc_param_def_t."""
    lib = core.lib
    lib.rc_param_def.restype, lib.rc_param_def.argtypes = ct.c_void_p, [ct.c_int]
    lib.rc_param_find_id.restype, lib.rc_param_find_id.argtypes = ct.c_int, [ct.c_uint16]
    lib.rc_param_find_name.restype, lib.rc_param_find_name.argtypes = ct.c_int, [ct.c_char_p]
    _, fields = _layouts(core)["rc_param_def_t"]
    table = param_table()
    for p in table:
        addr = lib.rc_param_def(p.index)
        assert addr
        name = ct.c_char_p.from_address(addr + fields["name"][0]).value
        got = [ct.c_int32.from_address(addr + fields[k][0]).value for k in ("min", "max", "def")]
        assert (name, got) == (p.name.encode(), [p.min, p.max, p.default]), p
        assert lib.rc_param_find_id(p.id) == p.index
        assert lib.rc_param_find_name(p.name.encode()) == p.index
    assert lib.rc_param_def(len(table)) is None
    assert lib.rc_param_find_id(len(table) + 1) < 0


def test_host_parameter_ids_are_params_toml() -> None:
    assert {p.name: p.index + 1 for p in param_table()} == PARAM_IDS


def test_scenarios_set_only_known_parameters_in_range() -> None:
    from ringclimb.hil.sim.scenario import list_scenarios, load_scenario
    from ringclimb.hil.sim.simulation import firmware_params

    table = {p.name: p for p in param_table()}
    for name in list_scenarios():
        for key, value in firmware_params(load_scenario(name)).items():
            assert key in table, (name, key)
            assert table[key].min <= value <= table[key].max, (name, key, value)


def _params_text(**changes: str) -> str:
    text = PARAMS_PATH.read_text(encoding="utf-8")
    for old, new in changes.items():
        assert old in text
        text = text.replace(old, new, 1)
    return text


@pytest.mark.parametrize(("old", "new", "error"), [
    ('id = 5\nname = "step_um"', 'id = 6\nname = "step_um"', "ids are the position"),
    ("default = 30000", "default = 70000", "outside"),
    ('name = "step_um"\nmin = 5000\nmax = 60000\ndefault = 30000\nunit = "um"',
     'name = "step_um"\nmin = 5000\nmax = 60000\ndefault = 30000\nunit = "ms"', "the name says"),
    ('name = "leg_max_um"', 'name = "leg_min_um"', "defined twice"),
    ('doc = "smallest adaptive step"', 'doc = "smallest */ step"', "one line"),
    ("default = 380000", "default = 380000\nread_only = true", "unknown keys"),
])
def test_parameter_table_rules(tmp_path: Path, old: str, new: str, error: str) -> None:
    path = tmp_path / "params.toml"
    path.write_text(_params_text(**{old: new}), encoding="utf-8")
    with pytest.raises(ParamTableError, match=error):
        load_params(path)
    assert gen.main(["--check", "--params", str(path)]) == 2


# ---------------------------------------------------------------------- struct layouts


def _ctypes_structures() -> list[type[ct.Structure]]:
    """Every ctypes Structure defined under hil/ (found in the source, then imported)."""
    found: list[type[ct.Structure]] = []
    for path in sorted((ROOT / "hil").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef) and any(
                    isinstance(b, ast.Attribute) and b.attr == "Structure" for b in node.bases):
                module = "ringclimb." + ".".join(path.relative_to(ROOT).with_suffix("").parts)
                cls = getattr(importlib.import_module(module), node.name)
                assert issubclass(cls, ct.Structure), (module, node.name)
                found.append(cls)
    return found


def _c_name(cls: type) -> str:
    """``IkOutT`` → ``rc_ik_out_t`` (the bindings' naming of the C types they mirror)."""
    assert cls.__name__.endswith("T"), cls
    return "rc_" + re.sub(r"(?<!^)(?=[A-Z])", "_", cls.__name__[:-1]).lower() + "_t"


def test_ctypes_structures_match_c(core: Core) -> None:
    layouts = _layouts(core)
    structures = _ctypes_structures()
    assert len(structures) >= 4
    for cls in structures:
        name = _c_name(cls)
        assert name in layouts, f"{cls.__qualname__}: no {name} in firmware/test/rc_layout.c"
        size, fields = layouts[name]
        py_fields = [f[0] for f in cls._fields_]  # type: ignore[attr-defined]
        assert py_fields == sorted(fields, key=lambda f: fields[f][0]), name
        assert ct.sizeof(cls) == size, name
        for field in py_fields:
            desc = getattr(cls, field)
            assert (desc.offset, desc.size) == fields[field], (name, field)


# ---------------------------------------------------------------------- stale copies


def _edited_dbc(tmp_path: Path, old: str, new: str, count: int = -1) -> Path:
    text = DBC_PATH.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "ringclimb.dbc"
    path.write_text(text.replace(old, new, count), encoding="utf-8")
    return path


def test_check_catches_a_changed_value_table(tmp_path: Path) -> None:
    dbc = _edited_dbc(tmp_path, 'Code 23 "DUPLICATE_NODE"',
                      'Code 24 "NEW_FAULT" 23 "DUPLICATE_NODE"')
    dbc.write_text(dbc.read_text(encoding="utf-8").replace(
        "SG_ Code : 8|8@1+ (1,0) [0|23]", "SG_ Code : 8|8@1+ (1,0) [0|24]"), encoding="utf-8")
    stale = gen.stale(ROOT, dbc)
    assert {f"{gen.GEN_DIR}/rc_proto_enums.h", "protocol/enums.py",
            f"{gen.GEN_DIR}/ringclimb.h"} <= set(stale)
    assert gen.main(["--check", "--dbc", str(dbc)]) == 1
    files = gen.render(dbc)
    assert "RC_FC_NEW_FAULT = 24," in files[f"{gen.GEN_DIR}/rc_proto_enums.h"]
    assert "    NEW_FAULT = 24\n" in files["protocol/enums.py"]


def test_check_catches_a_changed_fault_bit(tmp_path: Path) -> None:
    dbc = _edited_dbc(tmp_path, "bit10 ESTOP;", "bit10 ESTOP, bit11 BRAKE;")
    assert set(gen.stale(ROOT, dbc)) >= {f"{gen.GEN_DIR}/rc_proto_enums.h", "protocol/enums.py"}
    assert "RC_FAULT_BRAKE = 1u << 11," in gen.render(dbc)[f"{gen.GEN_DIR}/rc_proto_enums.h"]


def test_check_catches_a_changed_parameter(tmp_path: Path) -> None:
    path = tmp_path / "params.toml"
    path.write_text(_params_text(**{"default = 30000": "default = 31000"}), encoding="utf-8")
    assert gen.stale(ROOT, params=path) == [f"{gen.GEN_DIR}/rc_params_table.h"]
    assert gen.main(["--check", "--params", str(path)]) == 1
    assert '"step_um", 5000, 60000, 31000)' in gen.render(params=path)[
        f"{gen.GEN_DIR}/rc_params_table.h"]


@pytest.mark.parametrize(("old", "new", "count", "error"), [
    # one node's copy of a table edited, not the other's
    ('VAL_ 82 Code 23 "DUPLICATE_NODE"', 'VAL_ 82 Code 23 "DUPLICATE_NODE_LOST"', 1,
     "differs from"),
    # a new value table that no enum names
    ('VAL_ 16 Target', 'VAL_ 161 Travel_um 0 "ZERO" ;\nVAL_ 16 Target', 1, "without names"),
    # a fault bit list that skips back
    ("bit9 WATCHDOG, bit10 ESTOP", "bit9 WATCHDOG, bit8 ESTOP", -1, "fault bits"),
])
def test_generator_refuses_inconsistent_tables(tmp_path: Path, old: str, new: str, count: int,
                                               error: str) -> None:
    dbc = _edited_dbc(tmp_path, old, new, count)
    with pytest.raises(gen.GenerateError, match=error):
        gen.render(dbc)
    assert gen.main(["--check", "--dbc", str(dbc)]) == 2
