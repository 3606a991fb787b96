"""The Q1 Stokes start's Jacobian (reduced drag, intruder size H) factorized by UMFPACK and PARDISO (times, residuals),
PARDISO as a GMRES preconditioner, SuperLU; with `one`, the pressure-level multiplier put into one pressure row
instead of all (the dense column test). docs/results/q1/linear-solver.md.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/linear-solver/direct_solvers_stokes_start.py H [one]
"""
import sys, time
import numpy as np
import ngsolve
from ngsolve import GridFunction
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from ngf import api
from ngf.fem.intruder import IntruderProblem, G_
from ngf.fem.krylov import preconditioned_direction
import run_q1
ngsolve.SetNumThreads(1)
h = float(sys.argv[1])
if len(sys.argv) > 2 and sys.argv[2] == "one":
    from ngf.fem import forms
    from ngsolve import ds, dx, InnerProduct, div, GridFunction as GF, L2
    def ring_level(law, u, P, G, q, lam, nu, lift, e_r, size, volume, region=None):
        mesh = u.space.mesh
        ind = GF(L2(mesh, order=0))
        # one element touching the outer wall
        el = next(e for e in mesh.Elements() if e.mat == "granular" and any(
            abs((mesh[v].point[0]**2 + mesh[v].point[1]**2) ** 0.5 - 30.0) < 1e-6 for v in e.vertices))
        ind.vec[:] = 0; ind.vec[el.nr] = 1.0
        area = ngsolve.Integrate(ind, mesh)
        print("one pressure row: element", el.nr, "area", area)
        stress_on_lift = 2 * law.viscosity(u, P, G) * law.rate_product(u, lift) - P * div(lift)
        return ((nu * stress_on_lift / size + lam * q * ind / area) * dx(definedon=region)
                + nu * InnerProduct(lift, e_r) / size * ds("outer"))
    forms.ring_level = ring_level
    old_level = forms.pressure_level
    def pressure_level(P, q, lam, nu, size, boundary="outer", measure=None):
        if measure is None:
            return old_level(P, q, lam, nu, size, boundary, measure)
        mesh = P.space.mesh if hasattr(P, "space") else None
        mesh = q.space.mesh
        ind = GF(L2(mesh, order=0))
        el = next(e for e in mesh.Elements() if e.mat == "granular" and any(
            abs((mesh[v].point[0]**2 + mesh[v].point[1]**2) ** 0.5 - 30.0) < 1e-6 for v in e.vertices))
        ind.vec[:] = 0; ind.vec[el.nr] = 1.0
        area = ngsolve.Integrate(ind, mesh)
        print("start level: one pressure row, element", el.nr)
        return (lam * q * ind / area + (P - 1) * nu / size) * measure
    forms.pressure_level = pressure_level
run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=run_q1._drag_mesh(h), geometry={**run_q1.SMALL, "diameter": 2.0}, element="q1")
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
pb.set_speed(1e-2); pb.translation_start()
fl = GridFunction(pb.space.components[G_]); fl.vec.data = pb.state.components[G_].vec
form = pb.residual_form(frozen=fl)
form.AssembleLinearization(pb.state.vec)
freedofs = pb.space.FreeDofs(); free = np.array(list(freedofs), dtype=bool)
m = form.mat
res = pb.state.vec.CreateVector(); form.Apply(pb.state.vec, res)
scale = pb.row_scale()(m)[free]
print("ndof", pb.space.ndof, "scale range", scale.min(), scale.max())
b = res.FV().NumPy()[free] / scale
def rel(dx):
    full = res.CreateVector(); full[:] = 0; full.FV().NumPy()[free] = dx
    r2 = res.CreateVector(); r2.data = res - m * full
    a = r2.FV().NumPy()[free] / scale
    return np.linalg.norm(a) / np.linalg.norm(b), np.abs(a).max() / np.abs(b).max()
d = {}
for s in ("umfpack", "pardiso"):
    t0 = time.perf_counter(); inv = m.Inverse(freedofs, inverse=s); print(s, f"factor {time.perf_counter()-t0:.2f} s")
    du = res.CreateVector(); du.data = inv * res
    d[s] = du.FV().NumPy()[free].copy()
    print(s, "rel 2-norm, max", rel(d[s]))
    if s == "pardiso":
        for its in (5, 20, 40):
            dx, r = preconditioned_direction(m, inv, res, free, scale, 1e-10, its, best_effort=True)
            d[f"gm{its}"] = dx
            print(f" gmres {its}: est {r.relative_residual:.2e} true", rel(dx))
for k, v in d.items():
    print(k, "diff to umfpack", np.linalg.norm(v - d["umfpack"]) / np.linalg.norm(d["umfpack"]))
import scipy.sparse as sp, scipy.sparse.linalg as spla
r_, c_, v_ = m.COO()
A = sp.csr_matrix((np.array(v_), (np.array(r_), np.array(c_))), shape=(m.height, m.width))
idx = np.flatnonzero(free); A = A[idx][:, idx].tocsc()
for spec in ("COLAMD", "MMD_AT_PLUS_A"):
    t0 = time.perf_counter(); lu = spla.splu(A, permc_spec=spec, diag_pivot_thresh=0.1); t1 = time.perf_counter()
    x = lu.solve(res.FV().NumPy()[free])
    print(f"splu {spec}: factor {t1-t0:.2f} s, nnz L+U {lu.L.nnz + lu.U.nnz}, rel", rel(x))
