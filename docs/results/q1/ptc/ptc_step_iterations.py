"""Pseudo time's Newton iterations per step against the granular disc's cold start.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/ptc/ptc_step_iterations.py K ELEMENT RING INTERIOR [rigid|fluid]

The reduced cell of ``run_q1.py`` (R_i 10, R_o 30, L 8, D 2), the granular disc, the cold drag
solve at ``V = 1e-2`` (``cold_drag_solve``) with ``pseudo_time.STEP_ITERATIONS = K``, the mesh
``run_q1._drag_mesh(RING)`` with the disc's interior at ``INTERIOR`` (which, through Netgen's
face size, refines the ring to ``INTERIOR`` too). ``fluid``: the disc's start fluidity is the
translation start's mean on the ring instead of the rigid translation's (``rigid``, ngf's). Prints one JSON line: converged or the error,
the force, factorizations of the whole solve (failed steps included, ``newton.TOTALS``)."""
import sys

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from run_q1 import experiment  # noqa: E402

from ngf.fem import intruder as intruder_module, pseudo_time  # noqa: E402
from ngf.fem import intruder_probes as probes  # noqa: E402
from ngf.fem.intruder import IntruderProblem  # noqa: E402
from ngf.fem.intruder_paths import cold_drag_solve  # noqa: E402

k, element, ring, interior = int(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
start = sys.argv[5] if len(sys.argv) > 5 else "rigid"  # fluid: the disc's start fluidity the ring's mean
pseudo_time.STEP_ITERATIONS = k
if start == "fluid":
    translation_start = IntruderProblem.translation_start

    def fluid_disc_start(self, *a, **kw):
        """The translation start, then the disc's fluidity set to the start's mean on its
        ring (instead of the rigid translation's ``strain_rate_floor/mu_t``)."""
        from ngsolve import Integrate

        translation_start(self, *a, **kw)
        G = self.state.components[intruder_module.G_]
        ring_mean = Integrate(G, self.mesh, definedon=self.mesh.Boundaries("intruder")) / self.intruder_length
        G.Set(ring_mean, definedon=self.mesh.Materials("intruder"))
        self.log(f"fluid disc start: G = {ring_mean:.4g} in the disc")

    IntruderProblem.translation_start = fluid_disc_start


def solve(pb, row):
    cold_drag_solve(pb)
    row["force"] = probes.force(pb)


experiment({"step_iterations": k, "start": start}, solve, element, ring, interior)
