"""Steady flow down a rough incline: the 1D NGF depth solution and the stopping height.

A layer of thickness ``H`` on a rough plane inclined at ``theta``, periodic along the slope,
free surface on top (``ngf incline``). ``z`` is the height above the base (``0 <= z <= H``),
``x`` points down the slope. Units: lengths in ``d``, stresses in ``rho_s g d`` (the bulk
density taken as ``rho_s``, as in :mod:`ngf.fem.split_bottom`), speeds in ``sqrt(g d)``,
fluidity in ``sqrt(g/d)``.

Steady, fully developed flow depends on ``z`` alone: ``v = v(z) e_x``. Equilibrium of the
layer above ``z`` gives ``sigma_zz = -cos(theta) (H - z)`` and ``sigma_xz = sin(theta) (H - z)``;
with ``sigma = -P I + 2 (P/g) D`` and ``D`` purely ``xz``, the normal stresses are all ``-P``, so

    P = cos(theta) (H - z),    tau = sin(theta) (H - z),    mu = tau/P = tan(theta)  (uniform),

and the flow rule ``gamma_dot = dv/dz = g mu`` with no slip at the base gives
``v(z) = mu int_0^z g``. What is left is the fluidity equation, an ODE in ``z``, with
``theta_s = atan(mu_s)`` (20.9 deg for glass beads) the local yield angle. Two laws
(``fluidity_law``):

* ``steady``: SPEC's steady form ``A^2 g'' = |mu - mu_s| (g - g_loc(z))``,
  ``g_loc = H(mu - mu_s) sqrt(P) (mu - mu_s)/(mu b)`` (:func:`ngf.model.fluidity_residual`).
  With ``mu`` uniform it is linear, and its source ``|mu - mu_s| g_loc`` does not depend on
  ``g``: for ``theta > theta_s`` a flowing solution exists at **every** ``H`` and ``g = 0`` is
  never one. This law has no stopping height. With zero flux at both ends, integrating over
  the layer gives ``0 = (mu - mu_s) int_0^H (g - g_loc)``: the surface speed ``mu int g``
  equals the local (Bagnold) one exactly, for any ``A`` and ``H``.
* ``dynamic`` (default): the steady states of the dynamic form,
  ``A^2 g'' = (mu_s - mu) g + b mu g^2/sqrt(P)`` (:func:`ngf.model.dynamic_fluidity_rate`,
  Henann & Kamrin 2014), the route of Kamrin & Henann (Soft Matter 11, 179, 2015). Rest,
  ``g = 0``, is a solution at every ``H``; the flowing branch exists above ``H_stop``.

Boundary conditions: zero flux ``g'(H) = 0`` at the free surface (SPEC's zero flux); at the
rough base (``base_fluidity``) ``g(0) = 0`` (``zero``, default) or ``g'(0) = 0``
(``zero_flux``). Which of these Kamrin & Henann chose was **not** checked against their text
(the stored copy of the paper gave its abstract only).

Stopping height (derivation; :func:`stopping_height_closed_form`). Linearize the dynamic
form at rest: ``t0 dg/dt = A^2 g'' + (mu - mu_s) g``. The quadratic term, the only place the
pressure enters, drops out, so the coefficient is uniform even though ``P`` is linear in
depth. With ``g(0) = 0, g'(H) = 0`` the modes are ``sin(k_n z)``, ``k_n = (n + 1/2) pi/H``,
growing at the rate ``(mu - mu_s) - A^2 k_n^2``. Rest is linearly stable, and no flowing
branch has bifurcated from it (transcritical: ``g ~ (H - H_stop)``), as long as
``mu - mu_s < A^2 (pi/(2H))^2``, i.e. for ``theta > theta_s``

    H_stop(theta) = pi A / (2 sqrt(tan(theta) - mu_s))        (in d).

With zero flux at the base the lowest mode is uniform (``k_0 = 0``): ``H_stop = 0``, the
layer flows at every thickness above ``theta_s``. Below ``theta_s`` every mode decays (and
the ``g^2`` term only damps): rest at every ``H``, ``H_stop = inf``. In the ``steady`` law the
local part for ``mu > mu_s`` is a source, not a growth term, so there is no threshold.

Free surface: ``P -> 0`` at ``z = H``; inside ``sqrt(P)`` the law uses
``P_eff = floored(P, P_min)`` (:func:`ngf.model.floored`, ``solver.pressure_floor``), the
smooth floor of the split-bottom cell's free top.

Discretization: Chebyshev collocation on pieces graded toward the base (the boundary layer
``xi = A/sqrt(mu - mu_s)`` of ``g(0) = 0``) and toward the surface (``g_loc ~ sqrt(H - z)``,
the ``1/sqrt(P)`` of the dynamic term), glued by :func:`ngf.axisym.piecewise_system`. The
steady law is one sparse solve; the dynamic law is solved by MINPACK's ``hybrj``
(``scipy.optimize.root``, analytic Jacobian) from the steady law's solution or a warm start.
An independent check, :func:`solve_bvp_check`, solves the same ODE with
``scipy.integrate.solve_bvp`` (collocation with its own adaptive mesh).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import chebyshev as cheb

from .axisym import _cheb_nodes_and_derivative, _Piecewise, piecewise_system, solve_rows, split_pieces
from .config import InclineRun
from .errors import ConvergenceError, InputError
from .model import dynamic_fluidity_rate, floored, fluidity_residual, local_fluidity

BASE_GRADING = (0.1, 0.4, 1.5, 5.0, 15.0, 50.0, 150.0, 500.0)  # piece edges above the base [d]
SURFACE_GRADING = (1e-4, 1e-3, 1e-2, 0.05, 0.2, 0.5, 2.0, 8.0, 30.0, 100.0, 300.0)  # below the surface [d]
# Measured (H = 20, theta = 25 deg, steady law, zero flux: exact surface speed known): from 1e-8 d on the
# surface speed drifted by 1e-5 with the points (roundoff of the tiny pieces); from 1e-4 d it is exact
# to 5e-10 at 16-48 points, the dynamic law steady to 1e-8 and equal to solve_bvp_check to 1e-9.
MAX_PIECE = 25.0  # [d]: longer gaps are split evenly


def stress_ratio(run: InclineRun) -> float:
    """``mu = tan(theta)``, uniform through the layer."""
    return math.tan(math.radians(run.theta_deg))


def yield_angle_deg(material) -> float:
    """``theta_s = atan(mu_s)`` in degrees: the local rheology's threshold."""
    return math.degrees(math.atan(material.mu_s))


