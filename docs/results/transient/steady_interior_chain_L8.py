"""Steady drag chain on the reduced geometry (R_i 10, R_o 30, L 8, D 2, 0.3 d on the intruder)
for one intruder interior, from V = 1e-2 down to 1e-7: python steady_interior_chain_L8.py INTERIOR"""
import sys
import time

from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_drag_solve, walk_speed

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
interior = sys.argv[1]
t0 = time.time()
run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False},
                   intruder_fluidity=interior)
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
pb.set_speed(1e-2)
cold_drag_solve(pb)
print(interior, 1e-2, f"F={probes.force(pb):.6f}", f"{time.time() - t0:.0f}s", flush=True)
for V in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
    walk_speed(pb, V)
    print(interior, V, f"F={probes.force(pb):.6f}", f"g_I={probes.fluidity_at_intruder(pb):.4e}",
          f"{time.time() - t0:.0f}s", flush=True)
