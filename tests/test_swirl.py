"""Manufactured-solution (MMS) test of the swirling axisymmetric forms (``ngf.fem.swirl``).

The discrete problem is assembled from ``swirl.momentum + swirl.gravity +
swirl.incompressibility + swirl.fluidity`` with ``swirl.swirl_law`` (P2 velocity
components ``(u_r, u_z, u_theta)``, P1 pressure, P2 fluidity, Taylor–Hood on the meridian
half-plane), solved by ``ngf.fem.newton.Newton``, plus forcings that make smooth fields
``(u*, P*, G*)`` the exact solution of the *continuous* regularized equations, written in
their strong cylindrical form (not from the weak forms under test)::

    -(div sigma)_r  = -(d_r s_rr + d_z s_rz + (s_rr - s_thth)/r)           = f_r
    -(div sigma)_z  = -(d_r s_rz + d_z s_zz + s_rz/r)          + Bo        = f_z
    -(div sigma)_th = -(d_r s_rth + d_z s_zth + 2 s_rth/r)                 = f_th
    -(1/r) d_r(r u_r) - d_z u_z                                            = 0
    -A^2 ((1/r) d_r(r d_r G) + d_zz G) + |mu - mu_s|_w G - source/W        = f_G

on ``[R0, R0 + L] x [0, L]`` (``R0 = 8``, ``L = 10``: the hoop terms ``1/r`` vary by a
factor 2.25), velocity given on the whole boundary, the flux ``A^2 n.grad G*`` natural, the
pressure level by one multiplier. The strain rate of the forcing is built as the symmetric
part of the cylindrical velocity gradient (with its Christoffel terms ``-u_th/r`` and
``u_r/r``), another route than ``swirl.strain_rate_tensor``; the law is the independent
``_ExplicitLaw`` of ``tests/test_mms.py``. ``Bo = 0.1`` (gravity on): a wrong sign or
factor of the body force is not absorbed by the forcing.

Fields: ``u* = (-(1/r) d_z psi, (1/r) d_r psi)`` (divergence free in cylindrical
coordinates) for a perturbation ``psi``, and a swirl ``u_th* = (z - L/2) + 0.03 r sin(...)``
sheared in ``z`` and in ``r`` (its ``D_rth`` includes the hoop part ``-u_th/(2r)``);
``mu = gamma_dot/G*`` crosses ``mu_s`` (asserted), so both branches of the source are
exercised.

Measured (2026-12-16, n x n squares cut along a diagonal, h = L/n; 5-6 undamped Newton
steps to a scaled residual < 1e-11 from u = u*, P = 1, G = 2.8; 100 s on the loaded
2-core machine), orders expected 3, 2, 2, 3::

    n     L2(u)      H1(u)      L2(P)      L2(G)
    4     4.782e-01  1.278e+00  4.559e-01  1.633e-01
    8     6.669e-02  3.205e-01  9.458e-02  2.080e-02
    16    8.721e-03  8.052e-02  2.237e-02  2.346e-03
    32    1.104e-03  2.019e-02  5.519e-03  2.907e-04
    orders 4->8     2.84  2.00  2.27  2.97
    orders 8->16    2.94  1.99  2.08  3.15
    orders 16->32   2.98  2.00  2.02  3.01

The thresholds (2.7, 1.8, 1.8, 2.7 on the finest pair and the slope of the three finest)
are those of ``tests/test_mms.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from ngsolve import CF, H1, L2, BilinearForm, GridFunction, InnerProduct, Integrate, LinearForm, NumberSpace, ds, dx, grad, sin, cos, specialcf, x, y
from ngsolve.meshes import MakeStructured2DMesh

from ngf.config import Regularization, SolverSettings
from ngf.fem import swirl
from ngf.fem.fields import row_scale
from ngf.fem.newton import Newton
from ngf.model import Material
from test_mms import _ExplicitLaw, assert_observed_order

R0, L = 8.0, 10.0
K = math.pi / L
BO = 0.1  # rho_s g d / P_a of the manufactured problem
MESHES = (4, 8, 16, 32)
MATERIAL = Material()
REGULARIZATION = Regularization()

r, z = x, y
PSI = 0.1 * r / K**2 * sin(K * (r - R0) + 0.4) * sin(2 * K * z + 0.7)
U_R = -PSI.Diff(z) / r
U_Z = PSI.Diff(r) / r
U_T = (z - L / 2) + 0.03 * r * sin(K * (r - R0) + 0.2) * cos(K * z)
P_STAR = 1 + 0.2 * sin(K * (r - R0 + 2 * z) + 0.2)
G_STAR = 2.8 * (1 + 0.3 * sin(K * (r - R0) + 0.3) * cos(K * z - 0.5))


def cylindrical_strain_rate(u_r, u_th, u_z):
    """``D = sym(grad v)`` in the basis ``(e_r, e_th, e_z)`` from the cylindrical velocity
    gradient ``[i, j] = (grad v)_ij`` with its Christoffel terms (no theta dependence)."""
    gradient = [[u_r.Diff(r), -u_th / r, u_r.Diff(z)],
                [u_th.Diff(r), u_r / r, u_th.Diff(z)],
                [u_z.Diff(r), 0 * r, u_z.Diff(z)]]
    return CF(tuple((gradient[i][j] + gradient[j][i]) / 2 for i in range(3) for j in range(3)), dims=(3, 3))


D_STAR = cylindrical_strain_rate(U_R, U_T, U_Z)  # order (r, th, z)


class _CylindricalLaw(_ExplicitLaw):
    """The explicit law of ``test_mms`` on 3x3 tensors: ``sigma = -P I + 2 (P/G) D``."""

    def stress(self, D, P, G):
        return -P * CF((1, 0, 0, 0, 1, 0, 0, 0, 1), dims=(3, 3)) + 2 * self.viscosity(P, G) * D


def _forcing(law: _CylindricalLaw):
    """``(f, f_G, flux)`` in the ordering of the unknowns ``(r, z, th)``."""
    s = law.stress(D_STAR, P_STAR, G_STAR)  # indices 0 = r, 1 = th, 2 = z
    div_r = s[0, 0].Diff(r) + s[0, 2].Diff(z) + (s[0, 0] - s[1, 1]) / r
    div_z = s[2, 0].Diff(r) + s[2, 2].Diff(z) + s[2, 0] / r
    div_t = s[0, 1].Diff(r) + s[2, 1].Diff(z) + 2 * s[0, 1] / r
    f = CF((-div_r, -div_z + BO, -div_t))
    lap_G = (r * G_STAR.Diff(r)).Diff(r) / r + G_STAR.Diff(z).Diff(z)
    f_G = (-law.material.A**2 * lap_G + law.reaction(D_STAR, G_STAR)
           - law.source(D_STAR, P_STAR, G_STAR) / law.speed_scale)
    flux = law.material.A**2 * CF((G_STAR.Diff(r), G_STAR.Diff(z)))
    return f.Compile(), f_G.Compile(), flux


def _mesh(n: int):
    return MakeStructured2DMesh(quads=False, nx=n, ny=n, mapping=lambda a, b: (R0 + L * a, L * b))


FORCING_ORDER = 7  # interpolation error O(h^8) of the forcing: far below the discretization error


def _interpolated(mesh, cf):
    """``cf`` in a discontinuous P7 space: the symbolic momentum forcing (derivatives of the
    stress, smooth) is evaluated once per mesh instead of at every Newton assembly. The
    fluidity forcing stays symbolic, in the operator's quadrature: it has the kink of
    ``|mu - mu_s|`` at the yield line, which an interpolant would smear (measured: the G error
    moved by 1.2 % at n = 16 when it was interpolated too)."""
    gf = GridFunction(L2(mesh, order=FORCING_ORDER))
    gf.Set(cf)
    return gf


def solve_mms(n: int) -> dict:
    law = swirl.swirl_law(MATERIAL, REGULARIZATION, 1.0)
    f, f_G, flux = _forcing(_CylindricalLaw(MATERIAL, REGULARIZATION, 1.0))
    mesh = _mesh(n)
    walls = "left|right|top|bottom"
    velocity = [H1(mesh, order=2, dirichlet=walls) for _ in range(3)]
    space = velocity[0] * velocity[1] * velocity[2] * H1(mesh, order=1) * H1(mesh, order=2) * NumberSpace(mesh)
    (ur, uz, ut, P, G, lam), (wr, wz, wt, q, phi, nu) = space.TnT()
    u, w = (ur, uz, ut), (wr, wz, wt)
    a = BilinearForm(space)
    a += (swirl.momentum(law, u, P, G, w) + swirl.gravity(BO, w) + swirl.incompressibility(u, q)).Compile()
    a += swirl.fluidity(law, u, P, G, phi).Compile()
    f = [_interpolated(mesh, c) for c in (f[0], f[1], f[2])]
    a += (-r * (f[0] * wr + f[1] * wz + f[2] * wt + f_G * phi) + lam * q + (P - P_STAR) * nu) * dx
    a += -r * InnerProduct(flux, specialcf.normal(2)) * phi * ds

    state = GridFunction(space)
    for i, exact in enumerate((U_R, U_Z, U_T)):
        state.components[i].Set(exact)
    state.components[3].Set(1.0)
    state.components[4].Set(2.8)
    mass = LinearForm(r * H1(mesh, order=1).TestFunction() * dx).Assemble().vec.FV().NumPy().copy()
    settings = SolverSettings(tolerance=1e-11, max_iterations=25, progress=False)
    admissible = lambda s: bool(np.all(np.isfinite(s.vec.FV().NumPy())) and s.components[3].vec.FV().NumPy().min() > 0)  # noqa: E731
    record = Newton(a, state, space.FreeDofs(), row_scale(space, {3: mass, 5: 1.0}), settings, admissible).solve(
        label=f"swirl mms n={n}")

    uh = state.components
    norm = lambda cf: math.sqrt(Integrate(r * InnerProduct(cf, cf), mesh, order=10))  # noqa: E731
    exact = (U_R, U_Z, U_T)
    u_err = CF(tuple(uh[i] - exact[i] for i in range(3)))
    grad_err = CF(tuple(grad(uh[i])[j] - exact[i].Diff((r, z)[j]) for i in range(3) for j in range(2)))
    return {"h": L / n, "u_L2": norm(u_err), "u_H1": norm(grad_err), "P_L2": norm(uh[3] - P_STAR),
            "G_L2": norm(uh[4] - G_STAR), "record": record, "ndof": space.ndof}


def _points(mesh, m=31):
    a = np.linspace(0.01, 0.99, m)
    A, B = np.meshgrid(R0 + L * a, L * a)
    return mesh(A.ravel(), B.ravel())


def _values(cf, pts):
    return np.asarray(cf(pts)).ravel()


def test_strain_rate_tensor_matches_the_cylindrical_gradient():
    """``swirl.strain_rate_tensor`` of P6 interpolants of the fields equals the symmetric
    cylindrical gradient (same tensor, reordered), and its trace is ``swirl.divergence``."""
    mesh = _mesh(8)
    fes = H1(mesh, order=6)
    comps = []
    for exact in (U_R, U_Z, U_T):
        gf = GridFunction(fes)
        gf.Set(exact)
        comps.append(gf)
    pts = _points(mesh)
    ours = swirl.strain_rate_tensor(comps)  # (r, z, th)
    order = (0, 2, 1)  # our index -> index in D_STAR's (r, th, z)
    for i in range(3):
        for j in range(3):
            np.testing.assert_allclose(_values(ours[i, j], pts), _values(D_STAR[order[i], order[j]], pts),
                                       atol=1e-5, err_msg=f"D[{i},{j}]")  # P6 interpolation error ~1e-6
    np.testing.assert_allclose(_values(swirl.divergence(comps), pts), 0, atol=1e-5)
    np.testing.assert_allclose(_values(D_STAR[0, 0] + D_STAR[1, 1] + D_STAR[2, 2], pts), 0, atol=1e-12)


@pytest.mark.parametrize("name, field, expected", [
    # rigid rotation: no strain (catches a D_rth without its hoop part -u_th/r)
    ("rigid rotation", (0 * r, 0 * r, 0.7 * r), lambda: np.zeros((3, 3))),
    # radial source flow u_r = 1/r: divergence free, D_rr = -1/r^2, D_thth = +1/r^2 (r = 9)
    ("radial source", (1 / r, 0 * r, 0 * r), lambda: np.diag([-1.0, 0.0, 1.0]) / 81.0),
])
def test_strain_rate_of_simple_flows(name, field, expected):
    mesh = _mesh(8)
    pt = mesh(9.0, 3.0)
    comps = []
    for exact in field:  # P8 interpolants (1/r is not a polynomial: error ~1e-10 here)
        gf = GridFunction(H1(mesh, order=8))
        gf.Set(exact)
        comps.append(gf)
    D = np.asarray(swirl.strain_rate_tensor(comps)(pt)).reshape(3, 3)
    np.testing.assert_allclose(D, expected(), atol=1e-9, err_msg=name)
    assert abs(swirl.divergence(comps)(pt)) < 1e-9


def test_manufactured_state_exercises_both_branches():
    law = _CylindricalLaw(MATERIAL, REGULARIZATION, 1.0)
    mesh = _mesh(8)  # kept alive: mesh points of a freed mesh crash NGSolve
    mu = _values(law.stress_ratio(D_STAR, G_STAR), _points(mesh))
    assert mu.min() < MATERIAL.mu_s - 0.05 and mu.max() > MATERIAL.mu_s + 0.05
    assert 0.2 < np.mean(mu > MATERIAL.mu_s) < 0.8
    assert mu.max() < REGULARIZATION.stress_ratio_cap - 0.05


@pytest.fixture(scope="module")
def mms_results():
    results = [solve_mms(n) for n in MESHES]
    for res in results:
        print(f"  n = {round(L / res['h']):3d} ndof {res['ndof']:6d} newton {res['record'].iterations:2d}  "
              + "  ".join(f"{k} {res[k]:.3e}" for k in EXPECTED))
    return results


EXPECTED = {"u_L2": (3, 2.7), "u_H1": (2, 1.8), "P_L2": (2, 1.8), "G_L2": (3, 2.7)}


def test_newton_converges(mms_results):
    for res in mms_results:
        assert res["record"].converged and res["record"].iterations <= 10


@pytest.mark.parametrize("key", list(EXPECTED))
def test_observed_order(mms_results, key):
    assert_observed_order(mms_results, key, *EXPECTED[key])
