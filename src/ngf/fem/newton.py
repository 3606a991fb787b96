"""Full Newton on a nonlinear NGSolve form, with a backtracking line search.

The Jacobian is NGSolve's symbolic linearization of the residual form
(``BilinearForm.AssembleLinearization``), factorized by a sparse direct solver. Convergence is
measured by a *scaled* residual: each row divided by a natural scale (the Jacobian diagonal
for velocity and fluidity rows, the integral of the test function for pressure rows), so that
every block reads in units of its own unknown. Without it the rows of the rigid outer region,
where the viscosity is ``P/g_min``, would dominate any plain norm.
"""

from __future__ import annotations

import contextlib
import contextvars
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..config import SolverSettings
from ..errors import ConvergenceError

_DEBUG = bool(__import__("os").environ.get("NGF_DEBUG_NEWTON"))

# Every factorization and assembly of every Newton solve in this process, failed solves
# included (a NewtonRecord of a continuation path holds only the steps that converged).
# Read by benchmarks/; reset it by assigning zeros.
TOTALS = {"factorizations": 0, "pattern_reuses": 0, "assemblies": 0, "assembly": 0.0, "factorization": 0.0,
          "solve": 0.0, "krylov_directions": 0, "krylov_iterations": 0, "krylov": 0.0, "refinements": 0}
REFINEMENT_ITERATIONS = 40  # GMRES iterations refining an inaccurate direct solve (Newton._refined)
REFINEMENT_TOLERANCE = 1e-10  # the relative scaled linear residual a refined direct solve is taken to

# The first scaled residual above which the next Newton solve gives up before it factorizes
# (``first_residual_limit``); ``None``: no limit.
_FIRST_RESIDUAL_LIMIT: contextvars.ContextVar = contextvars.ContextVar("first_residual_limit", default=None)


@contextlib.contextmanager
def first_residual_limit(limit: float | None):
    """Inside, the *first* Newton solve that starts gives up (``ConvergenceError``, one
    assembly and no factorization spent) if its initial scaled residual is above ``limit``;
    solves nested in it or after it are not limited. For continuation steps that are known to
    fail from such a start (``continuation.follow_path``, ``reject_factor``)."""
    token = _FIRST_RESIDUAL_LIMIT.set(limit)
    try:
        yield
    finally:
        _FIRST_RESIDUAL_LIMIT.reset(token)


def linear_solver(name: str) -> str:
    """The sparse direct solver ``name`` stands for: ``auto`` is PARDISO if MKL is there, else UMFPACK.

    PARDISO's numeric refactorization (``Update()`` on a stored analysis) is about twice as
    fast as UMFPACK's on our Jacobians (``docs/benchmarks.md``); its first factorization is
    slower (it orders with METIS), so it wins from the second Newton step on.
    """
    from ..errors import InputError

    if name == "auto":
        return "pardiso" if _pardiso_available() else "umfpack"
    if name == "pardiso" and not _pardiso_available():
        raise InputError("solver.linear_solver", name, "auto or umfpack: pardiso needs MKL (pip install mkl)")
    return name


def _pardiso_available() -> bool:
    """Whether NGSolve can factorize with MKL PARDISO here (probed once on a 1x1 matrix)."""
    global _PARDISO
    if _PARDISO is None:
        from ngsolve.la import SparseMatrixd

        try:
            SparseMatrixd.CreateFromCOO([0], [0], [1.0], 1, 1).Inverse(inverse="pardiso")
            _PARDISO = True
        except Exception:  # NGSolve raises RuntimeError("MKL Pardiso is not available ...")
            _PARDISO = False
    return _PARDISO


_PARDISO: bool | None = None


