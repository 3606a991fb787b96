"""The steady NGF equations as weak forms, one small function per equation.

Unknowns, all scaled by a reference speed ``W`` (the wall speed in annular shear) so that they
are O(1) whatever the driving rate: velocity ``u = v/W``, pressure ``P``, fluidity
``G = g/W``. Because ``sigma' = 2 (P/g) D(v) = 2 (P/G) D(u)`` and ``mu = gamma_dot(v)/g =
gamma_dot(u)/G``, the momentum balance is the same in scaled variables; only the local
source of the fluidity equation carries ``1/W``.

Weak forms, for test functions ``(w, q, phi)`` (normalized units, ``d = rho_s = 1``)::

    momentum        int 2 (P_eff/G_eff) D(u):D(w) - P div w          = boundary terms
    incompressible  int -div(u) q                                     = 0
    fluidity        int A^2 grad G . grad phi + |mu - mu_s|_w G phi
                        - pos_w(mu - mu_s)^2 sqrt(P_eff) / (mu b W) phi = 0   (n.grad G = 0)

with ``G_eff = floored(G, g_min)`` (floors are relative to ``W``), ``P_eff = floored(P, P_min)``,
``mu = gamma_dot(u)/G_eff`` and the smoothings of :class:`ngf.config.Regularization`.
"""

from __future__ import annotations

import functools
import os
import shutil
import sys
from dataclasses import dataclass
from typing import Callable

from ngsolve import InnerProduct, Sym, Trace, div, dx, grad  # noqa: F401  (div re-exported)

from .. import model
from ..config import Regularization
from ..model import Material


def planar_strain_rate(u):
    """``D = sym(grad u)``: the strain-rate tensor of a planar velocity field."""
    return Sym(grad(u))


@functools.cache
def native_compiler() -> bool:
    """Whether NGSolve can compile integrands to machine code: its C++ wrapper ``ngscxx`` is on
    ``PATH``, or beside the Python executable (a virtual environment's ``bin``, not on ``PATH``
    when ngf is run as ``.venv/bin/ngf``), which is then put on ``PATH``."""
    if shutil.which("ngscxx"):
        return True
    here = os.path.dirname(sys.executable)
    if shutil.which("ngscxx", path=here) and shutil.which("c++"):  # ngscxx calls c++ and python3
        os.environ["PATH"] = here + os.pathsep + os.environ.get("PATH", "")
        return shutil.which("ngscxx") is not None
    return False


# Machine code (solver.native_code) only on meshes at least this large: the compile costs
# 15-40 s of CPU once, and saves 2.7 s a Jacobian on the coarse paper mesh (134k DOFs) but
# 0.26 s on the reduced test cell (12k), where it pays only after 150 steps
NATIVE_CODE_MIN_DOFS = 100_000


def compiled(integrals, native_code: bool = False, ndof: int = 0):
    """``integrals`` (a sum of integrals) compiled: as an expression program (``Compile()``),
    and with ``native_code`` on a space of at least ``NATIVE_CODE_MIN_DOFS`` unknowns (and a
    compiler, :func:`native_compiler`) also to machine code in a background thread, the
    program serving until the code is ready (``realcompile``, ``wait=False``). The coarse
    paper mesh, one thread: the Jacobian's assembly 1.1 s against 3.85 s, the residual 0.23 s
    against 0.53 s, the same residual to all digits (``benchmarks/assembly_cost.py``)."""
    if native_code and ndof >= NATIVE_CODE_MIN_DOFS and native_compiler():
        return integrals.Compile(realcompile=True, wait=False)
    return integrals.Compile()


