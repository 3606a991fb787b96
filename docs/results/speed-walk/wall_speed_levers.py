"""The creep family's wall-speed walk (issue 15): where its Newton steps go, and two levers.

Where the steps go: in the quick run's creep family (coarse paper mesh, `F = 0.75 F_c`,
benchmarks/results/reproduce-quick-2026-12-22-thirteenth/creep-L24-coarse-W1e-05.log) each
reported wall speed (1e-6, 1e-4, 1e-3, from 1e-5) is two half-decade steps of
``walk_wall_speed``, 5-6 Newton steps each, and the half-decade state between them is solved
to the full tolerance (5e-14) though it only starts the next step.

Hypothesis: (a) solving the half-decade state to ``solver.path_tolerance`` (``path``) or
(b) a decade a step (``decade``, as the drag chain's speed walk since 2026-12-17) cuts the
walk's factorizations by a third or more and leaves every reported creep speed the same to
1e-8 relative. Refuted if the count does not fall by a third, or a speed moves more.

    PYTHONPATH=src python docs/results/speed-walk/wall_speed_levers.py MESH VARIANT...

MESH: reduced (the cell of the tests, L/d = 8) | coarse (the paper geometry, L/d = 24, the
quick run's family); VARIANT: base (half decades, every state to the full tolerance: the
code of 23cb22c) | path | decade. One cold creep solve, then each variant from its state.
"""
import sys
import time

import ngsolve
import numpy as np

from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem import newton as nw
from ngf.fem.intruder import IntruderProblem
from ngf.fem.paths import walks
from ngf.fem.paths.creep import cold_creep_solve

ngsolve.SetNumThreads(1)
mesh, variants = sys.argv[1], sys.argv[2:] or ["base", "path", "decade"]
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
WALL_SPEEDS = (1e-6, 1e-4, 1e-3)  # the quick family's, walked from 1e-5 as creep_curve does
if mesh == "reduced":
    run = intruder_run(L=8.0, force=1.5, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
else:
    run = intruder_run(L=24.0, force=0.75 * 2.413830338734912, wall_speed=1e-5, mesh=mesh)


def walk(problem, wall_speed, variant):
    """``walk_wall_speed`` with the variant's step and tolerance of the intermediate states."""
    step = 1.0 if variant == "decade" else 0.5
    tol = problem.run.solver.path_tolerance if variant == "path" else None
    return walks._walk(problem, lambda e: walks._set_wall_speed(problem, 10.0**e), np.log10(problem.run.wall_speed),
                       np.log10(wall_speed), step, 1 / 64, lambda e: f"W={10.0**e:.3g}", path_tolerance=tol)


pb = IntruderProblem(run, speed_scale=run.wall_speed, log=lambda m: print(m, flush=True))
t0 = time.perf_counter()
cold_creep_solve(pb, run.force)
print(f"cold creep: {nw.TOTALS['factorizations']} factorizations, {time.perf_counter() - t0:.1f} s, "
      f"V/W = {probes.intruder_speed(pb) / run.wall_speed!r}", flush=True)
base = pb.snapshot()
summary = []
for variant in variants:
    rows = []
    for i, w in enumerate(WALL_SPEEDS):
        if i < 2:  # each side of the ladder (1e-6; 1e-4 then 1e-3) from the base state, as creep_curve
            pb.restore(*base)
        before, t1 = nw.TOTALS["factorizations"], time.perf_counter()
        walk(pb, w, variant)
        pb.run = pb.run.model_copy(update={"wall_speed": w})
        rows.append((w, probes.intruder_speed(pb) / w, nw.TOTALS["factorizations"] - before, time.perf_counter() - t1))
        print(f"{variant}: W = {w:g}: V/W = {rows[-1][1]!r}, {rows[-1][2]} factorizations, {rows[-1][3]:.1f} s",
              flush=True)
    summary.append((variant, rows))
print(f"mesh {mesh}: wall-speed walks from the cold creep state at F/(P_a D) = {run.force!r}")
for variant, rows in summary:
    ref = dict((w, v) for w, v, _, _ in summary[0][1])
    print(f"  {variant:7s} {sum(r[2] for r in rows):3d} factorizations {sum(r[3] for r in rows):7.1f} s  "
          + "  ".join(f"{w:g}: {v!r} ({v / ref[w] - 1:+.1e})" for w, v, _, _ in rows))
