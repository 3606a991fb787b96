"""The paper's studies on the sweep engine (:mod:`ngf.sweep`).

Each drag chain (Fig. 2, S2a) and each creep family (Figs. 3-5, S2b-c, S3) is one *unit*: a
ladder of the catalog whose cases are its points (one intruder run each, keyed by the hash
of its configuration). A unit is one task: the whole continuation (a cold solve, then the
walks), reporting every point as it reaches the disk. Units run in parallel on a Dask
``LocalCluster`` (one single-threaded worker per core), on an existing cluster
(``scheduler``), or in this process (``serial``); ``DIR/catalog.sqlite`` records them.

Resuming: a unit whose points are all done is not run again; a unit with unfinished points
goes on from its checkpoint (``DIR/cases/<name>/checkpoint/``, the state after its last
point: :mod:`ngf.checkpoint`), or from its cold solve without one (``engine["restart"]``:
always); the points it does not recompute are reported from their ``done.json``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..config import IntruderRun, SweepHeader
from ..errors import ConvergenceError
from ..results import atomic_write_text
from ..sweep.catalog import now
from ..sweep.ladder import describe, finished_record
from ..sweep.runner import run_sweep
from ..sweep.spec import Case, Ladder, SweepSpec, case_hash, ladder_id
from . import creep, drag


@dataclass(frozen=True)
class Unit:
    """One study: ``name`` is its directory under ``DIR/cases``; ``study`` is ``drag`` or
    ``creep``; ``run`` its base run; ``points`` ``{point directory: run}`` in study order;
    ``options`` the study's keyword arguments (plain data)."""

    name: str
    study: str
    run: IntruderRun
    points: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)


def drag_unit(name: str, run: IntruderRun, speeds, checks: bool) -> Unit:
    """A Fig. 2 chain: one point per speed."""
    points = {drag.point_dir(Path(name), v).as_posix(): run.model_copy(update={"speed": v}) for v in speeds}
    return Unit(name, "drag", run, points, {"speeds": list(speeds), "checks": checks})


def creep_unit(name: str, run: IntruderRun, forces, wall_speeds, critical_force: float) -> Unit:
    """A creep family: the base point, the force ladder and the wall-speed ladder."""
    pairs = [(run.force, run.wall_speed), *((f, run.wall_speed) for f in forces),
             *((run.force, w) for w in wall_speeds)]
    points = {creep.point_dir(Path(name), f, w).as_posix(): run.model_copy(update={"force": f, "wall_speed": w})
              for f, w in pairs}
    return Unit(name, "creep", run, points,
                {"forces": list(forces), "wall_speeds": list(wall_speeds), "critical_force": critical_force})


def run_units(units: list[Unit], out: Path, engine: dict | None = None, log=print, allow_failed: bool = False):
    """Run the units on the engine (``engine``: ``serial``, ``n_workers``, ``scheduler``,
    ``progress``, ``retry_failed``) and return the sweep summary. A failed point raises
    ConvergenceError unless ``allow_failed`` (the summary's ``failed`` then lists them)."""
    if not units:
        return None
    engine = {"serial": True, **(engine or {})}
    echo = engine.pop("echo", engine["serial"])  # Newton progress on stderr when run in this process
    restart = engine.pop("restart", False)
    spec = SweepSpec(SweepHeader(name="reproduce", kind="intruder"), [_ladder(u, echo, restart) for u in units])
    log(f"reproduce: {len(units)} studies ({sum(len(u.points) for u in units)} points) on the sweep engine "
        f"({'this process' if engine['serial'] else engine.get('scheduler') or 'LocalCluster'})")
    summary = run_sweep(spec, out, task=unit_task, **engine)
    if summary["failed"] and not allow_failed:
        reasons = "; ".join(f"{f['label']}: {f['reason']}" for f in summary["failed"][:3])
        raise ConvergenceError(f"{len(summary['failed'])} points failed ({reasons})", [])
    return summary


def finished(out: Path, unit: Unit) -> bool:
    """Whether ``DIR/cases/<name>`` holds this very unit's finished study.

    Directories are named by geometry and mesh preset, not by configuration: a directory left
    by another configuration (a changed preset, force list or ngf default) must not be
    reused. ``unit.json``, written when the study has finished, records its points' hashes.
    """
    where = out / "cases" / unit.name
    try:
        stored = json.loads((where / "unit.json").read_text())["points"]
    except (OSError, ValueError, KeyError):
        return False
    return (where / "summary.json").exists() and stored == {d: point_hash(unit, r) for d, r in unit.points.items()}


