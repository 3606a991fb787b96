"""Steady shear of the axisymmetric annular cell on its meridian half-plane (``dim = "axisym"``).

The cell ``R_i < r < R_o``, ``0 < z < H``, nothing depending on the azimuth; the forms of
:mod:`ngf.fem.swirl` (velocity ``(u_r, u_z, u_theta)`` Q2, pressure Q1, fluidity Q2 on the
quadrilaterals of :func:`ngf.geometry.meridian_mesh`, Taylor–Hood, measure ``r dr dz``) with the solve of :func:`ngf.fem.annular.solve_steady`.

Boundary conditions: rough (no-slip) cylinders, the inner one turning at ``W = Omega R_i``
(``u_theta = 1`` in scaled units), the outer one at rest; top and bottom frictionless
walls (``u_z = 0``, no shear traction: natural); zero fluidity flux everywhere (natural).
As in the plane, the outer wall's radial freedom sets the pressure level: its mean
pressure is ``P_a`` (``n.D.n = 0`` on a no-slip wall, so this is its mean normal stress),
one global multiplier; the wall is a cylinder ``r = R_o``, so the mean over its area
``2 pi R_o dz`` is the mean over its line ``dz`` (:func:`ngf.fem.forms.pressure_level`).

A free top (``axisym.top = "free"``, gravity on) is traction free, ``sigma n = 0``
(natural: no ``u_z`` condition, no pressure multiplier); there ``P -> 0`` and the law's
``P_eff = floored(P, P_min)`` (``regularization.pressure_floor``, a smooth floor
``P_min + (P + sqrt(P^2 + P_min^2))/2``) keeps the viscosity ``P_eff/g`` and the source
``sqrt(P_eff)`` finite and real; the exact pressure is still hydrostatic,
``P = Bo (H - z)``.

Gravity off: the exact solution does not depend on ``z`` and is the 1D annular solution
(:mod:`ngf.axisym`), with ``u_r = u_z = 0``. Gravity on (``Bo = rho_s g d / P_a``): still
``u_r = u_z = 0`` (quasi-static, no centrifugal term), the pressure is hydrostatic,
``P = 1 - Bo (z - H/2)``, and the swirl depends on ``z`` through ``P``.

The start is the 1D solution (``u_theta = v(r)/W``, ``G = g(r)/W``, ``u_r = u_z = 0``) with
the hydrostatic pressure, followed by the frozen-fluidity Stokes solve.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..config import AnnularRun
from ..geometry import meridian_mesh
from . import forms, swirl
from .annular import SteadyDiscretization, solve_steady
from .fields import set_boundary_values
from .newton import NewtonRecord
from .starts import radial_fields

U_R, U_Z, U_THETA, PRESSURE, FLUIDITY, MULTIPLIER = range(6)


def _spaces(mesh, free_top: bool = False):
    """``(u_r, u_z, u_theta, P, G[, multiplier])``: the multiplier of the outer wall's mean
    pressure only under a lid; a free top has no ``u_z = 0`` condition."""
    from ngsolve import H1, NumberSpace

    walls = "inner|outer"
    radial = H1(mesh, order=2, dirichlet=walls)
    axial = H1(mesh, order=2, dirichlet="inner|outer|bottom" + ("" if free_top else "|top"))
    swirl_ = H1(mesh, order=2, dirichlet=walls)
    space = radial * axial * swirl_ * H1(mesh, order=1) * H1(mesh, order=2)
    return space if free_top else space * NumberSpace(mesh, definedon=mesh.Boundaries("outer"))


def _velocity(trial_or_state):
    return tuple(trial_or_state[i] for i in (U_R, U_Z, U_THETA))


def _pressure_level(a, space, trial, test, outer_length: float) -> None:
    """Under a lid: the outer wall's mean pressure is 1 (a free surface needs nothing)."""
    if len(space.components) > MULTIPLIER:
        a += forms.pressure_level(trial[PRESSURE], test[PRESSURE], trial[MULTIPLIER], test[MULTIPLIER], outer_length)


