"""What one solve with a stored factorization costs, against the factorization itself: the
price of a GMRES iteration on the last factorization (``solver.krylov``).

    PYTHONPATH=src python benchmarks/linear_solve_cost.py [--mesh coarse|default] [--solver pardiso|umfpack]

The creep case's Jacobian (the paper geometry, L/d = 24, at the converged force-free
intruder), assembled and factorized once; then ``repeat`` solves ``inv * r`` and products
``matrix * x``. Prints seconds of each, one thread.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--mesh", default="coarse")
    p.add_argument("--solver", default="pardiso")
    p.add_argument("--repeat", type=int, default=5)
    a = p.parse_args()
    import ngsolve
    from ngsolve import TaskManager

    ngsolve.SetNumThreads(1)
    import cases
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.intruder_paths import free_intruder_solve

    run = cases._creep_problem(a.mesh, a.solver, True)
    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=lambda m: None)
    free_intruder_solve(pb)
    form, free = pb.form(), pb.space.FreeDofs()
    with TaskManager():
        t0 = time.perf_counter()
        form.AssembleLinearization(pb.state.vec)
        t1 = time.perf_counter()
        inv = form.mat.Inverse(free, inverse=a.solver)
        t2 = time.perf_counter()
        r, x = pb.state.vec.CreateVector(), pb.state.vec.CreateVector()
        r.SetRandom()
        first = time.perf_counter()
        x.data = inv * r
        first = time.perf_counter() - first
        solves, products = [], []
        for _ in range(a.repeat):
            s0 = time.perf_counter()
            x.data = inv * r
            s1 = time.perf_counter()
            r.data = form.mat * x
            s2 = time.perf_counter()
            solves.append(s1 - s0)
            products.append(s2 - s1)
    nnz = form.mat.nze
    print(f"mesh {a.mesh}, solver {a.solver}, DOFs {pb.space.ndof}, matrix entries {nnz}")
    print(f"assembly {t1 - t0:.3f} s, factorization {t2 - t1:.3f} s, first solve {first:.3f} s")
    print(f"solves {', '.join(f'{s:.3f}' for s in solves)} s; products {', '.join(f'{s:.3f}' for s in products)} s")


if __name__ == "__main__":
    main()
