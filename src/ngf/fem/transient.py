"""Time-stepped elasto-viscoplastic NGF (the paper's route, SPEC §7): implicit steps, adaptive.

The stepper advances a *cell* (the annulus of :class:`AnnulusCell`, or the intruder problem
of :mod:`ngf.fem.intruder`) through backward-Euler steps of the law of :mod:`ngf.fem.evp`,
one Newton solve per step on the velocity ``u = v/S``, the pressure, the fluidity ``G = g/S``
and the cell's scalar unknowns. Time is measured by the travel of the reference speed,
``X = S t`` (in ``d``): a step is ``h = S dt``.

**The outer wall is a rigid ring** that does not turn and moves radially under the confining
pressure: its velocity is ``U e_r`` with one scalar unknown ``U`` (the cell's component 3,
the steady solver's pressure-level multiplier). The velocity is ``u = u_0 + U l`` with
``u_0 = 0`` on the outer wall and ``l`` a fixed lift equal to ``e_r`` there; testing with
``l`` gives the ring's balance, ``int sigma:grad l dx + P_a int_outer l.e_r ds = 0``.

**Stored state**: the deviator ``S`` at the quadrature points (an ``IntegrationRuleSpace``;
every volume integral of a step uses exactly those points) and the last accepted state (its
pressure ``P_n``; its fluidity, for the dynamic fluidity form).

**Step control**: a step is cut to a quarter when Newton fails or an iterate leaves the
admissible range (``P <= 0``, as the paper's element cuts back when ``P`` or ``P + G dt g``
goes negative). Otherwise the next step follows the local error of the watched quantity
``q`` (the force, the wall stress): the distance of the new value from the linear
extrapolation of the last two, ``e = |q - q_pred| / |q|``; backward Euler's local error
grows like ``h^2``, so ``h <- h min(growth, max(1/4, 0.9 sqrt(tolerance/e)))``. An elastic
stretch (``q`` linear in time) is exact and lets the step grow; the yield transition takes
short steps. Steps with more than ``easy_iterations`` Newton iterations do not grow.

**Small strain**: the mesh is fixed; the intruder's travel is recorded, not applied to the
mesh. The neglected terms are of the order of the strain increment per step times the stress
(objective rates) and, for the intruder, of ``X/D`` in the geometry; results report ``X/D``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConvergenceError
from . import evp, forms
from .fields import block, radial, wall_lift
from .newton import Newton, NewtonRecord

U, P_, G_, RING = range(4)  # components shared by every cell (intruder cells have two or three more)
SNAPSHOT = ("state", "stored", "accepted")  # the vectors of TimeStepper.snapshot(), as checkpoints name them


@dataclass(frozen=True)
class StepControl:
    """Adaptive step sizes in travel ``h = S dt`` (``d``)."""

    first_step: float = 1e-7
    max_step: float = 1.0
    min_step: float = 1e-14
    growth: float = 2.0
    cut: float = 0.25
    easy_iterations: int = 4
    tolerance: float = 1e-3  # local error of the watched quantity per step (relative)
    predictor: bool = True  # start each step's Newton from the linear extrapolation of the last two states

    def next_step(self, h: float, error: float, iterations: int) -> float:
        """The step after an accepted step ``h`` with local error ``error``."""
        factor = self.growth if error <= 0 else min(self.growth, max(self.cut, 0.9 * (self.tolerance / error) ** 0.5))
        if iterations > self.easy_iterations:
            factor = min(factor, 1.0)
        return min(h * factor, self.max_step)


@dataclass
class History:
    """One row per accepted step: the columns of ``history.csv``."""

    rows: list[dict] = field(default_factory=list)

    def append(self, row: dict) -> None:
        self.rows.append(row)

    def column(self, name: str) -> np.ndarray:
        return np.array([r[name] for r in self.rows], dtype=float)

    def local_error(self, name: str) -> float:
        """``|q_n - q_pred|/max|q|``, ``q_pred`` the linear extrapolation in time of the two
        rows before, ``max|q|`` over the history (a quantity starting from or passing through
        zero, the creep speed when the wall starts, must not force ever shorter steps); 0
        with fewer than three rows."""
        if len(self.rows) < 3:
            return 0.0
        (t0, q0), (t1, q1), (t2, q2) = ((r["time"], r[name]) for r in self.rows[-3:])
        predicted = q1 + (q1 - q0) * (t2 - t1) / (t1 - t0)
        scale = max(abs(r[name]) for r in self.rows)
        return abs(q2 - predicted) / max(scale, 1e-300)

    def steady(self, name: str, tolerance: float, after: float = 0.0) -> bool:
        """Whether ``name`` changed by less than ``tolerance`` (relative) over the last
        doubling of time: ``|q(t) - q(t/2)| <= tolerance |q(t)|``, once ``t >= after``."""
        if len(self.rows) < 3:
            return False
        t, q = self.column("time"), self.column(name)
        if t[-1] < after or t[-1] <= 0:
            return False
        half = np.interp(t[-1] / 2, t, q)
        return bool(abs(q[-1] - half) <= tolerance * abs(q[-1]))


class TimeStepper:
    """Backward-Euler steps of the elasto-viscoplastic law on a cell.

    The cell provides ``mesh``, ``element`` (:class:`~ngf.fem.elements.Element`: P2/P1, or
    Q1/P0 whose P0 pressure makes the volumetric step hold for each element's mean
    dilatation), ``space`` (components ``u_0, P, G, ring, ...``), ``state``,
    ``law()`` (the steady :class:`~ngf.fem.forms.ScaledLaw`: material, floors, speed scale),
    ``filled`` (a meshed rigid disc with the fluidity solved inside), ``bed_pressure(fields)``
    (the pressure from the components: a granular disc has its own), ``row_scale()``,
    ``admissible(state)`` and ``boundary_terms(u, w, trial, test)`` (the intruder's contact
    and control; none for the annulus).
    """

    def __init__(self, cell, shear_modulus: float, bulk_modulus: float, control: StepControl = StepControl(),
                 settings=None, log=print, fluidity_time: float = 0.0):
        from ngsolve import GridFunction, Integrate, Parameter
        from ngsolve.comp import IntegrationRuleSpace

        if not getattr(cell, "ring_in_volume", True):  # the ring's lift enters volume integrals
            raise ValueError("a time-stepped intruder cell needs IntruderProblem(..., ring=True)")
        self.cell, self.control, self.log = cell, control, log
        self.shear, self.bulk = shear_modulus, bulk_modulus
        self.settings = settings or cell.run.solver
        m = cell.mesh
        # the stored deviator's points: 6 per triangle (P2), the 2x2 Gauss points per quadrilateral (Q1)
        quadrature = IntegrationRuleSpace(m, order=cell.element.quadrature_order)
        self.measure_rules = quadrature.GetIntegrationRules()
        self.stored = GridFunction(quadrature**4)  # (S_xx, S_yy, S_xy, S_zz) at the quadrature points
        self._scratch = GridFunction(quadrature**4)
        self.accepted = GridFunction(cell.space)  # x_n: its pressure is P_n, its fluidity g_n
        self.travel = Parameter(control.first_step)
        self.hold_fluidity = False
        # the dynamic form t0 dg/dt = A^2 lap g - |mu - mu_s| (g - g_loc) (0: the paper's, no time derivative)
        self.fluidity_time = fluidity_time
        self.e_r = radial()
        self.lift = wall_lift(cell.space.components[U], self.e_r, "outer")
        self.outer_length = Integrate(1, m, definedon=m.Boundaries("outer"))
        self.time = 0.0  # natural units
        self.next_step = control.first_step  # the step control's choice for the next step
        self.history = History()
        self.record = NewtonRecord()
        self._forms = {}
        self._previous = None  # (x_{n-1}, h_n) of the predictor

    # --- the step's forms ---------------------------------------------------------------

    def dx(self, region=None):
        from ngsolve import dx

        return dx(definedon=region, intrules=self.measure_rules)

    def step_law(self) -> evp.StepLaw:
        return evp.StepLaw(self.cell.law(), self.travel, self.stored, self.shear, self.bulk)

    def velocity_of(self, u0, ring):
        """``u = u_0 + U l`` and its gradient: the velocity with the ring's radial motion."""
        from ngsolve import grad

        return u0 + ring * self.lift, grad(u0) + ring * grad(self.lift)

    def form(self):
        """The residual of one step (cached per law: the cell's law may change between phases)."""
        law = self.cell.law()
        key = (law.speed_scale, law.regularization, self.hold_fluidity)
        if key not in self._forms:
            self._forms = {key: self._build_form()}
        return self._forms[key]

    def _build_form(self):
        from ngsolve import BilinearForm, InnerProduct, ds

        cell, step = self.cell, self.step_law()
        trial, test = cell.space.TnT()
        (u, grad_u), (w, grad_w) = self.velocity_of(trial[U], trial[RING]), self.velocity_of(test[U], test[RING])
        G, phi = trial[G_], test[G_]
        # a disc's pressure and the bed's have disjoint supports: one volumetric law serves both
        P, q, P_n = (cell.bed_pressure(f) for f in (trial, test, self.accepted.components))
        region = "granular" if cell.filled else None
        a = BilinearForm(cell.space)
        native = self.settings.native_code, cell.space.ndof  # machine code on large meshes
        a += forms.compiled(evp.momentum(step, grad_u, P, G, grad_w, self.dx(region))
                            + evp.volumetric(step, grad_u, P, P_n, q, self.dx(region)), *native)
        a += InnerProduct(w, self.e_r) * ds("outer")  # P_a = 1 on the ring
        if self.hold_fluidity:
            a += G * phi * self.dx()
        else:
            a += forms.compiled(forms.fluidity_balance(step.law, step.stress_ratio(grad_u, P, G), P, G, phi,
                                                       self.dx(region)), *native)
            if cell.filled:
                a += forms.rigid_fluidity(step.law, G, phi, region="intruder")
            if self.fluidity_time > 0:  # t0 (G - G_n)/dt with dt = h/S
                inverse = self.fluidity_time * step.law.speed_scale / self.travel
                a += forms.pseudo_time(G, self.accepted.components[G_], phi, inverse)
        for term in cell.boundary_terms(u, w, trial, test):
            a += term
        for i in cell.steady_only:  # multipliers of the steady solver's constraints: zero here
            a += trial[i] * test[i] * self.dx()
        return a

    def row_scale(self):
        base, ring = self.cell.row_scale(), block(self.cell.space, RING)

        def scale(jacobian):
            s = base(jacobian)
            s[ring] = self.outer_length  # the ring's balance reads as a mean normal stress
            return s

        return scale

    def newton(self):
        return Newton(self.form(), self.cell.state, self.cell.space.FreeDofs(), self.row_scale(), self.settings,
                      self.cell.admissible, self.log)

    # --- the state ------------------------------------------------------------------------

    def uniform_start(self) -> None:
        """At rest under the uniform pressure ``P_a``: ``S = 0``, ``P = 1``, ``g = 0``."""
        self._previous = None
        self.stored.vec[:] = 0.0
        self.cell.state.vec[:] = 0.0
        self.cell.set_pressure(1.0)
        self.accepted.vec.data = self.cell.state.vec

    def compressed_start(self, increment: float = 1e-9) -> NewtonRecord:
        """The paper's "compress" step: ``P_a`` applied to the ring of a stress-free bed in one
        elastic increment (the fluidity held at zero; walls and intruder at rest). ``increment``
        is the step's travel, short enough that the fluidity floor relaxes nothing.

        A granular disc (``cell.material``) starts at the hydrostatic ``P_a``, not stress-free:
        the ring's constraint keeps it from being compressed (its mean dilatation is the ring's
        normal motion, zero), and a stress-free granular disc has no strength at all."""
        self.stored.vec[:] = 0.0
        st = self.cell.state
        st.vec[:] = 0.0
        self.accepted.vec[:] = 0.0
        for i in self.cell.pressure_components[1:]:  # a granular disc's own pressure
            self.accepted.components[i].Set(1.0)
        self.cell.set_pressure(1.0)  # Newton's first iterate: admissible
        self.hold_fluidity = True
        self.travel.Set(increment)
        try:
            rec = self.newton().solve(label="compress")
        finally:
            self.hold_fluidity = False
        self.commit(increment)
        self._previous = None  # the compress step's velocity is no start for the next step
        return rec

    def commit(self, h: float) -> None:
        """Accept the converged step: store the returned deviator and the pressure."""
        st = self.cell.state
        _, grad_u = self.velocity_of(st.components[U], st.components[RING])
        self._scratch.Interpolate(self.step_law().deviator(grad_u, self.cell.pressure, st.components[G_]))
        self.stored.vec.data = self._scratch.vec
        self.accepted.vec.data = st.vec
        self.time += h / self.cell.law().speed_scale

    def snapshot(self) -> tuple[np.ndarray, ...]:
        """Copies of what the next step reads: the state, the stored deviator, the accepted
        state (:data:`SNAPSHOT`: a compressed start's accepted pressure is not the state's)."""
        return tuple(v.FV().NumPy().copy() for v in self._snapshot_vectors())

    def restore(self, snapshot) -> None:
        for v, values in zip(self._snapshot_vectors(), snapshot):
            v.FV().NumPy()[:] = values
        self._previous = None

    def _snapshot_vectors(self):
        return self.cell.state.vec, self.stored.vec, self.accepted.vec

    def predictor_state(self):
        """``(x_{n-1} as an array, h_n)`` of the predictor, or None (checkpoints save it)."""
        previous = self._previous
        return None if previous is None else (previous[0].FV().NumPy().copy(), previous[1])

    def set_predictor_state(self, values, h: float) -> None:
        vec = self.cell.state.vec.CreateVector()
        vec.FV().NumPy()[:] = values
        self._previous = (vec, h)

    # --- stepping -------------------------------------------------------------------------

    def step(self, h: float) -> NewtonRecord:
        """One step of travel ``h`` from the stored state; the state is restored on failure.

        With the predictor, Newton starts from ``x_n + (h/h_n)(x_n - x_{n-1})`` (the velocity,
        pressure and fluidity of the last two steps extrapolated), not from ``x_n``: through
        the yield transition the fields change by tens of per cent per step, and from ``x_n``
        Newton needed damped iterations at every step (measured in docs/transient.md).
        """
        st = self.cell.state.vec
        saved = st.CreateVector()
        saved.data = st
        self.travel.Set(h)
        previous = self._previous
        if self.control.predictor and previous is not None:
            st.data += (h / previous[1]) * saved
            st.data -= (h / previous[1]) * previous[0]
            if not self.cell.admissible(self.cell.state):
                st.data = saved
        try:
            rec = self.newton().solve(label=f"t={self.time + h / self.cell.law().speed_scale:.4g} (h={h:.3g})")
        except ConvergenceError:
            st.data = saved
            raise
        if previous is None:
            self._previous = (saved, h)
        else:
            previous[0].data = saved
            self._previous = (previous[0], h)
        return rec

    def advance(self, until_time: float, monitor, watch: str, steady_tolerance: float | None = None,
                on_step=None, since: float | None = None, first_step: float | None = None) -> str:
        """Step until ``until_time`` (natural units) or, with ``steady_tolerance``, until
        ``monitor()[watch]`` is steady (:meth:`History.steady`, not before twice the phase's
        start ``since``, default now). Returns why it stopped (``"time"`` or ``"steady"``).
        ``monitor()`` gives one history row (its ``time`` is set here); ``on_step(stepper)``
        is called after each accepted step (checkpoints, output). ``first_step``: start the
        step control afresh (a phase that changes the loading: a wall starting is a jump).
        """
        c = self.control
        if first_step is not None:
            self._previous = None  # a jump in the loading: nothing to extrapolate from
        h = min(first_step if first_step is not None else float(self.travel.Get()), c.max_step)
        S = self.cell.law().speed_scale
        t_start = self.time if since is None else since
        while self.time < until_time * (1 - 1e-12):
            h = min(h, (until_time - self.time) * S)
            try:
                rec = self.step(h)
            except ConvergenceError as exc:
                h *= c.cut
                self.log(f"step cut to h = {h:.3g} ({exc})")
                if h < c.min_step:
                    raise ConvergenceError(f"time step fell below {c.min_step:g} at t = {self.time:.6g}",
                                           exc.residual_history) from None
                continue
            self.record.merge(rec)
            self.commit(h)
            self.history.append({"time": self.time, **monitor()})
            h = self.next_step = c.next_step(h, self.history.local_error(watch), rec.iterations)
            if on_step is not None:
                on_step(self)  # a checkpoint saves next_step: a resumed run takes the same steps
            if steady_tolerance is not None and self.history.steady(watch, steady_tolerance, after=2 * t_start):
                return "steady"
        return "time"

    # --- measurements ---------------------------------------------------------------------

    def stress(self):
        """The stored in-plane stress ``-P I + S`` (valid at the quadrature points only)."""
        from ngsolve import Id

        return -self.cell.pressure * Id(2) + evp.in_plane(self.stored)

    def wall_stress_ratio(self) -> float:
        """``tau_w/P_a`` on the inner wall from the reaction torque of the stored stress."""
        from ngsolve import BND, GridFunction, Integrate, InnerProduct, grad

        from .fields import azimuthal

        if getattr(self, "_wall_lift", None) is None:
            self._wall_lift = GridFunction(self.cell.space.components[U])
            self._wall_lift.Set(azimuthal(), BND, definedon=self.cell.mesh.Boundaries("inner"))
        region = "granular" if self.cell.filled else None
        force = Integrate(InnerProduct(self.stress(), grad(self._wall_lift)) * self.dx(region), self.cell.mesh)
        R_i = self.cell.run.geometry.inner_radius
        return abs(float(force)) / (2 * np.pi * R_i)

    def max_fluidity(self) -> float:
        g = self.cell.state.components[G_].vec.FV().NumPy()
        return float(g.max()) * self.cell.law().speed_scale

    def stress_ratio_field(self):
        """``mu = tau/P`` of the stored stress as an element-wise P1 field (a least-squares
        fit to the quadrature values: the stored field is defined only at those points)."""
        from ngsolve import L2, BilinearForm, GridFunction, LinearForm

        if getattr(self, "_l2", None) is None:
            space = L2(self.cell.mesh, order=1)
            u, v = space.TnT()
            mass = BilinearForm(u * v * self.dx()).Assemble()
            self._l2 = (space, mass.mat.Inverse(inverse="sparsecholesky"))
        space, inverse = self._l2
        P = self.cell.law().effective_pressure(self.cell.pressure)
        f = LinearForm(evp.equivalent_shear_stress(self.stored) / P * space.TestFunction() * self.dx()).Assemble()
        mu = GridFunction(space)
        mu.vec.data = inverse * f.vec
        return mu


