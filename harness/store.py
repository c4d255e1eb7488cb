"""The results store: SQLite in WAL mode, one row per finished run, one transaction per run.

Only the coordinating process writes it. It is the only hand-over between running and reporting: everything a
report needs (key fields, parameters, values, checkpoints, curves, metrics, versions) is in the rows.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import socket
import sqlite3
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from harness.errors import HarnessError

if TYPE_CHECKING:
    import pandas as pd

COLUMNS = {  # name -> SQLite type; JSON columns hold lists or dicts
    "digest": "TEXT PRIMARY KEY",
    "label": "TEXT",
    "optimizer": "TEXT",
    "params": "JSON",
    "problem": "TEXT",
    "dim": "INTEGER",
    "budget": "INTEGER",
    "iterations": "INTEGER",
    "run": "INTEGER",
    "master_seed": "INTEGER",
    "target_stop": "INTEGER",
    "restart": "INTEGER",
    "seed": "JSON",
    "status": "TEXT",
    "message": "TEXT",
    "evaluations": "INTEGER",
    "stopped": "TEXT",
    "best_value": "REAL",
    "f_opt": "REAL",
    "error": "REAL",
    "checkpoints": "JSON",
    "curve": "JSON",
    "best_x": "JSON",
    "out_of_bounds": "INTEGER",
    "nonfinite": "INTEGER",
    "restarts": "INTEGER",
    "metrics": "JSON",
    "wall_time": "REAL",
    "versions": "JSON",
    "finished_at": "TEXT",
    "code": "JSON",
    "origin": "TEXT",
}
JSON_COLUMNS = [c for c, t in COLUMNS.items() if t == "JSON"]
# Columns that differ between two otherwise identical runs (when and how fast they ran).
TIMING_COLUMNS = ["wall_time", "finished_at"]

SWEEP_COLUMNS = {
    "id": "INTEGER PRIMARY KEY AUTOINCREMENT",
    "name": "TEXT",
    "spec_hash": "TEXT",
    "spec": "TEXT",
    "executor": "TEXT",
    "workers": "INTEGER",
    "versions": "JSON",
    "planned": "INTEGER",
    "skipped": "INTEGER",
    "completed": "INTEGER",
    "failed": "INTEGER",
    "status": "TEXT",
    "started_at": "TEXT",
    "finished_at": "TEXT",
    "stale_kept": "JSON",
}


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _encode(value: Any) -> Any:
    return json.dumps(value, allow_nan=True) if value is not None else None


def _real(value: Any) -> Any:
    # SQLite stores NaN as NULL; +inf (a run that never saw a finite value) is kept.
    return None if isinstance(value, float) and math.isnan(value) else value


class Store:
    """A results database at ``path`` (created with its folder when missing)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.db = sqlite3.connect(self.path, timeout=30)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")
            with self.db:
                cols = ", ".join(f"{c} {t.replace('JSON', 'TEXT')}" for c, t in COLUMNS.items())
                self.db.execute(f"CREATE TABLE IF NOT EXISTS runs ({cols})")
                cols = ", ".join(f"{c} {t.replace('JSON', 'TEXT')}" for c, t in SWEEP_COLUMNS.items())
                self.db.execute(f"CREATE TABLE IF NOT EXISTS sweeps ({cols})")
                for table, columns in (("runs", COLUMNS), ("sweeps", SWEEP_COLUMNS)):  # a store made earlier
                    have = {row[1] for row in self.db.execute(f"PRAGMA table_info({table})")}
                    for c in columns.keys() - have:
                        kind = columns[c].replace("JSON", "TEXT")  # INTEGER keeps its numbers as numbers
                        self.db.execute(f"ALTER TABLE {table} ADD COLUMN {c} {kind}")
        except sqlite3.DatabaseError as exc:
            raise HarnessError(f"cannot open results store {str(self.path)!r}: {exc}") from None

    def close(self) -> None:
        self.db.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def put(self, row: dict[str, Any]) -> None:
        """Write one finished run (replacing a failed attempt with the same key) in its own transaction."""
        self.put_many([row])

    def put_many(self, rows: list[dict[str, Any]]) -> None:
        """Write runs in one transaction (rows without an ``origin`` were computed here)."""
        marks = ", ".join("?" for _ in COLUMNS)
        rows = [{"origin": "computed", **r} for r in rows]
        values = [
            [_encode(r.get(c)) if c in JSON_COLUMNS else _real(r.get(c)) for c in COLUMNS] for r in rows
        ]
        with self.db:
            self.db.executemany(
                f"INSERT OR REPLACE INTO runs ({', '.join(COLUMNS)}) VALUES ({marks})", values
            )

    def cells(self) -> set[tuple[str, str, str, int, int]]:
        """(origin, label, problem, dim, budget) of every stored run."""
        rows = self.db.execute(
            "SELECT DISTINCT COALESCE(origin, 'computed'), label, problem, dim, budget FROM runs"
        )
        return set(rows)

    def statuses(self) -> dict[str, str]:
        """Digest -> status of every stored run."""
        return dict(self.db.execute("SELECT digest, status FROM runs"))

    def codes(self) -> dict[str, tuple[str, Any]]:
        """Digest -> (label, code identity) of every stored run (None for a run stored without one)."""
        rows = self.db.execute("SELECT digest, label, code FROM runs")
        return {d: (label, json.loads(c) if c else None) for d, label, c in rows}

    def count(self) -> int:
        return self.db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]

    def runs(
        self, where: str = "", args: Iterable[Any] = (), decode: Iterable[str] = JSON_COLUMNS
    ) -> pd.DataFrame:
        """Every run (optionally filtered by an SQL condition) as a DataFrame, the JSON columns in ``decode``
        decoded (the others keep their stored JSON text)."""
        import pandas as pd  # here: the sweep's workers import this module, and never need pandas

        condition = f"WHERE {where}" if where else ""
        query = f"SELECT * FROM runs {condition} ORDER BY label, problem, dim, run, digest"
        df = pd.read_sql_query(query, self.db, params=tuple(args))
        for c in decode:
            df[c] = [json.loads(v) if isinstance(v, str) else None for v in df[c]]
        df["target_stop"] = df["target_stop"].astype(bool)
        return df

    def start_sweep(self, **fields: Any) -> int:
        fields = {**fields, "started_at": now(), "status": "running"}
        fields = {k: _encode(v) if k in ("versions", "stale_kept") else v for k, v in fields.items()}
        with self.db:
            cur = self.db.execute(
                f"INSERT INTO sweeps ({', '.join(fields)}) VALUES ({', '.join('?' for _ in fields)})",
                list(fields.values()),
            )
        return int(cur.lastrowid)

    def finish_sweep(self, sweep_id: int, **fields: Any) -> None:
        fields = {**fields, "finished_at": now()}
        fields = {k: _encode(v) if k in ("versions", "stale_kept") else v for k, v in fields.items()}
        with self.db:
            self.db.execute(
                f"UPDATE sweeps SET {', '.join(f'{k} = ?' for k in fields)} WHERE id = ?",
                [*fields.values(), sweep_id],
            )

    def sweeps(self) -> pd.DataFrame:
        import pandas as pd

        return pd.read_sql_query("SELECT * FROM sweeps ORDER BY id", self.db)


