"""The stress-ratio cap at a converged state: released if it binds, restored before the next step.

The cap only guards Newton iterates against the non-elliptic range of the rheology. A
converged state where it binds is re-solved with the cap raised (:func:`release_cap`, called
at the end of the cold drag solve, of each speed walk and of the drag at a force), and
continuation goes on from the state at the base cap (:func:`restore_capped`). Its own module
because the cold starts, the walks and the drag at a force all end with it.
"""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError
from .. import intruder_probes as probes
from ..intruder import IntruderProblem
from ..newton import NewtonRecord


def release_cap(problem: IntruderProblem, growth: float = 1.25, largest: float = 5.0,
                relax: bool = True) -> NewtonRecord:
    """Raise the stress-ratio cap until it is inactive at the converged state, if possible.

    The cap only guards Newton iterates against the non-elliptic range; a converged state
    where it binds (``max mu >= 0.98 cap``: fast drag, where the local rheology gives large
    ``mu`` in the low-pressure wake) is re-solved with the cap raised, in steps that shrink
    on failure. If it cannot be released, the last converged state is kept and results
    report ``stress_ratio_cap_active = true``: such a state is a solution of the capped
    model, not of the NGF model, and is labelled so. A cap that failed is not tried again
    (the paper geometry at ``V = 1e-2``: 0.938 failed, 0.839 converged, and ``0.839 x 1.118``
    was 0.938 again, 4 Newton steps lost); the next trial is at most halfway to it.

    ``relax``: each raised cap is solved to ``solver.path_tolerance`` (the states before the
    last only start the next cap), and the state it ends at once more to ``solver.tolerance``.
    """
    total, saved = NewtonRecord(), problem.state.vec.CreateVector()
    loose = problem.run.solver.path_tolerance if relax else None
    active = probes.cap_active(problem)
    if active:  # continuation goes on from this state (restore_capped)
        problem.capped = (problem.state.vec.CreateVector(), problem.regularization)
        problem.capped[0].data = problem.state.vec
    raised = False  # a raised cap was solved (to the loose tolerance if relax)
    failed = np.inf  # the lowest cap that failed: never tried again (halfway to it at most)
    while active and growth > 1.02:
        current = problem.regularization.stress_ratio_cap
        cap = min(current * growth, (current + failed) / 2)
        if cap > largest or cap < 1.02 * current:
            break
        previous = problem.regularization
        saved.data = problem.state.vec
        problem.regularization = previous.model_copy(update={"stress_ratio_cap": cap})
        try:
            with problem.relaxed(loose):
                total.merge(problem.newton(problem.form()).solve(label=f"mu_cap={cap:.3g}"))
            raised = True
        except ConvergenceError as exc:
            problem.log(f"raising the stress-ratio cap to {cap:.3g} failed ({exc})")
            problem.state.vec.data = saved
            problem.regularization = previous
            growth, failed = np.sqrt(growth), cap
        active = probes.cap_active(problem)
    if loose is not None and raised:  # the state kept: to the full tolerance
        total.merge(problem.newton(problem.form()).solve(label=f"mu_cap={problem.regularization.stress_ratio_cap:.3g}"))
    return total


def restore_capped(problem: IntruderProblem) -> None:
    """Back to the state at the base cap, if :func:`release_cap` raised it.

    A raised cap lets ``mu`` grow in the fast wake (0.86 at ``V = 1e-2``, ``L/d = 18``,
    0.1 d on the intruder) and the pressure there fall to 1e-3 ``P_a``: from such a state
    every Newton step of the next speed drives a wake pressure negative. Continuation
    therefore goes on from the state at the base cap; the released one is only reported.
    """
    capped = problem.capped
    if capped is not None:
        problem.state.vec.data = capped[0]
        problem.regularization, problem.capped = capped[1], None
