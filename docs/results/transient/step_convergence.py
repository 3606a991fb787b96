"""Time-step and mesh convergence of one stress history (issue 14's verification item).

Annular shear of the reduced annulus (R_i 10, R_o 30, wall speed 1e-5, G 5e4, K 2e5, the
same set-up as tests/test_transient.py) from rest under the uniform P_a, through the elastic
stretch and the yield transition, to a wall travel of ``TRAVEL`` d. The watched history is
the wall stress ratio ``mu_w(t)``. Step convergence: the run at step tolerances
4e-2 ... 6.25e-4 against the finest, the difference taken at the finest run's times (linear
interpolation in log t of each run's accepted steps), max over the history. Mesh: the same
history on the coarse and default meshes at the finest tolerance, and each against its own
mesh's steady 2D ``mu_w``.

    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/transient/step_convergence.py [steps|mesh]

Output: step_convergence.txt beside it (the command's stdout).
"""

import sys
import time

import numpy as np

from ngf import api
from ngf.fem.histories import annular_history
from ngf.transient_api import transient_annular_run

R_I, R_O, W = 10.0, 30.0, 1e-5
TRAVEL = 0.02  # wall travel in d: the stretch, the yield (near 1e-4 d of travel) and the flow that follows
TOLERANCES = [4e-2, 1e-2, 2.5e-3, 6.25e-4]


def history(tol: float, mesh: str = "coarse"):
    annular = api.annular_run(W, 1.8, 2, mesh, geometry={"inner_radius": R_I, "outer_radius": R_O},
                              solver={"progress": False})
    run = transient_annular_run(annular, duration=TRAVEL / W,
                                stepping={"steady_tolerance": None, "step_tolerance": tol})
    t0 = time.perf_counter()
    out = annular_history(run, log=lambda m: None)
    rows = out.stepper.history.rows
    t = np.array([r["time"] for r in rows])
    mu = np.array([r["stress_ratio_wall"] for r in rows])
    return t[t > 0], mu[t > 0], time.perf_counter() - t0, annular


def difference(a, b) -> float:
    """max |mu_a - mu_b| at b's times (both positive-time histories; a interpolated in log t)."""
    (ta, ma), (tb, mb) = a, b
    keep = (tb >= ta[0]) & (tb <= ta[-1])
    return float(np.max(np.abs(np.interp(np.log(tb[keep]), np.log(ta), ma) - mb[keep])))


def steps():
    runs = {tol: history(tol) for tol in TOLERANCES}
    ref = runs[TOLERANCES[-1]][:2]
    print(f"reduced annulus, coarse mesh, wall travel {TRAVEL} d; reference: tolerance {TOLERANCES[-1]:g}")
    print("| step tolerance | steps | final mu_w | max abs(mu_w - mu_w,ref) over the history | ratio to the previous | s |")
    print("|---|---|---|---|---|---|")
    previous = None
    for tol, (t, mu, sec, _) in runs.items():
        if tol == TOLERANCES[-1]:
            print(f"| {tol:g} | {len(t)} | {mu[-1]:.7f} | (reference) | | {sec:.0f} |")
            continue
        err = difference((t, mu), ref)
        ratio = "" if previous is None else f"{previous / err:.2f}"
        print(f"| {tol:g} | {len(t)} | {mu[-1]:.7f} | {err:.3e} | {ratio} | {sec:.0f} |", flush=True)
        previous = err


def mesh():
    tol = TOLERANCES[-1]
    runs = {m: history(tol, m) for m in ("coarse", "default")}
    print(f"reduced annulus, step tolerance {tol:g}, wall travel {TRAVEL} d")
    print("| mesh | steps | final mu_w | its steady 2D mu_w | max abs(mu_w - mu_w,default) over the history | s |")
    print("|---|---|---|---|---|---|")
    ref = runs["default"][:2]
    for m, (t, mu, sec, annular) in runs.items():
        steady = api.run_annular(annular, log=lambda msg: None)["stress_ratio_wall"]
        err = "(reference)" if m == "default" else f"{difference((t, mu), ref):.3e}"
        print(f"| {m} | {len(t)} | {mu[-1]:.7f} | {steady:.7f} | {err} | {sec:.0f} |", flush=True)


if __name__ == "__main__":
    {"steps": steps, "mesh": mesh}[sys.argv[1] if len(sys.argv) > 1 else "steps"]()
