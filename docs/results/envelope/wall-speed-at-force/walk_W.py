"""Wall speed 1e-7 on the paper geometry by another path: the paper case (wall speed 1e-5) at
the target force first, then the wall speed walked down at that force (walk_wall_speed).

Hypothesis: what stalls the envelope's wall-speed-1e-7 row (its force path fails the first
step from F = 0, and pseudo time from F = 0 to the target struggles: the sweep's log of
2026-12-17) is the path, not the state: the local source's 1/W makes the force path 100
times stiffer at 1e-7 than at 1e-5. Refuted if the walk in W at the target force stalls too.

    PYTHONPATH=src python docs/results/envelope/wall-speed-at-force/walk_W.py [W]
"""
import sys
import time

from ngf.api import intruder_run
from ngf.errors import ConvergenceError
from ngf.fem import intruder_paths as ip
from ngf.fem import intruder_probes as probes
from ngf.fem import newton as nw
from ngf.fem.intruder import IntruderProblem

W = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-7
FORCE = 0.75 * 2.429774135380553  # the envelope's F
t0 = time.perf_counter()


def log(msg):
    print(f"[{time.perf_counter() - t0:7.1f} s] {msg}", flush=True)


run = intruder_run(L=24.0, force=FORCE, wall_speed=1e-5)
pb = IntruderProblem(run, speed_scale=1e-5, log=log)
ip.cold_creep_solve(pb, FORCE)
log(f"W = 1e-5 at F = {FORCE:.6g}: V/W = {probes.intruder_speed(pb) / 1e-5!r}, factorizations so far "
    f"{nw.TOTALS['factorizations']}")
try:
    ip.walk_wall_speed(pb, W)
    log(f"CONVERGED W = {W}: V = {probes.intruder_speed(pb)!r}, V/W = {probes.intruder_speed(pb) / W!r}, "
        f"forces {probes.forces(pb)}, extremes {probes.extremes(pb)}")
except ConvergenceError as exc:
    log(f"STOPPED {exc}")
log(f"factorizations in all {nw.TOTALS['factorizations']}, assemblies {nw.TOTALS['assemblies']}")
