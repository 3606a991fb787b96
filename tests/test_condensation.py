"""Static condensation has nothing to condense (docs/benchmarks.md, "Static condensation"):
the P2/P1/P2 spaces on triangles have no element-interior (``LOCAL_DOF``) DOFs; an order-3
H1 space on the same mesh has some, so the count can fail."""

from ngsolve import H1, COUPLING_TYPE, Mesh
from netgen.geom2d import unit_square

from ngf.fem.elements import P2


def _local_dofs(space) -> int:
    return sum(1 for i in range(space.ndof) if space.CouplingType(i) == COUPLING_TYPE.LOCAL_DOF)


def test_p2_p1_p2_has_no_interior_dofs():
    mesh = Mesh(unit_square.GenerateMesh(maxh=0.25))
    space = P2.velocity(mesh) * P2.pressure(mesh) * P2.fluidity(mesh)
    assert space.ndof > 0
    assert _local_dofs(space) == 0
    assert _local_dofs(H1(mesh, order=3)) > 0
