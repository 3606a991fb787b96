"""The Q1/P0 Jacobian of the reduced drag's frozen-fluidity Stokes start, factorized by PARDISO with the
pressure diagonal shifted by eps times the Schur-diagonal estimate, used alone and as the GMRES
preconditioner of the exact Jacobian; against UMFPACK (docs/results/q1/linear-solver.md).

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/linear-solver/shifted_factorization.py H EPS...
"""
import sys, time
import numpy as np
import ngsolve
from ngsolve import GridFunction
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from ngf import api
from ngf.fem.intruder import IntruderProblem, G_, P_
from ngf.fem.krylov import preconditioned_direction
import run_q1
ngsolve.SetNumThreads(1)
h = float(sys.argv[1]); eps_list = [float(e) for e in sys.argv[2:]]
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
b = res.FV().NumPy()[free] / scale
def rel(dx):
    full = res.CreateVector(); full[:] = 0; full.FV().NumPy()[free] = dx
    r2 = res.CreateVector(); r2.data = res - m * full
    a = r2.FV().NumPy()[free] / scale
    return np.linalg.norm(a) / np.linalg.norm(b), np.abs(a).max() / np.abs(b).max()
vals, cols, rowptr = m.CSR()
vals = np.asarray(vals); cols = np.asarray(cols).astype(np.int64); rowptr = np.asarray(rowptr).astype(np.int64)
rows = np.repeat(np.arange(m.height), np.diff(rowptr))
rng = pb.space.Range(P_); pdofs = np.arange(rng.start, rng.stop)
print("ndof", m.height, "P0 dofs", len(pdofs), "nnz", len(vals))
diag_pos = np.full(m.height, -1); dmask = rows == cols; diag_pos[rows[dmask]] = np.flatnonzero(dmask)
print("P0 diagonal in pattern:", np.all(diag_pos[pdofs] >= 0))
diag = np.zeros(m.height); diag[rows[dmask]] = vals[dmask]
ispress = np.zeros(m.height, bool); ispress[pdofs] = True
# S_i = - sum_j J_ij J_ji / J_jj over velocity-like j (non-pressure) for pressure rows i
import scipy.sparse as sp
J = sp.csr_matrix((vals.copy(), cols, rowptr), shape=(m.height, m.width))
Jt = J.T.tocsr()
Bp = J[pdofs]; Bt = Jt[pdofs]  # row i: J_i., and J_.i
Dinv = np.where((~ispress) & (np.abs(diag) > 0) & free, 1.0 / np.where(diag == 0, 1, diag), 0.0)
S = -np.asarray((Bp.multiply(Bt).multiply(Dinv[None, :])).sum(axis=1)).ravel()
print("S range", S.min(), S.max(), "J_pp diag range", diag[pdofs].min(), diag[pdofs].max())
ref = None
inv = m.Inverse(freedofs, inverse="umfpack"); du = res.CreateVector(); du.data = inv * res; ref = du.FV().NumPy()[free].copy(); del inv
for eps in eps_list:
    vals[diag_pos[pdofs]] += eps * S
    t0 = time.perf_counter(); inv = m.Inverse(freedofs, inverse="pardiso"); t1 = time.perf_counter()
    vals[diag_pos[pdofs]] -= eps * S
    du = res.CreateVector(); du.data = inv * res
    print(f"eps {eps:g}: factor {t1-t0:.2f} s, direct rel", rel(du.FV().NumPy()[free]))
    dx, r = preconditioned_direction(m, inv, res, free, scale, 1e-10, 40, best_effort=True)
    print(f"   gmres {r.iterations} its est {r.relative_residual:.1e}, true", rel(dx), "diff to umfpack", np.linalg.norm(dx-ref)/np.linalg.norm(ref))
