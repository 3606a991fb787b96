"""Steady flow in the split-bottom cell on its meridian half-plane (``ngf split-bottom``).

The cell (Fenistein & van Hecke, Nature 425, 256, 2003; Fenistein, van de Meent & van
Hecke, PRL 92, 094301, 2004): a cylinder of radius ``R`` filled to the height ``H``, a free
surface on top, a rough (no-slip) bottom and side wall; the bottom is split at ``R_s``. In
the experiments' variant (``turning = "outer"``) the side wall and the bottom ring
``r > R_s`` turn rigidly at ``Omega`` while the disc ``r < R_s`` is at rest; in the other
(``"inner"``) the disc turns and ring and wall are at rest. Nothing depends on the azimuth:
the forms of :mod:`ngf.fem.swirl` with gravity (velocity ``(u_r, u_z, u_theta)`` Q2,
pressure Q1, fluidity Q2, measure ``r dr dz``), solved by
:func:`ngf.fem.annular.solve_steady` (frozen-fluidity Stokes start, Newton, continuation
in the fluidity floor on failure): no Newton loop of its own.

Units: lengths in ``d``, stresses in ``rho_s g d``, speeds in ``sqrt(g d)``, fluidity in
``sqrt(g/d)``. With ``P_a := rho_s g d`` the gravity number of the forms is ``Bo = 1``.
The unknowns are scaled by the speed ``W = Omega R`` (``u = v/W``, ``G = g/W``).

Boundary conditions (scaled):

* side wall ``r = R``: no slip, ``u_r = u_z = 0``, ``u_theta = 1`` (outer turning) or 0;
* bottom ``z = 0``: no slip, ``u_r = u_z = 0``, ``u_theta = (r/R) s(r)`` (outer turning) or
  ``(r/R) (1 - s(r))`` (inner turning), with the split smoothed over the width ``w``
  (``cell.split_width``, 1 d by default): ``s(r) = (1 + tanh((r - R_s)/w))/2``. The sharp
  split is a velocity jump, singular (infinite strain rate at one point); the smoothed step
  rises from 12 % to 88 % within ``R_s -+ w``, and the mesh is refined around it
  (``mesh.split_size`` within ``mesh.band`` of ``R_s``);
* axis ``r = 0``: regularity, ``u_r = u_theta = 0``; ``u_z`` free (no shear traction), zero
  fluidity flux;
* top ``z = H``: traction free (natural); the pressure goes to zero there and the law uses
  ``P_eff = floored(P, P_min)`` (``regularization.pressure_floor``, the smooth floor
  ``P_min + (P + sqrt(P^2 + P_min^2))/2``, as for ``--top free`` of
  :mod:`ngf.fem.annular_axisym`) inside the viscosity ``P/g`` and the source ``sqrt(P)``;
* zero fluidity flux everywhere (natural).

Start: the hydrostatic pressure ``P = H - z`` and a uniform fluidity (:func:`start_fluidity`),
the velocity from the frozen-fluidity Stokes solve of :func:`~ngf.fem.annular.solve_steady`
(the flow of a Newtonian fluid in the cell); then Newton at ``A = max(A, 1)`` and, for the
3D ``A = 0.48``, continuation in ``A`` down to it (:func:`solve_split_bottom`).

The surface profile ``omega(r)/Omega = v_theta/(Omega r) = u_theta R / r`` at ``z = H`` is
fitted with ``1/2 + 1/2 erf((r - R_c)/W)`` (``1/2 - ...`` with the disc turning) by
``scipy.optimize.curve_fit``: the shear zone's centre ``R_c`` and width ``W``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..config import SplitBottomRun
from ..geometry import split_bottom_mesh
from . import swirl
from .annular import SteadyDiscretization, solve_steady, steady_newton
from .annular_axisym import FLUIDITY, PRESSURE, U_R, U_THETA, U_Z, CellSolution, _residual_form, _start_form
from .continuation import follow_path
from .fields import set_boundary_values

GRAVITY_NUMBER = 1.0  # Bo = rho_s g d / P_a with stresses in rho_s g d
START_STRESS_RATIO = 0.45  # mu_0 of the start's fluidity gamma_dot/mu_0
# Solves with a smaller A start at this one and continue in A. Measured (R = 50, R_s = 40,
# H = 12, default mesh): at A = 0.48 from the start Newton stalled at every floor of the
# ladder; at A = 1 it converged in 15 steps and one A step to 0.48 took 7 more.
CONTINUATION_AMPLITUDE = 1.0
# Slower walls start at this wall speed and walk log10(wall speed) down. Measured (R = 50,
# R_s = 40, H = 12, default mesh): 1e-3 from the start stalled at the floor 1e-3 of the
# ladder; walked from 1e-2 in half decades it took 5 Newton steps a half decade down to 3e-4.
CONTINUATION_WALL_SPEED = 1e-2


def _spaces(mesh):
    """``(u_r, u_z, u_theta, P, G)``: no slip on bottom and wall, regularity on the axis."""
    from ngsolve import H1

    return (H1(mesh, order=2, dirichlet="axis|bottom|wall") * H1(mesh, order=2, dirichlet="bottom|wall")
            * H1(mesh, order=2, dirichlet="axis|bottom|wall") * H1(mesh, order=1) * H1(mesh, order=2))


def split_step(r, cell, width: float | None = None):
    """``(1 + tanh((r - R_s)/w))/2`` as a coefficient function of ``r`` (``w`` = the cell's
    split width unless given); written with ``exp`` of a non-positive argument only."""
    from ngsolve import IfPos, exp

    w = cell.split_width if width is None else width
    t = 2 * (r - cell.split_radius) / w
    return IfPos(t, 1 / (1 + exp(-t)), exp(t) / (1 + exp(t)))


def bottom_swirl(r, cell, width: float | None = None):
    """The scaled swirl of the bottom, ``u_theta = (r/R) s(r)`` or ``(r/R) (1 - s(r))``."""
    s = split_step(r, cell, width)
    return r / cell.radius * (s if cell.turning == "outer" else 1 - s)


def start_fluidity(cell) -> float:
    """The start's uniform scaled fluidity ``G_0 = gamma_0/mu_0``: the strain rate
    ``gamma_0 = (R_s/R)/(w + H/2)`` of the swirl jump ``R_s/R`` across a zone ``w + H/2`` wide,
    at the stress ratio ``mu_0`` (:data:`START_STRESS_RATIO`)."""
    return cell.split_radius / cell.radius / (cell.split_width + cell.height / 2) / START_STRESS_RATIO


def _set_initial_state(state, run: SplitBottomRun) -> None:
    """Hydrostatic ``P = H - z``, the boundary values of the velocity, zero inside, and a
    uniform fluidity (:func:`start_fluidity`): the Stokes start that follows is the flow of
    a Newtonian fluid of viscosity ``1/G_0`` in the cell.

    Measured (R = 30, R_s = 20, H = 6): from this start Newton converged in 16 steps; from
    the fluidity ``gamma_dot/mu_0`` of a swirl guess (floored where the guess is at rest), the
    floored dead zones came out of the Stokes start at the stress-ratio cap and Newton stalled
    at every fluidity floor of the ladder, with or without pseudo time on the fluidity.
    """
    from ngsolve import CoefficientFunction, x, y

    cell = run.cell
    c = state.components
    for i in (U_R, U_Z, U_THETA):
        c[i].vec[:] = 0.0
    set_boundary_values(c[U_THETA], bottom_swirl(x, cell), "bottom", exact=True)
    set_boundary_values(c[U_THETA], CoefficientFunction(1.0 if cell.turning == "outer" else 0.0), "wall", exact=True)
    c[PRESSURE].Set(GRAVITY_NUMBER * (cell.height - y))
    c[FLUIDITY].Set(CoefficientFunction(start_fluidity(cell)))


def discretization() -> SteadyDiscretization:
    """The split-bottom cell's discretization: gravity ``Bo = 1``, free top, no multiplier."""
    from ngsolve import x

    return SteadyDiscretization(
        spaces=_spaces, law=swirl.swirl_law,
        residual_form=partial(_residual_form, weight=GRAVITY_NUMBER),
        start_form=partial(_start_form, weight=GRAVITY_NUMBER),
        set_initial_state=_set_initial_state,
        pressure=PRESSURE, fluidity=FLUIDITY, multiplier=None, weight=x,
        positive_pressure=False,  # P -> 0 at the free surface: P_eff's floor keeps the law real
    )