@contextmanager
def sweep_lock(path: str | Path) -> Iterator[None]:
    """Hold the store at ``path`` for one sweep: a second sweep on it stops with one line naming the holder.

    The lock is an ``flock`` on ``<store>.lock``, which the system releases when its process ends in any
    way (a ``kill -9`` included), so a dead holder never blocks the next sweep; the file only tells who
    holds it.
    """
    lock_path = Path(f"{path}.lock")
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            try:
                holder = json.loads(os.pread(fd, 4096, 0) or b"{}")
            except ValueError:
                holder = {}
            who = ", ".join(f"{k} {holder.get(k, '?')}" for k in ("pid", "host", "started"))
            raise HarnessError(
                f"results store {str(path)!r} is in use by another sweep ({who}); "
                "wait for it to finish or stop it"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(
            fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started": now()}).encode(), 0
        )
        yield
    finally:
        os.close(fd)  # releases the lock


def export(store: Store, out: str | Path, fmt: str) -> Path:
    """Write every run to ``out`` as Parquet (lists kept as lists) or CSV (lists and dicts as JSON)."""
    if fmt not in ("parquet", "csv"):
        raise HarnessError(f"unknown export format {fmt!r} (valid: csv, parquet)")
    # Heterogeneous dicts make no Parquet column type, and CSV has no lists: they stay the stored JSON text.
    df = store.runs(decode=("checkpoints", "curve", "best_x") if fmt == "parquet" else ())
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "parquet":
        df.to_parquet(out, index=False)
    else:
        df.to_csv(out, index=False)
    return out
