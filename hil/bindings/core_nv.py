"""ctypes add-on of :mod:`hil.core` for the non-volatile parameter store (``rc_nv.h``) over the
simulated flash of ``firmware/test/rc_batch_nv.c`` (erase and program byte by byte, with a power
cut after a given number of bytes)."""

from __future__ import annotations

import ctypes as ct
from dataclasses import dataclass

from ringclimb.hil.bindings.core import Core

RC_NV_BLANK = 1
RC_NV_ERR_IO = -50
RC_NV_ERR_NONE_VALID = -51
BANK_VALID, BANK_BLANK, BANK_BAD, BANK_IO = 0, 1, 2, 3


@dataclass(frozen=True)
class Boot:
    rc: int
    active: int
    seq: int
    banks: tuple[int, int]
    values: tuple[int, ...]


@dataclass(frozen=True)
class Table:
    ids: tuple[int, ...]
    defaults: tuple[int, ...]
    minima: tuple[int, ...]
    maxima: tuple[int, ...]


class NvSim:
    """Boot and write a two-bank store held in a Python bytearray."""

    def __init__(self, core: Core, bank_size: int) -> None:
        lib = core.lib
        p, i32, u32 = ct.c_void_p, ct.c_int32, ct.c_uint32
        for name, res, args in (
            ("rc_batch_nv_boot", ct.c_int, [p, u32, p, p, p]),
            ("rc_batch_nv_write", ct.c_int, [p, u32, p, i32, p]),
            ("rc_batch_nv_encode", ct.c_int, [u32, p, p, u32]),
            ("rc_batch_nv_table", ct.c_int, [p, p, p, p]),
        ):
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = res, args
        self.lib = lib
        self.bank_size = bank_size
        cols = [(ct.c_int32 * 64)() for _ in range(4)]
        n = lib.rc_batch_nv_table(*cols)
        self.n = n
        self.table = Table(*(tuple(c[:n]) for c in cols))

    def _values(self, values: tuple[int, ...] | list[int]) -> ct.Array[ct.c_int32]:
        if len(values) != self.n:
            raise ValueError(f"{self.n} values expected")
        return (ct.c_int32 * self.n)(*values)

    def boot(self, mem: bytearray) -> Boot:
        buf = (ct.c_uint8 * len(mem)).from_buffer(mem)
        vals = (ct.c_int32 * self.n)()
        info = (ct.c_int32 * 4)()
        seq = ct.c_uint32()
        rc = self.lib.rc_batch_nv_boot(buf, self.bank_size, vals, info, ct.byref(seq))
        return Boot(rc, info[1], seq.value, (info[2], info[3]), tuple(vals))

    def write(self, mem: bytearray, values: tuple[int, ...], budget: int = -1) -> tuple[int, int]:
        """(rc, bytes erased or programmed) of a write, the power failing after budget bytes."""
        buf = (ct.c_uint8 * len(mem)).from_buffer(mem)
        used = ct.c_int32()
        rc = self.lib.rc_batch_nv_write(buf, self.bank_size, self._values(values), budget,
                                        ct.byref(used))
        return rc, used.value

    def encode(self, seq: int, values: tuple[int, ...]) -> bytes:
        buf = (ct.c_uint8 * self.bank_size)()
        n = self.lib.rc_batch_nv_encode(seq & 0xFFFFFFFF, self._values(values), buf,
                                        self.bank_size)
        if n < 0:
            raise ValueError(f"encode failed: {n}")
        return bytes(buf[:n])