def _residual_form(space, law: forms.ScaledLaw, outer_length: float, weight: float = 0.0):
    """Nonlinear residual of ``(u_r, u_z, u_theta, P, G[, multiplier])``; ``weight`` is ``Bo``."""
    from ngsolve import BilinearForm

    trial, test = space.TnT()
    u, w = _velocity(trial), _velocity(test)
    P, G, q, phi = trial[PRESSURE], trial[FLUIDITY], test[PRESSURE], test[FLUIDITY]
    a = BilinearForm(space)
    bulk = swirl.momentum(law, u, P, G, w) + swirl.incompressibility(u, q)
    if weight:
        bulk += swirl.gravity(weight, w)
    a += bulk.Compile()
    a += swirl.fluidity(law, u, P, G, phi).Compile()
    _pressure_level(a, space, trial, test, outer_length)
    return a


def _start_form(space, law: forms.ScaledLaw, fluidity, outer_length: float, weight: float = 0.0):
    """Stokes problem with the viscosity ``1/G_eff`` of a frozen ``fluidity`` (and gravity)."""
    from ngsolve import BilinearForm

    trial, test = space.TnT()
    u, w = _velocity(trial), _velocity(test)
    P, G, q, phi = trial[PRESSURE], trial[FLUIDITY], test[PRESSURE], test[FLUIDITY]
    a = BilinearForm(space)
    a += swirl.frozen_momentum(law, u, P, fluidity, w) + swirl.incompressibility(u, q)
    if weight:
        a += swirl.gravity(weight, w)
    a += forms.hold(G, fluidity, phi)
    _pressure_level(a, space, trial, test, outer_length)
    return a


def _set_initial_state(state, run: AnnularRun, weight: float = 0.0) -> None:
    """The 1D solution: ``u_theta = v(r)/W``, ``G = g(r)/W``, hydrostatic ``P``."""
    from ngsolve import CoefficientFunction, x, y

    u_theta, fluidity, _ = radial_fields(run.geometry, run.material, run.wall_speed,
                                         run.regularization.fluidity_floor, x)
    c = state.components
    c[U_R].vec[:] = 0.0
    c[U_Z].vec[:] = 0.0
    c[U_THETA].Set(u_theta)
    set_boundary_values(c[U_THETA], CoefficientFunction(1.0), "inner")
    # no slip at rest: the spline of the 1D velocity is not exactly 0 at R_o (6e-5 of W at a
    # gap of 10 d), and Newton never moves Dirichlet values
    set_boundary_values(c[U_THETA], CoefficientFunction(0.0), "outer", exact=True)
    H = run.axisym.height
    c[PRESSURE].Set(weight * (H - y) if run.axisym.top == "free" else 1 - weight * (y - H / 2))
    c[FLUIDITY].Set(fluidity)
    if len(c) > MULTIPLIER:
        c[MULTIPLIER].vec[:] = 0.0


def discretization(weight: float, free_top: bool = False) -> SteadyDiscretization:
    """The meridian half-plane's discretization with gravity ``Bo = weight`` (0: none) and a
    lid or a free surface on top."""
    from ngsolve import x

    return SteadyDiscretization(
        spaces=partial(_spaces, free_top=free_top), law=swirl.swirl_law,
        residual_form=partial(_residual_form, weight=weight), start_form=partial(_start_form, weight=weight),
        set_initial_state=partial(_set_initial_state, weight=weight),
        pressure=PRESSURE, fluidity=FLUIDITY, multiplier=None if free_top else MULTIPLIER, weight=x,
        positive_pressure=not free_top,  # P -> 0 at a free surface: P_eff's floor keeps the law real
    )


