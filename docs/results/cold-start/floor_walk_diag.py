"""Diagnosis of the fluidity-floor walk of cold_drag_solve (step 5) on the rigid disc at
intruder size 0.075 d (dissipation_L8.py's recipe: wall 0.5, outer 3.0, grading 0.3), V = 1e-2:
python floor_walk_diag.py [SIZE]

Runs steps 1-4 of cold_drag_solve once (translation start, frozen-fluidity Stokes, beta = 0,
beta walk; at the cold floor 1e-3), saves the state, then from that same state walks the
floor from 1e-3 to the run's 1e-4 in log10 with each variant:
  E  plain Newton per step, min_step 1/16 (as cold_drag_solve), the linear solver UMFPACK
     instead of auto (= PARDISO here);
  C  Newton else pseudo-transient continuation per step, min_step 1/16, auto solver;
  B  plain Newton per step, min_step 1/128, auto solver.
(cold_drag_solve's own walk, plain Newton, min_step 1/16, auto solver, is the failing run
dissipation_filled_0.075_after.log.)
Prints per variant: reached or stalled, the force at the end, Newton iterations and
factorizations of the walk (failed attempts not counted), wall time."""
import sys
import time

import numpy as np

from ngf.api import intruder_run
from ngf.errors import ConvergenceError
from ngf.fem import intruder_probes as probes
from ngf.fem.continuation import follow_path
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import (COLD_FLUIDITY_FLOOR, frozen_stokes_start, newton_else_pseudo_transient,
                                    pressure_coupling_path)

size = float(sys.argv[1]) if len(sys.argv) > 1 else 0.075
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
MESH = {"intruder_size": size, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
t0 = time.time()
run = intruder_run(L=8.0, speed=1e-2, mesh_settings=MESH, **SMALL, solver={"progress": False},
                   intruder_fluidity="filled")
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: print(m, file=sys.stderr, flush=True))
pb.set_speed(1e-2)
target = run.regularization
pb.regularization = target.model_copy(update={"fluidity_floor": COLD_FLUIDITY_FLOOR})
pb.translation_start()
pb.pressure_coupling.Set(0.0)
frozen_stokes_start(pb)
pressure_coupling_path(pb)
print(f"size {size}: elements {pb.mesh.ne}, dofs {pb.space.ndof}; at g_min 1e-3 beta 1: "
      f"F={probes.forces(pb)['multiplier']:.10f} {time.time() - t0:.0f}s", flush=True)
saved = pb.state.vec.CreateVector()
saved.data = pb.state.vec


base_run = pb.run


def variant(name, min_step, ptc, linear_solver="auto"):
    pb.state.vec.data = saved
    pb.run = base_run.model_copy(update={"solver": base_run.solver.model_copy(update={"linear_solver": linear_solver})})
    pb.pressure_coupling.Set(1.0)

    def floor_at(log_floor):
        pb.regularization = target.model_copy(update={"fluidity_floor": 10.0**log_floor})
        if ptc:
            return newton_else_pseudo_transient(pb, f"g_min={10.0**log_floor:.2g}")
        return pb.newton(pb.form()).solve(label=f"g_min={10.0**log_floor:.2g}")

    t1 = time.time()
    print(f"--- variant {name}", file=sys.stderr, flush=True)
    try:
        rec = follow_path(floor_at, pb.state, np.log10(COLD_FLUIDITY_FLOOR), np.log10(target.fluidity_floor),
                          first_step=1.0, min_step=min_step, log=pb.log)
        out = (f"reached 1e-4: F={probes.forces(pb)['multiplier']:.10f} newton={rec.iterations} "
               f"factorizations={rec.factorizations}")
    except ConvergenceError as exc:
        out = f"failed: {exc}"
    print(f"variant {name} (min_step {min_step:g}, ptc {ptc}, solver {linear_solver}): {out} "
          f"{time.time() - t1:.0f}s", flush=True)


variant("E", 1 / 16, False, "umfpack")
variant("C", 1 / 16, True)
variant("B", 1 / 128, False)
