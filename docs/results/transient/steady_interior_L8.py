"""Steady drag on the reduced geometry (R_i 10, R_o 30, L 8) for each intruder interior."""
import sys, time
from ngf import api
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
V = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-3
for interior in sys.argv[2:] or ["filled", "material"]:
    t0 = time.time()
    run = api.intruder_run(L=8.0, speed=V, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False},
                           intruder_fluidity=interior)
    r = api.run_intruder(run, log=lambda m: print("  ", m, flush=True))
    print(interior, V, f"F={r['force_over_PaD']:.6f}", "forces", r.data.get("forces"), f"{time.time()-t0:.0f}s", flush=True)