def stopping_height_closed_form(theta_deg: float, material, base_fluidity: str = "zero") -> float:
    """``H_stop/d`` of the dynamic law (module docstring): ``pi A/(2 sqrt(tan theta - mu_s))``
    with ``g(0) = 0``; 0 with zero flux at the base; ``inf`` at or below ``theta_s``."""
    excess = math.tan(math.radians(theta_deg)) - material.mu_s
    if excess <= 0:
        return math.inf
    return 0.0 if base_fluidity == "zero_flux" else math.pi * material.A / (2 * math.sqrt(excess))


def bagnold_velocity(z, run: InclineRun) -> np.ndarray:
    """The local (``A = 0``) solution ``v = mu int_0^z g_loc``:
    ``(2/3) (mu - mu_s)/b sqrt(cos theta) (H^(3/2) - (H - z)^(3/2))`` above ``theta_s``, else 0."""
    mu, m, H = stress_ratio(run), run.material, run.height
    z = np.asarray(z, dtype=float)
    if mu <= m.mu_s:
        return np.zeros_like(z)
    c = math.cos(math.radians(run.theta_deg))
    return (2 / 3) * (mu - m.mu_s) / m.b * math.sqrt(c) * (H**1.5 - np.clip(H - z, 0, None) ** 1.5)


def _edges(H: float) -> np.ndarray:
    pts = [0.0, H, *(s for s in BASE_GRADING if s < H / 2), *(H - s for s in SURFACE_GRADING if s < H / 2)]
    pts = np.unique(pts)
    out = [pts[0]]
    for a, b in zip(pts[:-1], pts[1:]):
        k = max(1, math.ceil((b - a) / MAX_PIECE))
        out.extend(a + (b - a) * np.arange(1, k + 1) / k)
    return np.array(out)


