"""A = 0.9 on the paper geometry (default mesh, L/d = 24, F = 0.75 x 2.429774 P_a D, wall
speed 1e-5) with every force and speed step "Newton, else pseudo time from the step's
start" (remedies.py's ptc mode), to test whether pseudo-time-backed force steps get through
where the force path stalls with the intruder still carried by the flow and step 6's jump
to the target fails (A0.9-2026-12-16-pseudo-time-failed.log).

    PYTHONPATH=src python docs/results/envelope/residual-floor/paper_ptc_steps.py [A]
"""
import sys, time
from ngf.api import intruder_run
from ngf.errors import ConvergenceError
from ngf.fem import intruder_paths as ip, newton as nw
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem

A = float(sys.argv[1]) if len(sys.argv) > 1 else 0.9
FORCE = 0.75 * 2.429774135380553
from step_fallback import back_steps_by_pseudo_time

back_steps_by_pseudo_time(nest=False)
run = intruder_run(L=24.0, force=FORCE, wall_speed=1e-5, material={"A": A})
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(m, flush=True))
t = time.perf_counter()
try:
    ip.cold_creep_solve(pb, FORCE)
    print("CONVERGED V", repr(probes.intruder_speed(pb)), "F", probes.forces(pb)["multiplier"],
          "recorded factorizations", pb.record.factorizations, "extremes", probes.extremes(pb))
except ConvergenceError as e:
    print("STOPPED", e)
print("factorizations in all", nw.TOTALS["factorizations"], "s", round(time.perf_counter() - t, 1))
