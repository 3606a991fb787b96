"""Where the stress-ratio cap is active at the granular disc's cold start (README (7)'s hypothesis).

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/cap/cap_area.py ELEMENT RING INTERIOR [ITERATIONS]

The reproducer of README (7) (``run_q1._drag_mesh(RING)``, the disc's interior at INTERIOR,
``V = 1e-2``): ngf's cold start up to the ``beta = 0`` Newton (translation start, cold floor,
frozen-fluidity Stokes), then that Newton's first ITERATIONS iterates (default 4, not required
to converge). At the Stokes state and after each iterate: the area fraction of the disc and of
the bed where the cap is active (``gamma_dot > mu_cap G_eff``, the viscosity then that of a
perfectly plastic solid), the disc's largest and smallest ``G_eff``, and the steady residual.
Hypothesis: the cap is on over much of the disc (its start fluidity is the floor), so the
``beta = 0`` problem is rigid-plastic there. Refuted if the disc's capped fraction is small."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from run_q1 import granular_problem  # noqa: E402

from ngsolve import IfPos, Integrate  # noqa: E402

from ngf.errors import ConvergenceError  # noqa: E402
from ngf.fem.paths.cold import stokes_start  # noqa: E402

element, ring, interior = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
iterations = int(sys.argv[4]) if len(sys.argv) > 4 else 4
pb = granular_problem(element, ring, interior, log=lambda m: print(m, file=sys.stderr, flush=True))
stokes_start(pb)


def report(label, residual=None):
    law, m = pb.law(), pb.mesh
    u, G = pb.velocity, pb.scaled_fluidity
    g_eff = law.effective_fluidity(G)
    capped = IfPos(law.strain_rate(u) - law.regularization.stress_ratio_cap * g_eff, 1.0, 0.0)

    def fraction(region):
        return float(Integrate(capped, m, definedon=m.Materials(region)) / Integrate(1.0, m, definedon=m.Materials(region)))

    disc_g = [float(g_eff(m(pb.centre[0] + r * 0.95, pb.centre[1]))) for r in (-1.0, -0.5, 0.0, 0.5, 1.0)]
    print(json.dumps({"state": label, "capped_disc": fraction("intruder"), "capped_bed": fraction("granular"),
                      "G_eff_across_disc": disc_g, "residual": residual}), flush=True)


report("stokes start")
newton = pb.newton(pb.form())
for it in range(1, iterations + 1):
    try:
        rec = newton.solve(label=f"beta=0 iterate {it}", max_iterations=1, require_convergence=False)
        report(f"beta=0 iterate {it}", rec.residual_history[-1])
    except ConvergenceError as exc:
        print(json.dumps({"state": f"beta=0 iterate {it}", "error": str(exc)[:160]}), flush=True)
        break
