"""The reduced-annulus checks of docs/transient.md's verification table, printed as numbers.

The same set-up as tests/test_transient.py (R_i 10, R_o 30, coarse mesh, W = 1e-5, G 5e4,
K 2e5): the elastic start against the closed-form Couette stress, and the long-time limit of
annular shear against the steady 2D solver and the 1D solution. The tests assert bounds;
this prints what they measure, so that the measured figures of the table (1.0e-4, 2.5e-5,
7.5e-4, 5.8e-4, the step count) get a committed output: annular_limit.txt beside it. Written
on 2026-12-16 and not run yet (the machine was loaded 15-26 on its 2 cores all session).

    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/transient/annular_limit.py
"""

import numpy as np

from ngf import api, axisym
from ngf.fem.histories import annular_history
from ngf.fem.transient import AnnulusCell, StepControl, TimeStepper
from ngf.transient_api import transient_annular_run

R_I, R_O, W = 10.0, 30.0, 1e-5
G_M, K_M = 5e4, 2e5
QUIET = {"progress": False}


def annular(mesh="coarse"):
    return api.annular_run(W, 1.8, 2, mesh, geometry={"inner_radius": R_I, "outer_radius": R_O}, solver=QUIET)


def elastic_start():
    run = annular()
    cell = AnnulusCell(run, log=lambda m: None)
    st = TimeStepper(cell, G_M, K_M, StepControl(first_step=1e-8), log=lambda m: None)
    st.uniform_start()
    cell.set_wall_velocity(W)
    st.advance(0.05, lambda: {"stress_ratio_wall": st.wall_stress_ratio(), "max_fluidity": st.max_fluidity()},
               "stress_ratio_wall")
    errs = []
    for row in st.history.rows:
        theta = W * row["time"] / R_I
        exact = 2 * G_M * theta * R_O**2 / (R_O**2 - R_I**2)
        errs.append(abs(row["stress_ratio_wall"] / exact - 1))
    print(f"elastic start: {len(errs)} steps, theta up to {W * st.history.rows[-1]['time'] / R_I:.3g}; "
          f"max relative error against the Couette stress {max(errs):.2e}; "
          f"max fluidity {max(r['max_fluidity'] for r in st.history.rows):.2e}")


def long_time():
    run = transient_annular_run(annular(), duration=1e3 / W, stepping={"steady_tolerance": 1e-6})
    out = annular_history(run, log=lambda m: None)
    rows = out.stepper.history.rows
    mu_t = rows[-1]["stress_ratio_wall"]
    steady = api.run_annular(run.annular, log=lambda m: None)
    mu_s2d = steady["stress_ratio_wall"]
    ref = axisym.solve_axisymmetric(W, run.annular.material, R_I, R_O)
    r = np.linspace(R_I, R_O, 201)
    u = out.cell.state.components[0]
    v = np.array([u(out.cell.mesh(x, 0.0))[1] for x in r])
    print(f"long-time limit: ended {out.phases['shear']['ended']} after {len(rows)} steps")
    print(f"  mu_w time-stepped {mu_t:.7f}, steady 2D (same mesh) {mu_s2d:.7f}: difference {abs(mu_t - mu_s2d):.2e}")
    print(f"  mu_w 1D {ref.mu_wall:.7f}: time-stepped {abs(mu_t - ref.mu_wall):.2e} off, steady 2D {abs(mu_s2d - ref.mu_wall):.2e} off")
    print(f"  velocity vs 1D on the line theta = 0, max |v/W - v_1D/W|: time-stepped {np.max(np.abs(v - ref.velocity_over_wall_speed(r))):.2e}; "
          f"steady 2D result's max_velocity_difference_to_1d {steady['max_velocity_difference_to_1d']:.2e}")
    default = api.run_annular(annular("default"), log=lambda m: None)
    print(f"  steady 2D on the default mesh: mu_w {default['stress_ratio_wall']:.7f}, {abs(default['stress_ratio_wall'] - ref.mu_wall):.2e} off 1D")


if __name__ == "__main__":
    elastic_start()
    long_time()
