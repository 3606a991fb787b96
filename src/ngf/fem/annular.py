"""2D steady annular shear: mixed velocity–pressure and fluidity, full Newton.

The element is the run's ``element`` (:mod:`ngf.fem.elements`): Taylor–Hood P2/P1 with P2
fluidity on curved triangles (default), or the paper's Q1/P0 with Q1 fluidity on quadrilaterals.

Boundary conditions (paper, SPEC §2): no slip on both walls, the inner wall turning at
``W = Omega R_i`` (counter-clockwise, ``v = W e_theta``), the outer wall at rest; zero fluidity
flux on both walls (natural). The outer wall's radial freedom sets the pressure level; in a
steady state the wall does not move and the condition becomes "mean normal stress on the
outer wall is ``-P_a``". On a no-slip wall ``n.D.n = 0`` (incompressibility), so this is
``mean_{outer} P = 1``, imposed with one global Lagrange multiplier.

The start is the 1D axisymmetric solution (:mod:`ngf.axisym`) interpolated onto the mesh; if
Newton fails from there, the solve is continued from a larger fluidity floor down to the
requested one (:func:`ngf.fem.continuation.ladder`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..config import AnnularRun, Regularization
from ..geometry import annulus_mesh
from . import forms
from .continuation import ladder
from .elements import P2, Element
from .fields import azimuthal, block, row_scale, set_boundary_values
from .newton import Newton, NewtonRecord
from .starts import axisymmetric_fields


@dataclass
class AnnularSolution:
    """A converged 2D annular state with what is needed to post-process it."""

    run: AnnularRun
    mesh: object
    state: object  # GridFunction on (velocity, pressure, fluidity, multiplier)
    law: forms.ScaledLaw
    record: NewtonRecord
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def velocity(self):
        return self.state.components[0]

    @property
    def pressure(self):
        return self.state.components[1]

    @property
    def scaled_fluidity(self):
        return self.state.components[2]

    def stress_ratio_cf(self):
        return self.law.stress_ratio(self.velocity, self.scaled_fluidity)

    def sample(self, cf, x, y) -> np.ndarray:
        """Evaluate a coefficient function at points ``(x, y)``."""
        vals = np.asarray(cf(self.mesh(np.asarray(x, float), np.asarray(y, float))))
        return vals.reshape(len(x), -1).squeeze()

    def radial_profile(self, n: int = 401, angle: float = 0.0) -> dict[str, np.ndarray]:
        """Velocity ratio ``v_theta/(Omega R_i)``, normalized fluidity and ``mu`` along a radius."""
        g = self.run.geometry
        r = np.linspace(g.inner_radius, g.outer_radius, n)
        c, s = np.cos(angle), np.sin(angle)
        x, y = r * c, r * s
        u = self.sample(self.velocity, x, y)
        return {
            "r": r,
            "v_over_wall_speed": -u[:, 0] * s + u[:, 1] * c,
            "fluidity": self.sample(self.scaled_fluidity, x, y) * self.law.speed_scale,
            "stress_ratio": self.sample(self.stress_ratio_cf(), x, y),
        }

    def wall_torque_stress_ratio(self) -> float:
        """``mu_w = tau_w/P_a`` from the reaction torque on the inner wall.

        The reaction is the momentum residual tested with the Dirichlet lift of ``e_theta``
        on the inner wall (variationally consistent, far more accurate than the pointwise
        wall stress); divided by the wall length ``2 pi R_i``.
        """
        from ngsolve import BND, GridFunction

        lift = GridFunction(self.state.space)
        lift.components[0].Set(azimuthal(), BND, definedon=self.mesh.Boundaries("inner"))
        res = self.state.vec.CreateVector()
        _residual_form(self.state.space, self.law, element=Element(self.run.element)).Apply(self.state.vec, res)
        tangential_force = -float(np.dot(res.FV().NumPy(), lift.vec.FV().NumPy()))
        return abs(tangential_force) / (2 * np.pi * self.run.geometry.inner_radius)


def _spaces(mesh, element: Element = P2):
    """(velocity, pressure, fluidity, the pressure level's multiplier) of ``element``."""
    from ngsolve import NumberSpace

    velocity = element.velocity(mesh, dirichlet="inner|outer")
    # the ring level's multiplier enters volume integrals: it must live on the whole mesh
    level = NumberSpace(mesh) if element.ring_level else NumberSpace(mesh, definedon=mesh.Boundaries("outer"))
    return velocity * element.pressure(mesh) * element.fluidity(mesh) * level


def _residual_form(space, law: forms.ScaledLaw, outer_length: float | None = None, element: Element = P2):
    """Nonlinear residual form of the coupled (u, P, G, multiplier) system."""
    from ngsolve import BilinearForm

    (u, P, G, lam), (w, q, phi, nu) = space.TnT()
    mesh = space.mesh
    if outer_length is None:
        from ngsolve import Integrate

        outer_length = Integrate(1, mesh, definedon=mesh.Boundaries("outer"))
    a = BilinearForm(space)
    a += (forms.momentum(law, u, P, G, w) + forms.incompressibility(u, q)).Compile()
    a += forms.fluidity(law, u, P, G, phi).Compile()
    a += element.pressure_level(law, u, P, G, q, lam, nu, space.components[0], outer_length)
    return a


def _stokes_start_form(space, law: forms.ScaledLaw, fluidity, outer_length: float, element: Element = P2):
    """Linear Stokes problem with the viscosity ``1/G_eff`` of a frozen fluidity ``fluidity``.

    Its solution is a velocity in discrete equilibrium with that fluidity, so that
    ``mu = gamma_dot(u)/G`` starts consistent with the stress field; an interpolated velocity
    is not (its ``mu`` errors are amplified by the source ``(mu - mu_s)^2 / W``). The
    fluidity rows just hold ``G = fluidity``.
    """
    from ngsolve import BilinearForm

    (u, P, G, lam), (w, q, phi, nu) = space.TnT()
    a = BilinearForm(space)
    a += forms.frozen_momentum(law, u, P, fluidity, w) + forms.incompressibility(u, q)
    a += forms.hold(G, fluidity, phi)
    a += element.pressure_level(law, u, P, G, q, lam, nu, space.components[0], outer_length, start=True)
    return a


def _set_initial_state(state, run: AnnularRun) -> None:
    """Interpolate the 1D solution: ``u = v(r)/W e_theta``, ``P = 1``, ``G = g(r)/W``."""
    from ngsolve import CoefficientFunction

    velocity, fluidity, _ = axisymmetric_fields(run.geometry, run.material, run.wall_speed,
                                                run.regularization.fluidity_floor)
    u, P, G, _ = state.components
    u.Set(velocity)
    set_boundary_values(u, azimuthal(), "inner")
    set_boundary_values(u, CoefficientFunction((0.0, 0.0)), "outer", exact=True)  # the spline is not 0 at R_o
    P.Set(1.0)
    G.Set(fluidity)
    state.components[3].vec[:] = 0.0


def _pressure_positive(state, component: int = 1) -> bool:
    p = state.vec.FV().NumPy()[block(state.space, component)]
    return bool(np.all(np.isfinite(state.vec.FV().NumPy())) and p.min() > 0)


@dataclass(frozen=True)
class SteadyDiscretization:
    """What a steady annular solve needs to know of its discretization.

    ``spaces(mesh)``: the compound space (velocity ..., pressure, fluidity, outer multiplier);
    ``law(material, regularization, W)``: the :class:`~ngf.fem.forms.ScaledLaw`;
    ``residual_form(space, law, outer_length)`` and ``start_form(space, law, fluidity,
    outer_length)``: the Newton residual and the frozen-fluidity Stokes start;
    ``set_initial_state(state, run)``: the interpolated 1D solution; ``pressure``,
    ``fluidity``, ``multiplier``: component indices; ``weight``: the volume weight of the
    pressure rows' scale ``int q_i weight`` (``r`` on the meridian half-plane).
    """

    spaces: Callable
    law: Callable
    residual_form: Callable
    start_form: Callable
    set_initial_state: Callable
    pressure: int
    fluidity: int
    multiplier: int | None  # None: no pressure-level multiplier (a free surface sets the level)
    weight: object = 1.0
    positive_pressure: bool = True  # iterates must keep P > 0 (not at a free surface, where P -> 0)


PLANAR = SteadyDiscretization(
    spaces=_spaces, law=forms.ScaledLaw, residual_form=_residual_form, start_form=_stokes_start_form,
    set_initial_state=_set_initial_state,
    pressure=1, fluidity=2, multiplier=3,
)


def planar(element: Element) -> SteadyDiscretization:
    """The planar discretization of ``element``: :data:`PLANAR` for P2/P1, else its spaces,
    its law (the Q1/P0 one on the deviatoric strain rate) and its pressure trace."""
    if element == P2:
        return PLANAR
    from functools import partial

    return SteadyDiscretization(
        spaces=partial(_spaces, element=element), law=partial(forms.ScaledLaw, deviatoric=element.deviatoric),
        residual_form=partial(_residual_form, element=element), start_form=partial(_stokes_start_form, element=element),
        set_initial_state=_set_initial_state, pressure=1, fluidity=2, multiplier=3,
    )


def steady_newton(run, mesh, disc: SteadyDiscretization, state, log=print) -> Callable:
    """``newton_at(regularization, material=None)``: Newton on ``disc``'s residual from the
    current ``state`` with that regularization (and material, default ``run.material``), its
    rows scaled as in :func:`solve_steady`; returns the NewtonRecord or raises."""
    from ngsolve import Integrate, LinearForm, dx

    space = state.space
    settings = run.solver
    zero_block = Element(getattr(run, "element", "p2")).zero_pressure_block(space, [disc.pressure])
    q = space.components[disc.pressure].TestFunction()
    pressure_mass = LinearForm(disc.weight * q * dx).Assemble().vec.FV().NumPy().copy()
    fixed = {disc.pressure: pressure_mass, **({} if disc.multiplier is None else {disc.multiplier: 1.0})}
    scale_rows = row_scale(space, fixed)  # pressure rows: int q_i (r)
    outer_length = Integrate(1, mesh, definedon=mesh.Boundaries("outer"))

    def admissible(x):
        if disc.positive_pressure:
            return _pressure_positive(x, disc.pressure)
        return bool(np.all(np.isfinite(x.vec.FV().NumPy())))

    def newton_at(regularization: Regularization, material=None, form=None, label=None) -> NewtonRecord:
        material = run.material if material is None else material
        if form is None:
            form = disc.residual_form(space, disc.law(material, regularization, run.wall_speed), outer_length)
        newton = Newton(form, state, space.FreeDofs(), scale_rows, settings, admissible, log,
                        shifted_pressure=zero_block)
        return newton.solve(label=label or f"newton[g_min={regularization.fluidity_floor:.1e}]")

    newton_at.outer_length = outer_length
    return newton_at


def solve_steady(run, mesh, disc: SteadyDiscretization, log=print):
    """Stokes start from the interpolated 1D state, then Newton (floor ladder on failure).

    Returns ``(state, law, record)``; raises ConvergenceError on failure.
    """
    from ngsolve import GridFunction

    space = disc.spaces(mesh)
    state = GridFunction(space)
    law = disc.law(run.material, run.regularization, run.wall_speed)
    disc.set_initial_state(state, run)
    newton_at = steady_newton(run, mesh, disc, state, log)

    frozen = GridFunction(state.components[disc.fluidity].space)
    frozen.vec.data = state.components[disc.fluidity].vec
    start_form = disc.start_form(space, law, frozen, newton_at.outer_length)
    start_record = newton_at(run.regularization, form=start_form, label="stokes start")
    record = ladder(
        target=run.regularization,
        solve=newton_at,
        state=state,
        relaxed=lambda factor: run.regularization.model_copy(
            update={"fluidity_floor": run.regularization.fluidity_floor * factor}
        ),
        log=log,
    )
    start_record.merge(record)
    return state, law, start_record


def solve_annular_2d(run: AnnularRun, log=print) -> AnnularSolution:
    """Steady annular shear on the graded 2D mesh; raises ConvergenceError on failure."""
    t0 = time.perf_counter()
    element = Element(run.element)
    mesh = annulus_mesh(run.geometry, run.mesh, quadrilateral=element.quadrilateral)
    t_mesh = time.perf_counter() - t0
    state, law, record = solve_steady(run, mesh, planar(element), log)
    timings = {"mesh": t_mesh, "total": time.perf_counter() - t0, **record.timings}
    log(
        f"annular 2D: converged in {record.iterations} Newton steps, {state.space.ndof} DOFs, "
        f"{mesh.ne} elements, {timings['total']:.1f} s"
    )
    return AnnularSolution(run, mesh, state, law, record, timings)
