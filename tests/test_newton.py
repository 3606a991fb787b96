"""Newton's honesty on a tiny 1D problem (-u'' + u^3 = 1, u = 0 at both ends): a converged
solve records its criterion and final residual; iterates that leave the admissible range are
cut back and, if no admissible step remains, the solve fails with its residual history."""

import numpy as np
import pytest

from ngf.config import SolverSettings
from ngf.errors import ConvergenceError
from ngf.fem.newton import Newton


def problem(settings=SolverSettings(progress=False), admissible=None):
    from ngsolve import H1, BilinearForm, GridFunction, dx, grad
    from ngsolve.meshes import Make1DMesh

    mesh = Make1DMesh(16)
    fes = H1(mesh, order=1, dirichlet="left|right")
    u, v = fes.TnT()
    form = BilinearForm(fes)
    form += (grad(u) * grad(v) + u**3 * v - v) * dx
    gf = GridFunction(fes)
    scale = lambda mat: np.abs(np.array([mat[i, i] for i in range(fes.ndof)])) + 1e-300  # noqa: E731
    return Newton(form, gf, fes.FreeDofs(), scale, settings, admissible), gf


def test_converged_solve_records_criterion_and_final_residual():
    newton, gf = problem()
    rec = newton.solve()
    info = rec.convergence(newton.settings)
    assert rec.converged and info["converged"]
    assert info["final_residual"] < info["tolerance"] == 1e-9
    assert "max over free DOFs" in info["criterion"]
    assert gf.vec.FV().NumPy().max() == pytest.approx(0.12, abs=0.01)  # ~ x(1-x)/2 at x = 1/2


def test_inadmissible_iterates_fail_with_history_and_restore_the_state():
    newton, gf = problem(admissible=lambda x: False)  # e.g. every trial step has P <= 0 or NaN
    with pytest.raises(ConvergenceError, match="admissible range") as exc:
        newton.solve()
    assert len(exc.value.residual_history) == 1 and np.isfinite(exc.value.residual_history[0])
    assert not np.any(gf.vec.FV().NumPy())  # back at the last accepted iterate (the start)


def test_step_is_cut_back_until_admissible():
    """Only changes of at most 0.05 from the last accepted iterate are admissible (a stand-in
    for a pressure that must stay positive): Newton still converges, through cut steps."""
    newton, gf = problem()
    last = gf.vec.CreateVector()
    last.data = gf.vec

    def accepted(msg):  # Newton logs once per accepted iterate
        last.data = gf.vec

    newton.log = accepted
    newton.admissible = lambda x: bool(np.max(np.abs(x.vec.FV().NumPy() - last.FV().NumPy())) <= 0.05)
    rec = newton.solve()
    assert rec.converged and min(rec.step_lengths) < 1
    assert gf.vec.FV().NumPy().max() == pytest.approx(0.12, abs=0.01)


def test_reused_factorization_gives_the_same_iterates():
    """``reuse_pattern`` (``inverse.Update()`` on the same matrix) must change nothing but cost:
    the same residual history, and it is really used (one slot, the same inverse object)."""
    from ngf.fem import newton as nw

    histories = []
    for reuse in (False, True):
        solver, gf = problem(SolverSettings(progress=False, reuse_pattern=reuse, krylov=False))
        before = nw.TOTALS["pattern_reuses"]
        rec = solver.solve()
        assert nw.TOTALS["pattern_reuses"] - before == (rec.factorizations - 1 if reuse else 0)
        histories.append((rec.residual_history, gf.vec.FV().NumPy().copy()))
        kept = nw._Factorization.slot
        assert (kept is not None) == reuse
        if reuse:
            assert kept[0] is solver.form.mat  # the matrix the Jacobians were assembled into
    (h0, x0), (h1, x1) = histories
    assert len(h0) == len(h1) >= 3
    np.testing.assert_allclose(h1, h0, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(x1, x0, rtol=1e-12, atol=1e-14)


def test_pardiso_and_umfpack_give_the_same_iterates():
    """``auto`` is PARDISO where MKL is installed (a dependency on x86-64); it must agree with
    UMFPACK iterate by iterate, and the solver used is recorded with the convergence info."""
    from ngf.fem.newton import _pardiso_available, linear_solver

    assert linear_solver("umfpack") == "umfpack"
    assert linear_solver("auto") == ("pardiso" if _pardiso_available() else "umfpack")
    runs = {}
    for name in ("umfpack", "auto"):
        solver, gf = problem(SolverSettings(progress=False, linear_solver=name, krylov=False))
        rec = solver.solve()
        assert rec.convergence(solver.settings)["linear_solver"] == linear_solver(name)
        runs[name] = (rec.residual_history, gf.vec.FV().NumPy().copy())
    np.testing.assert_allclose(runs["auto"][0], runs["umfpack"][0], rtol=1e-6, atol=1e-13)
    np.testing.assert_allclose(runs["auto"][1], runs["umfpack"][1], rtol=1e-10, atol=1e-14)


def test_pardiso_without_mkl_is_an_input_error(monkeypatch):
    from ngf.errors import InputError
    from ngf.fem import newton as nw

    monkeypatch.setattr(nw, "_PARDISO", False)
    assert nw.linear_solver("auto") == "umfpack"
    with pytest.raises(InputError, match="solver.linear_solver.*pip install mkl"):
        nw.linear_solver("pardiso")


def test_a_solve_above_its_first_residual_limit_gives_up_before_factorizing():
    """``first_residual_limit`` (continuation steps known to fail from far away): the first
    solve inside gives up at its first residual, having factorized nothing and left the
    state as it was; the limit is that solve's alone, so the next one converges."""
    from ngf.fem import newton as nw

    newton, gf = problem()
    first = newton.residual_norms(np.ones(int(sum(newton.free))))[0]  # unscaled: only a bound
    before = nw.TOTALS["factorizations"]
    with nw.first_residual_limit(1e-12):
        with pytest.raises(ConvergenceError, match="first residual .* above the limit 1.000e-12") as exc:
            newton.solve()
        assert nw.TOTALS["factorizations"] == before and len(exc.value.residual_history) == 1
        assert not np.any(gf.vec.FV().NumPy()) and first > 0
        rec = newton.solve()  # the limit was spent by the first solve
    assert rec.converged and rec.factorizations >= 2
    with nw.first_residual_limit(10 * exc.value.residual_history[0]):  # a start below it is solved
        gf.vec[:] = 0.0
        assert newton.solve().converged
