"""The creep protocol time-stepped to a steady creep speed, against the steady solver (issue 14's
verification item "a creep case reaches the steady values within 1 %"), on the reduced cell.

Reduced geometry (R_i 10, R_o 30, L 8, D 2, filled disc, 0.3 d on the intruder: the set-up of
tests/test_transient.py), F = 1.78 P_a D (0.75 of F_c = 2.37, the drag force at 1e-7 there),
wall speed 1e-5, G 5e4, K 2e5, from the uniform state: the force held with the wall at rest
for t = 100, then the wall starts and the run goes on until the creep speed is steady (a
change below the steady tolerance over the last doubling of time) or the wall has travelled
TRAVEL. Beside it, the steady solver's creep solve of the same case (cold creep path).

    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/transient/creep_to_steady_L8.py [TRAVEL] [TOL]

Output: creep_to_steady_L8.txt beside it (the command's stdout).
"""
import sys
import time

from ngf import api
from ngf.fem.histories import intruder_history
from ngf.transient_api import transient_intruder_run

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
FORCE, WALL = 1.78, 1e-5
travel = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
tol = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-4

intruder = api.intruder_run(L=8.0, force=FORCE, wall_speed=WALL, mesh_settings=SMALL_MESH, **SMALL,
                            solver={"progress": False})
t0 = time.perf_counter()
steady = api.run_intruder(intruder, log=lambda m: None)
t_steady = time.perf_counter() - t0
print(f"steady solver: V_c = {steady['intruder_speed']:.6e}, fluidity at the intruder "
      f"{steady['fluidity_at_intruder']:.6e}, {steady['factorizations']} factorizations, {t_steady:.0f} s")
run = transient_intruder_run(intruder, hold=100.0, travel=travel, stepping={"steady_tolerance": tol})
t0 = time.perf_counter()
out = intruder_history(run, log=lambda m: None)
t_run = time.perf_counter() - t0
print("| phase | time | wall travel (d) | V_c | V_c / steady - 1 | fluidity at the intruder | F |")
print("|---|---|---|---|---|---|---|")
for r in out.stepper.history.rows:
    wall = max(r["time"] - run.hold, 0.0) * WALL
    rel = r["intruder_speed"] / steady["intruder_speed"] - 1
    print(f"| {r['phase']} | {r['time']:.4e} | {wall:.3e} | {r['intruder_speed']:.6e} | {rel:+.3%} | "
          f"{r['fluidity_at_intruder']:.4e} | {r['force_over_PaD']:.4f} |")
print(out.phases)
print(f"time-stepped: {len(out.stepper.history.rows)} steps, {out.stepper.record.factorizations} factorizations, {t_run:.0f} s")