def prune(cases_dir: Path, name: str, points: dict, log) -> list[str]:
    """Remove the point directories of ``cases_dir/name`` that its finished study no longer has.

    Points are named by their prescribed values (``F=<force>,W=<wall speed>``, ``V=<speed>``):
    when a configuration changes (a new ``F_c`` moves every force of a family) the old points
    would stay beside the new ones, never read but misleading. Only directories the engine
    wrote (those with a ``done.json``) are removed; each removal is logged.
    """
    keep = {cases_dir / d for d in points}
    removed = []
    for d in sorted((cases_dir / name).iterdir()):
        if d.is_dir() and (d / "done.json").exists() and d not in keep:
            shutil.rmtree(d)
            removed.append(d.name)
            log(f"{name}: removed {d.name}, a point of an earlier configuration")
    return removed


def point_hash(unit: Unit, run: IntruderRun) -> str:
    """A point's key: its configuration's hash and its study (the same configuration reached
    along two continuation paths, e.g. a family's base and another's wall-speed ladder, is
    two records: nearby steady states exist)."""
    return hashlib.sha256(f"{unit.name}/{case_hash('intruder', run)}".encode()).hexdigest()[:16]


def _ladder(unit: Unit, echo: bool, restart: bool = False) -> Ladder:
    cases = [Case(point_hash(unit, r), "intruder", r, {"point": d}) for d, r in unit.points.items()]
    context = {"name": unit.name, "study": unit.study, "run": unit.run.model_dump(mode="json"),
               "options": unit.options, "points": {d: c.hash for d, c in zip(unit.points, cases)}, "echo": echo,
               "restart": restart}
    return Ladder(ladder_id(cases), unit.name, cases, context)


def unit_task(payload: dict, out: str, report=None) -> list[dict]:
    """The task of one unit (in a Dask worker or in this process): run its study, report each
    point's record as its Result reaches the disk (``done.json`` written last, beside it)."""
    ctx, out = payload["context"], Path(out)
    report = report or (lambda event: None)
    cases_dir = out / "cases"
    points = ctx["points"]
    log_path = out / "logs" / f"{ctx['name']}.log"
    log_path.parent.mkdir(parents=True, exist_ok=True)
    records, started, t0 = [], now(), time.perf_counter()
    for h in points.values():
        report({"event": "running", "case_hash": h, "started_at": started})
    with open(log_path, "a") as log_file:

        def log(msg):
            log_file.write(f"{now()} {msg}\n")
            log_file.flush()
            if ctx.get("echo"):
                print(msg, file=sys.stderr, flush=True)

        def on_saved(res, path):
            h = points.get(Path(path).relative_to(cases_dir).as_posix())
            if h is None:
                return
            rec = {**finished_record(h, res, path, out, started, time.perf_counter() - t0),
                   "case": describe(payload, cases[h])}
            atomic_write_text(Path(path) / "done.json", json.dumps(rec, indent=1))
            report({"event": "done", "record": rec})
            records.append(rec)

        cases = {c["hash"]: c for c in payload["cases"]}
        if not ctx.get("restart"):
            records += _finished_points(cases_dir, points, report)
        try:
            _study(ctx, cases_dir, log, on_saved)
            prune(cases_dir, ctx["name"], points, log)
            atomic_write_text(cases_dir / ctx["name"] / "unit.json", json.dumps({"points": points}, indent=1))
        except ConvergenceError as exc:  # deterministic: recorded, not retried
            log(f"{ctx['name']}: {exc}")
            done = {r["case_hash"] for r in records}
            for h in points.values():
                if h not in done:
                    report({"event": "failed", "record": {"case_hash": h, "status": "failed", "finished_at": now(),
                                                          "reason": f"{ctx['name']} stopped: {exc}"}})
    return records


def _finished_points(cases_dir: Path, points: dict, report) -> list[dict]:
    """The records of this unit's points already on disk (a resumed unit does not recompute
    the points before its checkpoint), reported as done."""
    found = []
    for d, h in points.items():
        try:
            rec = json.loads((cases_dir / d / "done.json").read_text())
        except (OSError, ValueError):
            continue
        if rec.get("case_hash") == h:
            report({"event": "done", "record": rec})
            found.append(rec)
    return found


def _study(ctx: dict, cases_dir: Path, log, on_saved) -> None:
    run, opts, where = IntruderRun.model_validate(ctx["run"]), ctx["options"], cases_dir / ctx["name"]
    restart = ctx.get("restart", False)
    if ctx["study"] == "drag":
        drag.drag_study(run, where, opts["speeds"], log, checks=opts["checks"], on_saved=on_saved, restart=restart)
    else:
        creep.creep_study(run, where, opts["forces"], opts["wall_speeds"], opts["critical_force"], log,
                          on_saved=on_saved, restart=restart)
