"""The granular disc's cold start through a rigid disc released: an experiment (issue 14).

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/release/disc_release.py ELEMENT RING INTERIOR [KAPPA0]

Hypothesis: the granular disc's cold start fails (Q1 at 0.1 d on the reduced cell, at 0.17 d on
the paper geometry; the beta = 0 Newton, then pseudo time, stall) because the start is a rigid
disc (the translation start: ``u = V`` inside, fluidity at the floor) from which Newton must
switch the disc's interior flow on together with everything else, while the same cold path
converges for the rigid (``filled``) disc on the same meshes. So: solve the granular disc with a
penalty ``kappa int_disc (u - V).w dx`` that holds its interior near the rigid translation
(``kappa = KAPPA0``, default 1e3, in the scaled units of the momentum rows), by ngf's cold path,
then walk ``log10 kappa`` down to -4 by ngf's step control and solve at ``kappa = 0`` (the model).
Refuted if the walk stalls, or costs more than pseudo time's failures.

The reduced cell of ``run_q1.py`` (R_i 10, R_o 30, L 8, D 2), ``V = 1e-2`` then 1e-3; the mesh
``run_q1._drag_mesh(RING)`` with the disc's interior at ``INTERIOR``. One JSON line per speed:
force, factorizations of all solves (failed included, ``newton.TOTALS``), seconds."""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from run_q1 import experiment  # noqa: E402

from ngf.fem import intruder as intruder_module  # noqa: E402
from ngf.fem import intruder_probes as probes  # noqa: E402
from ngf.fem.continuation import follow_path  # noqa: E402
from ngf.fem.intruder import IntruderProblem  # noqa: E402
from ngf.fem.intruder_paths import cold_drag_solve, walk_speed  # noqa: E402

element, ring, interior = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
kappa0 = float(sys.argv[4]) if len(sys.argv) > 4 else 1e3
residual_form = IntruderProblem.residual_form


def with_disc_penalty(self, pseudo_time=False, frozen=None):
    """ngf's residual plus ``kappa int_disc (u - V).w dx`` (``self.disc_kappa``)."""
    from ngsolve import InnerProduct, Parameter, dx

    a = residual_form(self, pseudo_time=pseudo_time, frozen=frozen)
    if not hasattr(self, "disc_kappa"):
        self.disc_kappa = Parameter(kappa0)
    trial, test = self.space.TnT()
    u, w = trial[intruder_module.U], test[intruder_module.U]
    # the target speed, not the SPEED unknown: a NumberSpace on the ring is not seen by volume
    # integrals (speed control: the two are equal at every converged state)
    V = self.target_speed * self.load_direction
    a += self.disc_kappa * InnerProduct(u - V, w) * dx(definedon=self.mesh.Materials("intruder"))
    return a


IntruderProblem.residual_form = with_disc_penalty
log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731


def solve(pb, row):
    cold_drag_solve(pb)
    row["rigid_force"] = probes.force(pb)
    log(f"cold solve with kappa = {kappa0:g}: F = {row['rigid_force']:.6f}; releasing")

    def at(s):
        pb.disc_kappa.Set(10.0 ** s)
        return pb.newton(pb.form()).solve(label=f"kappa=1e{s:.2f}")

    follow_path(at, pb.state, math.log10(kappa0), -4.0, first_step=1.0, min_step=1 / 64, log=log,
                intermediate=lambda: pb.relaxed(pb.run.solver.path_tolerance))
    pb.disc_kappa.Set(0.0)
    pb.newton(pb.form()).solve(label="kappa=0")
    row["force_1e-2"] = probes.force(pb)
    walk_speed(pb, 1e-3)
    row["force_1e-3"] = probes.force(pb)


experiment({"kappa0": kappa0}, solve, element, ring, interior)