class _Factorization:
    """The last sparse direct factorization, re-used for the next matrix of the same pattern.

    Successive Newton Jacobians of one form are the same NGSolve matrix object with new
    values (``AssembleLinearization`` fills it in place), so ``inverse.Update()`` can redo the
    numeric factorization on the stored symbolic analysis (ordering, elimination tree).
    ``benchmarks/linear_solvers.py`` measured it 20 % cheaper than a new ``Inverse`` for
    UMFPACK and 5x cheaper for PARDISO, with the same result. One slot only: a factorization
    holds hundreds of MB, and it is dropped before a different matrix is factorized.
    """

    slot: tuple | None = None  # (matrix, free-DOF mask, solver, inverse)

    @classmethod
    def stored(cls, matrix, free: np.ndarray, solver: str):
        """The stored factorization if it is of ``matrix`` (an earlier Jacobian of it) with
        these free DOFs and this solver, else None."""
        last = cls.slot
        if last is not None and last[0] is matrix and last[2] == solver and np.array_equal(last[1], free):
            return last[3]
        return None

    @classmethod
    def of(cls, matrix, freedofs, free: np.ndarray, solver: str, reuse: bool, shifted_pressure=None):
        """The factorization of ``matrix`` (``shifted_pressure``: the zero pressure block's
        unknowns, factorized with the shift of :mod:`ngf.fem.saddle`)."""
        from .saddle import shifted

        last = cls.stored(matrix, free, solver) if reuse else None
        if last is not None:
            with shifted(matrix, shifted_pressure, free):
                last.Update()
            TOTALS["pattern_reuses"] += 1
            return last
        cls.slot = None  # free the old factorization first: never two alive at once
        with shifted(matrix, shifted_pressure, free):
            inverse = matrix.Inverse(freedofs, inverse=solver)
        if reuse:
            cls.slot = (matrix, free.copy(), solver, inverse)
        return inverse


@dataclass
class NewtonRecord:
    """What a Newton solve did: residuals, step lengths, linear solves and timings."""

    converged: bool = False
    final_residual: float | None = None  # the scaled residual that met the tolerance
    iterations: int = 0
    residual_history: list[float] = field(default_factory=list)
    step_lengths: list[float] = field(default_factory=list)
    factorizations: int = 0
    krylov_directions: int = 0  # Newton directions from GMRES on an earlier factorization (no new one)
    refinements: int = 0  # direct solves refined by GMRES on their own factorization (Newton._refined)
    krylov_iterations: int = 0
    linear_solver: str | None = None  # the sparse direct solver used (``auto`` resolved)
    timings: dict[str, float] = field(
        default_factory=lambda: {"assembly": 0.0, "factorization": 0.0, "solve": 0.0}
    )

    def merge(self, other: "NewtonRecord") -> None:
        """Accumulate another solve (a continuation step) into this record."""
        self.iterations += other.iterations
        self.residual_history += other.residual_history
        self.step_lengths += other.step_lengths
        self.factorizations += other.factorizations
        self.krylov_directions += other.krylov_directions
        self.refinements += other.refinements
        self.krylov_iterations += other.krylov_iterations
        for k, v in other.timings.items():
            self.timings[k] = self.timings.get(k, 0.0) + v
        self.converged = other.converged
        self.linear_solver = other.linear_solver or self.linear_solver
        if other.final_residual is not None:
            self.final_residual = other.final_residual

    def convergence(self, settings: SolverSettings) -> dict:
        """The criterion a result was accepted by and what was achieved (for ``result.json``)."""
        return {
            "converged": self.converged,
            "criterion": "max over free DOFs of |R_i / s_i| < tolerance (each row scaled by the "
            "Jacobian diagonal, pressure and multiplier rows by their test-function integrals)",
            "tolerance": settings.tolerance,
            "final_residual": self.final_residual,
            "max_iterations_per_solve": settings.max_iterations,
            "linear_solver": self.linear_solver or linear_solver(settings.linear_solver),
        }


