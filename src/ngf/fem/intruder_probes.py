"""What is measured on a converged intruder state: the force on the intruder (three ways),
its speed, the fluidity there, ``mu`` on the radius and near the intruder, the extremes of
``mu`` and ``P``.

Separate from the problem (:mod:`ngf.fem.intruder`) and from the paths that reach a state
(:mod:`ngf.fem.paths`): a measurement reads the state and changes nothing, and
every one of these is a function of the problem alone.
"""

from __future__ import annotations

import numpy as np

from . import forms
from .intruder import G_, LAM_C, RADIAL, SPEED, U, IntruderProblem


def cap_active(problem: IntruderProblem, max_stress_ratio: float | None = None) -> bool:
    """Whether the stress-ratio cap binds (``max mu >= 0.98 cap``); pass ``max mu`` if known."""
    if max_stress_ratio is None:
        max_stress_ratio = extremes(problem)["max_stress_ratio"]
    return bool(max_stress_ratio >= 0.98 * problem.regularization.stress_ratio_cap)


def force(problem: IntruderProblem) -> float:
    """``F/(P_a D)`` along the load direction: the constraint force ``-int lam (n.e_F) ds``."""
    from ngsolve import Integrate

    c = problem.state.components
    applied = problem.applied_force_density(c[U], c[LAM_C], problem.intruder_velocity(c[SPEED], c[RADIAL]))
    m = problem.mesh
    return Integrate(applied, m, definedon=m.Boundaries("intruder")) / problem.run.geometry.diameter


def forces(problem: IntruderProblem) -> dict[str, float]:
    """Applied force along the load direction, ``F/(P_a D)``, computed three ways.

    ``multiplier``: ``-int lam (n.e_F) ds`` (the constraint force, the reported value);
    ``residual``: the momentum residual tested with the lift of ``e_F`` on the intruder
    (variationally consistent); ``traction``: ``-int (sigma n).e_F ds`` from the fields.
    """
    from ngsolve import BND, BilinearForm, GridFunction

    D, m, st = problem.run.geometry.diameter, problem.mesh, problem.state
    e = problem.load_direction
    gamma = m.Boundaries("intruder")
    law = problem.law()
    (u, _, G, *_), (w, *_) = trial, test = problem.space.TnT()
    a = BilinearForm(problem.space)
    a += forms.momentum(law, u, problem.bed_pressure(trial), G, w)
    res = st.vec.CreateVector()
    a.Apply(st.vec, res)
    lift = GridFunction(problem.space)
    lift.components[U].Set(e, BND, definedon=gamma)
    f_res = float(np.dot(res.FV().NumPy(), lift.vec.FV().NumPy()))
    f_trac = _traction_force(problem, law)
    return {"multiplier": force(problem), "residual": f_res / D, "traction": f_trac / D}


def _traction_force(problem: IntruderProblem, law, points: int = 1440) -> float:
    """``-int (sigma n).e_F ds`` by the trapezoid rule on the circle, fields evaluated
    ``1e-3 D/2`` into the granular material: the curved elements approximate the circle
    only to ~1e-5 d, and a point on the wrong side would see the rigid disc (no stress)."""
    from ngsolve import Id, Sym, grad

    a = problem.run.geometry.diameter / 2
    theta = np.linspace(0, 2 * np.pi, points, endpoint=False)
    nx, ny = np.cos(theta), np.sin(theta)
    cx, cy = problem.centre
    pts = problem.mesh(cx + a * (1 + 1e-3) * nx, cy + a * (1 + 1e-3) * ny)
    u, P, G = problem.velocity, problem.pressure, problem.scaled_fluidity
    sigma = -P * Id(2) + 2 * law.viscosity(u, P, G) * Sym(grad(u))
    s = np.asarray(sigma(pts)).reshape(points, 2, 2)
    traction_y = s[:, 1, 0] * nx + s[:, 1, 1] * ny  # (sigma n) . e_y ; e_F = -sense e_y
    return problem.sense * float(np.sum(traction_y) * a * 2 * np.pi / points)


def intruder_speed(problem: IntruderProblem) -> float:
    """Normalized intruder speed, signed along the wall's direction of motion."""
    return -float(problem.state.components[SPEED].vec[0]) * problem.speed_scale


