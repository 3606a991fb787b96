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
base = IntruderProblem.newton


class NewtonElsePseudoTime:
    def __init__(self, problem, newton):
        self.problem, self.newton = problem, newton

    def solve(self, label="newton", **kw):
        if kw or not (label.startswith("F/(P_a D)") or label.startswith("V=")) or " ptc" in label:
            return self.newton.solve(label=label, **kw)
        saved = self.problem.state.vec.CreateVector()
        saved.data = self.problem.state.vec
        try:
            return self.newton.solve(label=label)
        except ConvergenceError as exc:
            self.problem.log(f"{label}: Newton failed ({exc}); pseudo time from the step's start")
            self.problem.state.vec.data = saved
            return ip.solve_pseudo_transient(self.problem, label=f"{label} ptc")


def newton(self, form, settings=None):
    solver = base(self, form, settings)
    return NewtonElsePseudoTime(self, solver) if form is self.form() else solver


IntruderProblem.newton = newton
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
