"""Manufactured-solution (MMS) convergence test of the 2D NGF discretization.

The discrete problem is the coupled nonlinear system assembled from ``ngf.fem.forms`` exactly
as the annular solver does (``forms.momentum + forms.incompressibility`` and
``forms.fluidity`` with a ``forms.ScaledLaw``; Taylor–Hood P2/P1 velocity/pressure, P2
fluidity), solved by ``ngf.fem.newton.Newton``, plus forcing terms that make chosen smooth
fields ``(u*, P*, G*)`` the exact solution of the *continuous* regularized equations.

Problem (square ``[0, L]^2``, ``L = 10`` grain diameters, so that diffusion, reaction and
source of the fluidity equation are all of comparable size)::

    -div sigma = f_u,  sigma = -P I + 2 (P_eff/G_eff) D(u)        u = u* on the boundary
    -div u     = 0                                                 mean(P) = mean(P*)
    -A^2 lap G + |mu - mu_s|_w G - pos_w(mu - mu_s)^2 sqrt(P_eff) / (mu b W) = f_G
                                     A^2 n.grad G = A^2 n.grad G*  on the boundary (natural)

with ``mu = gamma_dot(u)/G_eff`` and the regularizations of ``ngf.config.Regularization``
at their defaults: the floors sit many decades below the manufactured fields, the smoothing
width ``1e-5`` of the switch at ``mu = mu_s`` is what production runs use, and the
manufactured ``mu`` stays clear of the stress-ratio cap of the flow rule (asserted), so the
cap is inactive and the continuous equations are the model's. The forcing is added to the
same ``BilinearForm`` as the operator, so it is integrated with the same quadrature rule and
the kink of ``|mu - mu_s|`` at the yield line is consistent at every quadrature point.

* ``u* = curl psi`` (divergence free), a simple shear of unit rate plus a perturbation, so
  ``gamma_dot`` stays in [0.7, 1.3] (never near the strain-rate floor, where
  ``sqrt(2 D:D + floor^2)`` would have a kink);
* ``P* = 1 + 0.2 sin(...)`` in [0.8, 1.2], ``G* = 2.6 (1 + 0.3 sin cos)`` in [1.93, 3.38];
* so ``mu = gamma_dot/G*`` ranges over about [0.21, 0.52] and crosses ``mu_s = 0.3819``:
  the local source ``pos(mu - mu_s)^2 ...`` is active on about 58% of the square. With
  ``W = 1`` (``ScaledLaw.speed_scale``) the source (max 0.04) is about a fifteenth of the
  reaction and diffusion terms (max ~0.5-0.6): exercised, not dominant.

The forcing is derived *independently* of ``ngf.model``: the regularized law is written out
below from SPEC §1 and the ``Regularization`` docstring (``_ExplicitLaw``), derivatives are
taken by NGSolve's symbolic differentiation of coefficient functions (``cf.Diff(x)``; no
sympy needed — and ``ngf.model`` would not work on sympy objects anyway: it dispatches
``sqrt`` to NumPy, which fails on sympy expressions). ``test_explicit_law_matches_ngf_model``
checks pointwise that this explicit law agrees with ``ngf.model``/``ScaledLaw``, so that a
failure of the convergence test points at the forms, not at a difference of conventions.
The ``1/W`` of the local source (invisible at ``W = 1``) is checked directly by
``test_source_scales_with_inverse_speed``.

The pressure level is fixed by one global multiplier (``mean P = mean P*``); it also absorbs
the O(h^3) net flux of the interpolated boundary velocity, which would otherwise make the
incompressibility rows inconsistent (their sum involves Dirichlet data only).

Measured (n x n squares cut along one diagonal, h = L/n; max scaled Newton residual
< 1e-11 in 5-6 undamped steps from u = u*, P = 1, G = 2.6)::

    n     L2(u)      H1(u)      L2(P)      L2(G)
    4     1.351e-01  3.445e-01  1.586e-01  2.222e-01
    8     1.882e-02  8.632e-02  2.770e-02  2.664e-02
    16    2.459e-03  2.170e-02  6.295e-03  4.100e-03
    32    3.105e-04  5.443e-03  1.536e-03  4.713e-04
    64    3.885e-05  1.363e-03  3.818e-04  5.995e-05   (not in the test)
    128   4.866e-06  3.411e-04  9.529e-05  6.936e-06   (not in the test)
    orders 4->8     2.84  2.00  2.52  3.06
    orders 8->16    2.94  1.99  2.14  2.70
    orders 16->32   2.99  1.99  2.04  3.12
    orders 32->64   3.00  2.00  2.01  2.98
    orders 64->128  3.00  2.00  2.00  3.11

(expected 3, 2, 2, 3). The G rate wobbles around 3 (2.70-3.12). Not a quadrature or forcing
artefact: the G equation alone, with a degree-6 interpolant of u* as velocity, converges at
3.01, 2.99, 2.99 (8 -> 64), with the P2 interpolant (gradient error O(h^2)) at 2.89, 3.43,
3.03: the O(h^2) velocity-gradient error enters the fluidity equation through mu and the
non-smooth |mu - mu_s| at the yield line. With a stronger source (W = 0.25) the wobble grows
(2.86, 1.58, 2.72 from 8 to 64) and a cold start converges to a *different* solution
(G error 1.6 on every mesh, with or without the stress-ratio cap), so W = 0.25 is no
convergence case here. The thresholds below (2.7, 1.8, 1.8, 2.7, on the finest pair and for
the least-squares slope over the three finest meshes) leave room for the wobble and for
platform round-off but not for a lost order; a 1% error in the viscosity factor gives rates
of 0.1-1.0. About 20 s on 2 cores, mostly UMFPACK factorizations, which multithreaded
OpenBLAS slows down ~20x on systems this small (about 5 s in all with OMP_NUM_THREADS=1).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pytest
from ngsolve import (
    CF,
    H1,
    BilinearForm,
    GridFunction,
    Id,
    InnerProduct,
    Integrate,
    LinearForm,
    NumberSpace,
    VectorH1,
    cos,
    ds,
    dx,
    grad,
    sin,
    specialcf,
    sqrt,
    x,
    y,
)
from ngsolve.meshes import MakeStructured2DMesh

from ngf import model
from ngf.config import Regularization, SolverSettings
from ngf.fem import forms
from ngf.fem.fields import row_scale
from ngf.fem.newton import Newton
from ngf.model import Material

L = 10.0  # side of the square [d]
K = math.pi / L
MESHES = (4, 8, 16, 32)  # n x n squares, each cut into two triangles: h = L/n halves
SPEED_SCALE = 1.0  # ScaledLaw.speed_scale W of the convergence study

MATERIAL = Material()
REGULARIZATION = Regularization()  # defaults (see the module docstring)

# --- manufactured fields --------------------------------------------------------------------

PSI = 0.5 * (y - L / 2) ** 2 + 0.1 / K**2 * sin(K * x + 0.4) * sin(2 * K * y + 0.7)
G_STAR = 2.6 * (1 + 0.3 * sin(K * x + 0.3) * cos(K * y - 0.5))
P_STAR = 1 + 0.2 * sin(K * (x + 2 * y) + 0.2)
U_STAR = CF((PSI.Diff(y), -PSI.Diff(x)))  # curl psi: divergence free


def _grad_vector(v):
    """``grad v`` of a 2-vector CF, NGSolve convention ``[i, j] = d v_i / d x_j``."""
    return CF(tuple(v[i].Diff(c) for i in range(2) for c in (x, y)), dims=(2, 2))


def _div_matrix(m):
    """Row-wise divergence ``(div m)_i = d m_ij / d x_j`` of a 2x2 matrix CF."""
    return CF(tuple(m[i, 0].Diff(x) + m[i, 1].Diff(y) for i in range(2)))


GRAD_U_STAR = _grad_vector(U_STAR)
D_STAR = 0.5 * (GRAD_U_STAR + GRAD_U_STAR.trans)
GRAD_G_STAR = CF((G_STAR.Diff(x), G_STAR.Diff(y)))
LAP_G_STAR = G_STAR.Diff(x).Diff(x) + G_STAR.Diff(y).Diff(y)


# --- the regularized law, written out independently of ngf.model -----------------------------


@dataclass(frozen=True)
class _ExplicitLaw:
    """SPEC §1 with the regularizations of ``ngf.config.Regularization`` (scaled unknowns).

    Mirrors ``forms.ScaledLaw`` term by term, but from the written definitions:

    * ``pos_w(z) = (z + sqrt(z^2 + w^2))/2``; ``floored(z, f) = f + pos_f(z)``;
    * ``G_eff = floored(G, g_min)``, ``P_eff = floored(P, P_min)`` (the floors are relative
      to the speed scale ``W``: already in scaled units);
    * ``gamma_dot = sqrt(2 D:D + gdot_min^2)``, ``mu = gamma_dot / G_eff``;
    * ``sigma = -P I + 2 (P_eff/G_eff) D`` (the pressure term uses ``P`` itself);
    * fluidity operator ``-A^2 lap G + sqrt((mu-mu_s)^2 + w^2) G
      - pos_w(mu - mu_s)^2 sqrt(P_eff) / (mu b) / W``.
    """

    material: Material
    regularization: Regularization
    speed_scale: float

    @staticmethod
    def pos(z, width):
        return (z + sqrt(z * z + width * width)) / 2

    def g_eff(self, G):
        f = self.regularization.fluidity_floor
        return f + self.pos(G, f)

    def p_eff(self, P):
        f = self.regularization.pressure_floor
        return f + self.pos(P, f)

    def strain_rate(self, D):
        floor = self.regularization.strain_rate_floor
        return sqrt(2 * InnerProduct(D, D) + floor**2)

    def stress_ratio(self, D, G):
        return self.strain_rate(D) / self.g_eff(G)

    def viscosity(self, P, G):
        return self.p_eff(P) / self.g_eff(G)

    def stress(self, D, P, G):
        return -P * Id(2) + 2 * self.viscosity(P, G) * D

    def reaction(self, D, G):
        excess = self.stress_ratio(D, G) - self.material.mu_s
        return sqrt(excess * excess + self.regularization.smoothing**2) * G

    def source(self, D, P, G):
        """``pos_w(mu - mu_s)^2 sqrt(P_eff) / (mu b)`` (before the division by ``W``)."""
        mu = self.stress_ratio(D, G)
        excess = self.pos(mu - self.material.mu_s, self.regularization.smoothing)
        return excess**2 * sqrt(self.p_eff(P)) / (mu * self.material.b)


def _forcing(law: _ExplicitLaw):
    """``(f_u, f_G, g_N)``: volume forcings and the Neumann flux ``A^2 grad G*`` (a vector)."""
    f_u = -_div_matrix(law.stress(D_STAR, P_STAR, G_STAR))
    f_G = (
        -law.material.A**2 * LAP_G_STAR
        + law.reaction(D_STAR, G_STAR)
        - law.source(D_STAR, P_STAR, G_STAR) / law.speed_scale
    )
    return f_u.Compile(), f_G.Compile(), law.material.A**2 * GRAD_G_STAR


# --- discrete problem -------------------------------------------------------------------------


def _square(n: int):
    return MakeStructured2DMesh(quads=False, nx=n, ny=n, mapping=lambda a, b: (L * a, L * b))


def _row_scale(space, pressure_mass: np.ndarray):
    """|Jacobian diagonal| for velocity and fluidity rows, ``int q_i`` for pressure rows."""
    return row_scale(space, {1: pressure_mass, 3: 1.0})


def _admissible(state) -> bool:
    values = state.vec.FV().NumPy()
    return bool(np.all(np.isfinite(values)) and state.components[1].vec.FV().NumPy().min() > 0)


def solve_mms(n: int, speed_scale: float = 1.0, cold_start: bool = True) -> dict:
    """Solve the manufactured problem on the ``n x n`` mesh; return errors and Newton record.

    ``cold_start``: start from ``u = u*, P = 1, G = 2.6`` (constant); else from the
    interpolants of ``(u*, P*, G*)``.
    """
    law = forms.ScaledLaw(MATERIAL, REGULARIZATION, speed_scale)
    f_u, f_G, flux = _forcing(_ExplicitLaw(MATERIAL, REGULARIZATION, speed_scale))

    mesh = _square(n)
    space = (
        VectorH1(mesh, order=2, dirichlet="left|right|top|bottom")
        * H1(mesh, order=1)
        * H1(mesh, order=2)
        * NumberSpace(mesh)
    )
    (u, P, G, lam), (w, q, phi, nu) = space.TnT()
    normal = specialcf.normal(2)  # outward on this mesh (checked in test_outward_normal)

    a = BilinearForm(space)
    # The coupled NGF residual exactly as ngf.fem.annular assembles it ...
    a += (forms.momentum(law, u, P, G, w) + forms.incompressibility(u, q)).Compile()
    a += forms.fluidity(law, u, P, G, phi).Compile()
    # ... plus the manufactured forcing, in the same bilinear form so that it is integrated
    # with the same quadrature rule as the operator, the Neumann flux of G*, and the
    # mean-pressure multiplier.
    a += (-InnerProduct(f_u, w) - f_G * phi + lam * q + (P - P_STAR) * nu) * dx
    a += -InnerProduct(flux, normal) * phi * ds

    state = GridFunction(space)
    state.components[0].Set(U_STAR)  # boundary values exact (P2 interpolation), interior too
    state.components[1].Set(1.0 if cold_start else P_STAR)
    state.components[2].Set(2.6 if cold_start else G_STAR)

    pressure_mass = LinearForm(H1(mesh, order=1).TestFunction() * dx).Assemble()
    settings = SolverSettings(tolerance=1e-11, max_iterations=25, progress=False)
    newton = Newton(
        a, state, space.FreeDofs(), _row_scale(space, pressure_mass.vec.FV().NumPy().copy()),
        settings, _admissible,
    )
    record = newton.solve(label=f"mms n={n}")

    uh, Ph, Gh, _ = state.components
    order = 10

    def norm(cf):
        return math.sqrt(Integrate(InnerProduct(cf, cf), mesh, order=order))

    return {
        "h": L / n,
        "u_L2": norm(uh - U_STAR),
        "u_H1": norm(grad(uh) - GRAD_U_STAR),
        "P_L2": norm(Ph - P_STAR),
        "G_L2": norm(Gh - G_STAR),
        "record": record,
        "ndof": space.ndof,
    }


def observed_orders(results: list[dict], key: str) -> tuple[np.ndarray, float]:
    """Pairwise orders ``log2(e_k/e_{k+1})`` and the least-squares slope on the last three."""
    h = np.array([r["h"] for r in results])
    e = np.array([r[key] for r in results])
    pairwise = np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:])
    slope = np.polyfit(np.log(h[-3:]), np.log(e[-3:]), 1)[0]
    return pairwise, float(slope)


# --- tests ------------------------------------------------------------------------------------


def _sample_points(mesh, m: int = 41):
    s = np.linspace(0.01 * L, 0.99 * L, m)
    X, Y = np.meshgrid(s, s)
    return mesh(X.ravel(), Y.ravel())


def _values(cf, pts) -> np.ndarray:
    return np.asarray(cf(pts)).ravel()


def test_outward_normal():
    mesh = _square(4)
    # int_boundary n_x x ds = L^2 for the outward normal (right side x = L, n = +e_x).
    assert Integrate(specialcf.normal(2)[0] * x, mesh, definedon=mesh.Boundaries(".*")) == (
        pytest.approx(L * L, rel=1e-12)
    )


@pytest.mark.parametrize("speed_scale", [1.0, 0.25])
def test_explicit_law_matches_ngf_model(speed_scale):
    """The independently written law used for the forcing equals ngf.model / ScaledLaw."""
    mesh = _square(8)
    pts = _sample_points(mesh)
    ours = _ExplicitLaw(MATERIAL, REGULARIZATION, speed_scale)
    law = forms.ScaledLaw(MATERIAL, REGULARIZATION, speed_scale)
    floor = REGULARIZATION.strain_rate_floor
    mu_ngf = model.flow_stress_ratio(
        model.equivalent_strain_rate(D_STAR, floor), law.effective_fluidity(G_STAR)
    )
    excess = mu_ngf - MATERIAL.mu_s
    pairs = {
        "viscosity": (
            ours.viscosity(P_STAR, G_STAR),
            law.effective_pressure(P_STAR) / law.effective_fluidity(G_STAR),
        ),
        "stress ratio": (ours.stress_ratio(D_STAR, G_STAR), mu_ngf),
        "reaction": (
            ours.reaction(D_STAR, G_STAR),
            model.smooth_abs(excess, REGULARIZATION.smoothing) * G_STAR,
        ),
        "source": (
            ours.source(D_STAR, P_STAR, G_STAR),
            model.smoothed_fluidity_source(
                mu_ngf, law.effective_pressure(P_STAR), REGULARIZATION.smoothing, MATERIAL
            ),
        ),
    }
    for name, (a, b) in pairs.items():
        np.testing.assert_allclose(_values(a, pts), _values(b, pts), rtol=1e-13, atol=1e-15, err_msg=name)

    # ScaledLaw.stress_ratio itself, which is what forms.fluidity (and, through the same
    # flow-rule fluidity, forms.momentum) uses. It takes the velocity as a field: a degree-8
    # interpolant of u*. This includes any extra flow-rule regularization (the stress-ratio
    # cap of Regularization), which must be inactive on the manufactured state.
    u_fine = GridFunction(VectorH1(mesh, order=8))
    u_fine.Set(U_STAR)
    np.testing.assert_allclose(
        _values(law.stress_ratio(u_fine, G_STAR), pts),
        _values(ours.stress_ratio(D_STAR, G_STAR), pts),
        rtol=1e-7,
        err_msg="ScaledLaw.stress_ratio",
    )

    # The manufactured state really exercises both branches of the switch at mu_s ...
    mu = _values(mu_ngf, pts)
    assert mu.min() < MATERIAL.mu_s - 0.1 and mu.max() > MATERIAL.mu_s + 0.1
    assert 0.3 < np.mean(mu > MATERIAL.mu_s) < 0.9
    # ... stays clear of the stress-ratio cap (if the flow rule has one), so that Newton
    # iterates do not reach it either ...
    cap = getattr(REGULARIZATION, "stress_ratio_cap", math.inf)
    assert mu.max() < cap - 0.05
    # ... is divergence free, and far from the strain-rate floor.
    assert np.max(np.abs(_values(D_STAR[0, 0] + D_STAR[1, 1], pts))) < 1e-12
    assert _values(ours.strain_rate(D_STAR), pts).min() > 0.5


def test_source_scales_with_inverse_speed():
    """``forms.fluidity`` divides the local source by ``W`` once (invisible at ``W = 1``).

    At one state, ``R_W - R_1 = -(1/W - 1) int source phi`` for the fluidity rows; the floors
    that also carry ``1/W`` (``g_min/W``, strain-rate floor) change nothing at this state.
    """
    mesh = _square(4)
    space = VectorH1(mesh, order=2) * H1(mesh, order=1) * H1(mesh, order=2)
    (u, P, G), (w, q, phi) = space.TnT()
    state = GridFunction(space)
    for component, exact in zip(state.components, (U_STAR, P_STAR, G_STAR)):
        component.Set(exact)
    W = 0.25

    def fluidity_rows(speed_scale):
        law = forms.ScaledLaw(MATERIAL, REGULARIZATION, speed_scale)
        form = BilinearForm(space)
        form += forms.fluidity(law, u, P, G, phi)
        out = state.vec.CreateVector()
        form.Apply(state.vec, out)
        return out.FV().NumPy().copy(), law

    r_w, _ = fluidity_rows(W)
    r_1, law_1 = fluidity_rows(1.0)
    uh, Ph, Gh = state.components
    mu = law_1.stress_ratio(uh, Gh)
    source = model.smoothed_fluidity_source(
        mu, law_1.effective_pressure(Ph), REGULARIZATION.smoothing, MATERIAL
    )
    expected = LinearForm(-(1 / W - 1) * source * space.TestFunction()[2] * dx).Assemble()
    expected = expected.vec.FV().NumPy()
    assert np.max(np.abs(expected)) > 1e-3  # the source is not negligible here
    np.testing.assert_allclose(r_w - r_1, expected, rtol=0, atol=1e-10 * np.max(np.abs(expected)))


@pytest.fixture(scope="module")
def mms_results():
    t0 = time.perf_counter()
    results = [solve_mms(n, SPEED_SCALE) for n in MESHES]
    elapsed = time.perf_counter() - t0
    print(f"\nMMS (W = {SPEED_SCALE:g}): {elapsed:.1f} s")
    for r in results:
        print(
            f"  h = {r['h']:.4f}  ndof = {r['ndof']:6d}  newton = {r['record'].iterations:2d}  "
            f"u_L2 = {r['u_L2']:.3e}  u_H1 = {r['u_H1']:.3e}  P_L2 = {r['P_L2']:.3e}  "
            f"G_L2 = {r['G_L2']:.3e}"
        )
    return results


# error -> (expected order, asserted lower bound on the finest pair and on the LSQ slope)
EXPECTED = {"u_L2": (3, 2.7), "u_H1": (2, 1.8), "P_L2": (2, 1.8), "G_L2": (3, 2.7)}


def test_newton_converges_fast(mms_results):
    for r in mms_results:
        rec = r["record"]
        assert rec.converged
        assert rec.iterations <= 10
        assert rec.residual_history[-1] < 1e-11


def assert_observed_order(results: list[dict], key: str, expected: float, threshold: float) -> None:
    """The finest pair and the slope of the three finest meshes above ``threshold``, and not
    suspiciously above ``expected`` (that would hint at a test that measures nothing)."""
    pairwise, slope = observed_orders(results, key)
    print(f"{key}: pairwise orders {np.round(pairwise, 3)}, LSQ slope (3 finest) {slope:.3f}")
    assert pairwise[-1] > threshold, (key, pairwise)
    assert slope > threshold, (key, slope)
    assert pairwise[-1] < expected + 0.6, (key, pairwise)


@pytest.mark.parametrize("key", list(EXPECTED))
def test_observed_order(mms_results, key):
    assert_observed_order(mms_results, key, *EXPECTED[key])
