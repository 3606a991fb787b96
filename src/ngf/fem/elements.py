"""The two finite elements of the planar solvers: Taylor–Hood P2/P1 (default) and the paper's Q1/P0.

The steady annular solver (:mod:`ngf.fem.annular`), the intruder problem
(:mod:`ngf.fem.intruder`) and the time-stepped route (:mod:`ngf.fem.transient`) build their
velocity, pressure and fluidity spaces here and read from here what the element changes in
the forms; nothing else depends on it.

``p2`` — curved triangles. Velocity continuous P2, pressure continuous P1, fluidity
continuous P2; a time step stores its deviator at the 6 points of the degree-4 triangle rule.
The Taylor–Hood pair is inf-sup stable.

``q1`` — the element class of the paper (Henann & Kamrin's user element, SPEC §7): 4-node
bilinear quadrilaterals with a mean-dilatation volumetric treatment and bilinear fluidity.
Velocity continuous Q1, pressure **discontinuous P0** (one value per element), fluidity
continuous Q1; a time step stores its deviator at the 2x2 Gauss points (full integration).
The meshes are all-quadrilateral with straight edges (:func:`ngf.geometry.quadrilateral_split`).

*Mean dilatation.* Testing the volumetric equation with P0 enforces it on each element's
mean: ``int_K div u = 0`` (steady) or ``P_K = P_K,n - K_m h mean_K div u`` (a time step): the
pressure is a function of the element's mean dilatation only, the B-bar method (Nagtegaal,
Parks & Rice 1974; Hughes 1980), of which the paper's F-bar element is the finite-strain form.
Inside an element ``div u`` of a Q1 velocity is not zero (only its mean is), so the flow rule
must see the deviatoric strain rate: the time step does (``dev D`` with ``D_zz = 0``,
:mod:`ngf.fem.evp`), and so does the steady Q1 law (:attr:`Element.deviatoric`), so that the
time-stepped Q1 route has the steady Q1 solution as its long-time limit. With P2/P1 the
steady law keeps ``D`` (``div u`` is small there; the default stays as it was).

*Its known weakness.* Q1/P0 is not inf-sup stable: the pressure may carry element-to-element
oscillations that the velocity does not see; :func:`pressure_oscillation` measures them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

ELEMENTS = ("p2", "q1")


@dataclass(frozen=True)
class Element:
    """Spaces and integration of one element choice (``name`` in :data:`ELEMENTS`)."""

    name: str = "p2"

    def __post_init__(self):
        if self.name not in ELEMENTS:
            raise InputError("element", self.name, f"one of {', '.join(ELEMENTS)}")

    @property
    def quadrilateral(self) -> bool:
        """Whether the element needs an all-quadrilateral (straight-edged) mesh."""
        return self.name == "q1"

    @property
    def order(self) -> int:
        """Polynomial order of the velocity and of the fluidity."""
        return 1 if self.name == "q1" else 2

    @property
    def discontinuous_pressure(self) -> bool:
        return self.name == "q1"

    @property
    def deviatoric(self) -> bool:
        """Whether the steady flow rule sees the plane-strain deviator of ``D`` (module docstring)."""
        return self.name == "q1"

    @property
    def quadrature_order(self) -> int:
        """``IntegrationRuleSpace`` order of a time step's stored deviator: 2 on triangles
        (6 points), 1 on quadrilaterals (the 2x2 Gauss points)."""
        return 1 if self.name == "q1" else 2

    def zero_pressure_block(self, space, pressures) -> np.ndarray | None:
        """The unknowns of the pressure components ``pressures`` (indices into ``space``) if
        the steady Jacobian has no pressure-pressure entries to pivot on (Q1/P0: a P0
        pressure couples only to its element's velocities), to be factorized shifted
        (:mod:`ngf.fem.saddle`); None for P2/P1, whose PARDISO solves are accurate as they are."""
        if not self.discontinuous_pressure:
            return None
        blocks = [space.Range(i) for i in pressures]
        return np.concatenate([np.arange(b.start, b.stop, dtype=np.int64) for b in blocks])

    def velocity(self, mesh, **kwargs):
        from ngsolve import VectorH1

        return VectorH1(mesh, order=self.order, **kwargs)

    def pressure(self, mesh, **kwargs):
        """Continuous P1 (``p2``) or one constant per element (``q1``: the mean dilatation)."""
        from ngsolve import H1, L2

        return L2(mesh, order=0, **kwargs) if self.discontinuous_pressure else H1(mesh, order=1, **kwargs)

    def fluidity(self, mesh, **kwargs):
        from ngsolve import H1

        return H1(mesh, order=self.order, **kwargs)

    @property
    def ring_level(self) -> bool:
        """Whether the steady pressure level is the outer wall's radial balance
        (:func:`ngf.fem.forms.ring_level`) rather than ``mean_outer P = 1``."""
        return self.name == "q1"

    def pressure_level(self, law, u, P, G, q, lam, nu, velocity_space, outer_length: float, start: bool = False,
                       region=None):
        """The steady pressure-level term: ``mean_outer P = 1`` (P2/P1, as always), or the outer
        wall's radial balance (Q1/P0; ``start``, a linear start problem: the mean of ``P`` over
        ``region`` is 1). ``velocity_space``: the velocity component's space (its lift)."""
        from ngsolve import Integrate, dx

        from . import forms
        from .fields import radial, wall_lift

        if not self.ring_level:
            return forms.pressure_level(P, q, lam, nu, outer_length)
        mesh = velocity_space.mesh
        volume = Integrate(1, mesh, definedon=mesh.Materials(region) if region else None)
        if start:
            return forms.pressure_level(P, q, lam, nu, volume, measure=dx(definedon=region))
        lift = wall_lift(velocity_space, radial(), "outer")
        return forms.ring_level(law, u, P, G, q, lam, nu, lift, radial(), outer_length, volume, region)


