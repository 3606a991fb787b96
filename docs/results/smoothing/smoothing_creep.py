"""Does the smoothing of the switch at ``mu_s`` make the target solve of a cold creep slow?
(issue 15, docs/benchmarks.md "The smoothing width").

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/smoothing/smoothing_creep.py MESH WIDTH [WIDTH ...]

The benchmark's ``creep`` case (``L/d = 24``, ``F = 0.75 F_c``, wall speed 1e-5, cold:
``intruder_paths.cold_creep_solve``) with ``regularization.smoothing = WIDTH`` (ngf's default
1e-5). Prints, per width, one JSON line: all factorizations of the process (failed solves
included), the Newton steps of the target solve, ``V_c`` and the wall time.
"""

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))


def run(mesh: str, width: float) -> dict:
    import cases
    from ngf.fem import intruder_probes as probes
    from ngf.fem import newton
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.intruder_paths import cold_creep_solve

    run = cases._creep_problem(mesh, "auto", True, {"regularization": {"smoothing": width}})
    cases.reset_totals()
    t0 = time.perf_counter()
    lines = []
    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=lambda m: (lines.append(m), print(m, file=sys.stderr)))
    cold_creep_solve(pb, run.force)
    target = f"F/(P_a D)={run.force:.4g}"
    steps = sum(1 for m in lines if m.startswith(target) and " it " in m and "it 0:" not in m)
    return {"mesh": mesh, "smoothing": width, "factorizations_all": newton.TOTALS["factorizations"],
            "factorizations": pb.record.factorizations, "target_solve_steps": steps,
            "creep_speed_over_wall_speed": probes.intruder_speed(pb) / cases.WALL_SPEED,
            "wall_s": time.perf_counter() - t0}


if __name__ == "__main__":
    for w in sys.argv[2:]:
        print(json.dumps(run(sys.argv[1], float(w))), flush=True)
