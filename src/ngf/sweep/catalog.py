"""The results catalog: ``DIR/catalog.sqlite``, one row per case, keyed by its hash.

Only the client process writes (workers return records); every status change is one
transaction, in WAL mode, so an interruption at any moment leaves each row in a valid state:
``pending`` / ``running`` / ``done`` / ``failed`` (with its reason). A ``running`` row is
what an interruption leaves behind; :meth:`Catalog.recover` turns it back into ``pending``
(or ``done`` if its ``done.json`` was written). A ``done`` row is never changed again, unless
its files are gone from the disk (then it is ``pending``: the results on disk are the truth).

The catalog is an index of the case folders, which hold the results: a damaged (truncated,
malformed), missing or foreign catalog (one copied from another sweep's folder: its
``folder_id`` differs from ``DIR/.catalog-id``) is refused with an :class:`InputError`
naming the file and the remedy, ``ngf sweep rebuild DIR`` (:func:`ngf.sweep.repair.rebuild`),
which rebuilds it from the ``done.json`` files. The sweep specs a catalog has registered are
kept beside it (``DIR/specs/``) so a rebuild can list the unfinished cases as ``pending``.
"""

from __future__ import annotations

import csv
import errno
import hashlib
import json
import sqlite3
import uuid
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

from ..errors import InputError, storage_error

FILENAME = "catalog.sqlite"
ID_FILE = ".catalog-id"
STATUSES = ("pending", "running", "done", "failed")
REBUILD = "run `ngf sweep rebuild {out}` (it rebuilds the catalog from the case folders: every finished case is kept)"

def case_dir(out: str | Path, case_hash: str) -> Path:
    """Where a case's files go: ``DIR/cases/<hash>/``."""
    return Path(out) / "cases" / case_hash


def now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


SCHEMA = """
CREATE TABLE IF NOT EXISTS cases (
    case_hash   TEXT PRIMARY KEY,
    sweep       TEXT NOT NULL,
    kind        TEXT NOT NULL,
    ladder      TEXT NOT NULL,
    position    INTEGER NOT NULL,
    label       TEXT NOT NULL,
    params      TEXT NOT NULL,
    config      TEXT NOT NULL,
    ngf_version TEXT NOT NULL,
    status      TEXT NOT NULL CHECK (status IN ('pending', 'running', 'done', 'failed')),
    reason      TEXT,
    attempts    INTEGER NOT NULL DEFAULT 0,
    start       TEXT,
    seconds     REAL,
    scalars     TEXT,
    timings     TEXT,
    provenance  TEXT,
    result_dir  TEXT,
    files       TEXT,
    worker      TEXT,
    created_at  TEXT NOT NULL,
    started_at  TEXT,
    finished_at TEXT
);
CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS sweeps (
    name       TEXT NOT NULL,
    spec       TEXT NOT NULL,
    started_at TEXT NOT NULL
);
"""


def catalog_error(out: Path, problem: str) -> InputError:
    """The one message for a catalog that cannot be used: the file, what is wrong, the remedy."""
    return InputError("catalog", str(Path(out) / FILENAME), f"{problem}; {REBUILD.format(out=out)}")


def finished_on_disk(out: str | Path) -> list[Path]:
    """Every ``done.json`` under ``DIR/cases`` (the finished cases, whatever the catalog says)."""
    return sorted((Path(out) / "cases").rglob("done.json"))