def erf_profile(r, centre, width, turning: str = "outer"):
    """``1/2 + 1/2 erf((r - R_c)/W)`` (outer turning) or ``1/2 - 1/2 erf(...)`` (inner)."""
    from scipy.special import erf

    e = erf((np.asarray(r, float) - centre) / width)
    return 0.5 + 0.5 * e if turning == "outer" else 0.5 - 0.5 * e


def fit_shear_zone(r, omega, cell) -> dict:
    """Fit :func:`erf_profile` to ``omega(r)/Omega``: ``{"centre", "width", "rms"}`` in ``d``."""
    from scipy.optimize import curve_fit

    model = partial(_erf_model, turning=cell.turning)
    p0 = (cell.split_radius, max(1.0, cell.height / 3))
    (centre, width), _ = curve_fit(model, r, omega, p0=p0, bounds=([0.0, 1e-3], [cell.radius, 10 * cell.radius]))
    rms = float(np.sqrt(np.mean((model(r, centre, width) - omega) ** 2)))
    return {"centre": float(centre), "width": float(width), "rms": rms}


def _erf_model(r, centre, width, turning):
    return erf_profile(r, centre, width, turning)


@dataclass
class SplitBottomSolution(CellSolution):
    """A converged state of the split-bottom cell (``run`` a :class:`SplitBottomRun`)."""

    def surface_profile(self, n: int = 401) -> dict[str, np.ndarray]:
        """``omega/Omega = v_theta/(Omega r)`` at the free surface ``z = H``, ``r`` from
        ``R/n`` to ``R`` (the axis itself is left out: ``0/0`` there)."""
        cell = self.run.cell
        r = np.linspace(cell.radius / n, cell.radius, n)
        z = np.full_like(r, cell.height)
        u_theta = self.sample(self.velocity[2], r, z)
        return {"r": r, "z": z, "omega_over_Omega": u_theta * cell.radius / r,
                "v_over_wall_speed": u_theta,
                "fluidity": self.sample(self.scaled_fluidity, r, z) * self.law.speed_scale,
                "stress_ratio": self.sample(self.stress_ratio_cf(), r, z)}

    def shear_zone(self, n: int = 401) -> dict:
        """The erf fit of the surface profile (:func:`fit_shear_zone`)."""
        p = self.surface_profile(n)
        return fit_shear_zone(p["r"], p["omega_over_Omega"], self.run.cell)

    def angular_velocity(self, r, z) -> np.ndarray:
        """``omega/Omega = v_theta/(Omega r) = u_theta R / r`` at the points ``(r, z)``, ``r > 0``."""
        return self.sample(self.velocity[2], r, z) * self.run.cell.radius / np.asarray(r, float)

    def meridian(self, n_r: int = 81, n_z: int = 41) -> dict[str, np.ndarray]:
        """``omega/Omega`` on a grid of the meridian plane: ``r`` from ``R/n_r`` to ``R``,
        ``z`` from 0 to ``H`` (flattened, ``z`` varying fastest)."""
        cell = self.run.cell
        r, z = np.meshgrid(np.linspace(cell.radius / n_r, cell.radius, n_r), np.linspace(0.0, cell.height, n_z),
                           indexing="ij")
        return {"r": r.ravel(), "z": z.ravel(), "omega_over_Omega": self.angular_velocity(r.ravel(), z.ravel())}

    def shear_zone_by_depth(self, levels: int = 10, n: int = 401) -> dict[str, np.ndarray]:
        """The shear zone in the bulk: :func:`fit_shear_zone` of ``omega(r)/Omega`` at the
        heights ``z = H k/levels``, ``k = 1..levels`` (``z = H``: the surface fit). Its centre
        ``R_c(z)`` runs from the split (``z -> 0``) inward toward the surface, the
        "trumpet" of Fenistein, van de Meent & van Hecke (PRL 2004)."""
        cell = self.run.cell
        r = np.linspace(cell.radius / n, cell.radius, n)
        heights = cell.height * np.arange(1, levels + 1) / levels
        fits = [fit_shear_zone(r, self.angular_velocity(r, np.full_like(r, z)), cell) for z in heights]
        return {"z": heights, **{k: np.array([f[k] for f in fits]) for k in ("centre", "width", "rms")}}


