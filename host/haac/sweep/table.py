"""DIR/runs.parquet: the rows of a sweep, always a whole table on disk.

The table's metadata holds the fingerprint of the code that made its rows
(haac.sweep.run.fingerprint); a rerun with other code does not add to it.

Rows are collected in memory and the table is rewritten every few seconds (and
at the end, on Ctrl-C too) into a temporary file that replaces runs.parquet in
one rename, so the file on disk is always a valid table: a crash loses at most
the rows of the last few seconds, never the table. A rerun reads it and skips
the runs it holds.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from haac.errors import HaacError, UsageError
from haac.outdir import DISK_FULL

ARROW_TYPES = {str: pa.string(), int: pa.int64(), float: pa.float64(), bool: pa.bool_()}


def made_by(path: Path) -> str | None:
    """The fingerprint in the metadata of the table at path ("" if none), None without a table."""
    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, pa.ArrowException):
        return None
    return meta.get(b"haac_fingerprint", b"").decode()


class RunTable:
    """The table at ``path`` with the given schema; ``done`` holds the run_ids it has.

    Parameters
    ----------
    path : Path
        runs.parquet; the runs it holds are read (UsageError if it is another sweep's).
    schema : pyarrow.Schema
        The table's columns.
    min_interval_s : float
        The least time between two rewrites of the file, s (more when a write is slow).
    fingerprint : str
        The code that makes rows (haac.sweep.run.fingerprint), kept in the file's metadata;
        a file made by other code is refused.
    """

    def __init__(self, path: Path, schema: pa.Schema, min_interval_s: float = 2.0, fingerprint: str = ""):
        self.path = Path(path)
        self.schema = schema.with_metadata({"haac_fingerprint": fingerprint})
        self.min_interval_s = min_interval_s
        self.parts: list[pa.Table] = []
        self.new: list[dict] = []
        self.done: set[str] = set()
        self.last_write = time.monotonic()
        self.write_cost_s = 0.0
        if self.path.exists():
            try:
                old = pq.read_table(self.path)
            except (OSError, pa.ArrowException) as e:
                raise UsageError(f"{self.path}: not a readable Parquet table ({e}); move it away to start again") \
                    from None
            if old.schema.names != schema.names:
                missing = sorted(set(schema.names) - set(old.schema.names))
                extra = sorted(set(old.schema.names) - set(schema.names))
                raise UsageError(f"{self.path}: holds a sweep with other columns (missing {missing}, extra {extra}):"
                                 " another spec? use another --out")
            made_by = (old.schema.metadata or {}).get(b"haac_fingerprint", b"").decode()
            if made_by != fingerprint:
                raise UsageError(f"{self.path}: made by another build of the SIL library or of the simulation "
                                 f"sources (fingerprint {made_by or 'none'}, now {fingerprint}): its rows could "
                                 "differ from new ones; use another --out, or move the table away")
            self.parts.append(old.cast(self.schema))
            self.done = set(old.column("run_id").to_pylist())

    def __len__(self) -> int:
        return sum(t.num_rows for t in self.parts) + len(self.new)

    def add(self, row: dict) -> None:
        """Add a finished run's row; the file is rewritten when the last write is old enough."""
        self.new.append(row)
        self.done.add(row["run_id"])
        if time.monotonic() - self.last_write >= max(self.min_interval_s, 20 * self.write_cost_s):
            self.write()

    def table(self) -> pa.Table:
        """All rows, the old table's and the new ones, as one table."""
        if self.new:
            self.parts.append(pa.Table.from_pylist(self.new, schema=self.schema))
            self.new = []
        if len(self.parts) > 1:
            self.parts = [pa.concat_tables(self.parts)]
        return self.parts[0] if self.parts else self.schema.empty_table()

    def write(self) -> None:
        """Replace the file with the whole table (atomic rename)."""
        t0 = time.monotonic()
        table = self.table()
        tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        try:
            pq.write_table(table, tmp)
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except OSError as e:
            try:
                tmp.unlink()
            except OSError:
                pass
            if e.errno in DISK_FULL:
                raise HaacError(f"{self.path}: cannot write the table: {e.strerror}") from None
            raise
        self.last_write = time.monotonic()
        self.write_cost_s = self.last_write - t0