class Catalog:
    """``DIR/catalog.sqlite``, checked on opening (readable, of this folder); ``create``: a
    missing catalog is created (refused if finished cases exist: they need a rebuild)."""

    def __init__(self, out: str | Path, create: bool = True, rebuilding: bool = False):
        self.out = Path(out)
        self.path = self.out / FILENAME
        if not self.path.exists():
            found = finished_on_disk(self.out)
            if not create or (found and not rebuilding):
                raise catalog_error(self.out, f"missing, and {len(found)} finished cases are in {self.out / 'cases'}"
                                    if found else "missing (not a sweep directory?)")
        self.out.mkdir(parents=True, exist_ok=True)
        try:
            self.db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            self.db.row_factory = sqlite3.Row
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=FULL")
            self.db.executescript(SCHEMA)
            check = [r[0] for r in self.db.execute("PRAGMA quick_check").fetchall()]
            if check != ["ok"]:
                raise sqlite3.DatabaseError("; ".join(check[:3]))
        except sqlite3.DatabaseError as exc:
            self.db.close()
            raise catalog_error(self.out, f"damaged ({exc})") from None
        self._check_folder()

    def _check_folder(self) -> None:
        """The catalog's ``folder_id`` must be the folder's ``.catalog-id`` (both are written
        when the catalog is created; an older catalog without them adopts the folder)."""
        from ..results import atomic_write_text

        row = self.db.execute("SELECT value FROM meta WHERE key = 'folder_id'").fetchone()
        mine = row["value"] if row else None
        id_file = self.out / ID_FILE
        theirs = id_file.read_text().strip() if id_file.exists() else None
        if mine is None and theirs is None:
            mine = uuid.uuid4().hex
            with self.transaction() as db:
                db.execute("INSERT INTO meta VALUES ('folder_id', ?)", (mine,))
            atomic_write_text(id_file, mine + "\n")
        elif mine != theirs:
            self.db.close()
            raise catalog_error(self.out, "not this folder's catalog (copied from another sweep's folder?)")

    def close(self) -> None:
        self.db.close()

    @contextmanager
    def transaction(self):
        self.db.execute("BEGIN IMMEDIATE")
        try:
            yield self.db
        except BaseException as exc:
            self.db.execute("ROLLBACK")
            if isinstance(exc, sqlite3.OperationalError) and "full" in str(exc):
                raise storage_error(self.out, OSError(errno.ENOSPC, str(exc), str(self.path))) from None
            raise
        else:
            self.db.execute("COMMIT")

    # --- writes (client only) ----------------------------------------------------------

    def register(self, spec) -> None:
        """Insert every case of ``spec`` as ``pending`` (existing rows are kept as they are)."""
        from .. import __version__

        from ..results import atomic_write_text

        t = now()
        if spec.text:  # kept for a rebuild (the pending cases are in the spec only)
            digest = hashlib.sha256(spec.text.encode()).hexdigest()[:8]
            atomic_write_text(self.out / "specs" / f"{spec.header.name}-{digest}.toml", spec.text)
        with self.transaction() as db:
            db.execute("INSERT INTO sweeps VALUES (?, ?, ?)", (spec.header.name, spec.text, t))
            for ld in spec.ladders:
                for i, c in enumerate(ld.cases):
                    db.execute(
                        "INSERT INTO cases (case_hash, sweep, kind, ladder, position, label, params,"
                        " config, ngf_version, status, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 'pending', ?)"
                        " ON CONFLICT (case_hash) DO UPDATE SET sweep = excluded.sweep, kind = excluded.kind,"
                        " ladder = excluded.ladder, position = excluded.position, label = excluded.label,"
                        " params = excluded.params, config = excluded.config WHERE cases.ladder = ''",
                        (c.hash, spec.header.name, c.kind, ld.id, i, c.label(), json.dumps(c.params),
                         json.dumps(c.run.model_dump(mode="json"), sort_keys=True), __version__, t),
                    )

    def recover(self) -> int:
        """Rows an interruption left ``running`` (or finished on disk only): ``done`` if the
        case's ``done.json`` exists, else ``pending``. Returns how many rows changed."""
        changed = 0
        for row in self.db.execute("SELECT case_hash FROM cases WHERE status != 'done'").fetchall():
            done = case_dir(self.out, row["case_hash"]) / "done.json"
            if done.exists():
                self.record(json.loads(done.read_text()))
                changed += 1
        with self.transaction() as db:
            changed += db.execute("UPDATE cases SET status = 'pending' WHERE status = 'running'").rowcount
        return changed

    def forget_lost(self) -> list[str]:
        """``done`` rows whose ``done.json`` is gone (a deleted case folder) -> ``pending``;
        returns their hashes."""
        lost = [r["case_hash"] for r in self.db.execute("SELECT case_hash, result_dir FROM cases WHERE status = 'done'")
                if not (self.out / (r["result_dir"] or "-") / "done.json").exists()]
        with self.transaction() as db:
            db.executemany("UPDATE cases SET status = 'pending', result_dir = NULL, scalars = NULL, files = NULL"
                           " WHERE case_hash = ?", [(h,) for h in lost])
        return lost

    def reset_failed(self, hashes) -> None:
        with self.transaction() as db:
            db.executemany("UPDATE cases SET status = 'pending', reason = NULL WHERE case_hash = ? AND status = 'failed'",
                           [(h,) for h in hashes])

    def mark_running(self, case_hash: str, worker: str | None = None, started_at: str | None = None) -> None:
        with self.transaction() as db:
            db.execute(
                "UPDATE cases SET status = 'running', attempts = attempts + 1, worker = ?, started_at = ?,"
                " reason = NULL WHERE case_hash = ? AND status IN ('pending', 'running')",
                (worker, started_at or now(), case_hash),
            )

    def record(self, rec: dict) -> None:
        """A finished case (``done`` or ``failed``); a ``done`` row is never overwritten."""
        cols = {
            "status": rec["status"], "reason": rec.get("reason"), "start": rec.get("start"),
            "seconds": rec.get("seconds"), "worker": rec.get("worker"), "started_at": rec.get("started_at"),
            "finished_at": rec.get("finished_at") or now(), "result_dir": rec.get("result_dir"),
        }
        for key in ("scalars", "timings", "provenance", "files"):
            cols[key] = json.dumps(rec[key]) if rec.get(key) is not None else None
        sets = ", ".join(f"{k} = ?" for k in cols)
        with self.transaction() as db:
            # attempts >= 1: a record may overtake its "running" event (both travel through Dask)
            db.execute(f"UPDATE cases SET {sets}, attempts = MAX(attempts, 1) WHERE case_hash = ? AND status != 'done'",
                       (*cols.values(), rec["case_hash"]))

    def fail_unfinished(self, hashes, reason: str) -> None:
        with self.transaction() as db:
            db.executemany(
                "UPDATE cases SET status = 'failed', reason = ?, finished_at = ? WHERE case_hash = ? AND status != 'done'",
                [(reason, now(), h) for h in hashes],
            )

    def requeue_running(self, hashes=None) -> None:
        """``running`` -> ``pending`` (an interrupted sweep's cases in flight)."""
        with self.transaction() as db:
            if hashes is None:
                db.execute("UPDATE cases SET status = 'pending' WHERE status = 'running'")
            else:
                db.executemany("UPDATE cases SET status = 'pending' WHERE case_hash = ? AND status = 'running'",
                               [(h,) for h in hashes])

    # --- reads ----------------------------------------------------------------------------

    def statuses(self, hashes=None) -> dict[str, str]:
        rows = self.db.execute("SELECT case_hash, status FROM cases").fetchall()
        out = {r["case_hash"]: r["status"] for r in rows}
        return out if hashes is None else {h: out[h] for h in hashes if h in out}

    def counts(self, hashes=None) -> dict[str, int]:
        counts = dict.fromkeys(STATUSES, 0)
        for s in self.statuses(hashes).values():
            counts[s] += 1
        return counts

    def rows(self) -> list[dict]:
        rows = self.db.execute("SELECT * FROM cases ORDER BY sweep, ladder, position").fetchall()
        out = []
        for r in rows:
            d = dict(r)
            for key in ("params", "config", "scalars", "timings", "provenance", "files"):
                d[key] = json.loads(d[key]) if d[key] is not None else None
            out.append(d)
        return out


