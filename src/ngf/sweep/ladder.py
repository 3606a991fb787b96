"""One ladder on one worker: its cases in order, each warm-started from the previous state.

:func:`run_ladder` is what a Dask task (or ``--serial``) runs. It reports every status
change through ``report(event)`` (the runner turns events into catalog rows; workers never
touch the catalog) and returns the records of all its cases. A finished case leaves
``DIR/cases/<hash>/`` with the Result files and, last, ``done.json`` (its record, written
atomically): a case whose ``done.json`` exists is reused, never recomputed (a retried
ladder after a worker died, or a client killed before it could record the case).

Warm starts (kept in memory, per kind): 1D annular, the previous wall stress ratio as the
root-search start; intruder creep (force control, wall turning), :func:`walk_force` /
:func:`walk_wall_speed` from the previous state; intruder drag, :func:`walk_speed`. Any
other change between neighbours, a failed case, or a reused one means a cold start. The
split-bottom cell, the incline and its stopping height always start cold.
"""

from __future__ import annotations

import json
import os
import platform
import socket
import time
import traceback
from functools import partial
from pathlib import Path

from .. import api
from ..config import RUN_KINDS, SWEEP_KINDS
from ..errors import ConvergenceError, InputError, is_storage_fault
from ..results import atomic_write_text
from .catalog import case_dir, now

PROVENANCE_KEYS = ("ngf_version", "python", "ngsolve_version", "numpy_version", "scipy_version")
WALKABLE = {"creep": ("force", "wall_speed"), "drag": ("speed",)}


def pin_threads(n: int = 1) -> None:
    """One solver thread (a worker per core): OpenMP/BLAS variables and NGSolve's TaskManager."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(n)
    import ngsolve

    ngsolve.SetNumThreads(n)


class _Annular:
    """Annular runs: 1D warm-starts from the previous Result; 2D starts from the 1D solution."""

    def __init__(self, payload: dict):
        self.previous = None

    def solve(self, run, log):
        warm = self.previous if (self.previous is not None and run.dim == 1) else None
        res = api.run_annular(run, log=log, warm=warm)
        self.previous = res
        return res, "warm" if warm is not None else "cold"

    def reset(self):
        self.previous = None


class _Intruder:
    """Intruder runs: the converged problem is kept and walked to the next case. Force with
    the wall at rest is :func:`ngf.api.drag_at_force` (at rest below ``F_c``, the sweep's
    ``critical_force`` if given; a drag chain above it), always a cold start."""

    def __init__(self, payload: dict):
        self.pb = None
        self.critical_force = payload.get("critical_force")

    def solve(self, run, log):
        from ..fem.paths.walks import walk_force, walk_speed, walk_wall_speed

        if run.wall_speed == 0 and run.force is not None:
            self.pb = None
            return api.drag_at_force(run, log=log, critical_force_over_PaD=self.critical_force), "cold"
        pb, start = self.pb, "warm"
        mode = _mode(run)
        if pb is None or mode is None or _mode(pb.run) != mode or _rest(pb.run, mode) != _rest(run, mode):
            self.pb = None  # a failed cold solve leaves no state behind
            pb, start = api._intruder_problem(run, log), "cold"
        else:
            self.pb = None  # a failed walk leaves a state that is not converged
            if mode == "creep":
                if run.wall_speed != pb.run.wall_speed:
                    walk_wall_speed(pb, run.wall_speed)
                if run.force != pb.run.force:
                    walk_force(pb, run.force)
            elif run.speed != pb.run.speed:
                walk_speed(pb, run.speed)
        pb.run = run
        self.pb = pb
        return api.intruder_result(pb), start

    def reset(self):
        self.pb = None


def _mode(run):
    if run.wall_speed > 0 and run.force is not None:
        return "creep"
    if run.wall_speed == 0 and run.speed is not None:
        return "drag"
    return None


def _rest(run, mode) -> dict:
    return {k: v for k, v in run.model_dump().items() if k not in WALKABLE[mode]}


class _Cold:
    """Runs solved from their own start every time (no warm state is carried): the
    split-bottom cell, the incline and its stopping height. ``solve`` names the API function;
    the ladder's ``payload`` (what every stepper is built from) is not needed."""

    def __init__(self, solve: str, payload: dict):
        self.name = solve

    def solve(self, run, log):
        return getattr(api, self.name)(run, log=log), "cold"

    def reset(self):
        pass


# kind -> a stepper built from the ladder's payload
STEPPERS = {"annular": _Annular, "intruder": _Intruder, "split_bottom": partial(_Cold, "run_split_bottom"),
            "incline": partial(_Cold, "run_incline"), "stopping_height": partial(_Cold, "run_stopping_height")}


def scalars(data: dict) -> dict:
    """The scalar results of a Result: numbers and booleans at the top level."""
    out = {}
    for k, v in data.items():
        if k in PROVENANCE_KEYS or isinstance(v, str) or v is None:
            continue
        if hasattr(v, "item") and not hasattr(v, "__len__"):
            v = v.item()  # NumPy scalar
        if isinstance(v, (bool, int, float)):
            out[k] = v
    return out


