"""Creep (the wall turning, force control) from the intruder-free state, and its fallbacks.

:func:`cold_creep_solve` is the designed path: the force-free intruder carried by the
sheared bed (:func:`free_intruder_solve`, or at another ``A`` the walk from the paper's,
:func:`amplitude_path`), then the force walked to the target. Where that stalls it goes on
by the paper's ``A`` and wall speed at the target force (:func:`reference_at_force`), by the
speed walk, or in pseudo time (:func:`pseudo_time_to_force`). Its own module because its
fallbacks are the most involved continuation logic and need the walks (:mod:`.walks`) and
the Stokes start (:mod:`.cold`). ``FIRST_FORCE_STEP``, ``FORCE_PATH_FAILURES`` and the paper's
reference values are read here.
"""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError
from ..intruder import SPEED, IntruderProblem
from ..newton import NewtonRecord
from ..pseudo_time import newton_else_pseudo_transient, solve_pseudo_transient
from . import walks as walks_module  # FORCE_STEP_ITERATIONS is read from its home there
from .cold import frozen_stokes_start
from .walks import _set_wall_speed, _walk, walk_force, walk_force_by_speed


FIRST_FORCE_STEP = 1 / 16  # F/(P_a D): loading the carried intruder is stiff at first
# failed force steps after which the cold creep path walks the speed instead: the paper case's
# path has none; the crawls of L/d = 40 (nine) and mu_s = 0.2 (three, 30 Newton steps each) had
# more, each costing minutes without reaching the minimum step (docs/envelope.md)
FORCE_PATH_FAILURES = 3
REFERENCE_AMPLITUDE = 1.8  # the paper's A, at which the creep start is verified
REFERENCE_WALL_SPEED = 1e-5  # the paper's Omega R_i (sqrt(P_a/rho_s)), at which the creep path is verified


def off_reference(run) -> tuple[bool, bool]:
    """Whether the run's ``A`` and its wall speed differ from the paper's (step 5 of
    :func:`cold_creep_solve` walks those from the paper's case)."""
    return run.material.A != REFERENCE_AMPLITUDE, run.wall_speed != REFERENCE_WALL_SPEED


def cold_creep_solve(problem: IntruderProblem, force_over_PaD: float, first_step: float = 0.5) -> NewtonRecord:
    """Creep (``Omega > 0``, force control) from the intruder-free state: the designed path.

    1. :meth:`IntruderProblem.creep_start` (the 1D annular solution, intruder carried by the flow);
    2. the linear Stokes problem with that fluidity frozen (a velocity in equilibrium
       with it; the interpolated one is not), intruder force-free;
    3. Newton at ``F = 0`` (the intruder moves with the sheared material; to
       ``solver.path_tolerance`` unless ``F = 0`` is the target); if that fails
       at a nonlocal amplitude other than the paper's, steps 1-3 at ``A = 1.8`` and then
       ``A`` walked to the run's (:func:`amplitude_path`; at ``A = 0.9`` the direct
       start stalls, the walk converges);
    4. the force raised to ``force_over_PaD`` in ``F/(P_a D)`` steps of at most
       ``first_step``, halved on failure, each from the last converged state; the first
       step is ``FIRST_FORCE_STEP`` (on the paper geometry steps of 0.5, 0.25 and 0.125
       from ``F = 0`` each stalled after 6-9 Newton iterations, 1/16 converged in 6); the
       steps before the target to ``solver.path_tolerance`` (:func:`walk_force`).
    5. if that force path stalls (a step below 1/64 of ``first_step``, or
       ``FORCE_PATH_FAILURES`` failed steps in all): at an amplitude or wall speed other than
       the paper's, the target force at ``A = 1.8`` and wall speed 1e-5, then ``A`` and the
       wall speed walked at that force (:func:`reference_at_force`; ``A = 0.9``, wall speed
       1e-7); failing that, or in the paper's case, with the intruder already moving along
       the load, the rest of the way by :func:`walk_force_by_speed` from the last converged
       state (speed control in ``log V``, then force control at the target): where ``log V``
       is steep in ``F`` (near or above ``F_c``, or far from the wall) the force steps stall,
       the speed steps need not;
    6. if the speed walk fails too, or cannot start (the intruder still carried by the
       flow), the target force in pseudo time from the force path's last converged state
       (:func:`pseudo_time_to_force`): ``L/d = 40``'s residual floor.

    With the wall turning, the fluidity is positive everywhere (no floor region), and
    every state on the path is a steady creep state.
    """
    amplitude = problem.run.material.A
    # the force-free state only starts the force walk, unless it is the answer (F = 0)
    relaxed = problem.relaxed(problem.run.solver.path_tolerance if force_over_PaD != 0 else None)
    try:
        with relaxed:
            total = free_intruder_solve(problem)
    except ConvergenceError as exc:
        if amplitude == REFERENCE_AMPLITUDE:
            raise
        problem.log(f"free intruder at A = {amplitude:g} failed ({exc}); continuing in A from "
                    f"{REFERENCE_AMPLITUDE:g}")
        total = amplitude_path(problem, amplitude)
    problem.record.merge(total)
    try:
        total.merge(walk_force(problem, force_over_PaD, first_step, FIRST_FORCE_STEP,  # adds itself to the record
                               max_failures=FORCE_PATH_FAILURES))
    except ConvergenceError as exc:
        last = problem.snapshot()  # the last converged state (follow_path restored it)
        why = exc
        if any(off_reference(problem.run)):
            try:
                total.merge(reference_at_force(problem, force_over_PaD, exc))
                return total
            except ConvergenceError as exc2:
                why = exc2
                _restore_keeping_record(problem, last)
        if problem.state.components[SPEED].vec[0] > 0:  # moving along the load: the speed walk can start
            problem.log(f"force path stalled ({exc}); walking the speed to F/(P_a D) = {force_over_PaD:.6g} instead")
            try:
                total.merge(walk_force_by_speed(problem, force_over_PaD))
                return total
            except ConvergenceError as exc2:
                why = exc2
        total.merge(pseudo_time_to_force(problem, force_over_PaD, last, why))
    return total


