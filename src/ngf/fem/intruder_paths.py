"""How a converged intruder state is reached: the designed cold paths and the walks.

Cold paths start from nothing (:func:`cold_drag_solve`, :func:`cold_creep_solve`,
:func:`cold_rest_solve`) through homotopies that end at the model (pressure coupling
``beta``, the nonlocal amplitude ``A``, pseudo time on the fluidity); walks continue a
converged state in one parameter (force, speed, wall speed). They only drive the problem
(:mod:`ngf.fem.intruder`, which holds the equations) through its controls, so a new
strategy is a new function here and the equations stay where they are.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConvergenceError
from . import intruder_probes as probes
from .intruder import G_, SPEED, IntruderProblem
from .newton import NewtonRecord
from .pseudo_time import newton_else_pseudo_transient, solve_pseudo_transient


COLD_FLUIDITY_FLOOR = 1e-3  # relative floor of cold solves; lower floors are reached by continuation
FLOOR_NEWTON_FAILURES = 2  # failed Newton steps of the floor walk before pseudo time (floor_walk)
BETA_REJECT_FACTOR = 100.0  # a beta step starting 100x above the last one's residual is halved unsolved


def cold_drag_solve(problem: IntruderProblem) -> NewtonRecord:
    """Drag (``Omega = 0``) from nothing: the designed continuation.

    1. translation start (:meth:`IntruderProblem.translation_start`);
    2. the linear Stokes problem with the start's fluidity frozen (:func:`frozen_stokes_start`,
       one factorization): velocity and pressure in equilibrium with that fluidity;
    3. at pressure coupling ``beta = 0`` (viscosity and source see ``P_a``, not ``P``: a
       pressure-insensitive nonlocal fluid, well posed), Newton, or if that fails
       pseudo-transient continuation on the fluidity, then Newton;
    4. ``beta`` walked from 0 to 1 (the model) with step control;
    5. if the run asks for a fluidity floor below 1e-3 (relative), the floor is walked down
       in ``log10`` (:func:`floor_walk`; a cold solve at 1e-4 fails in its first steps).

    Without step 3 the Newton iterates drive the pressure behind the intruder through zero
    (the Newtonian-like pressure field of a start is far from the frictional one) and the
    line search stalls; see docs/intruder.md. Why step 2 (issue 15): the translation start's
    velocity is not in equilibrium with any pressure, and its ``mu`` errors are amplified by
    the local source; from it the ``beta = 0`` Newton wandered on finer meshes of the reduced
    geometry (P2 at 0.15 and 0.1 d, Q1 at 0.2 d: residual growing, line search stalled) and
    pseudo-transient continuation then accepted steps whose steady residual grew (to 41.9)
    and failed at every ``dtau``. From the Stokes state the ``beta = 0`` Newton converged
    directly in those cases and at 0.3 d, where the old start needed pseudo time (66 Newton
    iterations for the cold solve there), with the same converged forces
    (docs/results/q1/README.md, ``start=stokes``; docs/results/cold-start/README.md). The step
    is always on: measured, it never cost more than it saved on the reduced cases.
    """
    target = problem.run.regularization
    cold = min(max(target.fluidity_floor, COLD_FLUIDITY_FLOOR), 1e-2)
    problem.regularization = target.model_copy(update={"fluidity_floor": cold})
    problem.translation_start()
    problem.pressure_coupling.Set(0.0)
    total = frozen_stokes_start(problem)
    total.merge(pressure_coupling_path(problem))
    if target.fluidity_floor < cold:
        total.merge(floor_walk(problem, cold, target))
    problem.regularization = target
    total.merge(release_cap(problem))
    problem.record.merge(total)
    return total


def floor_walk(problem: IntruderProblem, start: float, regularization) -> NewtonRecord:
    """Step 5 of :func:`cold_drag_solve`: the relative fluidity floor from ``start`` down to
    ``regularization.fluidity_floor`` in ``log10`` with step control: Newton in halving
    steps until ``FLOOR_NEWTON_FAILURES`` steps have failed, then from the last floor reached
    each step Newton, else pseudo-transient continuation (:func:`newton_else_pseudo_transient`).

    Why both, by measurement (docs/benchmarks.md, "The floor walk"): on the coarse paper mesh
    at 1e-2 the step 1e-3 -> 1e-4 fails by Newton, but 1e-3 -> 10^-3.5 -> 1e-4 converges in
    3 + 3 Newton steps, where pseudo time from 1e-3 took 44. On the default paper mesh and the
    reduced cell the step to 1e-4 fails from 10^-3.5 too (non-positive pressure in the wake)
    and pseudo time from there costs what it costs from 1e-3 (46 against 44, 62 against 58
    Newton steps): the two failed attempts are what the halving costs there. On the rigid
    disc at 0.075 d plain Newton stalled at ``g_min`` 2.7e-4 with residuals stuck at
    1e-5-1e-6, also with UMFPACK, and pseudo time reached 1e-4
    (docs/results/cold-start/floor_walk_diag_0.075.txt)."""
    from .continuation import follow_path

    done, reached, stop = NewtonRecord(), np.log10(start), np.log10(regularization.fluidity_floor)

    def walk(solve, max_failures=None):  # from the last floor reached, each step by ``solve(label)``
        def floor_at(log_floor):
            nonlocal reached
            problem.regularization = regularization.model_copy(update={"fluidity_floor": 10.0**log_floor})
            rec = solve(f"g_min={10.0**log_floor:.2g}")
            reached = log_floor
            done.merge(rec)
            return rec

        follow_path(floor_at, problem.state, reached, stop, first_step=1.0, min_step=1 / 16, log=problem.log,
                    max_failures=max_failures)

    try:
        walk(lambda label: problem.newton(problem.form()).solve(label=label), FLOOR_NEWTON_FAILURES)
        return done
    except ConvergenceError as exc:  # the state is the last floor's (follow_path restored it)
        problem.log(f"floor walk by Newton stalled ({exc}); from g_min={10.0**reached:.2g} with pseudo time")
    walk(lambda label: newton_else_pseudo_transient(problem, label))
    return done


def frozen_stokes_start(problem: IntruderProblem, fluidity=None, label: str = "stokes start (frozen fluidity)"
                        ) -> NewtonRecord:
    """The linear start problem: Stokes with the viscosity ``1/G_eff`` of a frozen fluidity
    (``IntruderProblem.residual_form(frozen=...)``), ``G`` held at it; one factorization.
    ``fluidity``: a GridFunction of the fluidity space, by default a copy of the state's
    fluidity. Gives a velocity and pressure in equilibrium with that fluidity (an
    interpolated or guessed velocity is not). Not added to ``problem.record``."""
    from ngsolve import GridFunction

    if fluidity is None:
        fluidity = GridFunction(problem.space.components[G_])
        fluidity.vec.data = problem.state.components[G_].vec
    return problem.newton(problem.residual_form(frozen=fluidity)).solve(label=label)


def pressure_coupling_path(problem: IntruderProblem) -> NewtonRecord:
    """From a start, Newton at pressure coupling ``beta = 0`` (pseudo-transient
    continuation if that fails), then ``beta`` walked to 1 (the model) with step control,
    the couplings before 1 solved to ``solver.path_tolerance`` (their states only start the
    next step)."""
    from .continuation import follow_path

    problem.pressure_coupling.Set(0.0)
    total = newton_else_pseudo_transient(problem, "beta=0")  # at beta = 0 plain Newton often suffices

    def at(beta):
        problem.pressure_coupling.Set(beta)
        return problem.newton(problem.form()).solve(label=f"beta={beta:.3f}")

    total.merge(follow_path(at, problem.state, 0.0, 1.0, first_step=0.25, min_step=1 / 512, log=problem.log,
                            intermediate=lambda: problem.relaxed(problem.run.solver.path_tolerance),
                            reject_factor=BETA_REJECT_FACTOR))
    return total


def cold_rest_solve(problem: IntruderProblem, force_over_PaD: float) -> NewtonRecord:
    """The wall at rest (``Omega = 0``) under force control: the regularized rest state.

    Below ``F_c`` the steady model has no flow; only the fluidity floor ``g_min S`` (an
    absolute rate here, ``S`` is fixed) lets the intruder move, as a viscous body in a
    fluid of viscosity ``P/(g_min S)``. Path: the Stokes problem with the floor as the
    fluidity (``G = 0`` frozen), then :func:`pressure_coupling_path`. Used to check that
    without the wall's motion there is no creep (``tests/test_creep.py``).
    """
    from ngsolve import GridFunction

    if problem.run.wall_speed != 0:
        raise ValueError("cold_rest_solve needs wall_speed = 0")
    problem.set_wall_velocity()
    problem.set_force(force_over_PaD)
    problem.set_pressure(1.0)
    floor_only = GridFunction(problem.space.components[G_])  # G = 0: the floor alone
    total = frozen_stokes_start(problem, floor_only, label="stokes start (floor viscosity)")
    total.merge(pressure_coupling_path(problem))
    problem.record.merge(total)
    return total


FIRST_FORCE_STEP = 1 / 16  # F/(P_a D): loading the carried intruder is stiff at first
# failed force steps after which the cold creep path walks the speed instead: the paper case's
# path has none; the crawls of L/d = 40 (nine) and mu_s = 0.2 (three, 30 Newton steps each) had
# more, each costing minutes without reaching the minimum step (docs/envelope.md)
FORCE_PATH_FAILURES = 3
# Newton iterations of a force step before the target (walk_force; the target keeps
# solver.max_iterations). In the envelope's ladder logs of 2026-12-16 63 of 65 converged force
# steps took at most 8 iterations (one 16, one 28), and 8 of the 30 failed steps failed only
# after 28-30: at 12 they fail sooner and the failure budget hands over to the speed walk.
FORCE_STEP_ITERATIONS = 12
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
    relaxed = {"path_tolerance": run.solver.path_tolerance, "path_iterations": FORCE_STEP_ITERATIONS}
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
    from .continuation import follow_path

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


def _set_wall_speed(problem: IntruderProblem, wall_speed: float) -> None:
    """The wall speed ``W`` and with it the speed scale ``S = W`` of a creep run (the scaled
    fields stay: the predictor)."""
    problem.run = problem.run.model_copy(update={"wall_speed": wall_speed})
    problem.set_scale(wall_speed)


def release_cap(problem: IntruderProblem, growth: float = 1.25, largest: float = 5.0) -> NewtonRecord:
    """Raise the stress-ratio cap until it is inactive at the converged state, if possible.

    The cap only guards Newton iterates against the non-elliptic range; a converged state
    where it binds (``max mu >= 0.98 cap``: fast drag, where the local rheology gives large
    ``mu`` in the low-pressure wake) is re-solved with the cap raised, in steps that shrink
    on failure. If it cannot be released, the last converged state is kept and results
    report ``stress_ratio_cap_active = true``: such a state is a solution of the capped
    model, not of the NGF model, and is labelled so. A cap that failed is not tried again
    (the paper geometry at ``V = 1e-2``: 0.938 failed, 0.839 converged, and ``0.839 x 1.118``
    was 0.938 again, 4 Newton steps lost); the next trial is at most halfway to it.
    """
    total, saved = NewtonRecord(), problem.state.vec.CreateVector()
    active = probes.cap_active(problem)
    if active:  # continuation goes on from this state (restore_capped)
        problem.capped = (problem.state.vec.CreateVector(), problem.regularization)
        problem.capped[0].data = problem.state.vec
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
            total.merge(problem.newton(problem.form()).solve(label=f"mu_cap={cap:.3g}"))
        except ConvergenceError as exc:
            problem.log(f"raising the stress-ratio cap to {cap:.3g} failed ({exc})")
            problem.state.vec.data = saved
            problem.regularization = previous
            growth, failed = np.sqrt(growth), cap
        active = probes.cap_active(problem)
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


def _walk(problem: IntruderProblem, set_parameter, start: float, stop: float, step: float, min_step: float,
          label, initial_step: float | None = None, predictor: bool = False,
          path_tolerance: float | None = None, max_failures: int | None = None,
          path_iterations: int | None = None) -> NewtonRecord:
    """Continue the converged state from ``start`` to ``stop`` in one parameter
    (:func:`follow_path`): ``set_parameter(s)`` puts the problem at ``s``, then Newton on the
    steady system; the steps before ``stop`` to ``path_tolerance`` and in at most
    ``path_iterations`` Newton iterations if given. The work is added to ``problem.record``
    (what results report)."""
    from .continuation import follow_path

    def at(s):
        set_parameter(s)
        return problem.newton(problem.form()).solve(label=label(s))

    rec = follow_path(at, problem.state, start, stop, step, min_step, problem.log, initial_step, predictor,
                      intermediate=lambda: problem.relaxed(path_tolerance, path_iterations),
                      max_failures=max_failures)
    problem.record.merge(rec)
    return rec



def walk_force(problem: IntruderProblem, force_over_PaD: float, first_step: float = 0.5,
               initial_step: float | None = None, max_failures: int | None = None) -> NewtonRecord:
    """Force control: continue the current state to ``F/(P_a D)`` = ``force_over_PaD``.

    Starts with a solve at the present target force; steps are at most ``first_step`` in
    ``F/(P_a D)`` (the first one ``initial_step`` if given), halved on failure down to 1/64
    of ``first_step``. The forces before the target are solved to ``solver.path_tolerance``
    (if set; the target always to ``solver.tolerance``) in at most ``FORCE_STEP_ITERATIONS``
    Newton iterations. ``max_failures``: stalled after that
    many failed steps (:func:`~ngf.fem.continuation.follow_path`).
    """
    D = problem.run.geometry.diameter
    current = problem.target_force.Get() / D if problem.force_control.Get() else 0.0
    return _walk(problem, problem.set_force, current, force_over_PaD, first_step, first_step / 64,
                 lambda f: f"F/(P_a D)={f:.4g}", initial_step, problem.force_predictor,
                 problem.run.solver.path_tolerance, max_failures, FORCE_STEP_ITERATIONS)



def walk_force_by_speed(problem: IntruderProblem, force_over_PaD: float, decades_per_step: float = 0.5,
                        close: float = 0.05, max_steps: int = 12) -> NewtonRecord:
    """Force control across the stiff stretch near and above ``F_c``, where a few per cent in
    ``F`` move the creep speed by decades and Newton in ``F`` stalls: the speed is walked
    instead (speed control, the force free). Secant steps in ``log10 V`` on the creep curve
    ``F(V)`` (monotone there), each at most ``decades_per_step`` and each continued from the
    last converged state, until the next secant step would be shorter than ``close`` decades
    (or ``F`` is within 1e-3 of the target); then force control at the target from there. (A
    1 % force tolerance left 40 % in ``V`` to the force-controlled Newton near ``F_c``, where
    ``F(V)`` is flat: 11 damped iterations.)

    Falls back to :func:`walk_force` if the intruder does not move along the load.
    """
    from .continuation import follow_path

    along = problem.state.components[SPEED].vec[0] * problem.speed_scale  # speed along e_F
    if along <= 0:
        return walk_force(problem, force_over_PaD)
    rec = NewtonRecord()

    def at(log_v):
        problem.set_speed(10.0**log_v)
        return problem.newton(problem.form()).solve(label=f"V={10.0**log_v:.3g} (speed control)")

    target, x = force_over_PaD, float(np.log10(along))
    rec.merge(at(x))
    f, slope = probes.forces(problem)["multiplier"], None
    for _ in range(max_steps):
        if abs(f - target) <= 1e-3 * abs(target):
            break
        probe = np.sign(target - f) * decades_per_step / 2
        dx = probe if slope is None or slope <= 0 else float(np.clip(slope * (target - f), -decades_per_step,
                                                                     decades_per_step))
        if dx != probe and abs(dx) < close:
            break
        rec.merge(follow_path(at, problem.state, x, x + dx, decades_per_step, decades_per_step / 32, problem.log))
        f_new = probes.forces(problem)["multiplier"]
        slope = dx / (f_new - f) if f_new != f else None
        x, f = x + dx, f_new
    problem.set_force(target)
    rec.merge(problem.newton(problem.form()).solve(label=f"F/(P_a D)={target:.4g}"))
    problem.record.merge(rec)
    return rec



def walk_wall_speed(problem: IntruderProblem, wall_speed: float, max_decades_per_step: float = 0.5) -> NewtonRecord:
    """Creep at fixed force: continue a converged state to the wall speed ``wall_speed`` in
    ``log10 W`` (scale ``S = W``; the scaled fields of the last state are the predictor)."""
    return _walk(problem, lambda e: _set_wall_speed(problem, 10.0**e), np.log10(problem.run.wall_speed),
                 np.log10(wall_speed), max_decades_per_step, 1 / 64, lambda e: f"W={10.0**e:.3g}")



def walk_speed(problem: IntruderProblem, speed: float, max_decades_per_step: float = 1.0) -> NewtonRecord:
    """Speed control: continue a converged drag state to ``speed`` in ``log10 V``, adaptively.

    The scaled fields (``u = v/V``, ``G = g/V``) of the last converged speed are the
    predictor (at the base stress-ratio cap, :func:`restore_capped`); a failed
    step is halved. The stress-ratio cap is then released if it binds.

    Why a decade a step: a half decade cost 5-6 Newton steps, a decade 6-9, and the second
    half decade's work is saved (the drag chain 1e-3 -> 1e-7: 55 -> 40 factorizations on the
    reduced cell, 54 -> 36 on the coarse paper mesh, the same forces to 3e-12;
    docs/benchmarks.md, "The speed walk"). Solving the half-decade states only to
    ``solver.path_tolerance`` (49) or starting from a secant predictor (52) saved less.
    """
    restore_capped(problem)

    def set_speed(log_v):
        v = 10.0**log_v
        problem.set_scale(v)
        problem.set_speed(v)

    current = np.log10(problem.target_speed.Get() * problem.speed_scale)
    rec = _walk(problem, set_speed, current, np.log10(speed), max_decades_per_step, 1 / 64,
                lambda e: f"V={10.0**e:.3g}")
    released = release_cap(problem)
    problem.record.merge(released)
    rec.merge(released)
    return rec



def walk_to_force_bracket(problem: IntruderProblem, force_over_PaD: float, slowest: float,
                          decades_per_step: float = 0.5) -> list[tuple[float, float]]:
    """Drag (``Omega = 0``) from a converged speed-controlled state down the speed chain
    (``decades_per_step`` a step, :func:`walk_speed`) until ``F(V) <= force_over_PaD`` or
    ``V = slowest``. Returns the chain ``[(V, F), ...]`` (the state is at its last point):
    the force is bracketed by the last two points if the last ``F`` is at most the target."""
    v = problem.target_speed.Get() * problem.speed_scale
    chain = [(v, probes.forces(problem)["multiplier"])]
    while chain[-1][1] > force_over_PaD and v > slowest * (1 + 1e-12):
        v = max(v * 10.0**-decades_per_step, slowest)
        walk_speed(problem, v)
        chain.append((v, probes.forces(problem)["multiplier"]))
        problem.log(f"drag chain: V = {v:.3g}, F/(P_a D) = {chain[-1][1]:.6g} (target {force_over_PaD:.6g})")
    return chain


def drag_force_solve(problem: IntruderProblem, force_over_PaD: float, bracket, close: float = 1e-4,
                     max_secant: int = 10) -> list[tuple[float, float]]:
    """Force control with the wall at rest, from the chain state at the slow end of
    ``bracket`` (``(V_lo, F_lo), (V_hi, F_hi)`` with ``F_lo <= F <= F_hi``, the problem at
    ``V_lo``): false position (Illinois) in ``log10 V`` on the drag curve under speed control
    (:func:`walk_speed`, the speed scale ``S = V`` as in a drag chain) until ``F`` is within
    ``close`` (relative) of the target, then force control at the target from there (the
    same switch as :func:`ngf.fem.drag_checks.force_control_check`). If the force-controlled
    speed differs from the scale by more than 1e-3 the scale is set to it and the state
    solved again, so the floors (relative to ``S``) are those of a drag run at that speed.
    Returns the speed-controlled points visited ``[(V, F), ...]``.

    Near the plateau ``d ln F/d ln V`` is small (0.006 per decade on the paper geometry at
    1e-7), so a relative force error ``e`` is ``e/0.006`` in ``V``: the false position
    closes in under speed control, where the map is well posed, and the force-controlled
    Newton starts from a state whose force is within ``close`` of the target.
    """
    (v_lo, f_lo), (v_hi, f_hi) = bracket
    x_lo, x_hi, y_lo, y_hi = np.log10(v_lo), np.log10(v_hi), f_lo - force_over_PaD, f_hi - force_over_PaD
    visited, side = [], 0
    x, y = x_lo, y_lo
    for _ in range(max_secant):
        if abs(y) <= close * force_over_PaD:
            break
        x = x_lo - y_lo * (x_hi - x_lo) / (y_hi - y_lo)
        walk_speed(problem, 10.0**x)
        y = probes.forces(problem)["multiplier"] - force_over_PaD
        visited.append((10.0**x, y + force_over_PaD))
        problem.log(f"false position: V = {10.0**x:.6g}, F/(P_a D) = {y + force_over_PaD:.8g}")
        if y < 0:
            x_lo, y_lo = x, y
            y_hi, side = (y_hi / 2, side) if side == -1 else (y_hi, -1)  # Illinois: halve the stale end
        else:
            x_hi, y_hi = x, y
            y_lo, side = (y_lo / 2, side) if side == 1 else (y_lo, 1)
    problem.set_force(force_over_PaD)  # from the state whose force was measured (at its released cap, if raised)
    problem.solve_steady(label=f"F/(P_a D)={force_over_PaD:.6g} (force control)")
    speed = probes.intruder_speed(problem)
    if abs(abs(speed) / problem.speed_scale - 1) > 1e-3:
        problem.set_scale(abs(speed))
        problem.solve_steady(label=f"F/(P_a D)={force_over_PaD:.6g}, S = {abs(speed):.4g}")
    problem.record.merge(release_cap(problem))
    return visited
