"""Where the residual sits while the cold creep's target solve converges linearly
(issue 15; docs/benchmarks.md "The smoothing width").

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/smoothing/target_phase.py MESH

The benchmark's ``creep`` case (``benchmarks/cases.py``), cold. For every accepted Newton
iterate of the target solve (``F = 0.75 F_c``) it prints the scaled residual's maximum, the
component and, for a vertex DOF, the position of the DOF where it sits, and how many DOFs are
above a tenth of it (a residual held by a few DOFs, or spread), and where the largest
fluidity residuals sit, with the stress ratio there (at the yield switch ``mu_s``, or not).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
NAMES = ["u", "P", "g", "lam_P", "lam_c", "speed", "radial", "P_in", "lam_in"]


def main(mesh: str) -> None:
    import cases
    from ngf.fem import newton
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.intruder_paths import cold_creep_solve

    run = cases._creep_problem(mesh, "auto", True)
    last = {}
    norms = newton.Newton.residual_norms

    def residual_norms(self, scale):  # the same norms; keeps the scaled residual of the call
        out = norms(self, scale)
        r = np.zeros(len(self.free))
        r[self.free] = np.abs(self._res.FV().NumPy()[self.free] / scale)
        last["r"] = r
        return out

    newton.Newton.residual_norms = residual_norms
    target = f"F/(P_a D)={run.force:.4g}"
    holder = {}

    def log(msg):
        print(msg, file=sys.stderr, flush=True)
        if msg.startswith(target) and " it " in msg and "r" in last:
            describe(holder["pb"], msg.split(":")[0], last["r"])

    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=log)
    holder["pb"] = pb
    cold_creep_solve(pb, run.force)


def describe(pb, label, r):
    """One line per iterate: the maximum and its component, then the five largest fluidity
    DOFs with their node's position relative to the intruder's centre (in ``d``) and the
    stress ratio there."""
    space = pb.space
    i = int(np.argmax(r))
    comp = next(k for k in range(len(space.components)) if space.Range(k).start <= i < space.Range(k).stop)
    big = {NAMES[k]: int(np.sum(r[space.Range(k).start:space.Range(k).stop] > 0.1 * r[i]))
           for k in range(len(space.components))}
    print(f"{label}: max {r[i]:.3e} in {NAMES[comp]}; DOFs above a tenth of it "
          f"{ {k: v for k, v in big.items() if v} }", flush=True)
    g = r[space.Range(2).start:space.Range(2).stop]
    at = _node_positions(pb)
    law = pb.law()
    mu = law.stress_ratio(pb.velocity, pb.scaled_fluidity)
    cx, cy = pb.centre
    for j in np.argsort(g)[::-1][:5]:
        x, y = at[j]
        m = float(mu(pb.mesh(x, y)))
        print(f"    g DOF {j}: {g[j]:.3e} at ({x - cx:+.3f}, {y - cy:+.3f}) from the centre, "
              f"r = {np.hypot(x - cx, y - cy):.3f}, mu = {m:.4f} (mu_s {pb.run.material.mu_s})", flush=True)


_POSITIONS = {}


def _node_positions(pb):
    """The position of each fluidity DOF's node: a vertex, or an edge's midpoint."""
    if "g" not in _POSITIONS:
        from ngsolve import EDGE, VERTEX, NodeId

        fes = pb.space.components[2]
        at = np.full((fes.ndof, 2), np.nan)
        for v in pb.mesh.vertices:
            for d in fes.GetDofNrs(NodeId(VERTEX, v.nr)):
                at[d] = v.point
        for e in pb.mesh.edges:
            ends = [np.array(pb.mesh.vertices[v.nr].point) for v in e.vertices]
            for d in fes.GetDofNrs(NodeId(EDGE, e.nr)):
                at[d] = (ends[0] + ends[1]) / 2
        _POSITIONS["g"] = at
    return _POSITIONS["g"]


if __name__ == "__main__":
    main(sys.argv[1])
