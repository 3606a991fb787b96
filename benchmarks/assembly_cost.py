"""What one Newton step's assembly costs on the intruder problem, and whether NGSolve's
compiled integrands (``Compile(realcompile=True)``: C++ generated and compiled once) make it
cheaper than the expression-tree ``Compile()`` ngf uses.

    PYTHONPATH=src python benchmarks/assembly_cost.py [MESH] [REPEATS] [steady|transient]

Prints, per variant: the seconds of the first assembly (the compile included), then the
median of REPEATS assemblies of the Jacobian (``AssembleLinearization``) and of the residual
(``Apply``), at the translation start of the drag case (L/d = 24, V = 1e-2; ``transient``:
the time step's residual of the same case from the uniform start, G = 5e4, K = 2e5). One
thread.
"""
import statistics
import sys
import time

import ngsolve
from ngsolve import comp

from ngf.api import intruder_run
from ngf.fem.intruder import IntruderProblem

ngsolve.SetNumThreads(1)
mesh = sys.argv[1] if len(sys.argv) > 1 else "coarse"
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
which = sys.argv[3] if len(sys.argv) > 3 else "steady"
run = intruder_run(L=24.0, speed=1e-2, mesh=mesh)
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None, ring=which == "transient")
pb.set_speed(1e-2)
if which == "transient":
    from ngf.fem.transient import StepControl, TimeStepper

    stepper = TimeStepper(pb, 5e4, 2e5, StepControl(first_step=1e-6), log=lambda m: None)
    stepper.uniform_start()
    build_form = stepper._build_form
else:
    pb.translation_start()
    build_form = pb.residual_form
print(f"mesh {mesh}, {which}: {pb.space.ndof} DOFs, {pb.mesh.ne} elements", flush=True)
plain = comp.SumOfIntegrals.Compile


def timed(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


for variant in ("Compile()", "Compile(realcompile=True)"):
    if variant != "Compile()":
        comp.SumOfIntegrals.Compile = lambda self, *a, **k: plain(self, realcompile=True, wait=True)
    t0 = time.perf_counter()
    form = build_form()
    build = time.perf_counter() - t0
    res = pb.state.vec.CreateVector()
    first = timed(lambda: form.AssembleLinearization(pb.state.vec))
    jac = [timed(lambda: form.AssembleLinearization(pb.state.vec)) for _ in range(repeats)]
    app = [timed(lambda: form.Apply(pb.state.vec, res)) for _ in range(repeats)]
    print(f"{variant}: form built {build:.2f} s, first assembly {first:.2f} s, Jacobian median "
          f"{statistics.median(jac):.3f} s (min {min(jac):.3f}), residual median {statistics.median(app):.3f} s "
          f"(min {min(app):.3f}), residual norm {res.Norm():.6e}", flush=True)
comp.SumOfIntegrals.Compile = plain
