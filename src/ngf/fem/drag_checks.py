"""Checks of a converged drag state: each perturbs the problem, re-solves, measures the force,
and restores the converged state (so the continuation chain goes on from it untouched).

* :func:`regularization_sensitivity`: every floor and smoothing width times 0.5 and 2;
* :func:`rough_limit`: the intruder made rough (no slip) by a Navier-slip homotopy: the
  other limit of the intruder's surface condition (docs/intruder.md: at 1e-7 it needs 5 %
  *less* force than the frictionless one, at 1e-4 on the reduced geometry more);
* :func:`force_control_check`: force control at the force of this state, started from a
  neighbouring state of the chain, must come back to this speed.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from ..errors import ConvergenceError
from . import intruder_probes as probes
from .continuation import follow_path
from .intruder import G_, SPEED, U, IntruderProblem


@contextmanager
def trial(pb: IntruderProblem):
    """Run a perturbed solve; afterwards the converged state and every setting are back."""
    saved = pb.state.vec.CreateVector()
    saved.data = pb.state.vec
    settings = (pb.regularization, pb.friction.Get(), pb.force_control.Get(), pb.target_force.Get(),
                pb.target_speed.Get(), pb.speed_scale, pb.run)
    try:
        yield
    finally:
        pb.state.vec.data = saved
        pb.run = settings[6]
        pb.regularization = settings[0]
        pb.friction.Set(settings[1])
        pb.force_control.Set(settings[2])
        pb.target_force.Set(settings[3])
        if pb.speed_scale != settings[5]:
            pb.set_scale(settings[5])
        pb.target_speed.Set(settings[4])


def _force(pb: IntruderProblem) -> float:
    return probes.forces(pb)["multiplier"]


def regularization_sensitivity(pb: IntruderProblem, factors=(0.5, 2.0)) -> dict:
    """Relative change of ``F`` when all floors and widths are multiplied by each factor."""
    base = _force(pb)
    out = {"force_over_PaD": base}
    for f in factors:
        with trial(pb):
            pb.regularization = pb.regularization.scaled(f)
            try:
                pb.solve_steady(label=f"regularization x{f:g}")
                out[f"x{f:g}"] = _force(pb) / base - 1
            except ConvergenceError as exc:
                out[f"x{f:g}"] = None
                out[f"x{f:g}_error"] = str(exc)
    return out


def rough_limit(pb: IntruderProblem, largest: float = 1e6, smallest: float = 1e-2) -> dict:
    """``F`` of the rough (no-slip) intruder at this speed, by walking the Navier-slip
    coefficient ``k`` (scaled units) from ``smallest`` to ``largest`` in ``log10 k``.

    Reports the force and the remaining tangential slip (RMS over the intruder, relative to
    the intruder speed) at the end, so the no-slip limit can be judged.
    """
    from ngsolve import Integrate, InnerProduct, specialcf

    out = {"frictionless_force_over_PaD": _force(pb)}
    with trial(pb):
        def at(log_k):
            pb.friction.Set(10.0**log_k)
            return pb.solve_steady(label=f"friction k={10.0**log_k:.2g}")

        try:
            follow_path(at, pb.state, np.log10(smallest), np.log10(largest), 1.0, 1 / 16, pb.log)
        except ConvergenceError as exc:
            out.update(rough_force_over_PaD=None, error=str(exc), reached_coefficient=pb.friction.Get())
            return out
        n, m = specialcf.normal(2), pb.mesh
        slip = pb.velocity - pb.intruder_velocity(pb.state.components[SPEED])
        t_slip = slip - InnerProduct(slip, n) * n
        rms = np.sqrt(Integrate(InnerProduct(t_slip, t_slip), m, definedon=m.Boundaries("intruder")) / pb.intruder_length)
        out.update(rough_force_over_PaD=_force(pb), coefficient=largest,
                   tangential_slip=float(rms / abs(pb.state.components[SPEED].vec[0])), forces=probes.forces(pb))
    return out


def force_control_check(pb: IntruderProblem, start_state, start_scale: float, steps: int = 4) -> dict:
    """Force control at this state's force, started from ``start_state`` (a converged state
    of the chain at another speed, scaled by ``start_scale``), the force ramped in ``steps``.

    Returns the speed it comes back to and the relative error against this state's speed.
    """
    speed, force = abs(probes.intruder_speed(pb)), _force(pb)
    out = {"speed": speed, "force_over_PaD": force, "start_speed": None}
    with trial(pb):
        pb.state.vec.data = start_state
        for i in (U, G_, SPEED):  # the start in units of this state's scale
            pb.state.components[i].vec.data *= start_scale / pb.speed_scale
        out["start_speed"] = abs(probes.intruder_speed(pb))
        f0 = _force(pb)
        try:
            for k in range(1, steps + 1):
                pb.set_force(f0 + (force - f0) * k / steps)
                pb.solve_steady(label=f"force control {k}/{steps}")
        except ConvergenceError as exc:
            out.update(returned_speed=None, relative_error=None, error=str(exc))
            return out
        returned = abs(probes.intruder_speed(pb))
        out.update(returned_speed=returned, relative_error=returned / speed - 1)
    return out
