"""Where the drag's work goes, rigid against granular disc, on the reduced geometry (R_i 10,
R_o 30, L 8, D 2, 0.3 d on the intruder), steady chain 1e-2 ... 1e-7, walls at rest:
python dissipation_L8.py filled|material [INTRUDER_SIZE]  (raw output: dissipation_L8.txt; the
mesh study at 0.2 and 0.15 d on the intruder: dissipation_L8_mesh.txt)

Per speed: the force, the stress power of the bed and of the disc's interior
(``ngf.fem.intruder_probes.dissipation``), the power put in ``F V`` and the balance."""
import sys, time
from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_drag_solve, walk_speed
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
interior = sys.argv[1]
size = float(sys.argv[2]) if len(sys.argv) > 2 else 0.3
SMALL_MESH = {**SMALL_MESH, "intruder_size": size}
t0 = time.time()
run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False}, intruder_fluidity=interior)
pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: print(m, file=sys.stderr, flush=True))  # the solver log on stderr
pb.set_speed(1e-2)
cold_drag_solve(pb)
def show(V):
    d = probes.dissipation(pb)
    tot = d["granular"] + d["intruder"]
    print(interior, size, V, f"F={probes.force(pb):.6f}", f"bed={d['granular']:.6e}", f"disc={d['intruder']:.6e}",
          f"input={d['input']:.6e}", f"sum/input-1={tot/d['input']-1:.2e}", f"disc_share={d['intruder']/tot:.4f}", f"{time.time()-t0:.0f}s", flush=True)
show(1e-2)
for V in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
    walk_speed(pb, V)
    show(V)
