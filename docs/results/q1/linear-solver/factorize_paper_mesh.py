"""One Q1 Jacobian of the paper's coarse mesh (L/d = 24, translation start, V = 1e-2) factorized by each
direct solver named on the command line, with the solve's relative residual (docs/results/q1/linear-solver.md).

    OMP_NUM_THREADS=1 PYTHONPATH=src timeout 1500 python docs/results/q1/linear-solver/factorize_paper_mesh.py coarse umfpack pardiso
"""
import sys, time
import ngsolve
from ngf.api import intruder_run
from ngf.fem.intruder import IntruderProblem
ngsolve.SetNumThreads(1)
mesh = sys.argv[1]; solvers = sys.argv[2:]
t0 = time.perf_counter()
run = intruder_run(L=24.0, speed=1e-2, mesh=mesh, element="q1")
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
pb.set_speed(1e-2); pb.translation_start()
print(f"{mesh}: {pb.space.ndof} DOFs, {pb.mesh.ne} elements, setup {time.perf_counter()-t0:.1f} s", flush=True)
form = pb.residual_form()
t0 = time.perf_counter(); form.AssembleLinearization(pb.state.vec); print(f"assembly {time.perf_counter()-t0:.1f} s", flush=True)
free = pb.space.FreeDofs()
m = form.mat
print("nze", m.nze, flush=True)
res = pb.state.vec.CreateVector(); form.Apply(pb.state.vec, res)
for s in solvers:
    t0 = time.perf_counter()
    inv = m.Inverse(free, inverse=s)
    t1 = time.perf_counter()
    du = res.CreateVector(); du.data = inv * res
    r2 = res.CreateVector(); r2.data = res - m * du
    for i in range(len(free)):
        if not free[i]: r2[i] = 0
    print(f"{s}: factor {t1-t0:.1f} s, solve {time.perf_counter()-t1:.2f} s, rel residual {r2.Norm()/res.Norm():.2e}", flush=True)
