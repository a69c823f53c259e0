"""A study's results table (``results.parquet``): written whole and atomically, read strictly.

Only a run that finished on a worker is a row: it carries ``worker_pid``, the process that ran it.  A run
lost to the cluster (its worker killed, paused past the stall timeout, its future cancelled) never
becomes a row, so the same command runs it again.  A row of an older table without ``worker_pid`` (how
such losses used to be stored) is not a result either: it is left out when the table is read, and rerun.

A file that is not such a table (corrupt, truncated, empty, another program's Parquet, a folder in its
place) is an ``OutputError`` naming the file and what to do; it is never overwritten.  A temporary table
of a write that was killed (``.results.parquet.heavyarm-tmp-<pid>-<hex>``) is removed by the next
write once its process is gone.
"""
from __future__ import annotations

import io
import os
from pathlib import Path

from heavyarm.diagrams.output import TMP_TAG, OutputError, stale_temporaries

REQUIRED = ("id", "controller", "success", "message")   # columns every results table has


def _temp_name(path: Path) -> Path:
    return path.with_name(f".{path.name}{TMP_TAG}{os.getpid()}-{os.urandom(4).hex()}")


def remove_stale_tables(path: Path) -> list[Path]:
    """Removes the temporary siblings of ``path`` whose writing process no longer runs; returns them.
    (In a study's own folder every such file is ours: ``prepare_folder`` marked the folder first.)"""
    removed = [p for p in stale_temporaries(Path(path)) if p.is_file()]
    for p in removed:
        p.unlink(missing_ok=True)
    return removed


def replace_file(path: Path, data: bytes) -> None:
    """Writes ``data`` to ``path`` through a temporary sibling, fsync and ``os.replace``."""
    path = Path(path)
    if path.is_dir() and not path.is_symlink():
        raise OutputError(f"{path}: is a folder; move it away (it was not touched)")
    tmp = _temp_name(path)
    try:
        with open(tmp, "xb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def table_of(rows: list[dict]):
    """A pyarrow Table of rows (the union of their columns, a missing value null)."""
    import pyarrow as pa
    keys = []
    for r in rows:
        keys.extend(k for k in r if k not in keys)
    return pa.Table.from_pylist([{k: r.get(k) for k in keys} for r in rows])


def write_table(path: Path, rows: list[dict]) -> None:
    """Writes ``rows`` as Parquet to ``path`` atomically (a reader sees the old table or the new one),
    each page with its CRC, which ``read_table`` checks: a damaged table is refused, never read wrong."""
    import pyarrow.parquet as pq
    buf = io.BytesIO()
    pq.write_table(table_of(rows), buf, write_page_checksum=True)
    replace_file(Path(path), buf.getvalue())


def _refuse(path: Path, why: str) -> OutputError:
    return OutputError(f"{path}: {why}; it was not touched: move it away (or delete it) to start the study "
                       "over, or give another --out")


def read_table(path) -> list[dict]:
    """Every stored row of a results table (``[]`` if there is none); OutputError if it is not one."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    path = Path(path)
    if path.is_dir():
        raise _refuse(path, "is a folder, not a results table")
    try:        # one open and one read: a table replaced meanwhile is read whole, old or new
        data = path.read_bytes()
    except FileNotFoundError:
        return []
    except OSError as exc:
        raise _refuse(path, f"cannot be read ({exc.strerror or exc})") from None
    if not data:
        raise _refuse(path, "is empty, not a results table")
    try:
        # read here, in this thread (pq.read_table's dataset scan lets a pool thread drop the last
        # hold of the buffer later, which at interpreter exit aborts the process: 3 exits in 30)
        # and every page's CRC checked (a table written before they were has none, and is read as it is)
        with pq.ParquetFile(pa.BufferReader(data), page_checksum_verification=True) as parquet:
            table = parquet.read(use_threads=False)
    except Exception as exc:   # noqa: BLE001 (pyarrow raises several kinds for a damaged file)
        why = " ".join(str(exc).split())[:120]
        raise _refuse(path, f"is not a readable Parquet table ({why})") from None
    missing = [c for c in REQUIRED if c not in table.column_names]
    if missing:
        raise _refuse(path, f"is not a heavyarm results table (no column {missing[0]!r})")
    return table.to_pylist()


def read_rows(path) -> list[dict]:
    """The results of a table: its rows that finished on a worker (those with a ``worker_pid``)."""
    return [r for r in read_table(path) if r.get("worker_pid") is not None]
