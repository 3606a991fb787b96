from ngf import api
from ngf.fem.histories import intruder_history
from ngf.transient_api import transient_intruder_run
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
intruder = api.intruder_run(L=8.0, force=1.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False})
run = transient_intruder_run(intruder, hold=1000.0, travel=1e-3)
out = intruder_history(run, log=lambda m: None)
for r in out.stepper.history.rows:
    print(f"{r['phase']:5s} t={r['time']:.4e} X={r['travel_over_d']:.4e} V={r['intruder_speed']:.3e} gmax={r['max_fluidity']:.3e} gI={r['fluidity_at_intruder']:.3e} F={r['force_over_PaD']:.4f}")
print(out.phases)