@dataclass
class _Collocation:
    """Nodes, operators and the linear part of the collocation system of one layer."""

    run: InclineRun
    edges: np.ndarray
    z: np.ndarray  # stacked nodes of all pieces
    pressure: np.ndarray  # P_eff at the nodes
    matrix: np.ndarray  # linear part (ODE rows and boundary/interface rows)
    rhs: np.ndarray
    collocation: np.ndarray  # mask of the ODE rows

    @classmethod
    def build(cls, run: InclineRun) -> "_Collocation":
        n, m, H = run.solver.points, run.material, run.height
        mu = stress_ratio(run)
        cos = math.cos(math.radians(run.theta_deg))
        x, D = _cheb_nodes_and_derivative(n)
        edges = _edges(H)
        blocks, rhs, derivs, zs, ps = [], [], [], [], []
        for a, b in zip(edges[:-1], edges[1:]):
            z = a + (b - a) * (x + 1) / 2
            D1 = D * (2 / (b - a))
            P = floored(cos * (H - z), run.solver.pressure_floor)
            eye = np.eye(n + 1)
            if run.fluidity_law == "steady":
                # fluidity_residual is affine in (g, g''): its value at 0 is the source
                source = fluidity_residual(0.0, 0.0, mu, P, m)
                blocks.append(m.A**2 * D1 @ D1 - abs(mu - m.mu_s) * eye)
                rhs.append(-source)
            else:  # the linear part of dynamic_fluidity_rate; its g^2 term is added per iterate
                blocks.append(m.A**2 * D1 @ D1 + (mu - m.mu_s) * eye)
                rhs.append(np.zeros(n + 1))
            derivs.append(D1)
            zs.append(z)
            ps.append(P)
        base = np.eye(n + 1)[0] if run.base_fluidity == "zero" else derivs[0][0]
        M, b, mask = piecewise_system(blocks, rhs, derivs, (base, 0.0), (derivs[-1][-1], 0.0))
        return cls(run, edges, np.concatenate(zs), np.concatenate(ps), M, b, mask)

    def residual(self, g):
        """Collocation residual of the dynamic law and its Jacobian (the linear part for the steady law)."""
        F = self.matrix @ g - self.rhs
        J = self.matrix.copy()
        if self.run.fluidity_law == "dynamic":
            mu, m = stress_ratio(self.run), self.run.material
            # dynamic_fluidity_rate(g, 0, ...) - (mu - mu_s) g: the quadratic term -b mu g^2/sqrt(P) alone
            quad = dynamic_fluidity_rate(g, 0.0, mu, self.pressure, m) - (mu - m.mu_s) * g
            F = F + np.where(self.collocation, quad, 0.0)
            J += np.diag(np.where(self.collocation, -2 * m.b * mu * g / np.sqrt(self.pressure), 0.0))
        return F, J


@dataclass
class InclineSolution:
    """A steady state of the layer: the fluidity as Chebyshev pieces, the velocity from it."""

    run: InclineRun
    fluidity: _Piecewise = field(repr=False)
    flowing: bool
    state: str
    record: dict

    def velocity(self, z) -> np.ndarray:
        """``v(z) = mu int_0^z g`` (exact integration of each piece's series)."""
        z = np.asarray(z, dtype=float)
        return stress_ratio(self.run) * _antiderivative(self.fluidity)(z)

    @property
    def surface_speed(self) -> float:
        return float(self.velocity(np.array([self.run.height]))[0])

    def profile(self, points: int = 201) -> dict[str, np.ndarray]:
        run = self.run
        z = np.linspace(0.0, run.height, points)
        P = math.cos(math.radians(run.theta_deg)) * (run.height - z)
        return {"z_over_d": z, "velocity": self.velocity(z), "fluidity": self.fluidity(z),
                "local_fluidity": local_fluidity(stress_ratio(run), P, run.material) * np.ones_like(z),
                "pressure": P, "velocity_local": bagnold_velocity(z, run)}


def growth_rate_of_rest(run: InclineRun) -> float:
    """Largest growth rate of the rest state, ``t0 dg/dt = A^2 g'' + (mu - mu_s) g`` with the
    run's boundary rows (negative: rest is linearly stable): the generalized eigenproblem
    ``L v = lambda B v``, ``B`` the identity on the ODE rows. The linearized operator has
    constant coefficients (the pressure dropped out), so one Chebyshev piece on ``[0, H]``
    is exact to roundoff."""
    from scipy.linalg import eig

    n, m, H = run.solver.points, run.material, run.height
    x, D = _cheb_nodes_and_derivative(n)
    D1 = D * (2 / H)
    block = m.A**2 * D1 @ D1 + (stress_ratio(run) - m.mu_s) * np.eye(n + 1)
    base = np.eye(n + 1)[0] if run.base_fluidity == "zero" else D1[0]
    L, _, mask = piecewise_system([block], [np.zeros(n + 1)], [D1], (base, 0.0), (D1[-1], 0.0))
    lam = eig(L, np.diag(mask.astype(float)), right=False)
    return float(np.max(lam[np.isfinite(lam)].real))


