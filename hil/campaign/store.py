"""A campaign's records on disk: one flat record per run, written as the runs finish.

Records go to ``DIR/records/`` in numbered parts (``part-000001.parquet``, or ``.csv`` where
pyarrow is missing), each written whole under a temporary name and renamed, so a campaign that is
stopped at any moment leaves only complete parts.  :meth:`RecordStore.compact` joins them into
``DIR/records.parquet`` (``records.csv``) once the campaign is done.  Reading takes the
compacted file, then the parts in order; a run recorded again (an error re-run by ``--resume``)
counts as its last record.

A record holds scalars only: a list or table (a report's checks, its fault list, a soak run's
faults) is stored as its JSON text, so every part has the same kind of columns and the file reads
in any tool.  In the CSV form every cell is JSON text but strings, which are written as they are;
an empty cell is a missing value.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

Record = dict[str, Any]


def flat(value: Any) -> Any:
    """A record's value as a column can hold it: lists and tables as JSON text."""
    if isinstance(value, list | tuple | dict):
        return json.dumps(value, separators=(",", ":"))
    return value


def have_pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _csv_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, str):
        return v
    return json.dumps(v)


def _csv_value(text: str) -> Any:
    if text == "":
        return None
    try:
        v = json.loads(text)
    except ValueError:
        return text
    return v if isinstance(v, bool | int | float) else text


def _columns(records: list[Record]) -> list[str]:
    """Every column of ``records``, in the order they first appear."""
    columns: dict[str, None] = {}
    for r in records:
        columns |= dict.fromkeys(r)
    return list(columns)


def _table(records: list[Record]) -> Any:
    """An Arrow table of ``records``: a column per key of any record (a record without it has
    a missing value there), each column's type from all its values."""
    import pyarrow as pa

    return pa.table({c: pa.array([r.get(c) for r in records]) for c in _columns(records)})


class RecordStore:
    """The records of one campaign folder (module docstring)."""

    def __init__(self, out: Path, parquet: bool | None = None) -> None:
        self.out = out
        self.dir = out / "records"
        #: Parquet (pyarrow) or CSV; by default what is there, else Parquet when pyarrow is
        self.parquet = self._existing_format() if parquet is None else parquet
        if self.parquet is None:
            self.parquet = have_pyarrow()
        self._pending: list[Record] = []
        self._next = self._last_part() + 1

    @property
    def suffix(self) -> str:
        return ".parquet" if self.parquet else ".csv"

    @property
    def compacted(self) -> Path:
        return self.out / f"records{self.suffix}"

    def _existing_format(self) -> bool | None:
        for suffix, is_parquet in ((".parquet", True), (".csv", False)):
            if (self.out / f"records{suffix}").exists() or any(self.dir.glob(f"part-*{suffix}")):
                return is_parquet
        return None

    def _parts(self) -> list[Path]:
        return sorted(self.dir.glob(f"part-*{self.suffix}"))

    def _last_part(self) -> int:
        parts = self._parts()
        return int(parts[-1].stem.split("-")[1]) if parts else 0

    # ---------------------------------------------------------------- writing
    def add(self, record: Record) -> None:
        self._pending.append({k: flat(v) for k, v in record.items()})

    @property
    def pending(self) -> int:
        return len(self._pending)

    def flush(self) -> None:
        """Write what was added since the last flush as one part."""
        if not self._pending:
            return
        self.dir.mkdir(parents=True, exist_ok=True)
        path = self.dir / f"part-{self._next:06d}{self.suffix}"
        self._write(path, self._pending)
        self._next += 1
        self._pending = []

    def _write(self, path: Path, records: list[Record]) -> None:
        tmp = path.with_name(path.name + ".tmp")
        if self.parquet:
            import pyarrow.parquet as pq

            pq.write_table(_table(records), tmp)
        else:
            with tmp.open("w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=_columns(records))
                w.writeheader()
                for r in records:
                    w.writerow({k: _csv_cell(v) for k, v in r.items()})
        os.replace(tmp, path)

    # ---------------------------------------------------------------- reading
    def _read(self, path: Path) -> list[Record]:
        if self.parquet:
            import pyarrow.parquet as pq

            return list(pq.read_table(path).to_pylist())
        with path.open(newline="") as f:
            return [{k: _csv_value(v) for k, v in row.items()} for row in csv.DictReader(f)]

    def read(self) -> list[Record]:
        """Every run's last record, by run number."""
        by_run: dict[int, Record] = {}
        files = ([self.compacted] if self.compacted.exists() else []) + self._parts()
        for path in files:
            for r in self._read(path):
                by_run[int(r["run"])] = r
        return [by_run[k] for k in sorted(by_run)]

    def compact(self, records: Iterable[Record] | None = None) -> Path:
        """Join everything into one file (runs in order) and remove the parts."""
        self.flush()
        rows = [{k: flat(v) for k, v in r.items()}
                for r in (self.read() if records is None else records)]
        self._write(self.compacted, rows)
        for part in self._parts():
            part.unlink()
        if self.dir.exists() and not any(self.dir.iterdir()):
            self.dir.rmdir()
        return self.compacted


def json_field(record: Record, name: str) -> Any:
    """A list or table of a record (stored as JSON text), decoded."""
    v = record.get(name)
    if isinstance(v, str):
        try:
            return json.loads(v)
        except ValueError:
            return v
    return v


def finite(v: Any) -> float | None:
    """A number of a record as a float, None when missing or not finite."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        return None
    f = float(v)
    return f if math.isfinite(f) else None
