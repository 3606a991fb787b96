"""The cold drag path's levers (ninth session): the fluidity floor walked by Newton in halving
steps before pseudo time, the couplings and floors before the last solved to
``solver.path_tolerance``, a failed stress-ratio cap not tried again.

Hypothesis: the levers change the path, not the state: the cold drag solve at V = 1e-2 on the
reduced annulus gives the same force and state as before (to 1e-8, the Newton tolerance's
reach) in fewer Newton steps. Refuted if the force differs by more than 1e-8 or the steps grow.
Run with the code before and after (PYTHONPATH):

    PYTHONPATH=src python docs/results/cold-start/drag_levers.py
"""
import time

import ngsolve

from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem import newton as nw
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_drag_solve

ngsolve.SetNumThreads(1)
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
t0 = time.perf_counter()
run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: print(m, flush=True))
pb.set_speed(1e-2)
cold_drag_solve(pb)
print(f"force {probes.forces(pb)['multiplier']!r} cap {pb.regularization.stress_ratio_cap!r} "
      f"cap active {probes.cap_active(pb)} recorded factorizations {pb.record.factorizations} "
      f"all factorizations {nw.TOTALS['factorizations']} assemblies {nw.TOTALS['assemblies']} "
      f"wall {time.perf_counter() - t0:.1f} s")
