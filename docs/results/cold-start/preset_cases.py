"""The default-preset intruder cases of tests/test_intruder.py (reduced geometry R_i 10, R_o 30,
L 8, D 2, intruder 0.3 d, wall 0.5, outer 3.0, grading 0.3), before/after the cold-start change:
python preset_cases.py filled|neumann|material

filled: the `drag` fixture's chain (cold_drag_solve at 1e-2, walk_speed to 2e-3, 1e-3, 1e-4);
neumann, material: cold_drag_solve at 1e-2 only. Per stage: the force (contact multiplier,
12 digits), Newton iterations and factorizations of that stage, wall time since the start."""
import subprocess
import sys
import time
from pathlib import Path

from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_drag_solve, walk_speed

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
interior = sys.argv[1]
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).parent,
                        capture_output=True, text=True).stdout.strip()
import ngf  # noqa: E402
print(f"commit {commit} interior {interior} ngf from {Path(ngf.__file__).parent}", flush=True)
t0 = time.time()
run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, intruder_fluidity=interior, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: print(m, file=sys.stderr, flush=True))
pb.set_speed(1e-2)
rec = cold_drag_solve(pb)


def show(V, rec):
    print(f"{interior} V={V:g} F={probes.forces(pb)['multiplier']:.12f} newton={rec.iterations} "
          f"factorizations={rec.factorizations} {time.time() - t0:.0f}s", flush=True)


show(1e-2, rec)
if interior == "filled":
    for V in (2e-3, 1e-3, 1e-4):
        show(V, walk_speed(pb, V))
