"""Drag and rest from nothing, the wall at rest: the designed cold path and its steps.

:func:`cold_drag_solve` (drag, ``Omega = 0``) and :func:`cold_rest_solve` (the regularized
rest state under force control) start from a guessed state: the linear Stokes problem with a
frozen fluidity (:func:`frozen_stokes_start`), then the pressure coupling ``beta`` walked from
0 to the model (:func:`pressure_coupling_path`), then, for drag, the relative fluidity floor
walked down (:func:`floor_walk`). Kept apart from the creep path (:mod:`.creep`), which reuses
only the Stokes start, and from the walks, which continue a state these reach. The tunables
``COLD_FLUIDITY_FLOOR``, ``FLOOR_NEWTON_FAILURES`` and ``BETA_REJECT_FACTOR`` are read here.
"""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError
from ..intruder import G_, IntruderProblem
from ..newton import NewtonRecord
from ..pseudo_time import newton_else_pseudo_transient
from .cap import release_cap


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

    With a granular disc (``intruder_fluidity = material``) step 2 is followed by
    :func:`consistent_disc_start`: the fluidity solved at the Stokes velocity, then Stokes
    again.
    """
    target = problem.run.regularization
    total, cold = stokes_start(problem)
    if problem.material:
        total.merge(consistent_disc_start(problem))
    total.merge(pressure_coupling_path(problem))
    if target.fluidity_floor < cold:
        total.merge(floor_walk(problem, cold, target))
    problem.regularization = target
    total.merge(release_cap(problem))
    problem.record.merge(total)
    return total


def stokes_start(problem: IntruderProblem) -> tuple[NewtonRecord, float]:
    """Steps 1 and 2 of :func:`cold_drag_solve`: the cold fluidity floor (the run's, within
    ``[COLD_FLUIDITY_FLOOR, 1e-2]``), the translation start, ``beta = 0``, and the linear
    Stokes problem at the start's frozen fluidity. Returns its record and that floor."""
    target = problem.run.regularization
    cold = min(max(target.fluidity_floor, COLD_FLUIDITY_FLOOR), 1e-2)
    problem.regularization = target.model_copy(update={"fluidity_floor": cold})
    problem.translation_start()
    problem.pressure_coupling.Set(0.0)
    return frozen_stokes_start(problem), cold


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
    from ..continuation import follow_path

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


def fluidity_at_frozen_velocity(problem: IntruderProblem) -> NewtonRecord:
    """The steady fluidity equation alone, velocity, pressure and multipliers held: Newton on
    the fluidity's unknowns and rows (``IntruderProblem.newton(only=G_)``). Not added to
    ``problem.record``."""
    return problem.newton(problem.form(), only=G_).solve(label="fluidity at the frozen velocity")


def consistent_disc_start(problem: IntruderProblem) -> NewtonRecord:
    """After the Stokes start of a granular disc: the fluidity made consistent with that
    velocity (:func:`fluidity_at_frozen_velocity`), then the frozen-fluidity Stokes problem
    again (:func:`frozen_stokes_start`), so that the ``beta = 0`` Newton starts with velocity
    and fluidity in balance.

    Why (docs/results/q1/README.md (7)): the translation start leaves the disc's fluidity at the
    floor, so at the Stokes start nine tenths of the disc are at the stress-ratio cap, a
    perfectly plastic solid. Q1's ``beta = 0`` Newton kept a quarter of the disc capped and
    stalled, and pseudo time failed after it (Q1 at 0.1 d, at a ring of 0.15 d with a 0.3 d
    bed, and on the paper geometry at 0.17 d). With this start the same Newton converged from
    a residual of 0.031 in 4 iterations, the reduced cell's Q1 disc at 0.15 d reached the same
    forces as before to 1e-15 with 52 factorizations in all instead of 70 in the record.

    It only builds a start: if the fluidity solve does not converge (Q1 at 0.1 d on the paper
    geometry: the residual stalled at 3-6e-3 after 30 iterations, from 0.51), its last
    iterate is kept and the path goes on, as it would have without this step."""
    try:
        total = fluidity_at_frozen_velocity(problem)
    except ConvergenceError as exc:
        problem.log(f"consistent disc start: {exc}; its last iterate is kept as the start")
        total = NewtonRecord()
    total.merge(frozen_stokes_start(problem, label="stokes start again (the consistent fluidity)"))
    return total


def pressure_coupling_path(problem: IntruderProblem) -> NewtonRecord:
    """From a start, Newton at pressure coupling ``beta = 0`` (pseudo-transient
    continuation if that fails), then ``beta`` walked to 1 (the model) with step control,
    the couplings before 1 solved to ``solver.path_tolerance`` (their states only start the
    next step)."""
    from ..continuation import follow_path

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
