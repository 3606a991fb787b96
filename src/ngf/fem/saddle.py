"""Factorizing a saddle point whose pressure block is zero: the Q1/P0 Jacobian.

The steady Q1/P0 Jacobian has no pressure-pressure entries (``int_K div u = 0`` does not see
``P``), and each P0 pressure unknown couples only to the velocities of its element. PARDISO's
static pivoting then meets zero pivots and perturbs them: on the reduced drag's frozen-fluidity
Stokes start (0.3 d, 9.6k unknowns) its solve left a relative scaled residual of **1.96**
(a direction 44x off UMFPACK's), so bad that its factors do not even precondition GMRES
(``docs/results/q1/linear-solver.md``). UMFPACK's partial pivoting solves it, but took 26 s
for 26k unknowns and did not finish one factorization of the paper's coarse mesh (157k) in
25 minutes.

The remedy: factorize the Jacobian with the pressure diagonal shifted by a small multiple of
an estimate of the Schur complement, and let GMRES on the exact Jacobian
(:meth:`ngf.fem.newton.Newton._refined`) remove the shift:

    J_eps = J + eps diag(S),   S_i = - sum_j J_ij J_ji / J_jj   (j over the non-pressure unknowns),

``S`` the diagonal of ``J_pp - J_pu diag(J_uu)^{-1} J_up``, the Schur complement's sign and
scale in each pressure row (so the shift neither cancels it nor depends on the viscosity's
local level). With ``eps = 1e-8`` the shifted solve's residual was 3.4e-8 and two GMRES
iterations took it to 2e-15, the direction equal to UMFPACK's to 6e-13 (1e-10 to 1e-2 all
worked, 1 to 8 iterations; measured in the same file). The matrix is restored after the
factorization: Newton's residual and GMRES's products see the exact Jacobian, so the
converged state is the unshifted problem's.
"""

from __future__ import annotations

import contextlib

import numpy as np

SHIFT = 1e-8  # eps: the relative size of the pressure-diagonal shift


def _csr(matrix):
    """Writable NumPy views of an NGSolve sparse matrix's values, and its structure."""
    values, columns, starts = matrix.CSR()
    return np.asarray(values), np.asarray(columns).astype(np.int64), np.asarray(starts).astype(np.int64)


def schur_diagonal(matrix, pressure: np.ndarray, free: np.ndarray, csr=None) -> tuple[np.ndarray, np.ndarray]:
    """``(positions, S)``: the positions of the pressure unknowns' diagonal entries in the
    matrix's value array and ``S_i`` of the module docstring (free non-pressure ``j`` only).
    ``csr``: the matrix's :func:`_csr` views, if the caller has them already."""
    import scipy.sparse as sp

    values, columns, starts = _csr(matrix) if csr is None else csr
    n = matrix.height
    J = sp.csr_matrix((values, columns, starts), shape=(n, matrix.width))
    diagonal = J.diagonal()
    other = free.copy()
    other[pressure] = False
    inverse_diagonal = np.zeros(n)
    usable = other & (diagonal != 0)
    inverse_diagonal[usable] = 1.0 / diagonal[usable]
    pressure_rows, pressure_columns = J[pressure], J.T.tocsr()[pressure]
    S = -np.asarray(pressure_rows.multiply(pressure_columns).multiply(inverse_diagonal[None, :]).sum(axis=1)).ravel()
    row_of_entry = np.repeat(np.arange(n), np.diff(starts))
    on_diagonal = np.flatnonzero(row_of_entry == columns)
    position_of = np.full(n, -1, dtype=np.int64)
    position_of[row_of_entry[on_diagonal]] = on_diagonal
    positions = position_of[pressure]
    if np.any(positions < 0):
        raise RuntimeError("a pressure unknown has no diagonal entry in the matrix pattern")
    return positions, S


@contextlib.contextmanager
def shifted(matrix, pressure: np.ndarray | None, free: np.ndarray, eps: float = SHIFT):
    """Inside the block, the pressure diagonal of ``matrix`` is shifted by ``eps S``
    (:func:`schur_diagonal`); on exit its values are restored exactly. ``pressure`` None:
    nothing to do (an element with a pressure block, P2/P1 or the time step's bulk term
    alone)."""
    if pressure is None:
        yield
        return
    csr = _csr(matrix)
    values = csr[0]
    positions, S = schur_diagonal(matrix, pressure, free, csr)
    saved = values[positions].copy()
    values[positions] = saved + eps * S
    try:
        yield
    finally:
        values[positions] = saved
