"""Geometry and meshes (Netgen/OCC): the planar annulus with curved, graded triangulations.

Boundary names: ``inner`` (the turning wall, ``r = R_i``) and ``outer`` (``r = R_o``).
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
