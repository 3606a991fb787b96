"""Residual-floor lab, remedies: one per run on the reduced annulus (A 0.8, L 16, F 1.784).

    PYTHONPATH=src python docs/results/envelope/residual-floor/remedies.py MODE [ARG]

MODE: ptc (every force and speed step: Newton, else pseudo time from the step's start; the
pseudo time's own closing Newton too, so it nests), bonus B (the fluidity equation
integrated B orders higher), smooth W, none. Runs of 2026-12-16 on 902ae3e's successor
a31735d: remedy_*.log. remedy_nonmonotone5.log is MODE none with a temporary patch to
ngf/fem/newton.py (not kept): a non-monotone line search that accepts a step if the merit
falls below the largest of the last five iterations' (Grippo, Lampariello, Lucidi 1986).
"""
import sys, time
import ngsolve
from ngf.api import intruder_run
from ngf.fem import forms, intruder_paths as ip
from ngf.fem.intruder import IntruderProblem
from ngf.fem import intruder_probes as probes
from ngf.errors import ConvergenceError
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
mode = sys.argv[1]; arg = sys.argv[2] if len(sys.argv) > 2 else None
MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
reg = {"smoothing": float(arg)} if mode == "smooth" else {}
if mode == "bonus":
    B = int(arg)
    def fluidity(law, u, P, G, phi, region=None):
        return forms.fluidity_balance(law, law.stress_ratio(u, G), P, G, phi, ngsolve.dx(definedon=region, bonus_intorder=B))
    forms.fluidity = fluidity
if mode == "ptc":
    from step_fallback import back_steps_by_pseudo_time
    back_steps_by_pseudo_time(nest=True)  # the log line reads "PTC from the step's start" in the committed log
run = intruder_run(L=16.0, force=1.784, wall_speed=1e-5, mesh_settings=MESH, material={"A": 0.8}, regularization=reg, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(m, flush=True))
t = time.perf_counter()
try:
    ip.cold_creep_solve(pb, 1.784)
    print("CONVERGED V", probes.intruder_speed(pb), "F", probes.forces(pb)["multiplier"], "iterations", pb.record.iterations, "factorizations", pb.record.factorizations)
except ConvergenceError as e:
    print("STOPPED", e)
print("s", time.perf_counter() - t)
