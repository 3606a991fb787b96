"""Factorizing the Q1/P0 saddle point (:mod:`ngf.fem.saddle`): the shift's formula, its exact
removal, and the Newton direction it gives against UMFPACK's on the case PARDISO got wrong."""

import numpy as np
import pytest

from ngf.fem import saddle
from ngf.fem.newton import _pardiso_available


def _saddle_matrix():
    """[[A, C], [B, 0]] with A = diag(2, 4, 5), B = [[1, 2, 0]], C = [[3], [1], [7]] (the
    zero pressure diagonal stored explicitly, as NGSolve's element patterns store it)."""
    from ngsolve.la import SparseMatrixd

    rows = [0, 1, 2, 0, 1, 2, 3, 3, 3]
    cols = [0, 1, 2, 3, 3, 3, 0, 1, 3]
    vals = [2.0, 4.0, 5.0, 3.0, 1.0, 7.0, 1.0, 2.0, 0.0]
    return SparseMatrixd.CreateFromCOO(rows, cols, vals, 4, 4)


def test_the_shift_is_the_schur_diagonal_and_is_removed_exactly():
    """``S = -sum_j J_pj J_jp / J_jj = -(1*3/2 + 2*1/4) = -2`` (column 2 of B is zero); a
    fixed velocity unknown is left out of the sum; inside ``shifted`` the diagonal is
    ``eps S``, outside it is the stored value again, bit for bit."""
    m = _saddle_matrix()
    free = np.ones(4, dtype=bool)
    positions, S = saddle.schur_diagonal(m, np.array([3]), free)
    assert S == pytest.approx([-2.0], rel=1e-15)
    free[1] = False
    assert saddle.schur_diagonal(m, np.array([3]), free)[1] == pytest.approx([-1.5], rel=1e-15)
    before = np.asarray(m.CSR()[0]).copy()
    with saddle.shifted(m, np.array([3]), np.ones(4, dtype=bool), eps=1e-3):
        assert np.asarray(m.CSR()[0])[positions[0]] == pytest.approx(-2e-3, rel=1e-15)
    np.testing.assert_array_equal(np.asarray(m.CSR()[0]), before)


@pytest.mark.skipif(not _pardiso_available(), reason="PARDISO needs MKL (a dependency on x86-64)")
def test_the_q1_stokes_start_is_solved_by_pardiso_as_by_umfpack():
    """The reduced drag's frozen-fluidity Stokes start at 0.3 d on the intruder, Q1/P0: plain
    PARDISO left a relative scaled residual of 1.96 (docs/results/q1/linear-solver.md). With the
    shifted factorization one Newton step from the translation start must give UMFPACK's
    iterate to 1e-6 of the step (the shifted solve's linear residual was 3.4e-8, within the
    first step's forcing term 1e-2, so not refined); the unshifted PARDISO direction was 44x
    off."""
    from ngsolve import GridFunction

    from ngf import api
    from ngf.config import SolverSettings
    from ngf.fem.intruder import G_, IntruderProblem

    h = 0.3
    mesh = {"intruder_size": h, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
    run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=mesh, element="q1", solver={"progress": False},
                           geometry={"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0})
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    pb.set_speed(1e-2)
    pb.translation_start()
    start = pb.state.vec.CreateVector()
    start.data = pb.state.vec
    frozen = GridFunction(pb.space.components[G_])
    frozen.vec.data = pb.state.components[G_].vec
    iterates = {}
    for name in ("umfpack", "pardiso"):
        pb.state.vec.data = start
        settings = SolverSettings(progress=False, linear_solver=name, max_iterations=1)
        pb.newton(pb.residual_form(frozen=frozen), settings).solve(require_convergence=False)
        iterates[name] = pb.state.vec.FV().NumPy().copy()
    step = iterates["umfpack"] - start.FV().NumPy()
    assert np.linalg.norm(iterates["pardiso"] - iterates["umfpack"]) < 1e-6 * np.linalg.norm(step)
