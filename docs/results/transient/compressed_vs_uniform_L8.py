"""Issue 14, factor (1): does the decks' compress step change the steady drag force?

Hypothesis: no. The steady force is a property of the steady state, and the time-stepped
drag from either start reaches it; the compressed start only changes the approach.
Refuted if the force at the end of the travel differs between the two starts by more than
the uniform start's own distance from the steady solver (0.5 %, ``dissipation_L8.txt``).

Reduced geometry of the transient tests (``L = 8``, ``R_i = 10``, ``R_o = 30``, ``D = 2``,
0.3 d on the intruder), drag at ``V = 1e-4`` with the wall at rest, the rigid (``filled``)
disc, travel 0.1 d (the uniform start settles by 0.08 d, ``docs/transient.md``). The
compress step holds the disc along the load and frees it radially (``histories._held``).

    PYTHONPATH=src OMP_NUM_THREADS=1 python docs/results/transient/compressed_vs_uniform_L8.py \
        > docs/results/transient/compressed_vs_uniform_L8.txt
    ... compressed_vs_uniform_L8.py 1.0 compressed > docs/results/transient/compressed_L8_travel1.txt
        (optional arguments: the travel in d, then the starts to run)
"""

import sys
import time

from ngf import api
from ngf.fem.histories import intruder_history
from ngf.transient_api import transient_intruder_run

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
V = 1e-4
TRAVEL = float(sys.argv[1]) if len(sys.argv) > 1 else 0.1
STARTS = sys.argv[2:] or ["uniform", "compressed"]


def quiet(msg):
    pass


def drag(initial_state):
    intr = api.intruder_run(L=8.0, speed=V, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False})
    run = transient_intruder_run(intr, travel=TRAVEL,
                                 stepping={"initial_state": initial_state, "steady_tolerance": None})
    t0 = time.perf_counter()
    out = intruder_history(run, log=quiet)
    return out, time.perf_counter() - t0


def main():
    intr = api.intruder_run(L=8.0, speed=V, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False})
    t0 = time.perf_counter()
    steady = api.run_intruder(intr, log=quiet).data["force_over_PaD"]
    print(f"steady solver, V = {V:g}: F/(P_a D) = {steady:.6f} ({time.perf_counter() - t0:.0f} s)")
    finals = {}
    for state in STARTS:
        out, secs = drag(state)
        rows, rec = out.stepper.history.rows, out.stepper.record
        print(f"\n## start: {state}  ({secs:.0f} s; {len(rows)} steps, {rec.iterations} Newton iterations, "
              f"{rec.factorizations} factorizations)")
        print("start:", out.start)
        for x in (1e-7, 1e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1, 1.0):
            if x > 1.01 * TRAVEL:
                break
            row = min(rows, key=lambda r: abs(r["travel_over_d"] - x))
            print(f"  travel {row['travel_over_d']:.3e} d  F {row['force_over_PaD']:.6f}  "
                  f"g_I {row['fluidity_at_intruder']:.3e}  g_max {row['max_fluidity']:.3e}")
        finals[state] = final = rows[-1]["force_over_PaD"]
        print(f"final (travel {rows[-1]['travel_over_d']:.4f} d): F/(P_a D) = {final:.6f}, "
              f"vs steady {100 * (final / steady - 1):+.3f} %")
    if len(finals) == 2:
        u, c = finals["uniform"], finals["compressed"]
        print(f"\ncompressed - uniform at travel {TRAVEL} d: {100 * (c / u - 1):+.4f} %")


if __name__ == "__main__":
    main()
