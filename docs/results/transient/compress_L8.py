import numpy as np
from ngf import api
from ngf.fem.histories import make_stepper, start, _held
from ngf.fem.intruder import IntruderProblem
from ngf.transient_api import transient_intruder_run
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
intr = api.intruder_run(L=8.0, speed=1e-3, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False})
run = transient_intruder_run(intr, stepping={"initial_state": "compressed"})
pb = IntruderProblem(intr, speed_scale=1e-3, log=lambda m: None, ring=True)
st = make_stepper(pb, run, print)
pb.set_speed(1e-3)
s = start(st, "compressed", hold_intruder=lambda: _held(pb))
print(s)
mu = st.stress_ratio_field()
free = np.array(list(pb.space.FreeDofs()))
from ngf.fem.fields import block
p = pb.state.vec.FV().NumPy()[block(pb.space, 1)][free[block(pb.space, 1)]]
print("P free range", p.min(), p.max())
m = pb.mesh
pts = [(x, y) for x, y in [(12, 0), (18, 0), (17.05, 0), (18.95, 0), (18, 1.05), (18, -1.05), (25, 0), (29.5, 0), (10.2, 0)]]
for x, y in pts:
    print(x, y, "P", pb.state.components[1](m(x, y)), "mu", mu(m(x, y)))
mv = mu.vec.FV().NumPy()
el = np.argmax(mv) // 3
print("max mu", mv.max(), "element", el, [m[v].point for v in m[ngs_el].vertices] if (ngs_el := __import__('ngsolve').ElementId(__import__('ngsolve').VOL, el)) else None, m[ngs_el].mat)
