"""GMRES on an earlier factorization (ngf.fem.krylov, SolverSettings.krylov): the Krylov
solve itself, and Newton with it on the 1D model problem of test_newton.py: the same
converged state to the tolerance, with fewer factorizations."""

import numpy as np
import pytest

from ngf.config import SolverSettings
from ngf.fem.krylov import gmres

from test_newton import problem


def test_gmres_solves_a_perturbed_identity_in_few_iterations():
    rng = np.random.default_rng(0)
    n = 200
    low_rank = rng.standard_normal((n, 3)) @ rng.standard_normal((3, n)) / n
    A = np.eye(n) + low_rank + 1e-6 * rng.standard_normal((n, n))
    b = rng.standard_normal(n)
    out = gmres(lambda z: A @ z, b, eta=1e-8, max_iterations=20)
    assert out.converged and out.iterations <= 6  # rank 3 + the identity, the 1e-6 noise aside
    assert np.linalg.norm(A @ out.z - b) <= 1e-8 * np.linalg.norm(b) * 1.01
    assert out.relative_residual == pytest.approx(np.linalg.norm(A @ out.z - b) / np.linalg.norm(b), rel=1e-3)


def test_gmres_reports_failure_when_the_budget_is_short():
    n = 50
    A = np.diag(np.linspace(1.0, 100.0, n))
    out = gmres(lambda z: A @ z, np.ones(n), eta=1e-12, max_iterations=3)
    assert not out.converged and out.iterations == 3 and out.relative_residual > 1e-12


def test_newton_with_krylov_reaches_the_same_state_with_fewer_factorizations():
    from ngf.fem import newton as nw

    states, records = [], []
    for krylov in (False, True):
        nw._Factorization.slot = None
        solver, gf = problem(SolverSettings(progress=False, krylov=krylov))
        rec = solver.solve()
        assert rec.converged and rec.final_residual < 1e-9
        states.append(gf.vec.FV().NumPy().copy())
        records.append(rec)
    direct, krylov = records
    assert krylov.krylov_directions > 0 and krylov.factorizations < direct.factorizations
    assert krylov.factorizations + krylov.krylov_directions == krylov.iterations
    np.testing.assert_allclose(states[1], states[0], rtol=0, atol=1e-10)


def test_forcing_term_is_loose_in_a_linear_phase_and_tight_near_the_end():
    from ngf.fem.newton import forcing_term

    assert forcing_term(1.0, None, None, 1.0, 1e-9) == 1e-2  # a solve's first step: the largest
    assert forcing_term(0.8, 1.0, 1e-2, 1e-3, 1e-9) == 1e-2  # slow (linear) decrease: loose
    fast = forcing_term(1e-6, 1e-3, 1e-2, 1e-6, 1e-15)  # quadratic phase: 0.9 (1e-3)^2
    assert fast == pytest.approx(0.9e-6, rel=1e-12)
    # never tighter than the tolerance needs: 0.5 tol / rho = 5e-4 here, not 0.9e-8
    assert forcing_term(1e-7, 1e-3, 1e-2, 1e-6, 1e-9) == pytest.approx(5e-4, rel=1e-12)
