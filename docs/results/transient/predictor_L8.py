import sys, time
from ngf import api
from ngf.fem import histories
from ngf.fem.transient import StepControl
from ngf.transient_api import transient_intruder_run
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
pred = sys.argv[1] == "on"
orig = histories.make_stepper
def make(cell, run, log):
    st = orig(cell, run, log)
    st.control = StepControl(**{**st.control.__dict__, "predictor": pred})
    return st
histories.make_stepper = make
intr = api.intruder_run(L=8.0, speed=1e-3, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False})
run = transient_intruder_run(intr, travel=0.1)
t0 = time.time()
out = histories.intruder_history(run, log=lambda m: None)
r = out.stepper.history.rows
print(f"predictor {pred}: steps {len(r)} newton {out.stepper.record.iterations} factorizations {out.stepper.record.factorizations} wall {time.time()-t0:.1f} s F {r[-1]['force_over_PaD']:.6f} travel {r[-1]['travel_over_d']:.3e} ended {out.phases['drag']['ended']}")