def solve_split_bottom(run: SplitBottomRun, log=print) -> SplitBottomSolution:
    """Steady flow of the split-bottom cell; raises ConvergenceError on failure.

    The solve starts at ``A = max(A, CONTINUATION_AMPLITUDE)`` and the wall speed
    ``max(Omega R, CONTINUATION_WALL_SPEED)`` (Stokes start, Newton with the floor ladder of
    :func:`~ngf.fem.annular.solve_steady`), continues in ``A`` down to the run's (one step
    first, halved on failure), then in ``log10(Omega R)`` down to the run's (half a decade a
    step, halved on failure; the unknowns are scaled by ``Omega R``, so the converged scaled
    state is the predictor), both by :func:`~ngf.fem.continuation.follow_path`.
    """
    t0 = time.perf_counter()
    mesh = split_bottom_mesh(run.cell, run.mesh)
    t_mesh = time.perf_counter() - t0
    disc, target = discretization(), run.material.A
    start = max(target, CONTINUATION_AMPLITUDE)
    fast = run.model_copy(update={"wall_speed": max(run.wall_speed, CONTINUATION_WALL_SPEED)})
    with_amplitude = lambda A: run.material.model_copy(update={"A": A})  # noqa: E731
    start_run = fast if start == target else fast.model_copy(update={"material": with_amplitude(start)})
    state, _, record = solve_steady(start_run, mesh, disc, log)
    if start != target:
        newton_at = steady_newton(fast, mesh, disc, state, log)
        record.merge(follow_path(
            lambda A: newton_at(run.regularization, with_amplitude(A), label=f"newton[A={A:.3g}]"),
            state, start, target, first_step=start - target, min_step=0.01, log=log))
    if fast.wall_speed != run.wall_speed:
        record.merge(follow_path(partial(_newton_at_wall_speed, run, mesh, disc, state, log), state,
                                 math.log10(fast.wall_speed), math.log10(run.wall_speed), first_step=0.5,
                                 min_step=0.05, log=log))
    law = disc.law(run.material, run.regularization, run.wall_speed)
    timings = {"mesh": t_mesh, "total": time.perf_counter() - t0, **record.timings}
    log(f"split-bottom: converged in {record.iterations} Newton steps, {state.space.ndof} DOFs, {mesh.ne} elements, "
        f"H/d = {run.cell.height:g}, R_s/d = {run.cell.split_radius:g}, {timings['total']:.1f} s")
    return SplitBottomSolution(run, mesh, state, law, record, GRAVITY_NUMBER, timings)


def _newton_at_wall_speed(run, mesh, disc, state, log, log_speed: float):
    """Newton from ``state`` with the wall speed ``10**log_speed`` (the run's other settings)."""
    speed = 10.0 ** log_speed
    at = run.model_copy(update={"wall_speed": run.wall_speed if math.isclose(speed, run.wall_speed) else speed})
    return steady_newton(at, mesh, disc, state, log)(at.regularization, label=f"newton[wall speed={at.wall_speed:.3g}]")
