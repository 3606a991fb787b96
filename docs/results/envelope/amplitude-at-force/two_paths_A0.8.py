"""The reduced L/d = 40 analogue of tests/test_envelope.py (A = 0.8, L = 16, F = 1.784): step 5
(A walked at the force) against step 6 (pseudo time at the target). Two converged states?

    PYTHONPATH=src python docs/results/envelope/amplitude-at-force/two_paths_A0.8.py
"""
import sys, time
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[4] / "tests"))
from test_envelope import REDUCED
from ngf.api import intruder_run
from ngf.errors import ConvergenceError
from ngf.fem import intruder_paths, intruder_probes as probes
from ngf.fem.intruder import IntruderProblem, G_, U
from ngf.fem.intruder_paths import cold_creep_solve
import ngsolve; ngsolve.SetNumThreads(1)
from ngsolve import Integrate, IfPos

run = intruder_run(L=16.0, force=1.784, wall_speed=1e-5, mesh_settings=REDUCED["mesh"], material={"A": 0.8},
                   geometry={k: v for k, v in REDUCED["geometry"].items() if k != "distance"})
def solve(step5):
    real = intruder_paths.amplitude_at_force
    if not step5:
        def off(problem, force, why, *a, **k):
            raise ConvergenceError("off", [])
        intruder_paths.amplitude_at_force = off
    pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    try:
        cold_creep_solve(pb, 1.784)
    finally:
        intruder_paths.amplitude_at_force = real
    return pb
out = {}
for name, s5 in (("step5", True), ("step6", False)):
    t = time.perf_counter(); pb = solve(s5); out[name] = pb
    law = pb.law(); mu = law.stress_ratio(pb.state.components[U], pb.state.components[G_])
    yielded = Integrate(IfPos(mu - run.material.mu_s, 1.0, 0.0), pb.mesh, definedon=pb.mesh.Materials("granular"))
    print(name, "V", repr(probes.intruder_speed(pb)), "forces", probes.forces(pb), "g_I", probes.fluidity_at_intruder(pb),
          "yielded area", yielded, "extremes", probes.extremes(pb), "s", round(time.perf_counter() - t, 1), flush=True)
a, b = out["step5"], out["step6"]
# cross: each state in the other's (fresh) form
for x, y, label in ((a, b, "step5 state in step6 problem"), (b, a, "step6 state in step5 problem")):
    y2 = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    y2.set_force(1.784); y2.state.vec.data = x.state.vec
    rec = y2.newton(y2.form()).solve(label="cross", max_iterations=3, require_convergence=False)
    print(label, "residuals", rec.residual_history, "V after", probes.intruder_speed(y2))
