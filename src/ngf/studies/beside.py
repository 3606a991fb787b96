"""Independent studies computed beside the main job, in a second process.

``ngf reproduce --quick`` runs its drag chain and then the creep family in one process (the
family needs the chain's ``F_c``); Fig. S1 and the split-bottom section depend on neither. On
a machine with a second core they run there, one solver thread each, while the main process
computes the chain (about 95 s of the quick run's 759 s, thirteenth session). The child only
fills the studies' caches (``cached_case``): the main process then calls the same functions,
which reuse what the child finished and compute whatever it did not (a crash or a kill of
the child costs time, never a result).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import traceback
from pathlib import Path


def start_beside(target, args: tuple, log_path: Path, log=print):
    """Start ``target(*args, log)`` in a spawned process with one solver thread, its output
    in ``log_path``, and leave this process the other cores' threads; the process, or None
    where there is no second core."""
    cores = os.cpu_count() or 1
    if cores < 2:
        return None
    process = multiprocessing.get_context("spawn").Process(target=_child, args=(target, args, str(log_path)),
                                                           daemon=True)
    process.start()
    from ..sweep.ladder import pin_threads

    # the cores are shared now: BLAS threads that spin on a busy core made a factorization
    # 10x slower (docs/benchmarks.md, "Threads")
    pin_threads(cores - 1)
    what = (target.__doc__ or target.__name__).splitlines()[0]
    log(f"reproduce: {what} in a second process (pid {process.pid}, log {log_path})")
    return process


def wait_beside(process, log=print) -> None:
    """Wait for the process of :func:`start_beside` (None: nothing to wait for)."""
    if process is None:
        return
    process.join()
    if process.exitcode != 0:
        log(f"reproduce: the second process ended with exit code {process.exitcode}; "
            "what it did not finish is computed here")


def _child(target, args: tuple, log_path: str) -> None:
    from ..sweep.ladder import pin_threads

    pin_threads(1)
    with open(log_path, "a", buffering=1) as stream:
        os.dup2(stream.fileno(), sys.stderr.fileno())  # Newton progress too
        sys.stdout = sys.stderr = stream
        try:
            target(*args, lambda message: print(message, file=stream, flush=True))
        except BaseException:
            traceback.print_exc(file=stream)  # while the log is open
            raise SystemExit(1) from None
