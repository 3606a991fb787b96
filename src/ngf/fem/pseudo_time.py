"""Pseudo-transient continuation of a steady intruder solve: the dynamic fluidity equation
``t0 dg/dt = A^2 lap g - |mu - mu_s| (g - g_loc)`` marched in a pseudo time ``tau`` whose step
grows as the steady residual falls, then Newton on the steady system.

It damps the fluidity where Newton's model of the local source fails (a start far from the
solution, or partially yielded elements that switch the source on and off between iterates)
and, like every step of a designed path, does not add itself to ``problem.record``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConvergenceError
from .intruder import G_, IntruderProblem
from .newton import NewtonRecord


def solve_pseudo_transient(problem: IntruderProblem, first_step: float = 0.1, max_steps: int = 60,
                           label="ptc", rounds: int = 3) -> NewtonRecord:
    """Pseudo-transient continuation on the fluidity, then plain Newton.

    One Newton step per pseudo-time step; the step ``dtau`` grows with the ratio of
    successive residuals (switched evolution relaxation) until it exceeds 1e8, then the
    steady system is solved by Newton to the tolerance. If that Newton fails, up to
    ``rounds`` rounds in all: pseudo time again from where the last one ended (not from
    the failed Newton's iterate), ``dtau`` back at ``first_step``. Why rounds: where a few
    partially yielded elements switch the local source on and off (``L/d = 40``'s residual
    floor, docs/envelope.md), one round brought the residual from 0.7 to 5e-5 and Newton
    then stalled; the second and third rounds reached 2e-12 (the reduced lab case,
    docs/results/envelope/residual-floor/). Like every step of a designed path, not added
    to ``problem.record``: the path (``cold_*_solve``) adds its total once.
    """
    total = NewtonRecord()
    end = problem.state.vec.CreateVector()
    for round_ in range(1, rounds + 1):
        name = label if round_ == 1 else f"{label} round {round_}"
        total.merge(_pseudo_time_round(problem, first_step, max_steps, name))
        end.data = problem.state.vec
        try:
            total.merge(problem.newton(problem.form()).solve(label=f"{name} newton"))
            return total
        except ConvergenceError as exc:
            if round_ == rounds:
                raise
            problem.log(f"{name}: Newton after pseudo time failed ({exc}); pseudo time again from its end")
            problem.state.vec.data = end
    raise AssertionError("unreachable")


GROWTH_LIMIT = 4.0  # a pseudo step whose state has a steady residual this many times its start's is undone


def _pseudo_time_round(problem: IntruderProblem, first_step: float, max_steps: int, label: str) -> NewtonRecord:
    """At most ``max_steps`` pseudo-time steps (:func:`solve_pseudo_transient`); the
    pseudo-time term is off again at the end.

    A step is undone, and retried four times shorter, when Newton fails in it or when the
    state it reached has a steady residual above ``GROWTH_LIMIT`` times that of the state it
    started from (read at the next step's first iterate, where the pseudo-time term is zero).
    Why: pseudo time damps only the fluidity, and one Newton step per pseudo step can still
    throw the velocity and pressure far off. Measured on the Q1 granular disc (reduced cell,
    0.15 d, docs/results/q1/README.md (4)): accepted steps took the steady residual 1.1 ->
    13.5 -> 53 -> 6.7e3, after which no step down to ``dtau`` 1e-7 found a decrease.
    """
    total = NewtonRecord()
    augmented = problem.newton(problem.form(pseudo_time=True))
    dtau, prev = first_step, None
    saved = problem.state.vec.CreateVector()
    last = problem.state.vec.CreateVector()  # where the last accepted step started
    last_start = None  # (its steady residual, its dtau), None when there is nothing to undo
    try:
        for _ in range(max_steps):
            problem.old_fluidity.vec.data = problem.state.components[G_].vec
            problem.inverse_step.Set(1.0 / dtau)
            saved.data = problem.state.vec
            try:
                rec = augmented.solve(label=f"{label}[dtau={dtau:.2g}]", max_iterations=1, require_convergence=False)
            except ConvergenceError:
                problem.state.vec.data = saved  # a failed pseudo step is retried four times shorter
                dtau /= 4
                if dtau < 1e-6 * first_step:
                    raise
                continue
            start = rec.residual_history[0]  # the steady residual of the last step's state
            if last_start is not None and not start <= GROWTH_LIMIT * last_start[0]:
                problem.state.vec.data = last  # undo the last step as well as this one
                dtau, last_start, prev = last_start[1] / 4, None, None
                problem.log(f"{label}: steady residual {start:.3e} after the last step, above {GROWTH_LIMIT:g}x its "
                            f"start: undone, dtau {dtau:.2g}")
                if dtau < 1e-6 * first_step:
                    raise ConvergenceError(f"{label}: pseudo time could not reduce the residual", rec.residual_history)
                continue
            last.data = saved
            last_start = (start, dtau)
            total.merge(rec)
            rho = rec.residual_history[-1]
            if rho < problem.run.solver.tolerance:  # converged in pseudo time: the steady solve finishes
                break
            if prev is not None and np.isfinite(rho):
                dtau = min(dtau * max(min(prev / rho, 4.0), 0.5), 1e9)
            prev = rho
            if dtau >= 1e8:
                break
    finally:
        problem.inverse_step.Set(0.0)
    return total


def newton_else_pseudo_transient(problem: IntruderProblem, label: str) -> NewtonRecord:
    """Newton on the steady system; if it fails, pseudo-transient continuation from the
    same start (:func:`solve_pseudo_transient`). Not added to ``problem.record``."""
    saved = problem.state.vec.CreateVector()
    saved.data = problem.state.vec
    try:
        return problem.newton(problem.form()).solve(label=f"{label} newton")
    except ConvergenceError as exc:
        problem.log(f"{label}: Newton failed ({exc}); pseudo-transient continuation")
        problem.state.vec.data = saved
        return solve_pseudo_transient(problem, label=f"{label} ptc")
