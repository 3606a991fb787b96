"""Continuation of a converged intruder state in one parameter: force, speed, wall speed.

:func:`_walk` follows a path in one parameter with step control
(:func:`~ngf.fem.continuation.follow_path`) and adds the work to the problem's record;
:func:`walk_force`, :func:`walk_speed` and :func:`walk_wall_speed` are its uses, and
:func:`walk_force_by_speed` reaches a force where force steps stall by walking the speed
instead. The studies and ladders chain states with these; the creep path (:mod:`.creep`) and
the drag at a force (:mod:`.drag_at_force`) are built on them. ``FORCE_STEP_ITERATIONS`` lives
here, read by :func:`walk_force` and by :func:`~ngf.fem.paths.creep.reference_at_force`.
"""

from __future__ import annotations

import numpy as np

from .. import intruder_probes as probes
from ..intruder import SPEED, IntruderProblem
from ..newton import NewtonRecord
from .cap import release_cap, restore_capped


# Newton iterations of a force step before the target (walk_force; the target keeps
# solver.max_iterations). In the envelope's ladder logs of 2026-12-16 63 of 65 converged force
# steps took at most 8 iterations (one 16, one 28), and 8 of the 30 failed steps failed only
# after 28-30: at 12 they fail sooner and the failure budget hands over to the speed walk.
FORCE_STEP_ITERATIONS = 12


def _walk(problem: IntruderProblem, set_parameter, start: float, stop: float, step: float, min_step: float,
          label, initial_step: float | None = None, predictor: bool = False,
          path_tolerance: float | None = None, max_failures: int | None = None,
          path_iterations: int | None = None) -> NewtonRecord:
    """Continue the converged state from ``start`` to ``stop`` in one parameter
    (:func:`follow_path`): ``set_parameter(s)`` puts the problem at ``s``, then Newton on the
    steady system; the steps before ``stop`` to ``path_tolerance`` and in at most
    ``path_iterations`` Newton iterations if given. The work is added to ``problem.record``
    (what results report)."""
    from ..continuation import follow_path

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
                        close: float = 0.05, max_steps: int = 12, relax: bool = True) -> NewtonRecord:
    """Force control across the stiff stretch near and above ``F_c``, where a few per cent in
    ``F`` move the creep speed by decades and Newton in ``F`` stalls: the speed is walked
    instead (speed control, the force free). Secant steps in ``log10 V`` on the creep curve
    ``F(V)`` (monotone there), each at most ``decades_per_step`` and each continued from the
    last converged state, until the next secant step would be shorter than ``close`` decades
    (or ``F`` is within 1e-3 of the target); then force control at the target from there. (A
    1 % force tolerance left 40 % in ``V`` to the force-controlled Newton near ``F_c``, where
    ``F(V)`` is flat: 11 damped iterations.)

    ``relax``: the speed-controlled states (they only feed the secant and start the next
    solve; the force-controlled solve at the target is always to ``solver.tolerance``) are
    solved to ``solver.path_tolerance``. Measured on the quick family's step to 1.05 `F_c`
    (coarse paper mesh): 29 -> 22 factorizations, the same speed to 8e-10 (reduced cell:
    13 -> 9; docs/benchmarks.md, fourteenth session).

    Falls back to :func:`walk_force` if the intruder does not move along the load.
    """
    from ..continuation import follow_path

    along = problem.state.components[SPEED].vec[0] * problem.speed_scale  # speed along e_F
    if along <= 0:
        return walk_force(problem, force_over_PaD)
    rec = NewtonRecord()

    def at(log_v):
        problem.set_speed(10.0**log_v)
        return problem.newton(problem.form()).solve(label=f"V={10.0**log_v:.3g} (speed control)")

    target, x = force_over_PaD, float(np.log10(along))
    with problem.relaxed(problem.run.solver.path_tolerance if relax else None):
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


def _set_wall_speed(problem: IntruderProblem, wall_speed: float) -> None:
    """The wall speed ``W`` and with it the speed scale ``S = W`` of a creep run (the scaled
    fields stay: the predictor)."""
    problem.run = problem.run.model_copy(update={"wall_speed": wall_speed})
    problem.set_scale(wall_speed)


def walk_wall_speed(problem: IntruderProblem, wall_speed: float, max_decades_per_step: float = 1.0) -> NewtonRecord:
    """Creep at fixed force: continue a converged state to the wall speed ``wall_speed`` in
    ``log10 W`` (scale ``S = W``; the scaled fields of the last state are the predictor).

    Why a decade a step (as :func:`walk_speed`): the quick run's wall-speed ladder (1e-5 to
    1e-6, 1e-4, 1e-3, coarse paper mesh) cost 31 factorizations in half decades, 23 with the
    half-decade states to ``solver.path_tolerance`` and 19 a decade a step, the same creep
    speeds to 1e-8 (reduced cell: 29, 23, 14; docs/benchmarks.md, fourteenth session)."""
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
