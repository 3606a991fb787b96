"""Run a sweep: register its cases in the catalog, run the unfinished ladders, record.

* Dask (default): a ``LocalCluster`` with one single-threaded worker process per core, or
  an existing cluster (``scheduler="tcp://host:port"``). One task per ladder, submitted with
  ``retries`` (a task that raises is rerun); a worker that dies is replaced by its nanny and
  the scheduler reruns its task elsewhere, at most ``retries`` times
  (``distributed.scheduler.allowed-failures``, for the clusters we start), after which the
  ladder's unfinished cases are recorded as failed. A rerun ladder skips the cases already
  finished (their ``done.json``). Workers send status events (``Worker.log_event``); the
  client alone writes the catalog.
* Serial (``serial=True``): the same ladder function in this process, for debugging.

An interrupt (Ctrl-C) cancels the tasks, puts the cases in flight back to ``pending`` and
re-raises; a run that is killed leaves them ``running``, which the next run recovers
(:meth:`Catalog.recover`). Re-running the same sweep resumes: finished cases are skipped.
A case whose folder was deleted is run again (the summary's ``lost``). A write the file
system refuses (full disk, read-only folder) stops the sweep with one InputError (exit 2):
the case in flight goes back to ``pending``, no partial file stays under a result's name.
"""

from __future__ import annotations

import fcntl
import logging
import os
import queue
import time
import uuid
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError, is_storage_fault, storage_error
from .catalog import Catalog
from .ladder import pin_threads, run_ladder
from .progress import Progress
from .spec import SweepSpec, load_spec

THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
DEFAULT_RETRIES = 3


def run_sweep(spec: SweepSpec | str | Path, out: str | Path, *, serial: bool = False, scheduler: str | None = None,
              n_workers: int | None = None, retries: int = DEFAULT_RETRIES, retry_failed: bool = False,
              progress: bool = True, task=run_ladder) -> dict:
    """Run every unfinished case of ``spec`` into ``out``; return a summary.

    ``task(payload, out, report)`` runs one ladder (default :func:`run_ladder`; tests wrap
    it). Cases recorded ``failed`` are skipped unless ``retry_failed``.
    """
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    if retries < 0:
        raise InputError("--retries", retries, ">= 0")
    out = Path(out).absolute()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    with _lock(out), _storage(out):
        cat = Catalog(out)
        try:
            lost = cat.forget_lost()
            cat.register(spec)
            cat.recover()
            hashes = [c.hash for c in spec.cases]
            if retry_failed:
                cat.reset_failed(hashes)
            status = cat.statuses(hashes)
            todo = [(ld, [c for c in ld.cases if status[c.hash] == "pending"]) for ld in spec.ladders]
            todo = [(ld, cases) for ld, cases in todo if cases]
            bar = Progress(len(hashes), enabled=progress)
            bar.update(cat.counts(hashes))

            def apply(event: dict) -> None:
                if event["event"] == "running":
                    cat.mark_running(event["case_hash"], event.get("worker"), event.get("started_at"))
                else:
                    cat.record(event["record"])
                bar.update(cat.counts(hashes))

            try:
                if not todo:
                    pass
                elif serial:
                    workers = "serial"
                    _serial(todo, spec, out, cat, apply, task)
                else:
                    workers = _dask(todo, spec, out, cat, apply, bar, hashes, scheduler, n_workers, retries, task)
            except BaseException:
                cat.requeue_running(hashes)
                raise
            counts = cat.counts(hashes)
            bar.close(counts)
            rows = {r["case_hash"]: r for r in cat.rows()}
        finally:
            cat.close()
    failed = [{"case_hash": h, "label": rows[h]["label"], "reason": rows[h]["reason"]}
              for h in hashes if rows[h]["status"] == "failed"]
    return {"sweep": spec.header.name, "out": str(out), "cases": len(hashes), "ladders": len(spec.ladders),
            "run_now": sum(len(c) for _, c in todo), "counts": counts, "failed": failed,
            "workers": workers if todo else None, "seconds": time.monotonic() - t0, "lost": lost}


