"""Why step 5 failed at 0.15 d (two_paths_refined.py 0.15): the same run with step 5 only,
every log message printed."""
import sys, time
import ngsolve
from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.paths import creep as intruder_paths  # reference_at_force is read there (since the split)
ngsolve.SetNumThreads(1)
H = float(sys.argv[1]) if len(sys.argv) > 1 else 0.15
MESH = {"intruder_size": H, "wall_size": 0.5 * H / 0.3, "outer_size": 3.0 * H / 0.3, "grading": 0.3, "curve_order": 3}
run = intruder_run(L=16.0, force=1.784, wall_speed=1e-5, mesh_settings=MESH, material={"A": 0.8},
                   geometry={"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}, solver={"progress": True})
t0 = time.perf_counter()
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(f"[{time.perf_counter() - t0:7.1f}] {m}", flush=True))
real = intruder_paths.reference_at_force
def loud(problem, force, why, *a, **k):
    try:
        return real(problem, force, why, *a, **k)
    except Exception as exc:
        print(f"STEP 5 FAILED: {exc!r}", flush=True)
        raise
intruder_paths.reference_at_force = loud
intruder_paths.cold_creep_solve(pb, 1.784)
print("V", repr(probes.intruder_speed(pb)), "extremes", probes.extremes(pb), flush=True)
