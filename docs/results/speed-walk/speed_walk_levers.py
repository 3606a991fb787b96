"""The drag chain's speed walk (issue 15): where its Newton steps go and two levers.

Hypothesis: a half-decade step of ``walk_speed`` costs 5-6 Newton steps (the coarse Fig. 2
chain, docs/results/quick/reproduce-quick-2026-12-17-fig2-L24-coarse.log) because (a) the
intermediate half-decade state is solved to the full tolerance though it only starts the next
step, and (b) the predictor is the last speed's scaled state, not its extrapolation in
``log10 V``. Levers: ``path`` solves the intermediate steps to ``solver.path_tolerance``;
``predictor`` starts each step from the secant through the last two converged speeds (also
across chain points). Refuted if a lever does not cut the steps, or moves a chain force by
more than 1e-8 relative.

    PYTHONPATH=src python docs/results/speed-walk/speed_walk_levers.py VARIANT [MESH]

VARIANT: base (half-decade steps, walk_speed's step before this study) | path | predictor |
both (half-decade steps with the levers, patched in here) | decade (a decade a step, walk_speed's
step since) | decade-secant (2026-12-22: a decade a step, each started from the secant through
the last two chain points, across walks); MESH: reduced (the cell of the tests) | coarse (the paper geometry, L/d = 24).
The runs of 2026-12-17 patched the same levers into walk_speed itself (a ``variant`` argument,
not kept); this script applies them from outside, with the same effect on ``_walk``'s arguments.
"""
import sys
import time

import ngsolve

from ngf.api import intruder_run
from ngf.fem import intruder_paths as paths
from ngf.fem.paths import creep as creep_path, walks  # where _walk is read (since the split)
from ngf.fem import intruder_probes as probes
from ngf.fem import newton as nw
from ngf.fem.intruder import IntruderProblem

ngsolve.SetNumThreads(1)
variant = sys.argv[1]
plain_walk = paths._walk


CHAIN = {}  # decade-secant: the last chain point's state and log10 V (the secant across walks)


def patched_walk(problem, set_parameter, start, stop, step, min_step, label, *args, **kwargs):
    """``_walk`` of walk_speed (the label says so) with the variant's levers."""
    if label(0.0).startswith("V=") and variant == "decade-secant":
        return secant_walk(problem, set_parameter, start, stop, step, min_step, label)
    if label(0.0).startswith("V="):
        kwargs["predictor"] = variant in ("predictor", "both")
        kwargs["path_tolerance"] = problem.run.solver.path_tolerance if variant in ("path", "both") else None
    return plain_walk(problem, set_parameter, start, stop, step, min_step, label, *args, **kwargs)


def secant_walk(problem, set_parameter, start, stop, step, min_step, label):
    """A decade a step, started from the secant through the last two chain points (across
    walks): ``x_start + (stop - start)/(start - s_prev) (x_start - x_prev)``. One step, no
    halving (this variant's runs needed none)."""
    here = problem.state.vec.CreateVector()
    here.data = problem.state.vec
    if "last" in CHAIN:
        previous, s_prev = CHAIN["last"]
        factor = (stop - start) / (start - s_prev)
        problem.state.vec.data += factor * here
        problem.state.vec.data -= factor * previous
    set_parameter(stop)
    rec = problem.newton(problem.form()).solve(label=label(stop))
    CHAIN["last"] = (here, start)
    problem.record.merge(rec)
    return rec


walks._walk = creep_path._walk = patched_walk
STEP = 1.0 if variant in ("decade", "decade-secant") else 0.5
mesh = sys.argv[2] if len(sys.argv) > 2 else "reduced"
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
if mesh == "reduced":
    run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL)
else:
    run = intruder_run(L=24.0, speed=1e-2, mesh=mesh)
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: print(m, flush=True))
pb.set_speed(1e-2)
t0 = time.perf_counter()
paths.cold_drag_solve(pb)
cold_steps = nw.TOTALS["factorizations"]
print(f"cold solve: {cold_steps} factorizations, {time.perf_counter() - t0:.1f} s", flush=True)
rows = []
for k in range(3, 8):
    before, t1 = nw.TOTALS["factorizations"], time.perf_counter()
    paths.walk_speed(pb, 10.0**-k, max_decades_per_step=STEP)
    rows.append((10.0**-k, probes.forces(pb)["multiplier"], nw.TOTALS["factorizations"] - before,
                 time.perf_counter() - t1))
    print(f"chain V = 1e-{k}: F/(P_a D) = {rows[-1][1]!r}, {rows[-1][2]} factorizations, {rows[-1][3]:.1f} s",
          flush=True)
print(f"variant {variant} mesh {mesh}: speed walk {sum(r[2] for r in rows)} factorizations, "
      f"{sum(r[3] for r in rows):.1f} s; cold {cold_steps}")
for v, f, n, s in rows:
    print(f"  {v:.0e} {f!r} {n} {s:.1f}")