def forcing_term(merit: float, merit_prev: float | None, eta_prev: float | None, rho: float, tolerance: float,
                 gamma: float = 0.9, largest: float = 1e-2) -> float:
    """The relative linear residual an inexact Newton direction must reach (GMRES, ``krylov``).

    Eisenstat & Walker's choice 2 (SIAM J. Sci. Comput. 17 (1996) 16), on the RMS scaled
    residual ``m_k`` (the line-search merit): ``eta_k = gamma (m_k / m_{k-1})^2``, kept at
    least ``gamma eta_{k-1}^2`` when that is above 0.1 (no sudden drop), at most ``largest``
    (``largest`` on a solve's first step); and at least ``0.5 tolerance / rho`` (``rho`` the
    max scaled residual): a tighter linear solve than the last Newton step needs is wasted.
    Fast (quadratic) nonlinear convergence asks for small ``eta``, a linear phase (the
    residual falling slowly, the yielded patches switching) lets it be loose.
    """
    if merit_prev is None or eta_prev is None or merit_prev <= 0:
        eta = largest
    else:
        eta = gamma * (merit / merit_prev) ** 2
        if gamma * eta_prev**2 > 0.1:
            eta = max(eta, gamma * eta_prev**2)
    return float(min(largest, max(eta, 0.5 * tolerance / max(rho, 1e-300), 1e-12)))