@dataclass
class CellSolution:
    """A converged state of the axisymmetric cell with what is needed to post-process it."""

    run: AnnularRun
    mesh: object
    state: object
    law: forms.ScaledLaw
    record: NewtonRecord
    weight: float  # Bo = rho_s g d / P_a (0: gravity off)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def velocity(self):
        """``(u_r, u_z, u_theta)``: the scaled velocity components (GridFunctions)."""
        return _velocity(self.state.components)

    @property
    def velocity_vector(self):
        """The scaled velocity as one 3-vector coefficient function ``(u_r, u_z, u_theta)``."""
        from ngsolve import CoefficientFunction

        return CoefficientFunction(self.velocity)

    @property
    def pressure(self):
        return self.state.components[PRESSURE]

    @property
    def scaled_fluidity(self):
        return self.state.components[FLUIDITY]

    def stress_ratio_cf(self):
        return self.law.stress_ratio(self.velocity, self.scaled_fluidity)

    def sample(self, cf, r, z) -> np.ndarray:
        """Evaluate a coefficient function at points ``(r, z)``."""
        r, z = np.broadcast_arrays(np.asarray(r, float), np.asarray(z, float))
        vals = np.asarray(cf(self.mesh(r.ravel(), z.ravel())))
        return vals.reshape(r.size, -1).squeeze()

    def radial_profile(self, n: int = 401, height: float | None = None) -> dict[str, np.ndarray]:
        """``v_theta/(Omega R_i)``, fluidity and ``mu`` along the radius at ``z = height``
        (default mid-height)."""
        g = self.run.geometry
        r = np.linspace(g.inner_radius, g.outer_radius, n)
        z = np.full_like(r, self.run.axisym.height / 2 if height is None else height)
        return {
            "r": r,
            "z": z,
            "v_over_wall_speed": self.sample(self.velocity[2], r, z),
            "fluidity": self.sample(self.scaled_fluidity, r, z) * self.law.speed_scale,
            "stress_ratio": self.sample(self.stress_ratio_cf(), r, z),
        }

    def wall_torque(self, boundary: str = "inner") -> float:
        """``|T|/(2 pi)``: the reaction torque on the wall ``boundary`` (``inner`` or ``outer``).

        The momentum residual tested with the lift of ``e_theta`` on that wall is
        ``int (sigma n).e_theta r dz = -+ sigma_rtheta R H`` (variationally consistent, as in
        the plane); the torque is ``R`` times it.
        """
        from ngsolve import BND, CoefficientFunction, GridFunction

        lift = GridFunction(self.state.space)
        lift.components[U_THETA].Set(CoefficientFunction(1.0), BND, definedon=self.mesh.Boundaries(boundary))
        res = self.state.vec.CreateVector()
        form = _residual_form(self.state.space, self.law, 1.0, self.weight)
        form.Apply(self.state.vec, res)
        g = self.run.geometry
        radius = g.inner_radius if boundary == "inner" else g.outer_radius
        return radius * abs(float(np.dot(res.FV().NumPy(), lift.vec.FV().NumPy())))

    def wall_torque_stress_ratio(self) -> float:
        """``mu_w``: the mean shear stress on the inner wall, ``T / (2 pi R_i^2 H)``, over its
        mean pressure: ``P_a`` under a lid, ``Bo H / 2`` (hydrostatic) under a free surface."""
        g, cell = self.run.geometry, self.run.axisym
        mean_pressure = self.weight * cell.height / 2 if cell.top == "free" else 1.0
        return self.wall_torque("inner") / (g.inner_radius**2 * cell.height * mean_pressure)


def solve_annular_axisym(run: AnnularRun, log=print) -> CellSolution:
    """Steady shear of the axisymmetric cell; raises ConvergenceError on failure."""
    t0 = time.perf_counter()
    mesh = meridian_mesh(run.geometry, run.axisym.height, run.mesh)
    t_mesh = time.perf_counter() - t0
    weight = run.axisym.weight(run.material)
    state, law, record = solve_steady(run, mesh, discretization(weight, run.axisym.top == "free"), log)
    timings = {"mesh": t_mesh, "total": time.perf_counter() - t0, **record.timings}
    log(
        f"annular axisym: converged in {record.iterations} Newton steps, {state.space.ndof} DOFs, "
        f"{mesh.ne} elements, Bo = {weight:.4g}, {timings['total']:.1f} s"
    )
    return CellSolution(run, mesh, state, law, record, weight, timings)