def pseudo_time_to_force(problem: IntruderProblem, force_over_PaD: float, last: tuple, why: Exception
                         ) -> NewtonRecord:
    """Step 6 of :func:`cold_creep_solve`, the last resort: from the force path's last
    converged state (``last``, a :meth:`~IntruderProblem.snapshot`), the target force in
    pseudo time (:func:`solve_pseudo_transient`); ``why`` is what failed before, for the log.
    Where the background fluidity at the intruder is small (``L/d = 40``), Newton stalls at
    a residual floor, in force and in speed control alike: a few partially yielded elements
    at the intruder switch the local source (``1/W`` times the yield excess) on and off
    between iterates. Pseudo time damps the fluidity there until the switches settle
    (docs/envelope.md). Adds itself to ``problem.record`` (kept across the restore: the
    failed walks added nothing to it)."""
    problem.log(f"{why}; the target F/(P_a D) = {force_over_PaD:.6g} in pseudo time "
                "from the force path's last converged state")
    _restore_keeping_record(problem, last)
    problem.set_force(force_over_PaD)
    rec = solve_pseudo_transient(problem, label=f"F/(P_a D)={force_over_PaD:.4g} ptc")
    problem.record.merge(rec)
    return rec


def _restore_keeping_record(problem: IntruderProblem, last: tuple) -> None:
    """Back to a :meth:`~IntruderProblem.snapshot`, the work record so far kept."""
    record = problem.record
    problem.restore(*last)
    problem.record = record


