"""The Newton direction by GMRES, preconditioned with the last factorization.

A Newton step solves ``J_k dx = R_k``. Between successive Newton steps (and successive
continuation steps of one form) the Jacobian changes little: where the yielded patches at
the intruder switch the local source on, in a few rows. The factorization of an earlier
Jacobian ``J_old`` is then a preconditioner that leaves only a low-rank, small perturbation
of the identity, ``J_k J_old^{-1} = I + E``, and GMRES on it converges in a few iterations,
each one solve with the stored factors (no new factorization) and one product with ``J_k``.

The system is solved in the row-scaled residual space of the Newton convergence test
(``D = diag(1/s)``, ``s`` the row divisors), right-preconditioned, so that GMRES minimizes
exactly the quantity Newton measures, the scaled linear residual:

    min over z in K_m(A, b) of || b - A z ||_2,   A = D J_k J_old^{-1} D^{-1},   b = D R_k,
    dx = J_old^{-1} D^{-1} z.

The Krylov solve is *inexact*: it stops at ``|| b - A z || <= eta || b ||`` (the forcing
term of an inexact Newton method, Dembo-Eisenstat-Steihaug 1982). Newton still converges to
the same tolerance on the true residual, so the converged state is the same; only the path of
iterates differs. If GMRES does not reach ``eta`` in ``max_iterations`` iterations the caller
refactorizes (:class:`ngf.fem.newton.Newton`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class KrylovResult:
    """``z`` (the solution in the scaled space), whether ``eta`` was met, the iterations, and
    the relative scaled linear residual reached."""

    z: np.ndarray
    converged: bool
    iterations: int
    relative_residual: float


def gmres(apply, b: np.ndarray, eta: float, max_iterations: int) -> KrylovResult:
    """Unrestarted GMRES from ``z = 0`` for ``A z = b``, ``apply(z) = A z`` (NumPy vectors).

    Arnoldi with modified Gram-Schmidt, Givens rotations for the small least-squares
    problem; stops when the residual estimate ``|g_{m+1}|`` is at most ``eta ||b||``.
    """
    beta = float(np.linalg.norm(b))
    if beta == 0.0:
        return KrylovResult(np.zeros_like(b), True, 0, 0.0)
    m = max_iterations
    V = np.zeros((m + 1, b.size))
    H = np.zeros((m + 1, m))
    cs, sn = np.zeros(m), np.zeros(m)
    g = np.zeros(m + 1)
    g[0], V[0] = beta, b / beta
    k, rel = 0, 1.0
    for k in range(1, m + 1):
        w = apply(V[k - 1])
        for i in range(k):  # modified Gram-Schmidt
            H[i, k - 1] = float(V[i] @ w)
            w = w - H[i, k - 1] * V[i]
        h_next = H[k, k - 1] = float(np.linalg.norm(w))
        if h_next > 0:
            V[k] = w / h_next
        for i in range(k - 1):  # the earlier rotations on the new column
            H[i, k - 1], H[i + 1, k - 1] = (cs[i] * H[i, k - 1] + sn[i] * H[i + 1, k - 1],
                                            -sn[i] * H[i, k - 1] + cs[i] * H[i + 1, k - 1])
        r = np.hypot(H[k - 1, k - 1], H[k, k - 1])
        cs[k - 1], sn[k - 1] = H[k - 1, k - 1] / r, H[k, k - 1] / r
        H[k - 1, k - 1], H[k, k - 1] = r, 0.0
        g[k], g[k - 1] = -sn[k - 1] * g[k - 1], cs[k - 1] * g[k - 1]
        rel = abs(g[k]) / beta
        if rel <= eta or h_next == 0:  # met, or the Krylov space holds the exact solution
            break
    y = np.linalg.solve(np.triu(H[:k, :k]), g[:k])
    return KrylovResult(V[:k].T @ y, rel <= eta, k, rel)


def preconditioned_direction(matrix, inverse, residual, free: np.ndarray, scale: np.ndarray, eta: float,
                             max_iterations: int, best_effort: bool = False) -> tuple[np.ndarray | None, KrylovResult]:
    """The inexact Newton direction ``dx`` (free entries, NumPy) for ``matrix dx = residual``
    with ``inverse`` (an earlier factorization) as right preconditioner, solved in the
    row-scaled space (module docstring). Returns ``(dx, result)``; ``dx`` is None if GMRES
    did not reach ``eta``, unless ``best_effort``: then it is the smallest-residual direction
    found (never worse than ``inverse * residual``, the first Krylov direction).

    ``matrix`` and ``inverse`` are NGSolve operators on full vectors; ``residual`` the full
    residual vector; ``free`` the free-DOF mask; ``scale`` the row divisors of the free rows.
    """
    tmp, out = residual.CreateVector(), residual.CreateVector()
    work = residual.CreateVector()
    t, o = tmp.FV().NumPy(), out.FV().NumPy()

    def precondition(y):  # J_old^{-1} y on the free DOFs (y in residual units)
        t[:] = 0.0
        t[free] = y
        work.data = inverse * tmp
        return work.FV().NumPy()[free].copy()

    def apply(z):  # D J_k J_old^{-1} D^{-1} z
        t[:] = 0.0
        t[free] = precondition(z * scale)
        matrix.Mult(tmp, out)
        return o[free] / scale

    b = residual.FV().NumPy()[free] / scale
    result = gmres(apply, b, eta, max_iterations)
    if not result.converged and not best_effort:
        return None, result
    return precondition(result.z * scale), result
