"""Parameter names and their CAN ids (ParamRequest.ParamId).

The table is ``protocol/params.toml`` (read by :mod:`protocol.params`), the same file the
firmware's table is generated from; ``PARAM_IDS`` is its name → id map.  The second half reads
and writes the records of a node's non-volatile parameter store (``firmware/src/rc_nv.h``),
independently of the firmware: ``tests/test_nv_params.py`` checks the two agree byte for byte.
"""

from __future__ import annotations

import struct

from crc import Calculator, Crc16

from ringclimb.protocol.params import param_ids

PARAM_IDS: dict[str, int] = param_ids()


def param_id(param: int | str, table: dict[str, int] | None = None) -> int:
    """Resolve a parameter given by name or id (a number in decimal or 0x hex also works)."""
    if isinstance(param, int):
        pid = param
    else:
        text = param.strip()
        table = PARAM_IDS if table is None else table
        if text in table:
            return table[text]
        try:
            pid = int(text, 0)
        except ValueError:
            raise KeyError(f"unknown parameter {param!r}") from None
    if not 0 <= pid <= 0xFFFF:
        raise KeyError(f"parameter id {pid} outside 0..65535")
    return pid


def param_name(pid: int, table: dict[str, int] | None = None) -> str:
    """Name of a parameter id, or the id as text when unknown."""
    table = PARAM_IDS if table is None else table
    for name, value in table.items():
        if value == pid:
            return name
    return str(pid)


# -- the node's non-volatile parameter store (firmware/src/rc_nv.h, docs/nv-params.md) --------
# A store is two banks; the POSIX port keeps them in one file of NV_FILE_SIZE bytes.

NV_MAGIC = b"RCNV"
NV_COMMIT = b"RCNVDONE"
NV_VERSION = 1
NV_HEADER_LEN = 12
NV_ENTRY_LEN = 6
NV_FILE_BANK_SIZE = 4096
NV_FILE_SIZE = 2 * NV_FILE_BANK_SIZE
_CRC16 = Calculator(Crc16.IBM_3740)


def nv_record_len(n: int) -> int:
    """Bytes of a record of n entries, commit marker included."""
    return ((NV_HEADER_LEN + NV_ENTRY_LEN * n + 2 + 7) & ~7) + len(NV_COMMIT)


def nv_record(seq: int, values: dict[int, int]) -> bytes:
    """The record of a set (parameter id -> value) with sequence number seq."""
    body = NV_MAGIC + struct.pack("<BBHI", NV_VERSION, 0, len(values), seq & 0xFFFFFFFF)
    body += b"".join(struct.pack("<Hi", pid, v) for pid, v in values.items())
    body += struct.pack("<H", _CRC16.checksum(body))
    pad = nv_record_len(len(values)) - len(NV_COMMIT) - len(body)
    return body + b"\xff" * pad + NV_COMMIT


def nv_decode_bank(bank: bytes) -> tuple[int, dict[int, int]] | None:
    """(seq, id -> value) of a valid record, else None (the value checks are the firmware's)."""
    if len(bank) < nv_record_len(0) or bank[:4] != NV_MAGIC:
        return None
    version, zero, n, seq = struct.unpack_from("<BBHI", bank, 4)
    end = nv_record_len(n)
    if version != NV_VERSION or zero != 0 or end > len(bank):
        return None
    body = NV_HEADER_LEN + NV_ENTRY_LEN * n
    if bank[end - len(NV_COMMIT):end] != NV_COMMIT:
        return None
    if struct.unpack_from("<H", bank, body)[0] != _CRC16.checksum(bank[:body]):
        return None
    entries = (struct.unpack_from("<Hi", bank, NV_HEADER_LEN + NV_ENTRY_LEN * k) for k in range(n))
    return seq, dict(entries)


def nv_seq_newer(a: int, b: int) -> bool:
    """a is newer than b modulo 2^32."""
    return 1 <= (a - b) % (1 << 32) <= 0x7FFFFFFE


def nv_read_store(data: bytes, bank_size: int = NV_FILE_BANK_SIZE) -> dict[str, int] | None:
    """The set a node would boot from a store (names -> values; None: no valid bank).

    Parameters missing from the record keep the firmware's defaults (not known here), so only
    the stored ones are returned."""
    if len(data) != 2 * bank_size:
        raise ValueError(f"a parameter store is {2 * bank_size} bytes, not {len(data)}")
    banks = [nv_decode_bank(data[k * bank_size:(k + 1) * bank_size]) for k in (0, 1)]
    pick = banks[0]
    if banks[1] is not None and (pick is None or nv_seq_newer(banks[1][0], pick[0])):
        pick = banks[1]
    if pick is None:
        return None
    return {param_name(pid): v for pid, v in pick[1].items()}
