"""Time-stepped drag on the reduced geometry (R_i 10, R_o 30, L 8, D 2, 0.3 d on the intruder):
python transient_L8.py INTERIOR INITIAL_STATE V [TRAVEL]"""
import sys, time
from ngf import api
from ngf.fem.histories import intruder_history
from ngf.transient_api import transient_intruder_run
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
interior, initial, V = sys.argv[1], sys.argv[2], float(sys.argv[3])
travel = float(sys.argv[4]) if len(sys.argv) > 4 else 0.1
t0 = time.time()
intruder = api.intruder_run(L=8.0, speed=V, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False},
                            intruder_fluidity=interior)
run = transient_intruder_run(intruder, travel=travel, stepping={"initial_state": initial})
out = intruder_history(run, log=lambda m: None)
print("start", out.start)
print("phases", out.phases)
rows = out.stepper.history.rows
for r in rows[::3] + rows[-1:]:
    print(f"X={r['travel_over_d']:.3e} F {r['force_over_PaD']:.6f} gI {r['fluidity_at_intruder']:.3e}")
print(f"{interior} {initial} V={V:g}: F={rows[-1]['force_over_PaD']:.6f} steps={len(rows)} "
      f"factorizations={out.stepper.record.factorizations} {time.time()-t0:.0f}s", flush=True)
