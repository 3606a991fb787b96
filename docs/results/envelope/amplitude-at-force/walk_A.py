"""A = 0.9 on the paper geometry by another path: the paper case (A = 1.8) at the target force
first, then the nonlocal amplitude walked down to A at that force.

Hypothesis: what stalls A = 0.9 is the force path at A = 0.9 (steps from F = 0 fail at
0.1-0.3 P_a D with the intruder still carried by a flow whose background fluidity at the
intruder is 875 g_min; docs/envelope.md), not the state at the target. Refuted if the walk in
A at the target force stalls as well (a step below 1/64 of the first).

    PYTHONPATH=src python docs/results/envelope/amplitude-at-force/walk_A.py [A] [MESH] [--ptc]

``--ptc``: the solve at the target A falls back to pseudo time from the last converged state
when Newton stalls (``newton_else_pseudo_transient``: the remedy that converged L/d = 40 at
its residual floor), as step 6 of ``cold_creep_solve`` does for the force.
"""
import sys
import time

from ngf.api import intruder_run
from ngf.errors import ConvergenceError
from ngf.fem import intruder_paths as ip
from ngf.fem import intruder_probes as probes
from ngf.fem import newton as nw
from ngf.fem.continuation import follow_path
from ngf.fem.intruder import IntruderProblem
from ngf.fem.pseudo_time import newton_else_pseudo_transient

A = float(sys.argv[1]) if len(sys.argv) > 1 else 0.9
MESH = sys.argv[2] if len(sys.argv) > 2 and not sys.argv[2].startswith("--") else "default"
PTC = "--ptc" in sys.argv
FORCE = 0.75 * 2.429774135380553  # the envelope's F: 0.75 of the paper case's F_c (default mesh)
t0 = time.perf_counter()


def log(msg):
    print(f"[{time.perf_counter() - t0:7.1f} s] {msg}", flush=True)


run = intruder_run(L=24.0, force=FORCE, wall_speed=1e-5, material={"A": A}, mesh=MESH)
pb = IntruderProblem(run, speed_scale=1e-5, log=log)
ip._set_amplitude(pb, ip.REFERENCE_AMPLITUDE)
ip.cold_creep_solve(pb, FORCE)
log(f"A = 1.8 at F = {FORCE:.6g}: V = {probes.intruder_speed(pb)!r}, factorizations so far "
    f"{nw.TOTALS['factorizations']}")
pb.set_run(pb.run)  # the run still says A = 1.8; walk it to A


def at(a):
    ip._set_amplitude(pb, a)
    if PTC and a == A:
        return newton_else_pseudo_transient(pb, f"A={a:.4g}")
    return pb.newton(pb.form()).solve(label=f"A={a:.4g}")


try:
    follow_path(at, pb.state, ip.REFERENCE_AMPLITUDE, A, 0.3, 0.3 / 64, log,
                intermediate=lambda: pb.relaxed(pb.run.solver.path_tolerance, ip.FORCE_STEP_ITERATIONS))
    log(f"CONVERGED A = {A}: V = {probes.intruder_speed(pb)!r}, F = {probes.forces(pb)['multiplier']!r}, "
        f"extremes {probes.extremes(pb)}, fluidity at the intruder {probes.fluidity_at_intruder(pb)!r}")
except ConvergenceError as exc:
    log(f"STOPPED {exc}")
log(f"factorizations in all {nw.TOTALS['factorizations']}, assemblies {nw.TOTALS['assemblies']}")
