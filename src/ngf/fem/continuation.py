"""Continuation with step control: walk a parameter to its target, halving steps that fail.

Every step starts from the last *converged* state (saved and restored on failure), so a
failed Newton solve is never used as a starting point, let alone reported.
"""

from __future__ import annotations

import contextlib
from typing import Callable, ContextManager

import numpy as np

from ..errors import ConvergenceError
from .newton import NewtonRecord, first_residual_limit

# A step may stretch by this fraction to reach the target: the alternative is a sliver of a
# last step, which costs a whole Newton solve (4 iterations for a 0.014 P_a D remainder in the
# benchmark creep path, docs/benchmarks.md).
STRETCH = 0.125
GROWTH = 1.5  # a step that converged lets the next one grow by this factor (up to first_step)


def follow_path(
    solve_at: Callable[[float], NewtonRecord],
    state,
    start: float,
    stop: float,
    first_step: float,
    min_step: float,
    log: Callable[[str], None] = print,
    initial_step: float | None = None,
    predictor: bool = False,
    intermediate: Callable[[], ContextManager] | None = None,
    max_failures: int | None = None,
    reject_factor: float | None = None,
) -> NewtonRecord:
    """Solve at parameters from ``start`` to ``stop`` (inclusive), adaptively.

    ``solve_at(s)`` runs Newton at parameter ``s`` from the current ``state``. A failed step is
    halved (down to ``min_step``), a success lets the next step grow by ``GROWTH`` (up to
    ``first_step``); a step within ``STRETCH`` of the remaining distance goes to ``stop``.
    The first step is ``initial_step`` if given (a path known to be stiff at its start), else
    ``first_step``. ``start`` must already be solvable from the initial state.

    ``predictor``: each step after the first starts from the secant extrapolation of the last
    two converged states, ``x_s + (trial - s)/(s - s_prev) (x_s - x_prev)``, instead of
    ``x_s`` (off by default; measured in ``benchmarks/``).

    ``intermediate``: a context (e.g. a looser Newton tolerance, ``IntruderProblem.relaxed``)
    in which every solve but the one at ``stop`` runs. The states before ``stop`` are only
    starting points of the next step, never results; the solve at ``stop`` is always at the
    run's own tolerance, so the state returned is converged as without it (inexact path
    following: ``docs/benchmarks.md``, the relaxed path tolerance).

    ``max_failures``: the path is declared stalled (``ConvergenceError``, the state at the
    last converged parameter) after that many failed steps in all, not only when a step falls
    below ``min_step``. A path that fails, halves, succeeds, grows by 1.5 and fails again
    crawls without ever reaching ``min_step`` (the cold creep force path at ``L/d = 40``: nine
    failed steps in 52 min; at ``mu_s = 0.2``: three in 50 min, docs/envelope.md); a caller
    with a better path for the rest of the way sets it.

    ``reject_factor``: a step whose first scaled residual is above ``reject_factor`` times
    that of the last accepted step is failed before its first factorization
    (:func:`ngf.fem.newton.first_residual_limit`) and halved like any failed step. ``solve_at``
    must then start with its Newton solve (a pseudo-time fallback inside it would take the
    rejection for a Newton failure). Why, by measurement (docs/benchmarks.md, "The first
    residual"): the pressure-coupling step ``beta`` 0.75 -> 1 of the P2 cold drag solve
    starts at residuals 1e3-1e5 times the last step's and fails after 5-7 factorizations.
    """
    relax = intermediate or contextlib.nullcontext

    def solve_at_(s):
        if s == stop:
            return solve_at(s)
        with relax():
            return solve_at(s)

    total = NewtonRecord()
    failures, reference = 0, None  # reference: the first residual of the last accepted step
    saved = state.vec.CreateVector()
    previous, s_prev = (state.vec.CreateVector(), None) if predictor else (None, None)
    direction = np.sign(stop - start) or 1.0
    s, step = start, abs(initial_step or first_step)
    total.merge(solve_at_(s))
    while s != stop:
        trial = stop if abs(stop - s) <= step * (1 + STRETCH) else s + direction * step
        saved.data = state.vec
        if predictor and s_prev is not None:
            factor = (trial - s) / (s - s_prev)
            state.vec.data += factor * saved
            state.vec.data -= factor * previous
        limit = None if reject_factor is None or reference is None else reject_factor * reference
        try:
            with first_residual_limit(limit):
                rec = solve_at_(trial)
            total.merge(rec)
        except ConvergenceError as exc:
            state.vec.data = saved
            step = abs(trial - s) / 2  # half the distance that failed (the last step may be short)
            failures += 1
            log(f"continuation: step to {trial:.4g} failed ({exc}); step now {step:.3g}")
            budget_spent = max_failures is not None and failures >= max_failures
            if budget_spent or step < min_step:
                why = f": {failures} failed steps" if budget_spent else ""
                raise ConvergenceError(
                    f"continuation stalled at {s:.4g} (target {stop:.4g}){why}", total.residual_history
                ) from exc
            continue
        if predictor:
            previous.data, s_prev = saved, s
        reference = rec.residual_history[0] if rec.residual_history else reference
        s, step = trial, min(GROWTH * step, abs(first_step))
    return total


def ladder(target, solve, state, relaxed, log=print, decades: float = 4.0) -> NewtonRecord:
    """Solve at ``target`` directly; if that fails, continue from ``relaxed(10**decades)``.

    ``relaxed(factor)`` returns the parameter set ``factor`` times farther from the hard
    problem (``relaxed(1) == target``); the path runs in ``log10(factor)`` from ``decades``
    to 0.
    """
    saved = state.vec.CreateVector()
    saved.data = state.vec
    try:
        return solve(target)
    except ConvergenceError as exc:
        log(f"direct solve failed ({exc}); continuing from a relaxed problem")
        state.vec.data = saved
    return follow_path(
        lambda e: solve(relaxed(10.0**e)), state, decades, 0.0, first_step=1.0, min_step=1 / 16, log=log
    )
