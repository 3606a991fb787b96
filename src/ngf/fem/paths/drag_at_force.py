"""Drag (the wall at rest) at a given force: a speed bracket, then false position in the speed.

Force control on the drag curve is ill posed near the plateau, where the force hardly moves
with the speed: :func:`walk_to_force_bracket` walks the speed chain down until the force is
bracketed, :func:`drag_force_solve` closes in by false position in ``log10 V`` under speed
control and switches to force control at the target. Built on :func:`~.walks.walk_speed`
and the cap release (:mod:`.cap`); used by :func:`ngf.api.drag_at_force`.
"""

from __future__ import annotations

import numpy as np

from .. import intruder_probes as probes
from ..intruder import IntruderProblem
from .cap import release_cap
from .walks import walk_speed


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