class LawParameters:
    """The speed scale and the regularization as NGSolve ``Parameter`` s, for a form built
    once: :meth:`law` is the :class:`ScaledLaw` on them, :meth:`set` puts new values in.

    Why: a continuation changes the scale (every speed step) and the regularization (the
    floors, the stress-ratio cap) many times per solve. With their values compiled into the
    integrands each change built a new form, whose new matrix could not re-use the last
    factorization's symbolic analysis (coarse paper mesh: 3.2 s against 0.8 s)."""

    FIELDS = ("fluidity_floor", "pressure_floor", "smoothing", "strain_rate_floor", "stress_ratio_cap")

    def __init__(self):
        from types import SimpleNamespace

        from ngsolve import Parameter

        self.speed_scale = Parameter(1.0)
        self.regularization = SimpleNamespace(**{name: Parameter(1.0) for name in self.FIELDS})

    def set(self, speed_scale: float, regularization: Regularization) -> None:
        self.speed_scale.Set(speed_scale)
        for name in self.FIELDS:
            getattr(self.regularization, name).Set(getattr(regularization, name))

    def law(self, material: Material, pressure_coupling, **options) -> "ScaledLaw":
        return ScaledLaw(material, self.regularization, self.speed_scale, pressure_coupling, **options)


@dataclass(frozen=True)
class ScaledLaw:
    """The constitutive law evaluated on scaled unknowns ``(u, P, G)`` with regularization.

    ``kinematics`` maps the velocity unknown to its strain-rate tensor ``D``: planar
    ``sym(grad u)`` here, the swirling axisymmetric one with its hoop terms in
    :func:`ngf.fem.swirl.strain_rate_tensor`. Everything else of the law is the same.
    """

    material: Material
    regularization: Regularization  # or its values as Parameters (LawParameters)
    speed_scale: float  # or a Parameter (LawParameters)
    pressure_coupling: object = 1.0  # beta: the law sees 1 + beta (P - 1); 1 is the model
    kinematics: Callable = planar_strain_rate
    # the flow rule on the plane-strain deviator of D (D_zz = 0): the Q1/P0 element, whose
    # velocity is divergence-free only in each element's mean (ngf.fem.elements)
    deviatoric: bool = False

    def effective_fluidity(self, G):
        """``floored(G, g_min)``; the floor is relative to the speed scale (scaled units)."""
        return model.floored(G, self.regularization.fluidity_floor)

    def flow_fluidity(self, u, G):
        """The fluidity in the flow rule: ``max(G_eff, gamma_dot/mu_cap)``.

        The cap bounds the stress ratio ``mu = gamma_dot/g`` of Newton iterates by
        ``mu_cap``: the momentum balance with the pressure-dependent viscosity ``P/g`` loses
        ellipticity when ``mu`` is large (``d(P/g)/dP * |D| ~ mu``), and Newton then diverges.
        Converged states must have ``mu < mu_cap`` everywhere (checked and reported), so that
        the cap is inactive there and does not change the solution.
        """
        from ngsolve import IfPos

        g_eff = self.effective_fluidity(G)
        gd = self.strain_rate(u)
        cap = self.regularization.stress_ratio_cap
        return IfPos(gd - cap * g_eff, gd / cap, g_eff)

    def effective_pressure(self, P):
        """``floored(1 + beta (P - 1), P_min)``; ``beta = 1`` is the model.

        ``beta < 1`` weakens the pressure dependence of viscosity and source: a homotopy from
        a pressure-insensitive (well-posed, Newtonian-like) problem at ``beta = 0`` to the NGF
        model at ``beta = 1``, used to start intruder solves.
        """
        beta = self.pressure_coupling
        coupled = P if (isinstance(beta, float) and beta == 1.0) else 1 + beta * (P - 1)
        return model.floored(coupled, self.regularization.pressure_floor)

    def strain_rate(self, u):
        """``gamma_dot(u) = sqrt(2 D(u):D(u) + floor^2)`` in scaled units."""
        D = self.kinematics(u)
        if self.deviatoric:  # dev D:dev D = D:D - tr(D)^2/3
            return model._sqrt(2 * (InnerProduct(D, D) - Trace(D) ** 2 / 3) + self.regularization.strain_rate_floor**2)
        return model.equivalent_strain_rate(D, self.regularization.strain_rate_floor)

    def rate_product(self, u, w):
        """``D(u):D(w)`` of the viscous term; ``dev D(u):D(w)`` for a deviatoric law."""
        product = InnerProduct(Sym(grad(u)), Sym(grad(w)))
        return product - div(u) * div(w) / 3 if self.deviatoric else product

    def stress_ratio(self, u, G):
        return model.flow_stress_ratio(self.strain_rate(u), self.flow_fluidity(u, G))

    def viscosity(self, u, P, G):
        """``P / g`` in units where the velocity is scaled: ``P_eff / g_flow``."""
        return self.effective_pressure(P) / self.flow_fluidity(u, G)


