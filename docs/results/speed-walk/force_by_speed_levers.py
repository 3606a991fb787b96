"""The creep family's force ladder near F_c (issue 15): the speed-controlled states of
``walk_force_by_speed`` solved to ``solver.path_tolerance``.

Where the steps go: in the quick run's creep family (coarse paper mesh, base `F = 0.75 F_c`,
wall 1e-5; benchmarks/results/reproduce-quick-2026-12-22-thirteenth/creep-L24-coarse-W1e-05.log)
the point `F = 2.535` (1.05 `F_c`) is reached by walking the speed: six speed-controlled states,
4-5 Newton steps each to the full tolerance, then force control at the target (6 steps). The
speed states only feed the secant in `F(log V)` and start the next solve.

Hypothesis: solving them to ``solver.path_tolerance`` (1e-3) cuts the walk's factorizations by
a third and leaves the target's creep speed the same to 1e-8 relative (the target is solved
to the full tolerance either way). Refuted if the count does not fall by a third or the speed
moves more.

    PYTHONPATH=src python docs/results/speed-walk/force_by_speed_levers.py MESH [VARIANT...]

MESH: reduced (the tests' cell: 1.5 -> 2.0 -> 2.3 as test_creep.py) | coarse (the quick
family's 0.75 F_c -> 2.052 -> 2.293 -> 2.535); VARIANT: base | path. (Run at 056d1b9 with a ``path_tolerance`` argument, since ``relax``.)
"""
import sys
import time

import ngsolve

from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem import newton as nw
from ngf.fem.intruder import IntruderProblem
from ngf.fem.paths.creep import cold_creep_solve
from ngf.fem.paths.walks import walk_force, walk_force_by_speed

ngsolve.SetNumThreads(1)
mesh, variants = sys.argv[1], sys.argv[2:] or ["base", "path"]
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
if mesh == "reduced":
    run, forces = intruder_run(L=8.0, force=1.5, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL), (2.0, 2.3)
else:
    fc = 2.413830338734912
    run = intruder_run(L=24.0, force=0.75 * fc, wall_speed=1e-5, mesh=mesh)
    forces = (0.85 * fc, 0.95 * fc, 1.05 * fc)  # the quick family's force ladder (fig. 4)
pb = IntruderProblem(run, speed_scale=run.wall_speed, log=lambda m: print(m, flush=True))
t0 = time.perf_counter()
cold_creep_solve(pb, run.force)
for f in forces[:-1]:
    walk_force(pb, f)
print(f"start: {nw.TOTALS['factorizations']} factorizations, {time.perf_counter() - t0:.1f} s, "
      f"F = {forces[-2]!r}, V = {probes.intruder_speed(pb)!r}", flush=True)
base = pb.snapshot()
rows = []
for variant in variants:
    pb.restore(*base)
    before, t1 = nw.TOTALS["factorizations"], time.perf_counter()
    walk_force_by_speed(pb, forces[-1], relax=variant == "path")
    rows.append((variant, nw.TOTALS["factorizations"] - before, time.perf_counter() - t1, probes.intruder_speed(pb),
                 probes.forces(pb)["multiplier"]))
    print(f"{variant}: F = {rows[-1][4]!r}, V = {rows[-1][3]!r}, {rows[-1][1]} factorizations, {rows[-1][2]:.1f} s",
          flush=True)
print(f"mesh {mesh}: walk_force_by_speed {forces[-2]:.4g} -> {forces[-1]:.4g}")
for variant, n, s, v, f in rows:
    print(f"  {variant:5s} {n:3d} factorizations {s:7.1f} s  V = {v!r} ({v / rows[0][3] - 1:+.1e})  F = {f!r}")