P2 = Element("p2")


def pressure_oscillation(pressure, region=None) -> dict[str, float]:
    """Element-to-element oscillation of a P0 pressure (the checkerboard indicator).

    The element values ``P_K`` are averaged to the vertices (area-weighted) and back to the
    elements, ``Pbar_K``; a smooth field is reproduced to ``O(h^2)``, a checkerboard mode is
    removed. Returns ``max|P - Pbar|`` and its RMS (area-weighted), both over the range
    ``max P - min P``, the largest jump across an element edge (in ``P_a``) and the centre
    of an element on that edge (``max_jump_at``). NaN for a continuous pressure.
    """
    space = pressure.space
    mesh = space.mesh
    if type(space).__name__ != "L2":
        return {"max_over_range": float("nan"), "rms_over_range": float("nan"), "max_jump": float("nan")}
    from ngsolve import CoefficientFunction, Integrate

    values = pressure.vec.FV().NumPy()
    elements = [el for el in mesh.Elements() if region is None or el.mat == region]
    ids = np.array([el.nr for el in elements])
    areas = np.asarray(Integrate(CoefficientFunction(1.0), mesh, element_wise=True)).ravel()[ids]
    p = values[np.array([space.GetDofNrs(el)[0] for el in elements])]
    verts = [[v.nr for v in el.vertices] for el in elements]
    num, den = np.zeros(mesh.nv), np.zeros(mesh.nv)
    for vs, a, pk in zip(verts, areas, p):
        num[vs] += a * pk
        den[vs] += a
    vertex = num / np.where(den > 0, den, 1)
    dev = p - np.array([vertex[vs].mean() for vs in verts])
    span = max(float(p.max() - p.min()), 1e-300)
    owner: dict = {}
    jump, where = 0.0, -1
    for k, el in enumerate(elements):
        for e in el.edges:
            other = owner.setdefault(e.nr, k)
            if other != k and abs(p[k] - p[other]) > jump:
                jump, where = abs(p[k] - p[other]), k
    centre = np.mean([mesh[v].point for v in elements[where].vertices], axis=0) if where >= 0 else (np.nan, np.nan)
    return {"max_over_range": float(np.abs(dev).max() / span),
            "rms_over_range": float(np.sqrt(np.sum(areas * dev**2) / np.sum(areas)) / span),
            "max_jump": float(jump), "max_jump_at": [float(centre[0]), float(centre[1])]}
