"""The residual-floor lab (docs/envelope.md): a cold creep solve on the reduced annulus
(R_i = 10, R_o = 30, wall speed 1e-5) whose 1D background fluidity at the intruder,
g/W = 6.3e-5 at A = 0.8, L = 16 (background.txt), is that of the paper geometry's L/d = 40
(6.0e-5): it reproduces L/d = 40's stall in about 75 s instead of an hour.

    PYTHONPATH=src python docs/results/envelope/residual-floor/lab.py A L FORCE H MODE [REGULARIZATION_JSON [SOLVER_JSON]]

MODE: strict (the solver as it is) or finite (the line search's admissibility reduced to
finite values: the positive-pressure test off). H: element size on the intruder [d].
Runs of 2026-12-16 (code of 902ae3e): the *.log files beside this one.
"""
import sys, time
import numpy as np
from ngf.api import intruder_run
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_creep_solve
from ngf.fem import intruder_probes as probes
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
A, L, force, h, mode = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
import json
reg = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
solver = json.loads(sys.argv[7]) if len(sys.argv) > 7 else {}
MESH = {"intruder_size": h, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
if mode == "finite":
    IntruderProblem.admissible = lambda self, state: bool(np.all(np.isfinite(state.vec.FV().NumPy())))
run = intruder_run(L=L, force=force, wall_speed=1e-5, mesh_settings=MESH, material={"A": A}, regularization=reg, solver=solver, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(m, flush=True))
t = time.perf_counter()
def pmin():
    v = pb.state.vec.FV().NumPy()[pb.pressure_dofs()]
    return v.min()
try:
    cold_creep_solve(pb, force)
    print("V", probes.intruder_speed(pb), "F", probes.forces(pb)["multiplier"], "iterations", pb.record.iterations)
finally:
    print("min P at the end", pmin(), "extremes", probes.extremes(pb))
    print("s", time.perf_counter() - t)
