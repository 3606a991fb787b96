"""Residual-floor lab, where: which component and place holds the largest scaled residual at
every residual evaluation of the last solves (Newton.residual_norms wrapped)."""
import numpy as np
from ngf.fem import newton as nw
from ngf.api import intruder_run
from ngf.fem.intruder import IntruderProblem
from ngf.fem.intruder_paths import cold_creep_solve
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
run = intruder_run(L=16.0, force=1.784, wall_speed=1e-5, mesh_settings=MESH, material={"A": 0.8}, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(m, flush=True) if " it " in m or "stall" in m else None)
space = pb.space
ranges = [(i, space.Range(i)) for i in range(len(space.components))]
nv = pb.mesh.nv
verts = np.array([v.point for v in pb.mesh.vertices])
orig = nw.Newton.residual_norms

def residual_norms(self, scale):
    mx, rms = orig(self, scale)
    r = self._res.FV().NumPy()
    full = np.zeros_like(r)
    full[self.free] = np.abs(r[self.free] / scale)
    k = int(np.argmax(full))
    comp, local = next((i, k - rg.start) for i, rg in ranges if rg.start <= k < rg.stop)
    where = f"vertex ({verts[local][0]:.2f}, {verts[local][1]:.2f})" if local < nv and comp in (0, 1, 2) else f"dof {local}"
    # per component max
    per = {i: float(full[rg.start:rg.stop].max()) for i, rg in ranges}
    print(f"   max {mx:.3e} rms {rms:.3e} at component {comp} {where}; per component "
          + ", ".join(f"{i}:{v:.1e}" for i, v in per.items()), flush=True)
    return mx, rms

nw.Newton.residual_norms = residual_norms
print("components:", [type(c).__name__ for c in space.components], "nv", nv)
try:
    cold_creep_solve(pb, 1.784)
except Exception as e:
    print("stopped:", e)
