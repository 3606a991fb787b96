"""The cold creep's force path: fewer intermediate force steps? (issue 15; docs/benchmarks.md
"Twelfth session").

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/smoothing/force_path_levers.py MESH VARIANT ...

VARIANT: ``base`` (ngf's schedule: first force step 1/16, growth 1.5, at most 0.5),
``growth2`` (growth 2), ``first0.125`` (first step 1/8), ``max1`` (steps up to 1.0), or
``growth2+first0.125`` and the like. The benchmark's ``creep`` case, cold; one JSON line per
variant: all factorizations (failed solves included), the force steps, ``V_c``.
"""

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))


def run(mesh: str, variant: str) -> dict:
    import cases
    from ngf.fem import continuation, intruder_paths, newton
    from ngf.fem.paths import creep as creep_path  # where FIRST_FORCE_STEP is read (since the split)
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder import IntruderProblem

    continuation.GROWTH, creep_path.FIRST_FORCE_STEP, first_step = 1.5, 1 / 16, 0.5
    for part in variant.split("+"):
        if part == "growth2":
            continuation.GROWTH = 2.0
        elif part.startswith("first"):
            creep_path.FIRST_FORCE_STEP = float(part[5:])
        elif part.startswith("max"):
            first_step = float(part[3:])
        elif part != "base":
            raise SystemExit(f"unknown variant {part}")
    run = cases._creep_problem(mesh, "auto", True)
    cases.reset_totals()
    t0 = time.perf_counter()
    steps = []

    def log(msg):
        print(msg, file=sys.stderr, flush=True)
        if msg.startswith("F/(P_a D)=") and "it 0:" in msg:
            steps.append(msg.split(" it 0")[0][len("F/(P_a D)="):])

    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=log)
    intruder_paths.cold_creep_solve(pb, run.force, first_step)
    return {"mesh": mesh, "variant": variant, "factorizations_all": newton.TOTALS["factorizations"],
            "force_steps": steps, "creep_speed_over_wall_speed": probes.intruder_speed(pb) / cases.WALL_SPEED,
            "wall_s": time.perf_counter() - t0}


if __name__ == "__main__":
    for v in sys.argv[2:]:
        print(json.dumps(run(sys.argv[1], v)), flush=True)
