"""What one Newton step's assembly costs: the creep Jacobian (paper geometry) at its start state.

    PYTHONPATH=src python benchmarks/assembly.py [--mesh coarse|default|fine] [--repeat N]
                                                 [--realcompile] [--timers]

Builds the `creep` case of ``benchmarks/cases.py`` (L/d = 24, wall speed 1e-5), puts it at its
Stokes start (the 1D annular fluidity frozen), and times, on one thread, ``N`` Jacobian
assemblies (``AssembleLinearization``, the best of ``N`` after one untimed), ``N`` residual
evaluations (``Apply``), one PARDISO factorization and one numeric refactorization
(``Update``), for two layouts of the same problem:

* ``outer-wall level``: the steady P2/P1 problem as ngf builds it, the pressure level's
  multiplier a NumberSpace on the outer wall;
* ``whole-mesh level``: the same form with that multiplier a NumberSpace on the whole mesh
  (``IntruderProblem(ring=True)``, the layout the time-stepped route needs and every steady
  intruder solve had before 2026-12-17): its DOF is in every element, its row and column dense.

``--realcompile`` also times the two nonlinear forms compiled to C++ (``Compile(realcompile=True)``,
needs the ``ngscxx`` of the NGSolve wheel on ``PATH``), with the compile time. ``--timers``
prints NGSolve's timers after the runs (where an assembly spends its time).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import cases  # noqa: E402


def problem(mesh: str, whole_mesh_level: bool):
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.intruder_paths import frozen_stokes_start

    run = cases._creep_problem(mesh, "auto", True)
    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=lambda m: None, ring=whole_mesh_level)
    pb.creep_start()
    pb.set_force(0.0)
    frozen_stokes_start(pb)
    return pb


def time_form(form, pb, repeat: int, factorize: bool = True) -> dict:
    from ngsolve import TaskManager

    state, out = pb.state, {}
    residual = state.vec.CreateVector()
    with TaskManager():
        form.AssembleLinearization(state.vec)  # the first allocates the matrix
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            form.AssembleLinearization(state.vec)
            times.append(time.perf_counter() - t0)
        out["linearize_s"] = min(times)
        t0 = time.perf_counter()
        for _ in range(repeat):
            form.Apply(state.vec, residual)
        out["apply_s"] = (time.perf_counter() - t0) / repeat
        if factorize:
            t0 = time.perf_counter()
            inverse = form.mat.Inverse(pb.space.FreeDofs(), inverse="pardiso")
            out["factorize_s"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            inverse.Update()
            out["update_s"] = time.perf_counter() - t0
            del inverse
    out["nonzeros"] = form.mat.nze
    return out


def compiled_form(pb):
    """The two nonlinear forms of the steady residual compiled to C++ (the small boundary and
    level terms left out: they are not what costs)."""
    from ngsolve import BilinearForm

    from ngf.fem import forms

    law = pb.law()
    trial, test = pb.space.TnT()
    (u, P, G), (w, q, phi) = trial[:3], test[:3]
    a = BilinearForm(pb.space)
    a += (forms.momentum(law, u, P, G, w) + forms.incompressibility(u, q)).Compile(realcompile=True, wait=True)
    a += forms.fluidity(law, u, P, G, phi, region="granular").Compile(realcompile=True, wait=True)
    return a


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mesh", default="coarse", choices=["coarse", "default", "fine"])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--realcompile", action="store_true")
    p.add_argument("--timers", action="store_true")
    args = p.parse_args(argv)
    import ngsolve

    ngsolve.SetNumThreads(1)
    print(f"mesh {args.mesh}, one thread, load average {os.getloadavg()[0]:.2f}", flush=True)
    for label, whole in (("outer-wall level", False), ("whole-mesh level", True)):
        pb = problem(args.mesh, whole)
        r = time_form(pb.form(), pb, args.repeat)
        print(f"{label:18s} DOFs {pb.space.ndof} nonzeros {r['nonzeros']}: linearize {r['linearize_s']:.3f} s, "
              f"apply {r['apply_s']:.3f} s, factorize {r['factorize_s']:.2f} s, update {r['update_s']:.2f} s",
              flush=True)
        if args.realcompile and not whole:
            t0 = time.perf_counter()
            a = compiled_form(pb)
            compile_s = time.perf_counter() - t0
            r = time_form(a, pb, args.repeat, factorize=False)
            print(f"{'  realcompile':18s} compile {compile_s:.1f} s: linearize {r['linearize_s']:.3f} s, "
                  f"apply {r['apply_s']:.3f} s (the two nonlinear forms only)", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f}")
    if args.timers:
        for t in sorted(ngsolve.Timers(), key=lambda t: -t["time"])[:12]:
            print(f"{t['time']:9.3f} s  {t['name']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