class AnnulusCell:
    """The annulus without intruder (paper Fig. S1) as a cell of the stepper: the inner wall
    turning at ``wall_speed`` (Dirichlet), the ring outside; speed scale ``S = wall_speed``."""

    filled = False
    pressure_components = (P_,)
    steady_only = ()

    def __init__(self, run, log=print):
        from ngsolve import GridFunction, LinearForm, NumberSpace, dx

        from ..geometry import annulus_mesh
        from .elements import Element

        self.run, self.log = run, log
        self.element = el = Element(run.element)
        self.mesh = m = annulus_mesh(run.geometry, run.mesh, quadrilateral=el.quadrilateral)
        # the ring's scalar enters volume integrals (through its lift): a NumberSpace on the
        # whole mesh (one restricted to the outer boundary is zero in the volume)
        self.space = el.velocity(m, dirichlet="inner|outer") * el.pressure(m) * el.fluidity(m) * NumberSpace(m)
        self.state = GridFunction(self.space)
        q = self.space.components[P_].TestFunction()
        self._pressure_mass = LinearForm(q * dx).Assemble().vec.FV().NumPy().copy()
        self.speed_scale = run.wall_speed

    def law(self) -> forms.ScaledLaw:
        return forms.ScaledLaw(self.run.material, self.run.regularization, self.speed_scale)

    @property
    def pressure(self):
        return self.state.components[P_]

    @staticmethod
    def bed_pressure(fields):
        return fields[P_]

    def set_pressure(self, value: float) -> None:
        self.state.components[P_].Set(value)

    def row_scale(self):
        from .fields import row_scale

        return row_scale(self.space, {P_: self._pressure_mass, RING: 1.0})

    def pressure_dofs(self) -> slice:
        return block(self.space, P_)

    def admissible(self, state) -> bool:
        v = state.vec.FV().NumPy()
        return bool(np.all(np.isfinite(v)) and v[self.pressure_dofs()].min() > 0)

    def boundary_terms(self, u, w, trial, test) -> list:
        return []

    def sample(self, cf, x, y, inside: bool = False) -> np.ndarray:
        """``cf`` at the points ``(x, y)`` (as :meth:`IntruderProblem.sample`)."""
        x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
        return np.asarray(cf(self.mesh(x, y))).reshape(len(x), -1).squeeze()

    def set_wall_velocity(self, wall_speed: float) -> None:
        """The inner wall's velocity ``wall_speed e_theta`` (normalized; 0 stops it)."""
        from .fields import azimuthal, set_boundary_values

        set_boundary_values(self.state.components[U], (wall_speed / self.speed_scale) * azimuthal(), "inner", exact=True)
