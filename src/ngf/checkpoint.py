"""Checkpoints of long runs: the last converged state on disk, so a killed run resumes there.

A checkpoint is a folder ``<dir>/<name>/`` holding one ``<key>.npy`` per state vector (the
NumPy copy of an NGSolve GridFunction's vector, e.g. ``gf.vec.FV().NumPy()``) and
``checkpoint.json``: the configuration hash, the vectors' lengths and SHA-256 sums, the
caller's metadata (continuation parameter, step counts, solver settings) and an optional list
of history rows (a time history so far). Every file is written atomically
(:func:`ngf.results.atomic_path`), ``checkpoint.json`` last: a kill at any moment leaves the
previous checkpoint whole, or the new one whole (a vector newer than its JSON fails the sum
check and the checkpoint is ignored).

A checkpoint is used only by the configuration that wrote it: :func:`load` returns ``None``
(and says why through ``log``) when the folder is missing, unreadable, of another
configuration hash, of another vector length, or its vectors do not match their sums. It is
never used silently: each load that succeeds is logged too.

API (``path`` is the checkpoint folder, e.g. ``out/checkpoint/chain``)::

    config_hash(config) -> str                        # of any JSON-able value or pydantic model
    save(path, vectors, config_hash, meta=None, history=None) -> None
    load(path, config_hash, sizes=None, log=print) -> Checkpoint | None
    clear(path) -> bool                               # --restart: remove it (True if it existed)

    class Checkpointer(path, config_hash, interval=0.0, log=print)
        .load(sizes=None) -> Checkpoint | None
        .due() -> bool                                # interval seconds since the last save?
        .save(vectors, meta=None, history=None, force=False) -> bool   # saved now?
        .clear() -> bool

``vectors``: ``{key: array}`` (a single array is stored as ``"state"``); ``sizes``: the
expected ``{key: length}`` (e.g. ``{"state": gf.space.ndof}``). A :class:`Checkpoint` has
``vectors`` (``{key: float64 array}``), ``meta``, ``history`` and ``saved_at``. For a
time-stepped run: ``Checkpointer(out / "checkpoint" / "run", config_hash(run), interval=600)``,
``ck.save({"state": vec}, {"time": t, "step": n}, history)`` after each converged step (a
save happens only when ``due()``; pass ``force=True`` for the last one), and on start
``ck.load({"state": ndof})`` to continue from ``meta["time"]``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .results import atomic_path, atomic_write_text

META = "checkpoint.json"
FORMAT = 1


@dataclass
class Checkpoint:
    """A loaded checkpoint: the vectors, the caller's metadata and history rows."""

    vectors: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)
    history: list = field(default_factory=list)
    saved_at: str = ""

    @property
    def state(self) -> np.ndarray:
        return self.vectors["state"]


def config_hash(config) -> str:
    """SHA-256 (16 hex digits) of a configuration (pydantic model or JSON-able) and the ngf
    version: a checkpoint of another configuration or version is not resumed from."""
    data = config.model_dump(mode="json") if hasattr(config, "model_dump") else config
    blob = json.dumps({"config": data, "ngf_version": __version__}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _sha(array: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(array, dtype=float).tobytes()).hexdigest()


def save(path, vectors, config_hash: str, meta: dict | None = None, history: list | None = None) -> None:
    """Write the vectors, then ``checkpoint.json`` (atomically, each file)."""
    path = Path(path)
    if not isinstance(vectors, dict):
        vectors = {"state": vectors}
    arrays = {k: np.array(v, dtype=float) for k, v in vectors.items()}
    for key, array in arrays.items():
        with atomic_path(path / f"{key}.npy") as tmp:
            np.save(tmp, array)
    record = {"format": FORMAT, "config_hash": config_hash, "saved_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
              "vectors": {k: {"size": int(a.size), "sha256": _sha(a)} for k, a in arrays.items()},
              "meta": meta or {}, "history": list(history or [])}
    atomic_write_text(path / META, json.dumps(record, indent=1))


def load(path, config_hash: str, sizes: dict | None = None, log=print) -> Checkpoint | None:
    """The checkpoint in ``path`` if it is whole and of this configuration, else ``None``
    (with the reason logged; a missing checkpoint is not worth a message)."""
    path = Path(path)
    if not (path / META).exists():
        return None
    try:
        record = json.loads((path / META).read_text())
        if record.get("config_hash") != config_hash:
            return _ignored(log, path, f"written by another configuration ({record.get('config_hash')}, "
                                       f"this run is {config_hash})")
        vectors = {k: np.load(path / f"{k}.npy", allow_pickle=False) for k in record["vectors"]}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return _ignored(log, path, f"unreadable ({type(exc).__name__}: {exc})")
    for key, info in record["vectors"].items():
        want = (sizes or {}).get(key, info["size"])
        if vectors[key].size != info["size"] or vectors[key].size != want:
            return _ignored(log, path, f"vector {key!r} has {vectors[key].size} entries, {want} expected")
        if _sha(vectors[key]) != info["sha256"]:
            return _ignored(log, path, f"vector {key!r} does not match its checksum (a save was interrupted)")
    missing = set(sizes or {}) - set(vectors)
    if missing:
        return _ignored(log, path, f"no vector {sorted(missing)}")
    log(f"checkpoint {path}: resuming from the state saved at {record['saved_at']}")
    return Checkpoint(vectors, record.get("meta", {}), record.get("history", []), record["saved_at"])


def _ignored(log, path: Path, why: str) -> None:
    log(f"checkpoint {path} ignored: {why}")
    return None


def clear(path) -> bool:
    """Remove the checkpoint folder (``--restart``, or a run that has finished)."""
    path = Path(path)
    if not path.exists():
        return False
    shutil.rmtree(path)
    return True


class Checkpointer:
    """One run's checkpoint: its folder and configuration hash, and how often to save.

    ``interval`` (seconds): :meth:`save` writes only if that long has passed since the last
    save (0: every call). Continuation chains save at every converged point (a point takes
    minutes, a save milliseconds); time-stepped runs pass an interval.
    """

    def __init__(self, path, config_hash: str, interval: float = 0.0, log=print):
        self.path, self.hash, self.interval, self.log = Path(path), config_hash, interval, log
        self._last = time.monotonic()

    def load(self, sizes: dict | None = None) -> Checkpoint | None:
        return load(self.path, self.hash, sizes, self.log)

    def due(self) -> bool:
        return time.monotonic() - self._last >= self.interval

    def save(self, vectors, meta: dict | None = None, history: list | None = None, force: bool = False) -> bool:
        if not (force or self.due()):
            return False
        save(self.path, vectors, self.hash, meta, history)
        self._last = time.monotonic()
        return True

    def clear(self) -> bool:
        return clear(self.path)
