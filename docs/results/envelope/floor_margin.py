"""The fluidity floor against the background fluidity at the intruder (ngf.limits), measured.

Reduced annulus of tests/test_creep.py (R_i = 10, R_o = 30, L = 8, 0.3 d on the intruder),
creep at F/F_c = 0.75 (F_c = 2.378435 of this geometry), wall speed 1e-5: the converged
state at the default floor g_min = 1e-7 W/d, then the floor raised to fractions of the 1D
background fluidity at the intruder (each solve continued from the previous floor), and the
creep speed's relative change from the default-floor value.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/envelope/floor_margin.py
"""

import time

from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_creep_solve
from ngf.limits import background_fluidity

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
FORCE = 0.75 * 2.378435

run = intruder_run(L=8.0, force=FORCE, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
g_bg = float(background_fluidity(run))
print(f"1D background fluidity at the intruder g/W = {g_bg:.4e} /d; default floor {run.regularization.fluidity_floor:g}")
t0 = time.perf_counter()
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
cold_creep_solve(pb, FORCE)
v0 = probes.intruder_speed(pb)
print(f"g_min = 1e-07 (g_min/g_bg = {1e-7 / g_bg:.1e}): V = {v0:.6e}  ({time.perf_counter() - t0:.0f} s)")
for frac in (1e-3, 1e-2, 1e-1, 1.0):
    floor = frac * g_bg
    pb.regularization = pb.regularization.model_copy(update={"fluidity_floor": floor})
    rec = pb.newton(pb.form()).solve(label=f"g_min={floor:.3g}")
    v = probes.intruder_speed(pb)
    print(f"g_min = {floor:.3e} (g_min/g_bg = {frac:.0e}): V = {v:.6e}, change {v / v0 - 1:+.3e} "
          f"({rec.iterations} Newton iterations, {time.perf_counter() - t0:.0f} s)")
