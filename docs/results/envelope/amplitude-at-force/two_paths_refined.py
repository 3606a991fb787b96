"""Two paths, two steady states: do they merge under refinement of the intruder's mesh?

The reduced L/d = 40 analogue (A = 0.8, L = 16, F = 1.784, wall speed 1e-5) ended on two
discrete steady states 8.4 % apart in V at 0.3 d on the intruder (two_paths_A0.8.log): step 5
(the force at A = 1.8, A walked at the force) and step 6 (pseudo time at the target from the
stalled force path). Hypothesis: the two states are an artefact of the discretization (the
partially yielded elements at the intruder settle in more than one pattern), so their gap
shrinks when the intruder's elements are refined (0.15 d: wall and outer sizes halved too).
Refuted if the gap at 0.15 d is not smaller than 8.4 %.

    PYTHONPATH=src python docs/results/envelope/amplitude-at-force/two_paths_refined.py [H]
"""
import sys
import time

import ngsolve

from ngf.api import intruder_run
from ngf.errors import ConvergenceError
from ngf.fem.paths import creep as intruder_paths  # reference_at_force is read there (since the split)
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_creep_solve

ngsolve.SetNumThreads(1)
H = float(sys.argv[1]) if len(sys.argv) > 1 else 0.15
MESH = {"intruder_size": H, "wall_size": 0.5 * H / 0.3, "outer_size": 3.0 * H / 0.3, "grading": 0.3,
        "curve_order": 3}
FORCE = 1.784
run = intruder_run(L=16.0, force=FORCE, wall_speed=1e-5, mesh_settings=MESH, material={"A": 0.8},
                   geometry={"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}, solver={"progress": False})


def solve(step5: bool):
    real = intruder_paths.reference_at_force
    if not step5:
        def off(problem, force, why, *a, **k):
            raise ConvergenceError(f"step 5 off ({why})", [])
        intruder_paths.reference_at_force = off
    messages = []
    pb = IntruderProblem(run, speed_scale=1e-5, log=messages.append)
    try:
        cold_creep_solve(pb, FORCE)
    finally:
        intruder_paths.reference_at_force = real
    return pb, messages


out = {}
for name, s5 in (("step5", True), ("step6", False)):
    t = time.perf_counter()
    pb, messages = solve(s5)
    out[name] = pb
    route = [m[:160] for m in messages if "pseudo time" in m or "walked" in m]
    print(f"h={H} {name} DOFs {pb.space.ndof} V {probes.intruder_speed(pb)!r} forces {probes.forces(pb)} "
          f"g_I {probes.fluidity_at_intruder(pb)!r} extremes {probes.extremes(pb)} "
          f"s {time.perf_counter() - t:.1f} route {route}", flush=True)
a, b = (probes.intruder_speed(out[k]) for k in ("step5", "step6"))
print(f"h={H} gap (step6 - step5)/step5 = {(b - a) / a:+.4%}", flush=True)
for x, label in ((out["step5"], "step5 state in a fresh problem"), (out["step6"], "step6 state in a fresh problem")):
    y = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    y.set_force(FORCE)
    y.state.vec.data = x.state.vec
    rec = y.newton(y.form()).solve(label="cross", max_iterations=3, require_convergence=False)
    print(label, "residuals", rec.residual_history, "V after", repr(probes.intruder_speed(y)), flush=True)