def momentum(law: ScaledLaw, u, P, G, w):
    """``int 2 (P/g) D(u):D(w) - P div(w) dx``: equilibrium ``div sigma = 0``."""
    return (2 * law.viscosity(u, P, G) * law.rate_product(u, w) - P * div(w)) * dx


def frozen_momentum(law: ScaledLaw, u, P, fluidity, w):
    """``int 2 D(u):D(w)/G_eff - P div(w) dx`` with a frozen fluidity: the linear Stokes
    problem whose solution starts a Newton solve in equilibrium with that fluidity (an
    interpolated velocity is not: its ``mu`` errors are amplified by the local source)."""
    viscosity = 1 / law.effective_fluidity(fluidity)
    return (2 * viscosity * law.rate_product(u, w) - P * div(w)) * dx


def hold(G, fluidity, phi, region=None):
    """``int (G - fluidity) phi dx``: the fluidity rows of a start problem keep ``G`` fixed."""
    return (G - fluidity) * phi * dx(definedon=region)


def incompressibility(u, q):
    """``-int div(u) q dx``: ``div v = 0``."""
    return -div(u) * q * dx


def fluidity(law: ScaledLaw, u, P, G, phi, region=None):
    """``int A^2 grad G.grad phi + |mu - mu_s| (G - g_loc/W) phi dx``; zero flux is natural.

    ``mu = gamma_dot(u)/G``, the steady flow rule's stress ratio (:func:`fluidity_balance`).
    """
    return fluidity_balance(law, law.stress_ratio(u, G), P, G, phi, dx(definedon=region))


def fluidity_balance(law: ScaledLaw, mu, P, G, phi, measure, weight=1.0):
    """The fluidity equation for a given stress ratio ``mu``: the steady flow rule's
    (:func:`fluidity`) or the stored stress's of a time step (:mod:`ngf.fem.evp`).

    ``weight`` multiplies the integrand: 1 in the plane, ``r`` on the meridian half-plane of
    an axisymmetric field (:mod:`ngf.fem.swirl`), where ``int grad G.grad phi r dr dz`` is the
    weak cylindrical Laplacian ``(1/r) d_r(r d_r G) + d_zz G`` without azimuthal dependence."""
    mat, width = law.material, law.regularization.smoothing
    excess = mu - mat.mu_s
    source = model.smoothed_fluidity_source(mu, law.effective_pressure(P), width, mat)
    return weight * (
        mat.A**2 * InnerProduct(grad(G), grad(phi))
        + model.smooth_abs(excess, width) * G * phi
        - source / law.speed_scale * phi
    ) * measure


def rigid_fluidity(law: ScaledLaw, G, phi, region):
    """The fluidity equation in a rigid region (the ``filled`` intruder): no flow, ``mu = 0``.

    ``A^2 lap G = mu_s G``: no local source, decay over ``xi(0) = A d / sqrt(mu_s)``.
    """
    mat = law.material
    return (mat.A**2 * InnerProduct(grad(G), grad(phi)) + mat.mu_s * G * phi) * dx(definedon=region)


