"""Residual-floor lab, patch: at every residual evaluation, the two worst fluidity DOFs, their place and
the local state there (G, mu - mu_s, P, gamma_dot, the source's share)."""
import sys, json
import numpy as np
from ngsolve import NodeId, EDGE, VERTEX
from ngf.fem import newton as nw
from ngf.api import intruder_run
from ngf.fem.intruder import IntruderProblem, G_
from ngf.fem.intruder_paths import cold_creep_solve
from ngf import model
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
A, L, force, h = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
reg = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
MESH = {"intruder_size": h, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
run = intruder_run(L=L, force=force, wall_speed=1e-5, mesh_settings=MESH, material={"A": A}, regularization=reg, **SMALL)
pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: print(m, flush=True))
space, m = pb.space, pb.mesh
rg = space.Range(G_)
fes = space.components[G_]
where = {}
for v in m.vertices:
    for d in fes.GetDofNrs(NodeId(VERTEX, v.nr)):
        where[d] = ("v", np.array(v.point))
support = {}
for v in m.vertices:
    for d in fes.GetDofNrs(NodeId(VERTEX, v.nr)):
        support[d] = [el.nr for el in m[NodeId(VERTEX, v.nr)].elements]
for e in m.edges:
    p = np.mean([m.vertices[x.nr].point for x in e.vertices], axis=0)
    for d in fes.GetDofNrs(NodeId(EDGE, e.nr)):
        where[d] = ("e", p)
        support[d] = [el.nr for el in m[NodeId(EDGE, e.nr)].elements]
from ngsolve import ElementId, VOL
rng = np.random.default_rng(0)
bary = rng.dirichlet([1, 1, 1], 200)
def patch(d):
    xs = []
    for enr in support[int(d)]:
        el = m[ElementId(VOL, enr)]
        if el.mat != "granular":
            continue
        P = np.array([m.vertices[v.nr].point for v in el.vertices])
        xs.append(bary @ P)
    if not xs:
        return "no granular element"
    X = np.concatenate(xs)
    law = pb.law()
    mu = law.stress_ratio(pb.velocity, pb.scaled_fluidity) - law.material.mu_s
    src = model.smoothed_fluidity_source(law.stress_ratio(pb.velocity, pb.scaled_fluidity), law.effective_pressure(pb.pressure), law.regularization.smoothing, law.material) / law.speed_scale
    try:
        ex = pb.sample(mu, X[:, 0], X[:, 1]); sr = pb.sample(src, X[:, 0], X[:, 1]); G = pb.sample(pb.scaled_fluidity, X[:, 0], X[:, 1])
    except Exception as err:
        return f"sample failed {err}"
    ok = np.isfinite(ex)
    ex, sr, G = ex[ok], sr[ok], G[ok]
    return f"[{len(support[int(d)])} el: max mu-mus {ex.max():.2e}, yielded {np.mean(ex > 0):.2f}, max src {sr.max():.2e}, G {G.min():.2e}..{G.max():.2e}]"

orig = nw.Newton.residual_norms
cx, cy = pb.centre

def _at(cf, x, y):
    try:
        return float(pb.sample(cf, x, y, inside=True)[0])
    except Exception:
        return float('nan')

def local(x, y):
    law = pb.law()
    u, G = pb.velocity, pb.scaled_fluidity
    P = pb.pressure
    mu = law.stress_ratio(u, G)
    gd = law.strain_rate(u)
    src = model.smoothed_fluidity_source(mu, law.effective_pressure(P), law.regularization.smoothing, law.material) / law.speed_scale
    vals = [_at(cf, x, y) for cf in (G, mu - law.material.mu_s, P, gd, src, model.smooth_abs(mu - law.material.mu_s, law.regularization.smoothing) * G)]
    return vals

def residual_norms(self, scale):
    mx, rms = orig(self, scale)
    if not np.isfinite(mx):
        return mx, rms
    r = self._res.FV().NumPy()
    full = np.zeros_like(r)
    full[self.free] = np.abs(r[self.free] / scale)
    g = full[rg.start:rg.stop]
    if g.max() == 0:
        return mx, rms
    order = np.argsort(g)[::-1][:2]
    out = []
    for k in order:
        kind, p = where[int(k)]
        G, ex, P, gd, src, sink = local(*p)
        ang = np.degrees(np.arctan2(p[1] - cy, p[0] - cx))
        out.append(f"dof {k}{kind} ang {ang:.0f} r {np.hypot(p[0]-cx, p[1]-cy):.2f}: res {g[k]:.1e} G {G:.3e} mu-mus {ex:.2e} P {P:.3f} gd {gd:.2e} src {src:.2e} sink {sink:.2e} {patch(k)}")
    print(f"   max {mx:.3e} rms {rms:.3e} | " + " | ".join(out), flush=True)
    return mx, rms

nw.Newton.residual_norms = residual_norms
try:
    cold_creep_solve(pb, force)
except Exception as e:
    print("stopped:", e)
