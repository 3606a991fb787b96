import numpy as np
from ngf.api import intruder_run
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder import G_
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
run = intruder_run(L=16.0, force=1.784, wall_speed=1e-5, mesh_settings=MESH, material={"A": 0.8}, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
m = pb.mesh
fes = pb.space.components[G_]
print("G ndof", fes.ndof, "nv", m.nv, "nedge", m.nedge)
from ngsolve import NodeId, EDGE, VERTEX
centre = None
for d in (1505, 1506, 1445, 2027, 1431):
    for e in m.edges:
        if d in fes.GetDofNrs(NodeId(EDGE, e.nr)):
            p = np.mean([m.vertices[v.nr].point for v in e.vertices], axis=0)
            print(d, "edge", e.nr, "midpoint", p.round(3), "r", np.hypot(*p).round(3))
            break
    else:
        for v in m.vertices:
            if d in fes.GetDofNrs(NodeId(VERTEX, v.nr)):
                print(d, "vertex", v.point); break
print("intruder centre: L = 16 from the inner wall R_i = 10 -> r = 26 (position per geometry)")
