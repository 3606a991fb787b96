"""The steady NGF equations of a swirling axisymmetric flow, as weak forms on the meridian half-plane.

Cylindrical coordinates ``(r, theta, z)``; nothing depends on the azimuth ``theta``. The
unknowns live on the half-plane ``(r, z)``, ``r > 0`` (the mesh's ``x`` is ``r``, its ``y``
is ``z``): the velocity ``v = v_r e_r + v_z e_z + v_theta e_theta`` (all three components,
the swirl ``v_theta`` included), the pressure ``P`` and the fluidity ``g``. As in
:mod:`ngf.fem.forms` the velocity and the fluidity are scaled by a reference speed ``W``
(``u = v/W``, ``G = g/W``); normalized units, ``d = rho_s = 1``, stresses in ``P_a``.

Strain rate (physical components; the hoop terms are those with ``1/r``)::

    D_rr = d_r u_r        D_zz = d_z u_z        D_thth = u_r / r
    D_rz = (d_z u_r + d_r u_z) / 2
    D_rth = r d_r(u_th / r) / 2 = (d_r u_th - u_th / r) / 2
    D_zth = d_z u_th / 2
    div u = d_r u_r + u_r / r + d_z u_z = tr D

so a rigid rotation ``u_th = Omega r`` has ``D = 0``. The constitutive law is the planar
one (:class:`ngf.fem.forms.ScaledLaw` with ``kinematics = strain_rate_tensor``):
``sigma = -P I + 2 (P/g) D``, ``gamma_dot = sqrt(2 D:D)`` over all nine components,
``mu = gamma_dot / g``. With the volume ``dV = 2 pi r dr dz`` (the ``2 pi`` dropped
throughout) and test functions ``(w, q, phi)``::

    momentum        int [2 (P_eff/G_eff) D(u):D(w) - P div w] r dr dz
                        + Bo int w_z r dr dz   (gravity)                = boundary terms
    incompressible  -int div(u) q r dr dz                               = 0
    fluidity        int [A^2 grad G.grad phi + |mu - mu_s|_w G phi
                         - pos_w(mu - mu_s)^2 sqrt(P_eff)/(mu b W) phi] r dr dz = 0

``grad`` is the planar gradient in ``(r, z)``; ``int grad G.grad phi r dr dz`` is the weak
form of the cylindrical Laplacian ``(1/r) d_r(r d_r G) + d_zz G``, the hoop terms of
``div sigma`` (``(sigma_rr - sigma_thth)/r``, ``2 sigma_rth/r``, ``sigma_rz/r``) come from
``D(w)`` and the weight ``r``. Gravity is the body force ``-rho_s g e_z`` (``z`` up); in
normalized units its density is the number ``Bo = rho_s g d / P_a`` (the weight of one
grain diameter of material in units of the confining pressure), so the residual carries
``-(-Bo e_z).w = + Bo w_z``. Zero flux ``n.grad G = 0`` and zero traction are natural.

These forms are verified against a manufactured solution written from the strong
cylindrical equations (``tests/test_swirl.py``).
"""

from __future__ import annotations

from ngsolve import CF, InnerProduct, dx, grad, x

from . import forms

RADIUS = x  # the meridian half-plane's first coordinate is the radius r


def strain_rate_tensor(velocity):
    """The 3x3 strain rate ``D`` of ``velocity = (u_r, u_z, u_theta)``, in the basis
    ``(e_r, e_z, e_theta)`` (formulas in the module docstring)."""
    u_r, u_z, u_t = velocity
    g_r, g_z, g_t = grad(u_r), grad(u_z), grad(u_t)
    d_rr, d_zz, d_tt = g_r[0], g_z[1], u_r / RADIUS
    d_rz = (g_r[1] + g_z[0]) / 2
    d_rt = (g_t[0] - u_t / RADIUS) / 2
    d_zt = g_t[1] / 2
    return CF((d_rr, d_rz, d_rt,
               d_rz, d_zz, d_zt,
               d_rt, d_zt, d_tt), dims=(3, 3))


def divergence(velocity):
    """``div u = d_r u_r + u_r/r + d_z u_z`` (the trace of :func:`strain_rate_tensor`)."""
    u_r, u_z, _ = velocity
    return grad(u_r)[0] + u_r / RADIUS + grad(u_z)[1]


def swirl_law(material, regularization, speed_scale) -> forms.ScaledLaw:
    """The NGF law of :class:`~ngf.fem.forms.ScaledLaw` on the axisymmetric kinematics."""
    return forms.ScaledLaw(material, regularization, speed_scale, kinematics=strain_rate_tensor)


def _stress_power(viscosity, velocity, P, test):
    """``2 eta D(u):D(w) - P div w``: the stress ``-P I + 2 eta D(u)`` against ``D(w)``."""
    return (2 * viscosity * InnerProduct(strain_rate_tensor(velocity), strain_rate_tensor(test))
            - P * divergence(test))


def momentum(law: forms.ScaledLaw, velocity, P, G, test):
    """``int [2 (P/g) D(u):D(w) - P div w] r dr dz``: the stress part of ``div sigma = 0``."""
    return RADIUS * _stress_power(law.viscosity(velocity, P, G), velocity, P, test) * dx


def gravity(weight: float, test):
    """``+Bo int w_z r dr dz``: the body force ``-rho_s g e_z``, ``Bo = rho_s g d / P_a``."""
    return RADIUS * weight * test[1] * dx


def frozen_momentum(law: forms.ScaledLaw, velocity, P, fluidity, test):
    """:func:`momentum` with the viscosity ``1/G_eff`` of a frozen fluidity: the linear
    Stokes problem that starts a Newton solve (as :func:`ngf.fem.forms.frozen_momentum`)."""
    return RADIUS * _stress_power(1 / law.effective_fluidity(fluidity), velocity, P, test) * dx


def incompressibility(velocity, q):
    """``-int div(u) q r dr dz``: ``div v = 0``."""
    return -RADIUS * divergence(velocity) * q * dx


def fluidity(law: forms.ScaledLaw, velocity, P, G, phi):
    """The fluidity equation of :func:`ngf.fem.forms.fluidity_balance`, weighted by ``r``."""
    return forms.fluidity_balance(law, law.stress_ratio(velocity, G), P, G, phi, dx, weight=RADIUS)
