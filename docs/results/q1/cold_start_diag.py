import sys, numpy as np
from ngf import api
from ngf.fem.intruder import IntruderProblem
from ngf.fem.fields import block
el = sys.argv[1]; h = float(sys.argv[2]); iters = int(sys.argv[3])
mesh = {"intruder_size": h, "wall_size": 0.5*h/0.3, "outer_size": 3.0*h/0.3, "grading": 0.3, "curve_order": 3}
run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=mesh, geometry={"inner_radius": 10.0, "outer_radius": 30.0},
                       element=el, solver={"progress": True, "linear_solver": sys.argv[5] if len(sys.argv) > 5 else "auto"})
pb = IntruderProblem(run, speed_scale=1e-2, log=print)
pb.set_speed(1e-2)
pb.regularization = run.regularization.model_copy(update={"fluidity_floor": 1e-3})
pb.translation_start()
pb.pressure_coupling.Set(0.0)
if len(sys.argv) > 4 and sys.argv[4] == "stokes":
    from ngsolve import GridFunction
    frozen = GridFunction(pb.state.components[2].space); frozen.vec.data = pb.state.components[2].vec
    pb.newton(pb.residual_form(frozen=frozen)).solve(label="stokes")
    P0 = pb.state.components[1].vec.FV().NumPy(); print("after stokes P range", P0.min(), P0.max())
nw = pb.newton(pb.form())
try:
    nw.solve(label="diag", max_iterations=iters, require_convergence=False)
except Exception as e:
    print("stopped:", e)
# per-component scaled residual
form = pb.form()
res = pb.state.vec.CreateVector()
form.Apply(pb.state.vec, res)
form.AssembleLinearization(pb.state.vec)
scale = pb.row_scale()(form.mat)
free = np.array(list(pb.space.FreeDofs()), dtype=bool)
r = res.FV().NumPy() / scale
r[~free] = 0
names = ["U", "P", "G", "LAM_P", "LAM_C", "SPEED", "RADIAL"]
for i, n in enumerate(names):
    b = block(pb.space, i)
    rb = np.abs(r[b])
    print(n, "max scaled residual %.3e" % rb.max() if rb.size else "-", "at local dof", int(np.argmax(rb)) if rb.size else -1)
# directional derivative check along the Newton direction
inv = form.mat.Inverse(pb.space.FreeDofs(), inverse="umfpack")
d = pb.state.vec.CreateVector(); d.data = inv * res
Jd = pb.state.vec.CreateVector(); Jd.data = form.mat * d
x0 = pb.state.vec.CreateVector(); x0.data = pb.state.vec
for eps in (1e-3, 1e-5, 1e-7):
    pb.state.vec.data = x0 - eps * d
    r2 = pb.state.vec.CreateVector(); form.Apply(pb.state.vec, r2)
    fd = (res.FV().NumPy() - r2.FV().NumPy()) / eps
    err = np.abs(fd - Jd.FV().NumPy())[free] / scale[free]
    print("eps", eps, "max |FD - J d|/scale %.3e" % err.max(), "max |J d|/scale %.3e" % (np.abs(Jd.FV().NumPy())[free]/scale[free]).max(),
          "worst comp", [n for i, n in enumerate(names) if block(pb.space, i).start <= np.arange(len(free))[free][np.argmax(err)] < block(pb.space, i).stop])
pb.state.vec.data = x0
P = pb.state.components[1].vec.FV().NumPy()
print("P range", P.min(), P.max(), "G range", pb.state.components[2].vec.FV().NumPy().min(), pb.state.components[2].vec.FV().NumPy().max())
from ngf.fem import intruder_probes as probes
print(probes.extremes(pb))
sp = pb.state.components[1].space
m = pb.mesh
vals = []
for e in m.Elements():
    dofs = sp.GetDofNrs(e)
    if len(dofs) and dofs[0] >= 0:
        c = np.mean([m[v].point for v in e.vertices], axis=0)
        nb = sum(1 for ed in e.edges for b in [0])
        vals.append((P[dofs[0]], c[0], c[1]))
vals.sort()
cx = 18.0
for p, x, y in vals[:3] + vals[-5:]:
    print("P %.3f at (%.3f, %.3f), distance from intruder centre %.3f" % (p, x, y, np.hypot(x - cx, y)))
