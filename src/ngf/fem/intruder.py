"""Rigid frictionless intruder in the annulus: steady drag and creep, speed or force control.

**Why a steady solve is exact.** The intruder moves along the circle ``|x| = R_i + L``. The
model has no inertia and no time derivative, and its law is frame-indifferent (``D``, ``P``,
``mu`` and ``g`` do not change under a superposed rigid rotation). In the frame turning with
the intruder at ``omega_I = V/(R_i + L)`` the walls turn steadily and the intruder is at rest:
the problem is steady there, and its solution is the lab-frame solution plus the rigid
rotation ``-omega_I e_z x``, which changes no strain rate, stress or fluidity. We solve at the
instant the intruder centre is at ``c = (R_i + L, 0)`` with lab-frame wall velocities; the
intruder velocity enters only through its normal component, and on the circle the normal
component of the rotation ``omega_I e_z x`` equals that of the translation ``V e_theta(c)``.

Unknowns (scaled by a speed ``S``: the wall speed in creep, the intruder speed in drag):
``u = v/S``, ``P``, ``G = g/S``, the outer-wall pressure multiplier, the contact multiplier
``lam`` (the normal traction on the intruder, P1 on its boundary) and the intruder speed
``Vs = V/S`` along the load direction ``e_F = -e_theta(c)`` (against the wall's motion). Its
equation is ``Vs = V/S`` (speed control) or ``-int lam (n.e_F) ds = F`` (force control).

This module is the problem only (spaces, forms, boundary terms, controls, starts,
checkpoints): how a state is reached is :mod:`ngf.fem.paths`, what is measured on
it :mod:`ngf.fem.intruder_probes`, so that a new path or probe never touches the equations.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field

import numpy as np

from ..config import IntruderRun
from ..geometry import intruder_centre, intruder_mesh
from . import forms
from .fields import azimuthal, block, row_scale, set_boundary_values
from .newton import Newton, NewtonRecord

U, P_, G_, LAM_P, LAM_C, SPEED, RADIAL, P_IN, LAM_IN = range(9)  # component indices (P_IN, LAM_IN: a granular disc's)


@dataclass
class IntruderProblem:
    """Mesh, spaces, boundary data and the residual form of one intruder configuration."""

    run: IntruderRun
    speed_scale: float
    log: object = print
    mesh: object = None
    space: object = None
    state: object = None
    record: NewtonRecord = field(default_factory=NewtonRecord)
    timings: dict = field(default_factory=dict)
    force_predictor: bool = False  # walk_force: secant predictor between force steps (benchmarks/)
    tolerance_override: float | None = None  # a looser Newton tolerance while ``relaxed`` (intermediate states)
    iteration_override: int | None = None  # a smaller Newton iteration cap while ``relaxed``
    # the outer wall a rigid ring whose radial motion enters volume integrals through its lift:
    # the time-stepped route (ngf.fem.transient); its scalar is then the LAM_P component
    ring: bool = False

    def __post_init__(self):
        from ngsolve import CoefficientFunction, FESpace, GridFunction, H1, NumberSpace, Parameter

        from .elements import Element

        t0 = time.perf_counter()
        self.element = el = Element(self.run.element)  # P2/P1 or Q1/P0 (ngf.fem.elements)
        g, size = self.run.geometry, self.run.mesh.intruder_size
        self.filled = self.run.intruder_fluidity == "filled"  # a rigid disc, the fluidity solved inside
        self.material = self.run.intruder_fluidity == "material"  # the disc granular, behind the ring
        self.meshed_disc = self.filled or self.material
        self.mesh = intruder_mesh(g, self.run.mesh, g.distance, g.diameter, size, self.meshed_disc,
                                  interior_size=size if self.material else None, quadrilateral=el.quadrilateral)
        self.timings["mesh"] = time.perf_counter() - t0
        m = self.mesh
        granular = m.Materials("granular")
        flowing = m.Materials("granular|intruder") if self.material else granular
        spaces = [
            el.velocity(m, dirichlet="inner|outer", definedon=flowing),
            el.pressure(m, definedon=granular),
            el.fluidity(m),
            self._level_space(),  # steady: the pressure level's multiplier; time-stepped: the ring
            H1(m, order=1, definedon=m.Boundaries("intruder")),
            NumberSpace(m, definedon=m.Boundaries("intruder")),
            NumberSpace(m, definedon=m.Boundaries("intruder")),  # radial speed: 0, or free in a compress step
        ]
        if self.material:
            # the disc's own pressure (P1, or P0 with Q1): the ring's constraint force is a jump
            # of the normal stress, which one continuous pressure could not carry
            spaces += [el.pressure(m, definedon=m.Materials("intruder")),
                       NumberSpace(m, definedon=m.Materials("intruder"))]  # + its level's multiplier
        self.space = FESpace(spaces)
        self.pressure_components = (P_, P_IN) if self.material else (P_,)
        self.steady_only = (LAM_IN,) if self.material else ()  # no unknown of a time step (ngf.fem.transient)
        self.state = GridFunction(self.space)
        self.centre = intruder_centre(g, g.distance)
        self.sense = float(self.run.sense)  # -1: wall and load reversed (mirror image)
        self.load_direction = CoefficientFunction((0.0, -self.sense))  # -sense e_theta at c = (R_c, 0)
        self.radial_direction = CoefficientFunction((1.0, 0.0))  # e_r at c
        self.radial_free = Parameter(0.0)  # 1: no radial force (compress step), 0: no radial motion
        self.inverse_step = Parameter(0.0)
        self.pressure_coupling = Parameter(1.0)
        self.regularization = self.run.regularization  # the one in use (continuation may relax it)
        self.old_fluidity = GridFunction(self.space.components[G_])
        self.friction = Parameter(0.0)  # Navier slip coefficient k (scaled): 0 = frictionless
        self.force_control = Parameter(0.0)
        self.target_force = Parameter(0.0)  # F (natural units, per depth) along e_F
        self.target_speed = Parameter(0.0)  # V/S along e_F
        from ngsolve import Integrate

        self.outer_length = Integrate(1, m, definedon=m.Boundaries("outer"))
        self.intruder_length = Integrate(1, m, definedon=m.Boundaries("intruder"))
        self.disc_area = Integrate(1, m, definedon=m.Materials("intruder")) if self.material else 0.0
        self._scale_cache = None
        self.law_parameters = forms.LawParameters()  # the scale and regularization of the forms
        self._forms = {}
        self._pdofs = None
        self._samples = None
        # (state, regularization) at the base stress-ratio cap, if release_cap raised it
        # (ngf.fem.paths.cap): the next speed walk starts from there
        self.capped = None

    @property
    def ring_in_volume(self) -> bool:
        """Whether the ``LAM_P`` scalar is seen by volume integrals: the time-stepped ring
        (``ring``), or Q1/P0's steady ring level (:func:`ngf.fem.forms.ring_level`)."""
        return self.ring or self.element.ring_level

    def _level_space(self):
        """The ``LAM_P`` component: one scalar, on the whole mesh only where volume integrals
        see it. A NumberSpace on the whole mesh puts its DOF in every element and makes its
        matrix row and column dense; P2/P1's steady level lives on the outer wall alone, and
        there the Jacobian assembled 2.6 times faster (coarse paper mesh, one thread:
        docs/benchmarks.md, "The dense row")."""
        from ngsolve import NumberSpace

        m = self.mesh
        return NumberSpace(m) if self.ring_in_volume else NumberSpace(m, definedon=m.Boundaries("outer"))

    # --- the law and the forms ------------------------------------------------------------

    @property
    def velocity(self):
        return self.state.components[U]

    @property
    def pressure(self):
        return self.bed_pressure(self.state.components)

    def bed_pressure(self, fields):
        """The pressure the law sees, from a state's (or a trial's, a test's) components: the
        bed's, plus a granular disc's own (each is zero outside its region)."""
        return sum(fields[i] for i in self.pressure_components)

    def set_pressure(self, value: float) -> None:
        for i in self.pressure_components:
            self.state.components[i].Set(value)

    @property
    def scaled_fluidity(self):
        return self.state.components[G_]

    def law(self) -> forms.ScaledLaw:
        """The law with the regularization in use (continuation may have relaxed it)."""
        return forms.ScaledLaw(self.run.material, self.regularization, self.speed_scale, self.pressure_coupling,
                               deviatoric=self.element.deviatoric)

    def form_law(self) -> forms.ScaledLaw:
        """:meth:`law` on ``law_parameters``, set to the scale and regularization in use: the
        law of the residual forms, which are built once and serve every later value."""
        self.law_parameters.set(self.speed_scale, self.regularization)
        return self.law_parameters.law(self.run.material, self.pressure_coupling, deviatoric=self.element.deviatoric)

    def residual_form(self, pseudo_time: bool = False, frozen=None):
        """The steady residual; with ``frozen`` (a fluidity GridFunction) the linear start
        problem instead: Stokes with the viscosity ``1/G_eff`` of ``frozen``, ``G = frozen``."""
        from ngsolve import BilinearForm, dx

        law = self.form_law()
        trial, test = self.space.TnT()
        (u, P_bed, G, lp), (w, q_bed, phi, np_) = trial[:4], test[:4]
        P, q = self.bed_pressure(trial), self.bed_pressure(test)
        a = BilinearForm(self.space)
        if frozen is not None:
            a += forms.frozen_momentum(law, u, P, frozen, w) + forms.incompressibility(u, q)
            a += forms.hold(G, frozen, phi)
        else:
            native = self.run.solver.native_code, self.space.ndof
            a += forms.compiled(forms.momentum(law, u, P, G, w) + forms.incompressibility(u, q), *native)
            a += forms.compiled(forms.fluidity(law, u, P, G, phi, region=None if self.material else "granular"), *native)
            if self.filled:
                a += forms.rigid_fluidity(law, G, phi, region="intruder")
        if pseudo_time:
            a += forms.pseudo_time(G, self.old_fluidity, phi, self.inverse_step)
        a += self.element.pressure_level(law, u, P_bed, G, q_bed, lp, np_, self.space.components[U], self.outer_length,
                                         start=frozen is not None, region="granular")
        if self.material:
            a += forms.pressure_level(trial[P_IN], test[P_IN], trial[LAM_IN], test[LAM_IN], self.disc_area,
                                      measure=dx(definedon=self.mesh.Materials("intruder")))
        for term in self.boundary_terms(u, w, trial, test):
            a += term
        return a

    def boundary_terms(self, u, w, trial, test) -> list:
        """The intruder's terms for velocity ``u`` and test ``w``: frictionless contact, Navier
        friction and the control equation (speed or force), shared by the steady residual and
        the time-stepped one (:mod:`ngf.fem.transient`, where ``u`` carries the ring's motion)."""
        from ngsolve import ds, specialcf

        (lam, Vs, Vr), (kappa, zeta, zeta_r) = trial[LAM_C:RADIAL + 1], test[LAM_C:RADIAL + 1]
        n = specialcf.normal(2)  # points into the granular material on the intruder
        velocity = self.intruder_velocity(Vs, Vr)
        length, c, r = self.intruder_length, self.force_control, self.radial_free
        control = (c * (self.applied_force_density(u, lam, velocity) - self.target_force / length)
                   + (1 - c) * (Vs - self.target_speed) / length) * zeta * ds("intruder")
        radial = (r * self.applied_force_density(u, lam, velocity, self.radial_direction)
                  + (1 - r) * Vr / length) * zeta_r * ds("intruder")
        return [forms.frictionless_contact(u, w, lam, kappa, n, velocity),
                forms.surface_friction(u, w, n, velocity, self.friction), control, radial]

    def intruder_velocity(self, Vs, Vr=0.0):
        """``Vs e_F + Vr e_r``: along the load, and radially (zero but in a compress step)."""
        return Vs * self.load_direction + Vr * self.radial_direction

    def applied_force_density(self, u, lam, velocity, direction=None):
        """Force per length on the intruder along ``direction`` (default ``e_F``) balancing the
        material's traction: ``-(lam n + k s_t).e`` (normal multiplier plus Navier friction on
        the slip ``s = u - velocity``)."""
        from ngsolve import InnerProduct, specialcf

        n, e = specialcf.normal(2), self.load_direction if direction is None else direction
        slip = u - velocity
        tangential = slip - InnerProduct(slip, n) * n
        return -lam * InnerProduct(n, e) - self.friction * InnerProduct(tangential, e)

    def row_scale(self):
        """Row divisors: Jacobian diagonal, or test-function integrals for multiplier rows."""
        from ngsolve import LinearForm, ds, dx

        def integrals(i, measure):  # int phi over the measure for each basis function of component i
            return LinearForm(self.space.components[i].TestFunction() * measure).Assemble().vec.FV().NumPy().copy()

        if self._scale_cache is None:
            m = self.mesh
            fixed = {P_: integrals(P_, dx(definedon=m.Materials("granular"))), LAM_C: integrals(LAM_C, ds("intruder")),
                     LAM_P: 1.0, SPEED: 1.0, RADIAL: 1.0}
            if self.material:
                fixed[P_IN], fixed[LAM_IN] = integrals(P_IN, dx(definedon=m.Materials("intruder"))), 1.0
            self._scale_cache = fixed
        return row_scale(self.space, self._scale_cache)

    def newton(self, form, settings=None, only=None):
        """Newton on ``form`` from the state; ``only``: a component index whose unknowns alone
        are solved for (their rows alone measured), every other component held as it is."""
        settings = settings or self.run.solver
        if self.tolerance_override is not None:
            settings = settings.model_copy(update={"tolerance": max(settings.tolerance, self.tolerance_override)})
        if self.iteration_override is not None:
            settings = settings.model_copy(update={"max_iterations": min(settings.max_iterations,
                                                                         self.iteration_override)})
        if only is not None:
            return Newton(form, self.state, self._free_of(only), self.row_scale(), settings, self.admissible, self.log)
        return Newton(form, self.state, self.space.FreeDofs(), self.row_scale(), settings, self.admissible, self.log,
                      shifted_pressure=self.element.zero_pressure_block(self.space, self.pressure_components))

    def _free_of(self, component: int):
        """The free unknowns of one component, as a BitArray over the whole space."""
        from ngsolve import BitArray

        free, own = np.zeros(self.space.ndof, dtype=bool), block(self.space, component)
        free[own] = np.array(list(self.space.FreeDofs()), dtype=bool)[own]
        return BitArray(free.tolist())

    @contextlib.contextmanager
    def relaxed(self, tolerance: float | None, max_iterations: int | None = None):
        """Newton solves inside run to ``max(tolerance, solver.tolerance)`` and at most
        ``min(max_iterations, solver.max_iterations)`` iterations (``None``: no change): for
        states that only start a later solve (``continuation.follow_path``)."""
        before = self.tolerance_override, self.iteration_override
        self.tolerance_override, self.iteration_override = tolerance, max_iterations
        try:
            yield
        finally:
            self.tolerance_override, self.iteration_override = before

    def admissible(self, state) -> bool:
        """Finite, and the pressure the law sees positive at every granular vertex."""
        v = state.vec.FV().NumPy()
        if not np.all(np.isfinite(v)):
            return False
        p = v[self.pressure_dofs()]
        beta = self.pressure_coupling.Get()
        return bool((1 + beta * (p - 1)).min() > 0)

    def pressure_dofs(self) -> np.ndarray:
        """Indices of the pressure DOFs in use (the bed's and a granular disc's)."""
        if self._pdofs is None:
            free = np.array(list(self.space.FreeDofs()), dtype=bool)
            index = np.arange(len(free))
            self._pdofs = np.concatenate([index[block(self.space, i)][free[block(self.space, i)]]
                                          for i in self.pressure_components])
        return self._pdofs

    # --- controls ---------------------------------------------------------------------------

    def set_speed(self, speed: float) -> None:
        """Speed control at ``|V|`` = ``speed`` (normalized) along the load direction."""
        self.force_control.Set(0.0)
        self.target_speed.Set(speed / self.speed_scale)

    def set_run(self, run: IntruderRun) -> None:
        """Replace the run (a continuation changes its material) and drop the compiled forms."""
        self.run, self._forms = run, {}

    def set_force(self, force_over_PaD: float) -> None:
        """Force control: ``F/(P_a D)`` along the load direction."""
        self.force_control.Set(1.0)
        self.target_force.Set(force_over_PaD * self.run.geometry.diameter)

    # --- initial states ---------------------------------------------------------------------

    def set_wall_velocity(self, exact: bool = False) -> None:
        """The inner wall's no-slip values (``exact``: the outer wall's zeros too, every
        wall DOF written; see :func:`ngf.fem.fields.set_boundary_values`)."""
        from ngsolve import CoefficientFunction

        wall = self.sense * self.run.wall_speed / self.speed_scale
        set_boundary_values(self.state.components[U], wall * azimuthal(), "inner", exact=exact)
        if exact:
            set_boundary_values(self.state.components[U], CoefficientFunction((0.0, 0.0)), "outer", exact=True)

    def translation_start(self, decay_length: float = 2.0, stress_ratio: float = 0.385) -> None:
        """Drag start: the intruder's rigid translation decaying away from it, ``P = 1``, and
        the fluidity ``gamma_dot/mu_t`` of that velocity (``mu_t`` just above ``mu_s``).

        The translation is cut off smoothly at both walls, ``(1 - exp(-(r - R_i)/l))
        (1 - exp(-(R_o - r)/l))`` with ``l = 1`` d, so that the walls' no-slip values are the
        start's own: a field left on the wall DOFs would move the walls (``exp(-(L - D/2)/2)
        V``, 3 % of ``V`` at the reduced ``L/d = 8``), and zeros written over it would leave a
        jump within the wall's elements."""
        from ngsolve import IfPos, exp, sqrt, x, y

        cx, cy = self.centre
        g = self.run.geometry
        dist = sqrt((x - cx) ** 2 + (y - cy) ** 2) - g.diameter / 2
        r = sqrt(x * x + y * y)
        cutoff = (1 - exp(-IfPos(r - g.inner_radius, r - g.inner_radius, 0)))
        cutoff = cutoff * (1 - exp(-IfPos(g.outer_radius - r, g.outer_radius - r, 0)))
        st = self.state
        speed = self.target_speed.Get()
        st.components[U].Set(speed * self.load_direction * exp(-IfPos(dist, dist, 0) / decay_length) * cutoff)
        self.set_wall_velocity(exact=True)
        self.set_pressure(1.0)
        st.components[SPEED].vec[:] = speed
        st.components[G_].Set(self.law().strain_rate(st.components[U]) / stress_ratio)

    def creep_start(self) -> None:
        """Creep start (``Omega > 0``, scale ``S = W``): the 1D annular solution interpolated
        (velocity, ``P = 1``, fluidity, also inside a filled disc), the intruder moving with
        the background flow at its centre."""
        from .starts import axisymmetric_fields

        geo = self.run.geometry
        velocity, fluidity, one_d = axisymmetric_fields(geo, self.run.material, self.run.wall_speed,
                                                        self.regularization.fluidity_floor)
        st = self.state
        st.components[U].Set(self.sense * velocity)
        self.set_wall_velocity()
        self.set_pressure(1.0)
        st.components[G_].Set(fluidity)
        background = one_d.velocity(self.centre[0]) / self.speed_scale  # along the wall's motion, -e_F
        st.components[SPEED].vec[:] = -background

    # --- solves ---------------------------------------------------------------------------

    def set_scale(self, speed_scale: float) -> None:
        """Change the speed scale ``S``; the scaled fields stay as they are (the predictor)."""
        speed = self.target_speed.Get() * self.speed_scale
        self.speed_scale = speed_scale
        self.target_speed.Set(speed / speed_scale)
        self.set_wall_velocity()

    def form(self, pseudo_time: bool = False):
        """The steady residual (with the pseudo-time term if asked) at the scale and
        regularization in use: built once, its parameters set to those values."""
        self.law_parameters.set(self.speed_scale, self.regularization)
        if pseudo_time not in self._forms:
            self._forms[pseudo_time] = self.residual_form(pseudo_time=pseudo_time)
        return self._forms[pseudo_time]

    def solve_steady(self, label: str = "newton") -> NewtonRecord:
        """Newton on the steady system from the current state."""
        rec = self.newton(self.form()).solve(label=label)
        self.record.merge(rec)
        return rec

    # --- evaluation on the mesh -------------------------------------------------------------

    def sample(self, cf, x, y, inside: bool = False) -> np.ndarray:
        """``cf`` at the points ``(x, y)``; NaN inside the disc unless ``inside`` and the disc
        is meshed (``filled``, ``material``): a ``neumann`` disc is a hole, with no mesh to evaluate on."""
        x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
        cx, cy = self.centre
        # 1e-3 margin: the curved elements approximate the circle only to ~1e-5 d
        disc = (x - cx) ** 2 + (y - cy) ** 2 < (self.run.geometry.diameter / 2 * (1 + 1e-3)) ** 2
        keep = ~disc if not (inside and self.meshed_disc) else np.ones_like(disc)
        out = np.full(x.shape, np.nan)
        out[keep] = np.asarray(cf(self.mesh(x[keep], y[keep]))).ravel()
        return out

    def granular_points(self) -> np.ndarray:
        """Vertices and element centres of the granular region (where ``mu`` is sampled)."""
        if self._samples is None:
            m = self.mesh
            verts = np.array([v.point for v in m.vertices])
            centres = np.array([np.mean([m[v].point for v in el.vertices], axis=0) for el in m.Elements()])
            pts = np.vstack([verts, centres])
            cx, cy = self.centre
            outside = (pts[:, 0] - cx) ** 2 + (pts[:, 1] - cy) ** 2 > (self.run.geometry.diameter / 2) ** 2 * (1 + 1e-6)
            self._samples = pts[outside]
        return self._samples

    # --- checkpoints (ngf.checkpoint) ------------------------------------------------------

    PARAMETERS = ("inverse_step", "pressure_coupling", "friction", "force_control", "target_force", "target_speed",
                  "radial_free")

    def snapshot(self) -> tuple[dict, dict]:
        """The converged state as plain data: ``(vectors, settings)``.

        Everything the next continuation step reads: the state (and the state at the base
        stress-ratio cap the next speed walk starts from, :func:`~ngf.fem.paths.cap.restore_capped`), the run,
        scale, regularization in use, the control parameters and the work record so far.
        :meth:`restore` on a problem built from the same run resumes the same path.
        """
        from dataclasses import asdict

        vectors = {"state": self.state.vec.FV().NumPy().copy()}
        settings = {"run": self.run.model_dump(mode="json"), "speed_scale": self.speed_scale,
                    "regularization": self.regularization.model_dump(mode="json"),
                    "parameters": {n: getattr(self, n).Get() for n in self.PARAMETERS},
                    "record": asdict(self.record), "capped_regularization": None}
        capped = self.capped
        if capped is not None:
            vectors["capped"] = capped[0].FV().NumPy().copy()
            settings["capped_regularization"] = capped[1].model_dump(mode="json")
        return vectors, settings

    def restore(self, vectors: dict, settings: dict) -> None:
        """Put the problem in the state of a :meth:`snapshot` (of a problem of this mesh)."""
        Reg = type(self.regularization)
        self.run = IntruderRun.model_validate(settings["run"])
        self.speed_scale, self._forms = settings["speed_scale"], {}
        self.regularization = Reg.model_validate(settings["regularization"])
        for name, value in settings["parameters"].items():
            getattr(self, name).Set(value)
        self.record = NewtonRecord(**settings["record"])
        self.state.vec.FV().NumPy()[:] = vectors["state"]
        self.capped = None
        if settings.get("capped_regularization") is not None:
            self.capped = (self.state.vec.CreateVector(), Reg.model_validate(settings["capped_regularization"]))
            self.capped[0].FV().NumPy()[:] = vectors["capped"]

