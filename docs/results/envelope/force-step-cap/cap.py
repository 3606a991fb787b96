"""Force-step iteration cap, measured (PYTHONPATH=src python docs/results/envelope/force-step-cap/cap.py 12 30): mu_s = 0.2 on the reduced annulus (the test case of
test_creep.py), cold creep at F = 1.784, with FORCE_STEP_ITERATIONS = 12 and 30 (no cap)."""
import sys, time
from ngf.api import intruder_run
from ngf.fem import newton as nw
from ngf.fem.paths import creep as ip, walks  # FORCE_STEP_ITERATIONS is read from walks (since the split)
from ngf.fem.intruder import IntruderProblem
from ngf.fem import intruder_probes as probes
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
for cap in map(int, sys.argv[1:]):
    walks.FORCE_STEP_ITERATIONS = cap
    for k in nw.TOTALS:
        nw.TOTALS[k] = 0 * nw.TOTALS[k]
    run = intruder_run(L=8.0, force=1.784, wall_speed=1e-5, mesh_settings=MESH, material={"mu_s": 0.2}, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(f"[cap {cap}] {m}", flush=True))
    t = time.perf_counter()
    ip.cold_creep_solve(pb, 1.784)
    print(f"RESULT cap {cap}: V {probes.intruder_speed(pb)!r} recorded iterations {pb.record.iterations} "
          f"factorizations (all, failed included) {nw.TOTALS['factorizations']} assemblies {nw.TOTALS['assemblies']} "
          f"wall {time.perf_counter() - t:.1f} s", flush=True)
