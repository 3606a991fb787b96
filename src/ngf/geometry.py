"""Geometry and meshes (Netgen/OCC): the planar annulus, with or without the intruder.

Boundary names: ``inner`` (the turning wall, ``r = R_i``), ``outer`` (``r = R_o``) and
``intruder`` (the circle ``|x - c| = D/2``, ``c = (R_i + L, 0)``). Regions: ``granular``
and, when the intruder disc is meshed (``filled`` fluidity variant), ``intruder``.
The element size is ``wall_size`` on the inner wall and grows geometrically (Netgen's
``grading``) up to ``outer_size``: fine across the inner-wall shear band, coarse toward the
outer wall. Boundaries are curved to ``curve_order`` (isoparametric for P2 at order 2).
"""

from __future__ import annotations

from .config import AnnulusGeometry, MeshSettings


def annulus_mesh(geometry: AnnulusGeometry, settings: MeshSettings):
    """Curved, graded triangulation of ``R_i < r < R_o``; returns an ``ngsolve.Mesh``."""
    import ngsolve
    from netgen.occ import OCCGeometry, WorkPlane

    outer = WorkPlane().Circle(0, 0, geometry.outer_radius).Face()
    inner = WorkPlane().Circle(0, 0, geometry.inner_radius).Face()
    outer.edges.name = "outer"
    outer.edges.maxh = settings.outer_size
    inner.edges.name = "inner"
    inner.edges.maxh = settings.wall_size
    domain = outer - inner
    domain.faces.name = "granular"
    ngmesh = OCCGeometry(domain, dim=2).GenerateMesh(
        maxh=settings.outer_size, grading=settings.grading
    )
    mesh = ngsolve.Mesh(ngmesh)
    mesh.Curve(settings.curve_order)
    return mesh


def intruder_centre(geometry: AnnulusGeometry, distance: float) -> tuple[float, float]:
    """Centre of the intruder: on the x axis, ``distance`` (= L) from the inner wall."""
    return (geometry.inner_radius + distance, 0.0)


def intruder_mesh(
    geometry: AnnulusGeometry,
    settings: MeshSettings,
    distance: float,
    diameter: float,
    intruder_size: float,
    filled: bool,
    interior_size: float | None = None,
):
    """Annulus with a circular intruder of ``diameter`` centred ``distance`` from the inner wall.

    ``intruder_size`` is the element size on the intruder boundary; Netgen's grading
    coarsens away from it. With ``filled`` the disc is meshed as region ``intruder`` (the
    fluidity equation is solved inside, or the disc is granular material), at ``interior_size``
    (default twice ``intruder_size``); otherwise it is a hole.
    """
    import ngsolve
    from netgen.occ import Glue, OCCGeometry, WorkPlane

    cx, cy = intruder_centre(geometry, distance)
    outer = WorkPlane().Circle(0, 0, geometry.outer_radius).Face()
    inner = WorkPlane().Circle(0, 0, geometry.inner_radius).Face()
    disc = WorkPlane().Circle(cx, cy, diameter / 2).Face()
    outer.edges.name, outer.edges.maxh = "outer", settings.outer_size
    inner.edges.name, inner.edges.maxh = "inner", settings.wall_size
    disc.edges.name, disc.edges.maxh = "intruder", intruder_size
    granular = outer - inner - disc
    granular.faces.name = "granular"
    if filled:
        disc.faces.name = "intruder"
        disc.faces.maxh = interior_size or intruder_size * 2
        shape = Glue([granular, disc])
    else:
        shape = granular
    ngmesh = OCCGeometry(shape, dim=2).GenerateMesh(maxh=settings.outer_size, grading=settings.grading)
    mesh = ngsolve.Mesh(ngmesh)
    mesh.Curve(settings.curve_order)
    return mesh
