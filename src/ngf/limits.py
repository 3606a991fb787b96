"""Limits checked before meshing: cases the discretization cannot resolve are refused.

**The fluidity floor against the background fluidity (creep).** A creeping intruder moves
through the fluidity the turning wall spreads into the bed; away from the wall it decays
roughly like ``exp(-x sqrt|mu - mu_s| / A)`` (the cooperativity length ``xi = A d /
sqrt|mu - mu_s|``). The 2D solver's viscosity uses ``g_eff ~ g + g_min`` (the smooth floor
of :class:`ngf.config.Regularization`, ``g_min`` relative to the wall speed ``W``), so
where the background fluidity at the intruder is not far above ``g_min`` the creep speed
is the floor's, not the model's: a relative error of about ``g_min/g``. The 1D annular
solution (:mod:`ngf.axisym`, milliseconds) gives that background ``g(R_i + L)`` before any
mesh is made; a creep case needs ``g(R_i + L) >= FLOOR_MARGIN g_min`` (1 % and less).
Measured on the default annulus at ``W = 1e-5`` (docs/envelope.md): ``g/W`` at ``L/d`` = 24,
34, 40, 50, 60, 80 is 4.3e-3, 3.1e-4, 6.0e-5, 3.3e-6, 1.7e-7, 3.5e-10 (``A = 1.8``) and
7.6e-8 at ``A = 0.48``, ``L/d = 24``: with the default ``g_min = 1e-7`` the last four are
refused, with the distance that would be allowed and the floor that would be needed.

**The drag speed (the steady solver).** The wake behind a dragged intruder unloads as the
speed rises. On the paper's case, default mesh (docs/envelope.md, the drag class, 2026-12-22)
the smallest pressure is 0.31 ``P_a`` at ``V = 1e-7``, 0.19 at ``1e-3`` and 0.005 at
``1e-2``, where the stress-ratio cap binds (0.84: a solution of the capped model, labelled
so); at ``V = 0.1`` the cold solve does not converge (its floor walk stalls). A steady
solution with positive pressure behind the intruder is not reached above
``DRAG_SPEED_LIMIT``, the fastest speed of the paper's Fig. 2, so faster steady drag is
refused before meshing (the time-stepped solver, which cuts its step where the pressure
would go negative, is not limited).
"""

from __future__ import annotations

import numpy as np

from .errors import InputError

FLOOR_MARGIN = 100.0  # background fluidity at the intruder / fluidity floor, at least
DRAG_SPEED_LIMIT = 1e-2  # V sqrt(rho_s/P_a) of a steady drag case, at most


def background_fluidity(run, radii=None):
    """``g/W`` (in ``1/d``) of the 1D annular solution of ``run``'s material, annulus and wall
    speed at ``radii`` (default: the intruder's centre, ``R_i + L``)."""
    from .axisym import solve_axisymmetric

    g = run.geometry
    sol = solve_axisymmetric(run.wall_speed, run.material, g.inner_radius, g.outer_radius)
    r = g.inner_radius + g.distance if radii is None else radii
    return sol.fluidity(r) / run.wall_speed


def check_resolvable(run) -> None:
    """Refuse (an :class:`InputError`) a steady drag case faster than ``DRAG_SPEED_LIMIT``
    (naming ``speed``) and a creep case whose background fluidity at the intruder is below
    ``FLOOR_MARGIN`` times the fluidity floor (naming ``geometry.distance``)."""
    if run.speed is not None and run.speed > DRAG_SPEED_LIMIT:
        raise InputError(
            "speed", run.speed,
            f"<= {DRAG_SPEED_LIMIT:g} (V sqrt(rho_s/P_a)) for a steady drag: the wake behind the intruder unloads "
            f"(its smallest pressure 0.005 P_a at 1e-2 on the paper's case, where the stress-ratio cap binds) and "
            f"the steady solver reaches no solution with positive pressure above it (measured: V = 0.1 fails); "
            f"the time-stepped solver (ngf transient intruder) is not limited")
    if not (run.wall_speed > 0 and run.force is not None):
        return  # drag and force at rest: the fluidity is the intruder's own, no background
    floor = run.regularization.fluidity_floor
    here = float(background_fluidity(run))
    if here >= FLOOR_MARGIN * floor:
        return
    g = run.geometry
    lo, hi = g.diameter / 2 + 2.0, g.outer_radius - g.inner_radius - g.diameter / 2 - 2.0  # IntruderGeometry's range
    x = np.linspace(lo, hi, 801)
    ok = x[background_fluidity(run, g.inner_radius + x) >= FLOOR_MARGIN * floor]
    where = f"<= {ok.max():.3g}" if ok.size else "none"
    lower = (f"lower regularization.fluidity_floor below {here / FLOOR_MARGIN:.2g}" if here > 0 else
             "the 1D fluidity there is below round-off")
    raise InputError(
        "geometry.distance", g.distance,
        f"{where} (L/d) at A = {run.material.A:g}, mu_s = {run.material.mu_s:g}, wall speed {run.wall_speed:g}: the "
        f"1D background fluidity at the intruder is {max(here, 0.0):.2g} W/d, below {FLOOR_MARGIN:g} x the fluidity "
        f"floor g_min = {floor:g} W/d, which would set the creep speed (the floor adds g_min to the fluidity); bring "
        f"the intruder nearer the wall, or {lower}")