@contextmanager
def _storage(out: Path):
    """A write the file system refuses (full disk, read-only folder) -> one InputError: the
    cases in flight are back to ``pending`` and their partial files removed by then."""
    try:
        yield
    except OSError as exc:
        if is_storage_fault(exc):
            raise storage_error(out, exc) from None
        raise


class _lock:
    """One sweep at a time per output directory (``DIR/.sweep.lock``, released on exit)."""

    def __init__(self, out: Path):
        self.path = out / ".sweep.lock"

    def __enter__(self):
        self.fh = open(self.path, "w")
        try:
            fcntl.flock(self.fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.fh.close()
            raise InputError("--out", str(self.path.parent), "a directory no other sweep is running in") from None
        return self

    def __exit__(self, *exc):
        fcntl.flock(self.fh, fcntl.LOCK_UN)
        self.fh.close()


def _payload(ld, cases, spec) -> dict:
    return {**ld.payload(cases), "figures": spec.header.figures, "sweep": spec.header.name,
            "critical_force": spec.header.critical_force}


def _serial(todo, spec, out, cat, apply, task) -> None:
    for ld, cases in todo:
        try:
            task(_payload(ld, cases, spec), str(out), apply)
        except Exception as exc:  # noqa: BLE001 - the ladder's other cases are recorded failed
            if is_storage_fault(exc):
                raise
            cat.fail_unfinished([c.hash for c in cases], f"ladder task failed: {type(exc).__name__}: {exc}")


def on_worker(task, payload: dict, out: str, topic: str) -> list[dict]:
    """The Dask task: pin one solver thread, run the ladder, send events to the client."""
    from distributed import get_worker

    pin_threads(1)
    worker = get_worker()
    return task(payload, out, lambda event: worker.log_event(topic, event))


def start_client(scheduler: str | None, n_workers: int | None, retries: int):
    """A Dask client: of the cluster at ``scheduler``, or of a new LocalCluster (returned too)."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    n = n_workers or os.cpu_count() or 1
    with dask.config.set({"distributed.scheduler.allowed-failures": retries}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR, env=THREAD_ENV)
    return Client(cluster), cluster


def _dask(todo, spec, out, cat, apply, bar, hashes, scheduler, n_workers, retries, task) -> str:
    from distributed import as_completed

    if n_workers is not None and n_workers < 1:
        raise InputError("--workers", n_workers, ">= 1")
    client, cluster = start_client(scheduler, n_workers, retries)
    events: queue.Queue = queue.Queue()
    topic = f"ngf-sweep-{uuid.uuid4().hex}"
    futures = {}
    try:
        client.subscribe_topic(topic, lambda event: events.put(event[1]))
        for ld, cases in todo:
            f = client.submit(on_worker, task, _payload(ld, cases, spec), str(out), topic, retries=retries,
                              pure=False, key=f"ngf-ladder-{ld.id}-{topic[-8:]}")
            futures[f] = cases
        workers = scheduler or f"LocalCluster({len(client.scheduler_info()['workers'])} workers)"
        ac = as_completed(list(futures))

        def drain() -> None:
            while True:
                try:
                    apply(events.get_nowait())
                except queue.Empty:
                    return

        while not ac.is_empty():
            drain()
            for f in ac.next_batch(block=False):
                drain()
                cases = futures[f]
                if f.status == "finished":
                    for rec in f.result():
                        apply({"event": rec["status"], "record": rec})
                else:
                    exc = f.exception()
                    if is_storage_fault(exc):
                        raise exc
                    cat.fail_unfinished([c.hash for c in cases], f"ladder task failed: {type(exc).__name__}: {exc}")
            bar.update(cat.counts(hashes))
            time.sleep(0.1)
        drain()
        return workers
    finally:
        for f in futures:
            f.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
