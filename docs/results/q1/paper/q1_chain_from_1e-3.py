"""The paper geometry's Q1 granular disc with the chain's cold solve at V = 1e-3 instead of
1e-2 (where the beta path stalls at 0.85 on non-positive pressures at 0.1 d), then walked down
to 1e-7. The speed scale is reset to each speed by the walk (the floor 1e-7 V, as ngf's chain).

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/paper/q1_chain_from_1e-3.py INTRUDER_SIZE

One JSON line per speed: force, factorizations so far (newton.TOTALS), seconds."""
import json
import sys
import time

from ngf import api
from ngf.config import INTRUDER_MESH_PRESETS
from ngf.fem import intruder_probes as probes, newton
from ngf.fem.intruder import IntruderProblem
from ngf.fem.paths.cold import cold_drag_solve
from ngf.fem.paths.walks import walk_speed

size = float(sys.argv[1])
mesh = {**INTRUDER_MESH_PRESETS["coarse"].model_dump(), "intruder_size": size}  # --mesh coarse --intruder-size
run = api.intruder_run(L=24.0, speed=1e-3, element="q1", intruder_fluidity="material", mesh_settings=mesh,
                       solver={"progress": True})
t0 = time.perf_counter()
pb = IntruderProblem(run, speed_scale=1e-3, log=lambda m: print(m, file=sys.stderr, flush=True))
pb.set_speed(1e-3)
cold_drag_solve(pb)
for k in range(3, 8):
    if k > 3:
        walk_speed(pb, 10.0**-k)
    print(json.dumps({"element": "q1", "intruder_size": size, "speed": 10.0**-k, "force": probes.force(pb),
                      "elements": pb.mesh.ne, "factorizations_all": newton.TOTALS["factorizations"],
                      "seconds": time.perf_counter() - t0}), flush=True)
