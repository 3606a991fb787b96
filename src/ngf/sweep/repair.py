"""``ngf sweep rebuild DIR``: a new catalog from the case folders (the results are the truth).

A catalog that is damaged (a full disk, a copy cut short), missing, or another folder's is
set aside as ``catalog.sqlite.broken-<time>`` (never deleted: it may still hold the reasons
of failed cases), and a new one is built: every case of the specs kept in ``DIR/specs/`` is
``pending``, every case with a ``done.json`` under ``DIR/cases`` is ``done`` with the record
it holds. The same command serves ``ngf reproduce`` folders (their cases are registered
again by the next ``ngf reproduce``; a finished study is not rerun).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from ..errors import InputError
from .catalog import FILENAME, ID_FILE, Catalog, finished_on_disk, now
from .runner import _lock
from .spec import load_spec


def rebuild(out: str | Path) -> dict:
    """Rebuild ``DIR/catalog.sqlite``; return what was found (counts, the file set aside)."""
    out = Path(out)
    if not (out / "cases").is_dir() and not (out / FILENAME).exists():
        raise InputError("DIR", str(out), "a sweep or reproduce output directory (with cases/)")
    with _lock(out):
        aside = _set_aside(out)
        cat = Catalog(out, rebuilding=True)
        try:
            for path in sorted((out / "specs").glob("*.toml")):
                cat.register(load_spec(path))
            unreadable = []
            for done in finished_on_disk(out):
                try:
                    rec = json.loads(done.read_text())
                except (OSError, ValueError):
                    unreadable.append(str(done))
                    continue
                _ensure_row(cat, out, done.parent, rec)
                cat.record(rec)
            cat.requeue_running()
            counts = cat.counts()
        finally:
            cat.close()
    return {"catalog": str(out / FILENAME), "set_aside": aside, "counts": counts, "unreadable": unreadable}


def _set_aside(out: Path) -> str | None:
    """Move the old catalog (and its WAL files) and the folder id out of the way."""
    (out / ID_FILE).unlink(missing_ok=True)
    old = out / FILENAME
    if not old.exists():
        return None
    target = out / f"{FILENAME}.broken-{time.strftime('%Y%m%dT%H%M%S')}"
    for suffix in ("", "-wal", "-shm"):
        if Path(f"{old}{suffix}").exists():
            Path(f"{old}{suffix}").replace(f"{target}{suffix}")
    return str(target)


def _ensure_row(cat: Catalog, out: Path, where: Path, rec: dict) -> None:
    """A row for a finished case no stored spec lists (a ``reproduce`` point, or a spec not
    kept): from the record's ``case``, else from its ``result.json``. A next run of its
    spec fills in what is missing (rows with an empty ``ladder``)."""
    from .. import __version__

    case = rec.get("case") or {}
    config = case.get("config")
    if config is None:
        try:
            config = json.loads((where / "result.json").read_text()).get("config", {})
        except (OSError, ValueError):
            config = {}
    kind = case.get("kind") or ("annular" if "dim" in config else "intruder")
    cat.db.execute(
        "INSERT OR IGNORE INTO cases (case_hash, sweep, kind, ladder, position, label, params, config, ngf_version,"
        " status, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 'pending', ?)",
        (rec["case_hash"], case.get("sweep", ""), kind, case.get("ladder", ""), case.get("position", 0),
         case.get("label") or where.relative_to(out / "cases").as_posix(), json.dumps(case.get("params", {})),
         json.dumps(config, sort_keys=True), (rec.get("provenance") or {}).get("ngf_version") or __version__, now()),
    )