def fluidity_at_intruder(problem: IntruderProblem) -> float:
    """Normalized fluidity at the intruder centre (a meshed disc) or mean on its boundary."""
    from ngsolve import Integrate

    G = problem.state.components[G_]
    if problem.meshed_disc:
        return float(G(problem.mesh(*problem.centre))) * problem.speed_scale
    mean = Integrate(G, problem.mesh, definedon=problem.mesh.Boundaries("intruder")) / problem.intruder_length
    return float(mean) * problem.speed_scale


def radial_profile(problem: IntruderProblem, n: int = 401) -> dict[str, np.ndarray]:
    """Fluidity and ``mu`` on the radial line from the inner wall through the intruder centre."""
    g = problem.run.geometry
    r = np.linspace(g.inner_radius, g.outer_radius, n)
    zero = np.zeros_like(r)
    fl = problem.sample(problem.state.components[G_], r, zero, inside=True) * problem.speed_scale
    mu = problem.sample(problem.law().stress_ratio(problem.velocity, problem.scaled_fluidity), r, zero)
    return {"r_over_d": r, "fluidity": fl, "stress_ratio": mu}


def near_field(problem: IntruderProblem, half_width: float = 4.0, n: int = 121) -> dict[str, np.ndarray]:
    """``mu`` on an ``n x n`` grid of the square ``c +- half_width`` (NaN inside the disc)."""
    cx, cy = problem.centre
    xs = np.linspace(cx - half_width, cx + half_width, n)
    ys = np.linspace(cy - half_width, cy + half_width, n)
    X, Y = np.meshgrid(xs, ys)
    mu = problem.sample(problem.law().stress_ratio(problem.velocity, problem.scaled_fluidity), X, Y)
    return {"x_over_d": X.ravel() - cx, "y_over_d": Y.ravel() - cy, "stress_ratio": mu}


def extremes(problem: IntruderProblem) -> dict[str, float]:
    """Largest stress ratio (to show the cap is inactive) and smallest pressure.

    ``mu`` is sampled at the vertices and element centres of the granular region.
    """
    m = problem.mesh
    pts = problem.granular_points()
    law = problem.law()
    mu = np.asarray(law.stress_ratio(problem.velocity, problem.scaled_fluidity)(m(pts[:, 0], pts[:, 1]))).ravel()
    p = problem.state.vec.FV().NumPy()[problem.pressure_dofs()]
    return {"max_stress_ratio": float(np.nanmax(mu)), "min_pressure": float(p.min())}


def dissipation(problem: IntruderProblem) -> dict[str, float]:
    """Where the drag's work goes: the stress power ``int sigma:D dA`` of each meshed region.

    In steady flow with the walls at rest the only power put in is the intruder's,
    ``F . V`` (per unit depth), and it is all dissipated::

        F . V = int sigma:D dA = int [2 (P/g) D:D - P div v] dA    (= int mu P gamma_dot dA)

    so the regions' shares say where a change of the drag force comes from. Normalized units
    (``P_a d^2 sqrt(P_a/rho_s)`` per unit depth); with the scaled fields ``u = v/W``,
    ``G = g/W`` the integrand is ``W [2 (P/G) D(u):D(u) - P div u]``. Returns the power of
    ``granular`` (the bed), of ``intruder`` (a granular disc's interior; 0 for the other
    interiors) and ``input`` ``F . V``. The integrals use the assembled momentum form's
    quadrature (order 4 for P2 velocities), on which the identity holds to round-off (the
    integrand is not a polynomial: order 12 moves the sum by about 1e-4 on the 0.3 d mesh)."""
    from ngsolve import Integrate, div

    law, m, W = problem.law(), problem.mesh, problem.speed_scale
    u, P, G = problem.velocity, problem.pressure, problem.scaled_fluidity
    # the momentum form's own integrand tested with u (forms.momentum): D:D, or dev D:D for Q1/P0
    density = W * (2 * law.viscosity(u, P, G) * law.rate_product(u, u) - P * div(u))
    order = 2 * problem.space.components[U].globalorder

    def region(name):
        return float(Integrate(density, m, order=order, definedon=m.Materials(name)))

    power = {"granular": region("granular"), "intruder": region("intruder") if problem.material else 0.0}
    power["input"] = abs(force(problem) * problem.run.geometry.diameter * intruder_speed(problem))
    return power