def reference_at_force(problem: IntruderProblem, force_over_PaD: float, why: Exception,
                       amplitude_step: float = 0.3, decades_per_step: float = 0.5) -> NewtonRecord:
    """Step 5 of :func:`cold_creep_solve` for a run off the paper's case in ``A`` or the wall
    speed: the target force at the paper's ``A = 1.8`` and wall speed 1e-5
    (:func:`cold_creep_solve` there, its own steps 1-6), then, at that force, ``A`` walked to
    the run's in steps of at most ``amplitude_step`` and the wall speed in steps of at most
    ``decades_per_step`` decades, each halved on failure, the steps before the run's values to
    ``solver.path_tolerance`` and at most ``FORCE_STEP_ITERATIONS`` Newton iterations.

    Why: where the force path stalls (docs/envelope.md), the cause is the path, not the state.
    At ``A = 0.9`` on the paper geometry the force path stalls at 0.06-0.3 ``P_a D`` with the
    intruder still carried by a flow of small background fluidity (the speed walk cannot
    start, pseudo time from there failed), while from the paper case at the target force the
    walk in ``A`` converged ("The amplitude at the force"); at wall speed 1e-7 the force path
    fails its first step (the local source's ``1/W`` makes it 100 times stiffer), pseudo time
    took 120 factorizations, the wall speed walked at the force 45, to the same state within
    1.5e-9 ("Wall speed 1e-7"). On a reduced case the ``A`` walk and step 6 ended on two
    discrete states 8.4 % apart in ``V`` ("Two paths, two steady states"). ``why``: the force
    path's failure, for the log. On failure the run is back at its own ``A`` and wall speed,
    the state not restored (the caller restores its snapshot)."""
    run = problem.run
    amplitude, wall_speed = run.material.A, run.wall_speed
    at_force = f"at F/(P_a D)={force_over_PaD:.4g}"
    relaxed = {"path_tolerance": run.solver.path_tolerance, "path_iterations": walks_module.FORCE_STEP_ITERATIONS}
    walks = {  # name: the walk from the paper's value to the run's, in this order
        "A": lambda: _walk(problem, lambda A: _set_amplitude(problem, A), REFERENCE_AMPLITUDE, amplitude,
                           amplitude_step, amplitude_step / 64, lambda A: f"A={A:.4g} {at_force}", **relaxed),
        "the wall speed": lambda: _walk(problem, lambda e: _set_wall_speed(problem, 10.0**e),
                                        np.log10(REFERENCE_WALL_SPEED), np.log10(wall_speed), decades_per_step,
                                        1 / 64, lambda e: f"W={10.0**e:.3g} {at_force}", **relaxed),
    }
    off = dict(zip(walks, off_reference(run)))
    problem.log(f"{why}; the target F/(P_a D) = {force_over_PaD:.6g} at the paper's A = {REFERENCE_AMPLITUDE:g}, "
                f"wall speed {REFERENCE_WALL_SPEED:g} first, then {' and '.join(n for n in walks if off[n])} walked "
                f"to the run's (A = {amplitude:g}, wall speed {wall_speed:g}) at that force")
    try:
        _set_amplitude(problem, REFERENCE_AMPLITUDE)
        _set_wall_speed(problem, REFERENCE_WALL_SPEED)
        total = cold_creep_solve(problem, force_over_PaD)
        for name, walk in walks.items():
            if off[name]:
                total.merge(walk())
    finally:
        problem.set_run(run)
        problem.set_scale(wall_speed)
    return total


def free_intruder_solve(problem: IntruderProblem) -> NewtonRecord:
    """Steps 1-3 of :func:`cold_creep_solve`: the force-free intruder in the sheared bed."""
    problem.creep_start()
    problem.set_force(0.0)
    total = frozen_stokes_start(problem, label="stokes start")
    total.merge(newton_else_pseudo_transient(problem, "free intruder"))  # PTC needed at L/d = 18 (coarse)
    return total


def amplitude_path(problem: IntruderProblem, amplitude: float, first_step: float = 0.3) -> NewtonRecord:
    """The force-free intruder at the nonlocal amplitude ``A = amplitude``, continued from
    the paper's ``A = 1.8`` in steps of at most ``first_step``, halved on failure."""
    from ..continuation import follow_path

    run = problem.run

    def at(A):
        _set_amplitude(problem, A)
        return problem.newton(problem.form()).solve(label=f"A={A:.4g}")

    try:
        _set_amplitude(problem, REFERENCE_AMPLITUDE)
        total = free_intruder_solve(problem)
        total.merge(follow_path(at, problem.state, REFERENCE_AMPLITUDE, amplitude, first_step,
                                first_step / 64, log=problem.log))
    finally:
        problem.set_run(run)
    return total


def _set_amplitude(problem: IntruderProblem, amplitude: float) -> None:
    material = problem.run.material.model_copy(update={"A": amplitude})
    problem.set_run(problem.run.model_copy(update={"material": material}))