def _antiderivative(pw: _Piecewise) -> _Piecewise:
    """``int_{edges[0]}^z f`` of a piecewise Chebyshev function, piece by piece."""
    pieces, tail = [], 0.0
    for k, c in enumerate(pw.coefficients):
        a, b = pw.edges[k], pw.edges[k + 1]
        ci = cheb.chebint(c, lbnd=-1.0) * (b - a) / 2
        ci[0] += tail
        tail = cheb.chebval(1.0, ci)
        pieces.append(ci)
    return _Piecewise(pw.edges, pieces)


def _rest(run: InclineRun, col: _Collocation, state: str, record: dict) -> InclineSolution:
    g = np.zeros(col.z.size)
    return InclineSolution(run, _Piecewise(col.edges, split_pieces(g, run.solver.points)), False, state, record)


def solve_incline(run: InclineRun, warm: np.ndarray | None = None, log=print) -> InclineSolution:
    """The steady state of the layer (module docstring); raises ConvergenceError on failure.

    Steady law: one sparse solve. Dynamic law: if rest is linearly stable
    (:func:`growth_rate_of_rest` <= 0, i.e. ``H <= H_stop`` of the discretization) the
    state is rest, ``g = 0``, exactly; otherwise ``hybrj`` from ``warm`` (nodal values of a
    neighbouring solution on the same pieces; ignored by the steady law) or from the steady
    law's solution. A converged iterate with negative fluidity (the unphysical branch) or at
    rest although rest is unstable is refused.
    """
    t0 = time.perf_counter()
    col = _Collocation.build(run)
    record = {"method": "", "residual_history": [], "function_evaluations": 0, "growth_rate_of_rest": None}
    mu = stress_ratio(run)
    if mu <= run.material.mu_s:
        record.update(method="below the yield angle: g = 0 solves both laws", timings={"total": time.perf_counter() - t0})
        return _rest(run, col, "rest: theta <= theta_s = atan(mu_s)", record)
    steady = run if run.fluidity_law == "steady" else run.model_copy(update={"fluidity_law": "steady"})
    linear = col if steady is run else _Collocation.build(steady)
    start = solve_rows(linear.matrix, linear.rhs) if warm is None or steady is run else warm
    if run.fluidity_law == "steady":
        g = start
        F, _ = col.residual(g)
        record.update(method="Chebyshev collocation, one sparse LU (linear ODE)",
                      residual_history=[_scaled(F / np.abs(col.matrix).max(axis=1), g)])
    else:
        growth = growth_rate_of_rest(run)
        record["growth_rate_of_rest"] = growth
        if growth <= 0:
            record.update(method="rest is linearly stable (largest growth rate <= 0): g = 0",
                          timings={"total": time.perf_counter() - t0})
            return _rest(run, col, "rest: H <= H_stop (the static layer is linearly stable)", record)
        g = _hybrj(col, start, record, run.solver.tolerance)
        if np.min(g) < -1e-8 * np.max(np.abs(g)):
            raise ConvergenceError(f"incline: the iterate converged to negative fluidity (min {np.min(g):.3g}) at "
                                   f"H = {run.height:g}", record["residual_history"])
        if not np.max(g) > 1e-6 * np.max(start):
            raise ConvergenceError(f"incline: hybrj landed at rest although rest is unstable at H = {run.height:g} "
                                   "(just above H_stop: start from a thicker layer, as stopping_height_continuation does)",
                                   record["residual_history"])
    record["timings"] = {"total": time.perf_counter() - t0}
    sol = InclineSolution(run, _Piecewise(col.edges, split_pieces(g, run.solver.points)), True, "flowing", record)
    record["nodal_fluidity"] = g
    log(f"incline: {record['method']}, H/d = {run.height:g}, theta = {run.theta_deg:g} deg, surface speed "
        f"{sol.surface_speed:.6g} sqrt(g d), {record['timings']['total']:.2f} s")
    return sol


def _scaled(F, g) -> float:
    """``max |F|`` of the row-equilibrated residual relative to ``max |g|``."""
    return float(np.max(np.abs(F)) / max(np.max(np.abs(g)), 1e-300))