class Newton:
    """Newton–Raphson for ``R(x) = 0`` given by an NGSolve ``BilinearForm`` in trial functions.

    ``row_scale(jacobian)`` returns per-DOF divisors (a NumPy array) of the residual, so that
    ``max |R_i / s_i|`` over free DOFs is the convergence measure; ``admissible(x)`` rejects
    iterates that leave the physical range (e.g. non-positive pressure).
    """

    def __init__(
        self,
        form,
        gridfunction,
        freedofs,
        row_scale: Callable,
        settings: SolverSettings,
        admissible: Callable | None = None,
        log: Callable[[str], None] | None = None,
        shifted_pressure: np.ndarray | None = None,
    ):
        self.form, self.x, self.settings = form, gridfunction, settings
        self.shifted_pressure = shifted_pressure  # a zero pressure block's unknowns (ngf.fem.saddle)
        self.free = np.array(list(freedofs), dtype=bool)
        self.freedofs = freedofs
        self.row_scale = row_scale
        self.admissible = admissible or (lambda x: True)
        self.log = log or (lambda msg: None)
        self._res = gridfunction.vec.CreateVector()

    def residual_norms(self, scale: np.ndarray) -> tuple[float, float]:
        """(max, RMS) of the scaled residual over free DOFs; ``inf`` if not finite.

        The RMS is the line-search merit: for a fixed row scaling ``S`` the Newton direction
        is a descent direction of ``||S R||_2``, not necessarily of the max norm.
        """
        self.form.Apply(self.x.vec, self._res)
        r = self._res.FV().NumPy()[self.free] / scale
        if not np.all(np.isfinite(r)):
            return np.inf, np.inf
        return float(np.max(np.abs(r))), float(np.sqrt(np.mean(r * r)))

    def _direction(self, dx, rec: NewtonRecord, scale: np.ndarray, eta: float) -> str:
        """The Newton direction ``dx`` for the assembled Jacobian and residual; returns how it
        was found, for the log.

        With ``settings.krylov`` and a stored factorization of this matrix (an earlier
        Jacobian of the same form), GMRES preconditioned with it first (:mod:`ngf.fem.krylov`)
        to the relative scaled linear residual ``eta`` (:func:`forcing_term`); if it does not
        meet ``eta`` in ``krylov_iterations`` iterations, or there is no such factorization,
        the Jacobian is factorized and solved directly.
        """
        s, res = self.settings, self._res
        stored = _Factorization.stored(self.form.mat, self.free, rec.linear_solver) if s.krylov else None
        if stored is not None:
            from .krylov import preconditioned_direction

            t0 = time.perf_counter()
            step, kr = preconditioned_direction(self.form.mat, stored, res, self.free, scale, eta,
                                                s.krylov_iterations)
            seconds = time.perf_counter() - t0
            rec.krylov_iterations += kr.iterations
            rec.timings["krylov"] = rec.timings.get("krylov", 0.0) + seconds
            TOTALS["krylov_iterations"] += kr.iterations
            TOTALS["krylov"] += seconds
            if step is not None:
                rec.krylov_directions += 1
                TOTALS["krylov_directions"] += 1
                dx.FV().NumPy()[:] = 0.0
                dx.FV().NumPy()[self.free] = step
                return f"gmres {kr.iterations} its to {kr.relative_residual:.1e}, {seconds:.2f} s"
            note = f"gmres {kr.iterations} its at {kr.relative_residual:.1e} > {eta:.1e}, {seconds:.2f} s; "
        else:
            note = ""
        t0 = time.perf_counter()
        inv = _Factorization.of(self.form.mat, self.freedofs, self.free, rec.linear_solver,
                                s.reuse_pattern or s.krylov, self.shifted_pressure)
        t1 = time.perf_counter()
        dx.data = inv * res
        t2 = time.perf_counter()
        rec.factorizations += 1
        rec.timings["factorization"] += t1 - t0
        rec.timings["solve"] += t2 - t1
        TOTALS["factorizations"] += 1
        TOTALS["factorization"] += t1 - t0
        TOTALS["solve"] += t2 - t1
        return note + f"factorization {t1 - t0:.2f} s" + self._refined(inv, dx, rec, scale, eta)

    def _refined(self, inverse, dx, rec: NewtonRecord, scale: np.ndarray, eta: float) -> str:
        """Check a direct solve ``dx = J^{-1} R``: if its relative scaled linear residual
        ``||D (R - J dx)|| / ||D R||`` is above the forcing term ``eta``, refine ``dx`` by GMRES
        preconditioned with the same factorization (:mod:`ngf.fem.krylov`) to
        ``REFINEMENT_TOLERANCE`` (the accuracy of an exact solve, not the forcing term: the
        2-norm hides errors concentrated in a few rows, measured on the Q1 Stokes start, where
        a direction refined to 4e-4 left the max residual at 0.42), at most
        ``REFINEMENT_ITERATIONS`` iterations, keeping the best direction found.

        Why: a direct solve is not always exact. The Q1/P0 Jacobian is factorized with its
        pressure block shifted (:mod:`ngf.fem.saddle`), so its solve is accurate only to about
        the shift (3.4e-8 measured), and PARDISO perturbs tiny pivots anywhere. GMRES on the
        exact Jacobian with those factors recovers the direction in a few iterations, a
        triangular solve each (2 for the shifted Q1 Stokes start, docs/results/q1/
        linear-solver.md). For a solve that is already accurate the check costs one
        matrix-vector product. Returns the note for the Newton log ('' when no refinement was
        needed).
        """
        res, free = self._res, self.free
        check = res.CreateVector()
        check.data = res - self.form.mat * dx
        b = res.FV().NumPy()[free] / scale
        relative = float(np.linalg.norm(check.FV().NumPy()[free] / scale) / max(np.linalg.norm(b), 1e-300))
        if relative <= eta:
            return ""
        from .krylov import preconditioned_direction

        t0 = time.perf_counter()
        step, kr = preconditioned_direction(self.form.mat, inverse, res, free, scale, REFINEMENT_TOLERANCE,
                                            REFINEMENT_ITERATIONS, best_effort=True)
        seconds = time.perf_counter() - t0
        dx.FV().NumPy()[:] = 0.0
        dx.FV().NumPy()[free] = step
        rec.refinements += 1
        rec.krylov_iterations += kr.iterations
        rec.timings["krylov"] = rec.timings.get("krylov", 0.0) + seconds
        TOTALS["refinements"] += 1
        TOTALS["krylov_iterations"] += kr.iterations
        TOTALS["krylov"] += seconds
        return (f"; direct solve's linear residual {relative:.1e} > {eta:.1e}, refined by gmres "
                f"{kr.iterations} its to {kr.relative_residual:.1e}, {seconds:.2f} s")

    def solve(self, label: str = "newton", max_iterations: int | None = None, require_convergence: bool = True) -> NewtonRecord:
        """Iterate in NGSolve's task manager (parallel assembly); see :meth:`_solve`."""
        from ngsolve import TaskManager

        with TaskManager():
            return self._solve(label, max_iterations, require_convergence)

    def _solve(self, label: str, max_iterations: int | None, require_convergence: bool) -> NewtonRecord:
        """Iterate to the tolerance; raise ConvergenceError unless it is reached.

        With ``require_convergence=False`` at most ``max_iterations`` steps are taken and the
        record is returned either way (used by pseudo-transient continuation).
        """
        s, rec = self.settings, NewtonRecord(linear_solver=linear_solver(self.settings.linear_solver))
        cap = s.max_iterations if max_iterations is None else max_iterations
        x = self.x.vec
        merit_prev = eta = None  # the last step's RMS scaled residual and GMRES forcing term
        dx = x.CreateVector()
        x_old = x.CreateVector()
        scale = None
        limit = _FIRST_RESIDUAL_LIMIT.get()
        _FIRST_RESIDUAL_LIMIT.set(None)  # the limit is this solve's alone
        for it in range(cap + 1):
            if it == cap and not require_convergence:
                return rec  # the last step's residual is recorded; no need to reassemble
            t0 = time.perf_counter()
            self.form.AssembleLinearization(x)
            rec.timings["assembly"] += time.perf_counter() - t0
            TOTALS["assemblies"] += 1
            TOTALS["assembly"] += time.perf_counter() - t0
            scale = self.row_scale(self.form.mat)[self.free]
            rho, merit = self.residual_norms(scale)
            if it == 0:
                rec.residual_history.append(rho)
                self.log(f"{label} it 0: residual {rho:.3e}")
            if not np.isfinite(rho):
                raise ConvergenceError(f"{label}: residual is not finite", rec.residual_history)
            if it == 0 and limit is not None and rho > limit:
                self.log(f"{label}: first residual {rho:.3e} above the step's limit {limit:.3e}; not started")
                raise ConvergenceError(f"{label}: first residual {rho:.3e} above the limit {limit:.3e}",
                                       rec.residual_history)
            if rho < s.tolerance:
                rec.converged, rec.final_residual = True, rho
                return rec
            if it == cap:
                break
            eta, merit_prev = forcing_term(merit, merit_prev, eta, rho, s.tolerance), merit
            how = self._direction(dx, rec, scale, eta)
            x_old.data = x
            alpha, rho_new, rejected = 1.0, np.inf, 0
            while alpha >= s.min_step:
                x.data = x_old - alpha * dx
                if not self.admissible(self.x):
                    rejected += 1  # non-finite, or non-positive pressure: cut the step back
                else:
                    rho_new, merit_new = self.residual_norms(scale)
                    if _DEBUG:
                        self.log(f"  line search alpha={alpha:.3g}: max {rho_new:.3e} merit {merit_new:.3e} (from {merit:.3e})")
                    if merit_new < (1 - 1e-4 * alpha) * merit:
                        break
                alpha /= 2
            else:
                x.data = x_old
                why = (f"every trial step down to {s.min_step:g} left the admissible range "
                       f"(non-finite values or non-positive pressure)" if not np.isfinite(rho_new)
                       else f"line search found no decrease below step {s.min_step:g}"
                       + (f" ({rejected} trial steps inadmissible)" if rejected else ""))
                self.log(f"{label} it {it + 1}: {why} (residual {rho:.3e}, merit {merit:.3e})")
                raise ConvergenceError(f"{label} at iteration {it + 1}: {why}", rec.residual_history)
            rec.iterations = it + 1
            rec.residual_history.append(rho_new)
            rec.step_lengths.append(alpha)
            self.log(f"{label} it {it + 1}: residual {rho_new:.3e} step {alpha:.3g} ({how})")
        if not require_convergence:
            return rec
        raise ConvergenceError(
            f"{label}: no convergence to {s.tolerance:g} in {cap} iterations",
            rec.residual_history,
        )
