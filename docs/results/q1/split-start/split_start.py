"""The granular disc's cold start with the fluidity made consistent with the Stokes velocity
first: an experiment (README (7)'s lever).

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/split-start/split_start.py ROUNDS ELEMENT RING INTERIOR [V ...]

Measured (README (7), ``cap/``): at the Stokes start nine tenths of the disc are at the
stress-ratio cap (its fluidity is the floor), and Q1's ``beta = 0`` Newton keeps a quarter of it
capped and stalls. Lever: after ngf's frozen-fluidity Stokes start, ROUNDS rounds of (the
fluidity equation alone at the frozen velocity and pressure, by Newton on the fluidity's
unknowns only; then the frozen-fluidity Stokes problem again), then ngf's path as before
(``beta = 0`` Newton, else pseudo time; ``beta`` to 1; floor; cap). Refuted if the reproducer
(Q1, ring 0.3, interior 0.15) still fails. Since 6e289b4 ngf's ``cold_drag_solve`` does one
such round itself for a granular disc (``paths.cold.consistent_disc_start``), so with that
code ROUNDS adds rounds to ngf's; the committed outputs here were made before it, except
``split_p2_0.15`` (ngf's round and the script's). One JSON line: converged, forces at the speeds V
(default 1e-2), factorizations of all solves (``newton.TOTALS``), seconds, the first
residual of the ``beta = 0`` Newton."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from run_q1 import experiment  # noqa: E402

from ngf.fem import newton  # noqa: E402
from ngf.fem import intruder_probes as probes  # noqa: E402
from ngf.fem.intruder import G_, IntruderProblem  # noqa: E402
from ngf.fem.paths import cold  # noqa: E402
from ngf.fem.paths.walks import walk_speed  # noqa: E402

rounds, element, ring, interior = int(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
speeds = [float(v) for v in sys.argv[5:]] or [1e-2]
stokes = cold.frozen_stokes_start


def fluidity_at_frozen_velocity(problem: IntruderProblem):
    """Newton on the steady residual's fluidity rows and unknowns only: the velocity, the
    pressure and the multipliers stay as they are."""
    from ngsolve import BitArray

    space, all_free = problem.space, problem.space.FreeDofs()
    free = BitArray(space.ndof)
    free.Clear()
    block = space.Range(G_)
    for i in range(block.start, block.stop):
        if all_free[i]:
            free.Set(i)
    solver = newton.Newton(problem.form(), problem.state, free, problem.row_scale(), problem.run.solver,
                           problem.admissible, problem.log)
    return solver.solve(label="fluidity at the frozen velocity")


def split_start(problem, fluidity=None, label="stokes start (frozen fluidity)"):
    total = stokes(problem, fluidity, label)
    for k in range(rounds):
        total.merge(fluidity_at_frozen_velocity(problem))
        total.merge(stokes(problem, None, f"stokes again ({k + 1})"))
    return total


cold.frozen_stokes_start = split_start


def solve(pb, row):
    cold.cold_drag_solve(pb)
    row["force_1e-2"] = probes.force(pb)
    for v in speeds:
        if v != 1e-2:
            walk_speed(pb, v)
            row[f"force_{v:g}"] = probes.force(pb)


experiment({"rounds": rounds}, solve, element, ring, interior)