def _hybrj(col: _Collocation, start, record, tolerance) -> np.ndarray:
    from scipy.optimize import root

    history = record["residual_history"]
    rows = 1.0 / np.abs(col.matrix).max(axis=1)  # row equilibration: D2 on a 1e-4 d piece is ~1e10 larger

    def fun(g):
        F, J = col.residual(g)
        history.append(_scaled(F * rows, g))
        return F * rows, J * rows[:, None]

    sol = root(fun, start, jac=True, method="hybr", options={"xtol": 1e-13, "maxfev": 2000})
    F, _ = col.residual(sol.x)
    final = _scaled(F * rows, sol.x)
    record.update(method="Chebyshev collocation, MINPACK hybrj (scipy.optimize.root, analytic Jacobian)",
                  function_evaluations=int(sol.nfev), final_residual=final, solver_message=str(sol.message))
    if not final < tolerance:
        raise ConvergenceError(f"incline: hybrj stopped at scaled residual {final:.3g} ({sol.message})", history)
    return sol.x


# --- the stopping height -----------------------------------------------------------------


def stopping_height_eigen(run: InclineRun, bracket: tuple[float, float] = (0.05, 5000.0)) -> float:
    """``H_stop`` of the discretization: the root in ``H`` of the largest growth rate of rest
    (Brent's method in ``log H``); the dynamic law with ``g(0) = 0``."""
    from scipy.optimize import brentq

    def rate(logH):
        return growth_rate_of_rest(run.model_copy(update={"height": float(np.exp(logH))}))

    lo, hi = np.log(bracket[0]), np.log(bracket[1])
    if not rate(lo) < 0 < rate(hi):
        raise ConvergenceError(f"incline: no change of stability of rest for H in {bracket}")
    return float(np.exp(brentq(rate, lo, hi, xtol=1e-12, rtol=1e-12)))


def stopping_height_continuation(run: InclineRun, start_height: float, step: float = 0.1, min_step: float = 1e-3,
                                 speed_ratio: float = 1e-3, log=print) -> dict:
    """``H_stop`` from the flowing branch: from ``start_height`` walk ``H`` down (steps of
    ``step`` times the start, halved when a solve fails or lands at rest or below zero speed)
    with each solution the next start, until the surface speed falls below ``speed_ratio``
    of the first one or the step below ``min_step``; then the root of the quadratic through
    the last three ``(H, surface speed)`` points (the branch is transcritical: the surface
    speed vanishes linearly). Rest is never taken from the stability test here: each point
    is a nonlinear solve (``_hybrj``) of the flowing branch.
    """
    branch, warm, first = [], None, None
    work = {"function_evaluations": 0, "final_residuals": []}
    H, h = start_height, step * start_height
    while h >= min_step * start_height:
        trial = run.model_copy(update={"height": H})
        sol = _flowing(trial, warm, run.solver.tolerance, work)
        if sol is None:
            if not branch:
                raise ConvergenceError(f"incline: no flowing solution at the start H = {start_height:g}")
            h /= 2
            H = branch[-1][0] - h
            continue
        v = sol.surface_speed
        branch.append((H, v))
        log(f"incline continuation: H/d = {H:.6g}, surface speed {v:.6g}")
        warm, first = (trial, sol), first or v
        if v < speed_ratio * first:
            break
        while H - h <= 0:
            h /= 2
        H -= h
    if len(branch) < 3:
        raise ConvergenceError(f"incline: the flowing branch from H = {start_height:g} has {len(branch)} points")
    (H1, v1), (H2, v2), (H3, v3) = branch[-3:]
    c = np.polyfit([H1, H2, H3], [v1, v2, v3], 2)
    roots = [r.real for r in np.roots(c) if abs(r.imag) < 1e-12 and r.real < H3 + 1e-12]
    estimate = max(roots) if roots else H3 - v3 * (H2 - H3) / (v2 - v3)
    linear = H3 - v3 * (H2 - H3) / (v2 - v3)
    return {"H_stop": float(estimate), "H_stop_linear": float(linear), "branch": branch,
            "lowest_flowing_height": H3, **work}


