"""Steady Newton against pseudo-time stepping to the same creep state, side by side.

Both routes use the same engine (forms, Newton, linear solver) and the same start: the 1D
annular state with the intruder carried by the flow, then the linear Stokes start (the first
two steps of ``intruder_paths.cold_creep_solve``).

* **steady**: the rest of ``cold_creep_solve``: Newton at ``F = 0``, then force steps to
  ``F = 0.75 F_c`` with step control (``walk_force``).
* **pseudo-time** (the paper's strategy: load increments, then time until steady): the
  dynamic fluidity equation ``dG/dt = A^2 lap G - |mu - mu_s| (G - g_loc/W)`` (the pseudo-time
  term of ``solve_pseudo_transient``) integrated by backward Euler with a *fixed* step
  ``dtau``, momentum balance and force balance at every step (quasi-static); the force is
  raised in ``--increments`` equal increments, one time step each, then held, and stepping
  continues until ``V_c`` is steady: the geometric extrapolation of the remaining change,
  ``|dV| rho/(1 - rho)`` with ``rho`` the ratio of the last two changes, is below
  ``--v-tolerance`` of ``|V_c|``. Every time step is a Newton solve to the same residual
  tolerance as the steady route.

Reported: wall seconds and factorizations of each route, their ratios, and the relative
difference of the two ``V_c`` (both to the same tolerance on ``V_c``).

    PYTHONPATH=src python benchmarks/pseudo_time.py [--geometry paper|reduced] [--mesh coarse|default|fine]
                                                    [--dtau 10] [--increments 8] [--v-tolerance 1e-3]

``reduced`` is the test geometry of ``tests/test_creep.py`` (R_i = 10, R_o = 30, L = 8, its
mesh, ``F_c`` = 2.3656 measured there): seconds-to-minutes instead of tens of minutes. The
last line is one JSON object.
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

REDUCED = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
REDUCED_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
REDUCED_CRITICAL_FORCE = 2.3656  # tests/test_creep.py: drag at 1e-7 on that geometry and mesh
REDUCED_L = 8.0


def make_run(geometry: str, mesh: str):
    from ngf.api import intruder_run

    if geometry == "reduced":
        force = cases.CREEP_RATIO * REDUCED_CRITICAL_FORCE
        return intruder_run(L=REDUCED_L, force=force, wall_speed=cases.WALL_SPEED, mesh_settings=REDUCED_MESH,
                            **REDUCED)
    return cases._creep_problem(mesh, "umfpack", True)


def started(run, log):
    """The problem at the common start: 1D state, Stokes start at F = 0 (not timed)."""
    from ngsolve import GridFunction

    from ngf.fem.intruder import G_, IntruderProblem

    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=log)
    pb.creep_start()
    pb.set_force(0.0)
    frozen = GridFunction(pb.space.components[G_])
    frozen.vec.data = pb.state.components[G_].vec
    pb.newton(pb.residual_form(frozen=frozen)).solve(label="stokes start")
    return pb


def steady(run, log) -> dict:
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder_paths import FIRST_FORCE_STEP, newton_else_pseudo_transient, walk_force

    pb = started(run, log)
    t0 = time.perf_counter()
    rec = newton_else_pseudo_transient(pb, "free intruder")
    rec.merge(walk_force(pb, run.force, 0.5, FIRST_FORCE_STEP))
    wall = time.perf_counter() - t0
    return {"route": "steady Newton", "wall_s": wall, "factorizations": rec.factorizations,
            "newton_iterations": rec.iterations, "intruder_speed": probes.intruder_speed(pb),
            "force_over_PaD": probes.forces(pb)["multiplier"], "dofs": pb.space.ndof, "elements": pb.mesh.ne}


def pseudo_time(run, log, dtau: float, increments: int, v_tolerance: float, max_steps: int) -> dict:
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder import G_
    from ngf.fem.newton import NewtonRecord

    pb = started(run, log)
    t0 = time.perf_counter()
    newton = pb.newton(pb.form(pseudo_time=True))
    pb.inverse_step.Set(1.0 / dtau)
    rec, speeds, steps, converged = NewtonRecord(), [], 0, False
    for k in range(max_steps):
        force = run.force * min(k + 1, increments) / increments
        pb.set_force(force)
        pb.old_fluidity.vec.data = pb.state.components[G_].vec
        rec.merge(newton.solve(label=f"t={(k + 1) * dtau:g} F={force:.4g}"))
        steps = k + 1
        speeds.append(probes.intruder_speed(pb))
        if k + 1 > increments + 1:
            d1, d0 = speeds[-1] - speeds[-2], speeds[-2] - speeds[-3]
            rho = abs(d1 / d0) if d0 else 0.0
            remaining = abs(d1) * rho / (1 - rho) if rho < 1 else np.inf
            if remaining < v_tolerance * abs(speeds[-1]) and abs(d1) < v_tolerance * abs(speeds[-1]):
                converged = True
                break
    wall = time.perf_counter() - t0
    pb.inverse_step.Set(0.0)
    steady_residual = _steady_residual(pb)
    return {"route": "pseudo-time", "wall_s": wall, "factorizations": rec.factorizations,
            "newton_iterations": rec.iterations, "time_steps": steps, "steady": converged, "dtau": dtau,
            "increments": increments, "intruder_speed": probes.intruder_speed(pb),
            "steady_residual_at_end": float(steady_residual), "speed_history": speeds,
            "force_over_PaD": probes.forces(pb)["multiplier"]}


def _steady_residual(pb) -> float:
    """The Newton-scaled residual of the *steady* system at the final pseudo-time state."""
    from ngsolve import TaskManager

    newton = pb.newton(pb.form())
    with TaskManager():
        newton.form.AssembleLinearization(pb.state.vec)
        scale = newton.row_scale(newton.form.mat)[newton.free]
        return newton.residual_norms(scale)[0]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--geometry", default="paper", choices=["paper", "reduced"])
    p.add_argument("--mesh", default="coarse", choices=["coarse", "default", "fine"])
    p.add_argument("--dtau", type=float, default=10.0, help="pseudo-time step (scaled units: t W/d)")
    p.add_argument("--increments", type=int, default=8, help="force increments (one time step each)")
    p.add_argument("--v-tolerance", type=float, default=1e-3, help="relative tolerance on V_c")
    p.add_argument("--max-steps", type=int, default=400)
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--threads", type=int, default=None,
                   help="NGSolve threads (set OPENBLAS_NUM_THREADS to the same in the environment for BLAS)")
    args = p.parse_args()
    if args.threads:
        import ngsolve

        ngsolve.SetNumThreads(args.threads)
    log = cases._log(args.quiet)
    run = make_run(args.geometry, args.mesh)
    load0 = os.getloadavg()
    a = steady(run, log)
    b = pseudo_time(run, log, args.dtau, args.increments, args.v_tolerance, args.max_steps)
    diff = abs(b["intruder_speed"] - a["intruder_speed"]) / abs(a["intruder_speed"])
    out = {"geometry": args.geometry, "mesh": args.mesh if args.geometry == "paper" else "reduced",
           "force_over_PaD": run.force, "wall_speed": run.wall_speed, "steady": a, "pseudo_time": b,
           "wall_ratio": b["wall_s"] / a["wall_s"], "factorization_ratio": b["factorizations"] / a["factorizations"],
           "relative_speed_difference": diff, "v_tolerance": args.v_tolerance,
           "load_average_before": load0, "load_average_after": os.getloadavg(),
           "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, **cases.environment(),
           "threads": args.threads, "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS")}
    for r in (a, b):
        print(f"{r['route']:15s} {r['wall_s']:8.1f} s  {r['factorizations']:4d} factorizations  "
              f"V_c = {r['intruder_speed']:.6e}", flush=True)
    print(f"pseudo-time / steady: wall {out['wall_ratio']:.2f}x, factorizations {out['factorization_ratio']:.2f}x; "
          f"V_c differ by {diff:.2e} (relative); pseudo-time steady: {b['steady']} after {b['time_steps']} steps",
          flush=True)
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