def pseudo_time(G, G_old, phi, inverse_step, region=None):
    """``int (G - G_old)/dtau phi dx``: backward-Euler pseudo-time term of the fluidity.

    The dynamic NGF form ``t0 dg/dt = A^2 lap g - |mu - mu_s| (g - g_loc)`` integrated in a
    pseudo time; it damps the first Newton steps and vanishes as ``dtau -> inf``.
    """
    return inverse_step * (G - G_old) * phi * dx(definedon=region)


def frictionless_contact(u, w, lam, kappa, normal, velocity, boundary="intruder"):
    """Rigid frictionless intruder moving with ``velocity`` (a vector).

    ``int_G lam (w.n) + kappa (u.n - velocity.n) ds``: no penetration, no tangential
    traction; the multiplier ``lam`` is the normal traction ``n.sigma.n`` on the intruder.
    """
    from ngsolve import ds

    return (lam * InnerProduct(w, normal) + kappa * InnerProduct(u - velocity, normal)) * ds(boundary)


def surface_friction(u, w, normal, velocity, coefficient, boundary="intruder"):
    """Navier slip on the intruder: ``int k (s - (s.n) n).w ds`` with the slip ``s = u - velocity``.

    The tangential traction is ``-k`` times the tangential slip: ``k = 0`` is the frictionless
    intruder of the paper, ``k -> inf`` a rough (no-slip) one. ngf uses it as a homotopy from
    the frictionless to the rough limit (docs/intruder.md: bracketing the critical force).
    """
    from ngsolve import ds

    slip = u - velocity
    tangential = slip - InnerProduct(slip, normal) * normal
    return coefficient * InnerProduct(tangential, w) * ds(boundary)


def pressure_level(P, q, lam, nu, size: float, boundary: str = "outer", measure=None):
    """``mean P = 1`` by a multiplier: ``int (lam q + (P - 1) nu) ds / |outer|``.

    The steady form of "the outer wall confines at ``P_a``": on a no-slip wall
    ``n.sigma.n = -P``, so its mean normal stress is ``-P_a`` exactly when ``mean P = 1``.
    With ``measure`` (and ``size`` its measure) the mean is taken there instead: a granular
    disc enclosed by the intruder's ring, whose incompressible steady flow leaves its pressure
    level free, keeps the level ``P_a`` it starts from in the time-stepped route (its mean
    dilatation is the ring's normal motion, zero).
    """
    from ngsolve import ds

    return ((lam * q + (P - 1) * nu) / size) * (ds(boundary) if measure is None else measure)


def ring_level(law: ScaledLaw, u, P, G, q, lam, nu, lift, e_r, size: float, volume: float, region=None):
    """The pressure level from the outer wall's radial balance: ``int sigma:grad l dx +
    P_a int_outer l.e_r ds = 0`` (by the multiplier ``lam``, tested with ``nu``), ``l`` the
    lift of ``e_r`` on the outer wall (a velocity GridFunction).

    It is the time-stepped route's ring (:mod:`ngf.fem.transient`) at rest: the steady state
    that route tends to. With P2/P1 it is :func:`pressure_level` (``n.sigma.n = -P`` on a
    no-slip wall); with Q1/P0, whose ``div u`` vanishes only in each element's mean, the
    deviatoric normal stress on the wall is not zero, and reading a P0 pressure on the wall
    needs skeleton integrals (slow in NGSolve: 0.45 s per residual on 609 quadrilaterals).
    ``lam`` enters the pressure rows as ``lam q / volume`` (a constant pressure is not seen
    by the velocity with both walls fixed: the rows need one more unknown; ``lam = 0`` at
    the solution). ``size``: the outer wall's length, the row's scale."""
    from ngsolve import ds

    stress_on_lift = 2 * law.viscosity(u, P, G) * law.rate_product(u, lift) - P * div(lift)
    return ((nu * stress_on_lift / size + lam * q / volume) * dx(definedon=region)
            + nu * InnerProduct(lift, e_r) / size * ds("outer"))