def open_existing(out: str | Path) -> Catalog:
    if not Path(out).is_dir():
        raise InputError("DIR", str(out), f"a sweep output directory (with {FILENAME})")
    return Catalog(out, create=False)


STATUS_COLUMNS = ("case_hash", "status", "sweep", "label", "attempts", "start", "seconds", "reason")


def status_table(out: str | Path) -> str:
    """The catalog as a text table (one line per case) with the counts underneath."""
    cat = open_existing(out)
    try:
        rows = cat.rows()
    finally:
        cat.close()
    cells = [[_cell(r[c], c) for c in STATUS_COLUMNS] for r in rows]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(STATUS_COLUMNS)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(STATUS_COLUMNS, widths))]
    lines += ["  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in cells]
    counts = dict.fromkeys(STATUSES, 0)
    for r in rows:
        counts[r["status"]] += 1
    lines.append(f"{len(rows)} cases: " + ", ".join(f"{n} {s}" for s, n in counts.items()))
    return "\n".join(lines)


def _cell(value, column: str) -> str:
    if value is None:
        return "-"
    if column == "seconds":
        return f"{value:.2f}"
    text = str(value)
    return text if column != "reason" or len(text) <= 70 else text[:67] + "..."


BASE_COLUMNS = ("case_hash", "status", "reason", "sweep", "kind", "ladder", "position", "label", "attempts",
                "start", "seconds", "worker", "started_at", "finished_at", "ngf_version", "result_dir")


def export_csv(out: str | Path, path: str | Path) -> int:
    """One row per case: catalog columns, the axis parameters, then every scalar result."""
    cat = open_existing(out)
    try:
        rows = cat.rows()
    finally:
        cat.close()
    params = sorted({k for r in rows for k in r["params"]})
    results = sorted({k for r in rows for k in (r["scalars"] or {})})
    header = list(BASE_COLUMNS) + params + [k for k in results if k not in BASE_COLUMNS and k not in params]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            values = {**{c: r[c] for c in BASE_COLUMNS}, **r["params"], **(r["scalars"] or {})}
            w.writerow(["" if values.get(c) is None else _csv_value(values[c]) for c in header])
    tmp.replace(path)
    return len(rows)


def _csv_value(v):
    return repr(v) if isinstance(v, float) else v
