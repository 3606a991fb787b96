"""The sparse-direct-solver lever on one of our (non-symmetric) Jacobians.

Assembles the creep Jacobian (L/d = 24, wall speed 1e-5, F = 0.75 F_c, at the state after the
Stokes start: the 1D annular fluidity, an equilibrium velocity; same matrix pattern and value
ranges as every Newton step of the `creep` case) or the annular one, and for each of NGSolve's
direct solvers times the factorization and one solve, and checks the solution: the relative
residual ``||J x - b|| / ||b||`` and the Newton-scaled one ``max |(J x - b)_i / s_i|`` (rows
scaled as in the Newton convergence test) with ``b`` the residual of the state.

Also the re-use lever: ``inverse.Update()`` after the matrix values change (same pattern) —
whether it is cheaper than a new ``Inverse`` (i.e. whether the symbolic analysis is reused).

    PYTHONPATH=src python benchmarks/linear_solvers.py [--problem creep|annular] [--mesh coarse|default|fine]
                                                       [--solvers umfpack pardiso sparsecholesky superlu]
                                                       [--threads N]   (with OPENBLAS_NUM_THREADS=N)

``sparsecholesky`` assumes a symmetric matrix: on ours it returns a wrong answer (see the
residuals). ``pardiso`` needs MKL (``pip install mkl``); if it is missing the row says so.
The last line is one JSON object with every row.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cases  # noqa: E402


def rss_mb() -> float:
    import psutil

    return psutil.Process().memory_info().rss / 2**20


def creep_jacobian(mesh: str):
    from ngsolve import GridFunction

    from ngf.fem.intruder import G_, IntruderProblem

    run = cases._creep_problem(mesh, "umfpack", True)
    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=lambda m: None)
    pb.creep_start()
    pb.set_force(0.0)
    frozen = GridFunction(pb.space.components[G_])
    frozen.vec.data = pb.state.components[G_].vec
    pb.newton(pb.residual_form(frozen=frozen)).solve(label="stokes start")
    pb.set_force(run.force)
    return pb.form(), pb.state, pb.space.FreeDofs(), pb.row_scale(), pb.mesh.ne


def annular_jacobian(mesh: str):
    from ngsolve import GridFunction, H1, LinearForm, dx

    from ngf.api import annular_run
    from ngf.fem import forms
    from ngf.fem.annular import _residual_form, _set_initial_state, _spaces
    from ngf.fem.fields import row_scale
    from ngf.geometry import annulus_mesh

    run = annular_run(wall_speed=cases.WALL_SPEED, dim=2, mesh=mesh)
    m = annulus_mesh(run.geometry, run.mesh)
    space = _spaces(m)
    state = GridFunction(space)
    law = forms.ScaledLaw(run.material, run.regularization, run.wall_speed)
    _set_initial_state(state, run, law)
    q = H1(m, order=1).TestFunction()
    mass = LinearForm(q * dx).Assemble().vec.FV().NumPy().copy()
    return _residual_form(space, law), state, space.FreeDofs(), row_scale(space, {1: mass, 3: 1.0}), m.ne


def measure(form, state, freedofs, scale_fn, solver: str) -> dict:
    from ngsolve import TaskManager

    free = np.array(list(freedofs), dtype=bool)
    row = {"solver": solver}
    with TaskManager():
        form.AssembleLinearization(state.vec)
        b = state.vec.CreateVector()
        form.Apply(state.vec, b)
        scale = scale_fn(form.mat)[free]
        before = rss_mb()
        t0 = time.perf_counter()
        try:
            inv = form.mat.Inverse(freedofs, inverse=solver)
        except Exception as exc:  # e.g. pardiso without MKL
            row.update(available=False, error=str(exc).strip().splitlines()[0])
            return row
        t1 = time.perf_counter()
        x = b.CreateVector()
        x.data = inv * b
        t2 = time.perf_counter()
        r = b.CreateVector()
        r.data = b - form.mat * x
        rv, bv = r.FV().NumPy()[free], b.FV().NumPy()[free]
        row.update(available=True, factorization_s=t1 - t0, solve_s=t2 - t1, rss_increase_mb=rss_mb() - before,
                   relative_residual=float(np.linalg.norm(rv) / np.linalg.norm(bv)),
                   scaled_residual_max=float(np.max(np.abs(rv) / scale)),
                   scaled_rhs_max=float(np.max(np.abs(bv) / scale)))
        # re-use: perturb the values (same pattern), then Update() against a new Inverse()
        values = form.mat.AsVector().FV().NumPy()
        values *= 1.0 + 1e-3
        t0 = time.perf_counter()
        inv.Update()
        t1 = time.perf_counter()
        x.data = inv * b
        r.data = b - form.mat * x
        row.update(update_s=t1 - t0, update_relative_residual=float(np.linalg.norm(r.FV().NumPy()[free]) / np.linalg.norm(bv)))
        del inv
        t0 = time.perf_counter()
        inv2 = form.mat.Inverse(freedofs, inverse=solver)
        row["second_factorization_s"] = time.perf_counter() - t0
        del inv2
        values /= 1.0 + 1e-3
    return row


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--problem", default="creep", choices=["creep", "annular"])
    p.add_argument("--mesh", default="default", choices=["coarse", "default", "fine"])
    p.add_argument("--solvers", nargs="+", default=["umfpack", "pardiso", "sparsecholesky", "superlu"])
    p.add_argument("--threads", type=int, default=None,
                   help="NGSolve threads (set OPENBLAS_NUM_THREADS to the same in the environment for BLAS)")
    args = p.parse_args()
    if args.threads:
        import ngsolve

        ngsolve.SetNumThreads(args.threads)
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    form, state, freedofs, scale_fn, ne = (creep_jacobian if args.problem == "creep" else annular_jacobian)(args.mesh)
    setup = time.perf_counter() - t0
    ndof = state.space.ndof
    print(f"{args.problem} Jacobian, mesh {args.mesh}: {ndof} DOFs, {ne} elements (set-up {setup:.1f} s)", flush=True)
    rows = []
    for s in args.solvers:
        row = measure(form, state, freedofs, scale_fn, s)
        rows.append(row)
        if row["available"]:
            print(f"  {s:15s} factorization {row['factorization_s']:6.2f} s (again {row['second_factorization_s']:6.2f} s, "
                  f"Update() {row['update_s']:6.2f} s)  solve {row['solve_s']:5.2f} s  +{row['rss_increase_mb']:5.0f} MB  "
                  f"residual rel {row['relative_residual']:.1e}, scaled max {row['scaled_residual_max']:.1e} "
                  f"(rhs {row['scaled_rhs_max']:.1e})", flush=True)
        else:
            print(f"  {s:15s} not available: {row['error']}", flush=True)
    out = {"problem": args.problem, "mesh": args.mesh, "dofs": ndof, "elements": ne, "rows": rows,
           "load_average_before": load0, "load_average_after": os.getloadavg(),
           "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, **cases.environment(),
           "threads": args.threads, "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS")}
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