def _flowing(run: InclineRun, warm, tolerance, work: dict) -> InclineSolution | None:
    """A flowing solution (hybrj from :func:`_warm_start`), or None if the solve fails or
    lands at rest (fluidity below 1e-6 of the start's) or on negative fluidity."""
    col = _Collocation.build(run)
    start = _warm_start(run, warm)
    record = {"residual_history": []}
    try:
        g = _hybrj(col, start, record, tolerance)
    except ConvergenceError:
        return None
    finally:
        work["function_evaluations"] += len(record["residual_history"])
    work["final_residuals"].append(record["final_residual"])
    if not (np.max(g) > 1e-6 * np.max(start) and np.min(g) > -1e-8 * np.max(g)):
        return None  # landed at rest (g = 0 solves the dynamic law at every H) or below zero
    sol = InclineSolution(run, _Piecewise(col.edges, split_pieces(g, run.solver.points)), True, "flowing", {})
    return sol if sol.surface_speed > 0 else None


def _warm_start(run: InclineRun, warm):
    """Nodal start on ``run``'s pieces: the previous solution's fluidity profile, stretched
    to the new thickness (``z/H`` kept), or the steady law's solution for the first point."""
    col = _Collocation.build(run)
    if warm is None:
        steady = _Collocation.build(run.model_copy(update={"fluidity_law": "steady"}))
        return solve_rows(steady.matrix, steady.rhs)
    prev_run, prev = warm
    return prev.fluidity(col.z * prev_run.height / run.height)


# --- an independent check ----------------------------------------------------------------


def solve_bvp_check(run: InclineRun, tol: float = 1e-6, nodes: int = 400) -> dict:
    """The same ODE solved with ``scipy.integrate.solve_bvp`` (its own 4th-order collocation
    and adaptive mesh), as a first-order system ``(g, g', v)`` with ``v' = mu g``, started
    from the local solution on a mesh graded toward both ends. Returns ``z``, ``velocity``,
    ``fluidity``, ``surface_speed`` and the solver's status."""
    from scipy.integrate import solve_bvp

    m, H, mu = run.material, run.height, stress_ratio(run)
    cos = math.cos(math.radians(run.theta_deg))
    pmin = run.solver.pressure_floor

    def rhs(z, y):
        g, q, _ = y
        P = floored(cos * (H - z), pmin)
        if run.fluidity_law == "steady":  # A^2 g'' = -(residual with g'' = 0)
            gpp = -fluidity_residual(g, 0.0, mu, P, m) / m.A**2
        else:
            gpp = -dynamic_fluidity_rate(g, 0.0, mu, P, m) / m.A**2
        return np.vstack([q, gpp, mu * g])

    def bc(ya, yb):
        base = ya[0] if run.base_fluidity == "zero" else ya[1]
        return np.array([base, yb[1], ya[2]])

    s = (1 - np.cos(np.linspace(0, np.pi, nodes))) / 2
    z = H * s
    P = cos * (H - z)
    g0 = np.maximum(local_fluidity(mu, P, m), 1e-3) * np.ones_like(z)
    if run.base_fluidity == "zero":
        g0 = g0 * (1 - np.exp(-z / max(m.A / math.sqrt(abs(mu - m.mu_s)), 1e-3)))
    y0 = np.vstack([g0, np.gradient(g0, z), mu * np.concatenate([[0], np.cumsum(np.diff(z) * (g0[1:] + g0[:-1]) / 2)])])
    out = solve_bvp(rhs, bc, z, y0, tol=tol, max_nodes=50000)
    return {"z": out.x, "velocity": out.y[2], "fluidity": out.y[0], "surface_speed": float(out.y[2][-1]),
            "status": int(out.status), "message": out.message, "nodes": int(out.x.size), "sol": out.sol}


def check_inputs(run: InclineRun) -> None:
    """The stopping height exists only for the dynamic law above ``theta_s`` with ``g = 0``
    at the base (with zero flux there the uniform mode grows at every ``H``: ``H_stop = 0``)."""
    if run.base_fluidity != "zero":
        raise InputError("base_fluidity", run.base_fluidity, "zero for --stopping-height (with zero flux at the base the "
                         "uniform mode grows at every H: H_stop = 0)")
    if run.fluidity_law != "dynamic":
        raise InputError("fluidity_law", run.fluidity_law, "dynamic for --stopping-height (the steady law's local source "
                         "flows at every H above theta_s: it has no stopping height)")
    if stress_ratio(run) <= run.material.mu_s:
        raise InputError("theta_deg", run.theta_deg, f"> theta_s = atan(mu_s) = {yield_angle_deg(run.material):.4g} deg "
                         "for --stopping-height (below it the layer is at rest at every H)")
