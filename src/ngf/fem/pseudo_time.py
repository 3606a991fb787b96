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


GROWTH_LIMIT = 4.0  # a pseudo-time state whose steady residual is this many times the round's best is undone
GROWTH_RETRIES = 2  # returns to the same best state before the round ends there (_pseudo_time_round)
# Newton iterations per pseudo-time step. 4 measured (the Q1 granular disc's cold start on the
# reduced cell, docs/results/q1/README.md (7)): it failed as 1 did, each pseudo step's own
# Newton then diverging even at dtau 4e-7 (the fluidity frozen): not the lever
STEP_ITERATIONS = 1


def _pseudo_time_round(problem: IntruderProblem, first_step: float, max_steps: int, label: str) -> NewtonRecord:
    """At most ``max_steps`` pseudo-time steps (:func:`solve_pseudo_transient`); the
    pseudo-time term is off again at the end.

    A failed step (Newton fails in it) is retried four times shorter from where it started.
    A state whose steady residual (read at the next step's first iterate, where the
    pseudo-time term is zero) is above ``GROWTH_LIMIT`` times the smallest of the round is
    abandoned: the round goes back to that best state, four times shorter than the shorter of
    the two steps. Why: pseudo time damps only the fluidity, and one Newton step per pseudo
    step can still throw the velocity and pressure far off. Measured on the granular disc
    (reduced cell; Q1 at 0.15 d, P2 at 0.1 d; docs/results/q1/README.md (4b)): accepted steps
    took the steady residual 1.1 -> 13.5 -> 53 -> 6.7e3, or 3.1 -> 12 -> 30 -> 231 in steps each
    under 4x, after which no step down to ``dtau`` 1e-7 found a decrease.

    After ``GROWTH_RETRIES`` returns to the same best state the round ends there: the rise is
    then not the step's length, and the caller's Newton and next round (``dtau`` back at
    ``first_step``) start from that state. Measured (docs/results/q1/README.md (6)): the Q1
    granular disc on the paper geometry at 0.17 d went back 12 times from 0.114 to 0.624,
    ``dtau`` down to 3.5e-8, and failed all rounds at the smallest ``dtau``; going on from the
    rise instead (a variant not kept) took the Q1 disc at 0.15 d on the reduced cell 0.46 ->
    5.9 -> 82 -> 1.6e3.
    """
    total = NewtonRecord()
    augmented = problem.newton(problem.form(pseudo_time=True))
    dtau, prev = first_step, None
    saved = problem.state.vec.CreateVector()
    best = problem.state.vec.CreateVector()  # the round's state of smallest steady residual
    best_residual, best_step, returns = np.inf, first_step, 0

    def back_to_best(residual: float) -> bool:
        """Return to the best state if ``residual`` (the steady residual of the current
        state) is too far above it; whether it did. The ``GROWTH_RETRIES + 1``-th return to
        the same best state ends the round (``_RoundOver``)."""
        nonlocal dtau, prev, returns
        if not residual > GROWTH_LIMIT * best_residual:
            return False
        problem.state.vec.data = best
        if returns >= GROWTH_RETRIES:
            problem.log(f"{label}: steady residual {residual:.3e} again after {returns} returns to the best "
                        f"state ({best_residual:.3e}): not the step's length; the round ends at that state")
            raise _RoundOver
        returns += 1
        dtau, prev = min(dtau, best_step) / 4, None
        problem.log(f"{label}: steady residual {residual:.3e}, above {GROWTH_LIMIT:g}x the round's best "
                    f"{best_residual:.3e}: back to that state, dtau {dtau:.2g}")
        return True

    try:
        for _ in range(max_steps):
            problem.old_fluidity.vec.data = problem.state.components[G_].vec
            problem.inverse_step.Set(1.0 / dtau)
            saved.data = problem.state.vec
            try:
                rec = augmented.solve(label=f"{label}[dtau={dtau:.2g}]", max_iterations=STEP_ITERATIONS,
                                     require_convergence=False)
            except ConvergenceError as exc:
                problem.state.vec.data = saved  # a failed pseudo step is retried four times shorter
                if not (exc.residual_history and back_to_best(exc.residual_history[0])):
                    dtau /= 4
                if dtau < 1e-6 * first_step:
                    raise
                continue
            total.merge(rec)  # counted even if the state is abandoned below: the work was done
            start = rec.residual_history[0]  # the steady residual of the state this step started from
            if back_to_best(start):
                if dtau < 1e-6 * first_step:
                    raise ConvergenceError(f"{label}: pseudo time could not reduce the residual", rec.residual_history)
                continue
            if start < best_residual:
                best.data = saved
                best_residual, best_step, returns = start, dtau, 0
            rho = rec.residual_history[-1]
            if rho < problem.run.solver.tolerance:  # converged in pseudo time: the steady solve finishes
                break
            if prev is not None and np.isfinite(rho):
                dtau = min(dtau * max(min(prev / rho, 4.0), 0.5), 1e9)
            prev = rho
            if dtau >= 1e8:
                break
    except _RoundOver:
        pass
    finally:
        problem.inverse_step.Set(0.0)
    return total


class _RoundOver(Exception):
    """The pseudo-time round ends at its best state (``_pseudo_time_round``)."""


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