def _files(path: Path) -> list[str]:
    return sorted(p.name for p in path.iterdir() if not p.name.startswith("."))


def finished_record(case_hash: str, res, path: Path, out: Path, started: str, seconds: float,
                    start: str = "cold") -> dict:
    """The catalog record of a case whose Result was written to ``path`` (under ``out``)."""
    host, pid = socket.gethostname(), os.getpid()
    return {"case_hash": case_hash, "started_at": started, "worker": f"{host}:{pid}", "host": host,
            "status": "done", "reason": None, "start": start, "seconds": seconds, "scalars": scalars(res.data),
            "timings": res.data.get("timings", {}),
            "provenance": {**{k: res.data.get(k) for k in PROVENANCE_KEYS},
                           "host": host, "pid": pid, "platform": platform.platform()},
            "result_dir": str(Path(path).relative_to(out)), "files": _files(Path(path)) + ["done.json"],
            "finished_at": now()}


def describe(payload: dict, case: dict) -> dict:
    """A case as its catalog row lists it: kept in ``done.json`` (``case``) so that a rebuilt
    catalog (:func:`ngf.sweep.repair.rebuild`) lists it as the lost one did."""
    return {"sweep": payload.get("sweep", ""), "kind": case["kind"], "ladder": payload["ladder"],
            "position": case["position"], "label": case.get("label", ""), "params": case.get("params", {}),
            "config": case["config"]}


def run_ladder(payload: dict, out: str, report=None, log_dir: str | None = None) -> list[dict]:
    """Run the cases of ``payload`` (from :meth:`Ladder.payload`) in order; return their records."""
    report = report or (lambda event: None)
    out = Path(out)
    log_path = Path(log_dir or out / "logs") / f"ladder-{payload['ladder']}.log"
    log_path.parent.mkdir(parents=True, exist_ok=True)
    figures = payload.get("figures", False)
    host, pid = socket.gethostname(), os.getpid()
    steppers: dict[str, object] = {}
    records = []
    with open(log_path, "a") as log_file:

        def log(msg):
            log_file.write(f"{now()} {msg}\n")
            log_file.flush()

        for case in payload["cases"]:
            h, kind = case["hash"], case["kind"]
            stepper = steppers.setdefault(kind, STEPPERS[kind](payload))
            done = case_dir(out, h) / "done.json"
            if done.exists():  # finished before (a retry, or the client died before recording it)
                rec = json.loads(done.read_text())
                report({"event": "done", "record": rec})
                records.append(rec)
                stepper.reset()
                continue
            started = now()
            report({"event": "running", "case_hash": h, "worker": f"{host}:{pid}", "started_at": started})
            log(f"case {h} (position {case['position']}): start")
            t0 = time.perf_counter()
            rec = {"case_hash": h, "started_at": started, "worker": f"{host}:{pid}", "host": host}
            try:
                run = RUN_KINDS[SWEEP_KINDS[kind]].model_validate(case["config"])
                res, start = stepper.solve(run, lambda m, h=h: log(f"{h} {m}"))
                seconds = time.perf_counter() - t0
                res.data.setdefault("timings", {})["case"] = seconds
                res.data["start"] = start
                if not figures:
                    res.writers = {k: v for k, v in res.writers.items() if not k.endswith(".png")}
                path = res.write(case_dir(out, h))
                rec = {**finished_record(h, res, path, out, started, seconds, start), "case": describe(payload, case)}
                atomic_write_text(done, json.dumps(rec, indent=1))  # last: the case is finished
                log(f"case {h}: done ({start} start) in {seconds:.2f} s")
            except InputError as exc:  # refused before meshing (ngf.limits): the case names its limit
                stepper.reset()
                reason = f"refused: {exc}"
                rec.update(status="failed", reason=reason, seconds=time.perf_counter() - t0, finished_at=now())
                log(f"case {h}: {reason}")
            except ConvergenceError as exc:
                stepper.reset()
                tail = ", ".join(f"{r:.3e}" for r in exc.residual_history[-3:])
                reason = f"not converged: {exc}" + (f" (last residuals {tail})" if tail else "")
                rec.update(status="failed", reason=reason, seconds=time.perf_counter() - t0, finished_at=now())
                log(f"case {h}: {reason}")
            except Exception as exc:  # noqa: BLE001 - one case's bug must not stop the others
                if is_storage_fault(exc):
                    raise  # the next case would fail alike: the sweep stops, the case stays pending
                stepper.reset()
                reason = f"error: {type(exc).__name__}: {exc}"
                rec.update(status="failed", reason=reason, seconds=time.perf_counter() - t0, finished_at=now())
                log(f"case {h}: {reason}\n{traceback.format_exc()}")
            report({"event": rec["status"], "record": rec})
            records.append(rec)
    return records
