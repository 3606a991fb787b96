"""Initial states shared by the 2D solvers: the 1D axisymmetric solution as fields.

The 1D solution (:mod:`ngf.axisym`) of annular shear at wall speed ``W`` is exact to
discretization; interpolated onto any 2D mesh of the annulus (with or without the intruder
hole), or onto the meridian half-plane of the axisymmetric cell, it gives the velocity
``u = v(r)/W e_theta`` and the fluidity ``G = g(r)/W`` (scaled by ``W``), the starting point
of every solve with the inner wall turning.
"""

from __future__ import annotations

import numpy as np

from ..axisym import solve_axisymmetric


def radial_fields(geometry, material, wall_speed: float, fluidity_floor: float, radius, nodes: int = 2401):
    """``(u_theta, G, one_d)``: the scaled 1D swirl ``v(r)/W`` and fluidity ``g(r)/W`` as NGSolve
    coefficient functions of the coefficient function ``radius``, and the 1D solution.

    ``G`` is interpolated in ``log g`` (it spans ten decades), bounded below by the floor
    ``fluidity_floor`` (relative to ``W``).
    """
    from ngsolve import BSpline, exp

    W = wall_speed
    one_d = solve_axisymmetric(W, material, geometry.inner_radius, geometry.outer_radius)
    r_nodes = np.linspace(geometry.inner_radius, geometry.outer_radius, nodes)
    knots = [r_nodes[0]] + list(r_nodes) + [r_nodes[-1]]
    u_theta = BSpline(2, knots, list(one_d.velocity(r_nodes) / W))
    log_g = BSpline(2, knots, list(np.log(np.maximum(one_d.fluidity(r_nodes), fluidity_floor * W))))
    return u_theta(radius), exp(log_g(radius)) / W, one_d


def axisymmetric_fields(geometry, material, wall_speed: float, fluidity_floor: float, nodes: int = 2401):
    """``(u, G, one_d)`` on the plane: :func:`radial_fields` with ``r = |x|`` and
    ``u = u_theta(r) e_theta``."""
    from ngsolve import sqrt, x, y

    from .fields import azimuthal

    r = sqrt(x * x + y * y)
    u_theta, fluidity, one_d = radial_fields(geometry, material, wall_speed, fluidity_floor, r, nodes)
    return u_theta * azimuthal(), fluidity, one_d
