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
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..config import IntruderRun
from ..errors import ConvergenceError
from ..geometry import intruder_centre, intruder_mesh
from . import forms
from .fields import block, row_scale, set_boundary_values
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

    def __post_init__(self):
        from ngsolve import CoefficientFunction, FESpace, GridFunction, H1, NumberSpace, Parameter, VectorH1

        t0 = time.perf_counter()
        g, size = self.run.geometry, self.run.mesh.intruder_size
        self.filled = self.run.intruder_fluidity == "filled"  # a rigid disc, the fluidity solved inside
        self.material = self.run.intruder_fluidity == "material"  # the disc granular, behind the ring
        self.meshed_disc = self.filled or self.material
        self.mesh = intruder_mesh(g, self.run.mesh, g.distance, g.diameter, size, self.meshed_disc,
                                  interior_size=size if self.material else None)
        self.timings["mesh"] = time.perf_counter() - t0
        m = self.mesh
        granular = m.Materials("granular")
        flowing = m.Materials("granular|intruder") if self.material else granular
        spaces = [
            VectorH1(m, order=2, dirichlet="inner|outer", definedon=flowing),
            H1(m, order=1, definedon=granular),
            H1(m, order=2),
            NumberSpace(m),  # steady: the pressure level's multiplier; time-stepped: the ring (ngf.fem.transient)
            H1(m, order=1, definedon=m.Boundaries("intruder")),
            NumberSpace(m, definedon=m.Boundaries("intruder")),
            NumberSpace(m, definedon=m.Boundaries("intruder")),  # radial speed: 0, or free in a compress step
        ]
        if self.material:
            # the disc's own pressure: the ring's constraint force is a jump of the normal
            # stress, which one continuous P1 pressure could not carry
            spaces += [H1(m, order=1, definedon=m.Materials("intruder")), NumberSpace(m)]  # + its level's multiplier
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
        self.disc_area = Integrate(1, m, definedon=m.Materials("intruder")) if self.meshed_disc else 0.0
        self._scale_cache = None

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
        return forms.ScaledLaw(self.run.material, self.regularization, self.speed_scale, self.pressure_coupling)

    def residual_form(self, pseudo_time: bool = False, frozen=None):
        """The steady residual; with ``frozen`` (a fluidity GridFunction) the linear start
        problem instead: Stokes with the viscosity ``1/G_eff`` of ``frozen``, ``G = frozen``."""
        from ngsolve import BilinearForm, dx

        law = self.law()
        trial, test = self.space.TnT()
        (u, P_bed, G, lp), (w, q_bed, phi, np_) = trial[:4], test[:4]
        P, q = self.bed_pressure(trial), self.bed_pressure(test)
        a = BilinearForm(self.space)
        if frozen is not None:
            a += forms.frozen_momentum(law, u, P, frozen, w) + forms.incompressibility(u, q)
            a += forms.hold(G, frozen, phi)
        else:
            a += (forms.momentum(law, u, P, G, w) + forms.incompressibility(u, q)).Compile()
            a += forms.fluidity(law, u, P, G, phi, region=None if self.material else "granular").Compile()
            if self.filled:
                a += forms.rigid_fluidity(law, G, phi, region="intruder")
        if pseudo_time:
            a += forms.pseudo_time(G, self.old_fluidity, phi, self.inverse_step)
        a += forms.pressure_level(P_bed, q_bed, lp, np_, self.outer_length)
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
        from ngsolve import H1, LinearForm, ds, dx

        if self._scale_cache is None:
            m = self.mesh
            q = H1(m, order=1, definedon=m.Materials("granular")).TestFunction()
            mass_p = LinearForm(q * dx(definedon=m.Materials("granular"))).Assemble().vec.FV().NumPy().copy()
            k = H1(m, order=1, definedon=m.Boundaries("intruder")).TestFunction()
            mass_c = LinearForm(k * ds("intruder")).Assemble().vec.FV().NumPy().copy()
            fixed = {P_: mass_p, LAM_C: mass_c, LAM_P: 1.0, SPEED: 1.0, RADIAL: 1.0}
            if self.material:
                q = H1(m, order=1, definedon=m.Materials("intruder")).TestFunction()
                fixed[P_IN] = LinearForm(q * dx(definedon=m.Materials("intruder"))).Assemble().vec.FV().NumPy().copy()
                fixed[LAM_IN] = 1.0
            self._scale_cache = fixed
        return row_scale(self.space, self._scale_cache)

    def newton(self, form, settings=None):
        return Newton(form, self.state, self.space.FreeDofs(), self.row_scale(), settings or self.run.solver,
                      self.admissible, self.log)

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
        if getattr(self, "_pdofs", None) is None:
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

    def set_force(self, force_over_PaD: float) -> None:
        """Force control: ``F/(P_a D)`` along the load direction."""
        self.force_control.Set(1.0)
        self.target_force.Set(force_over_PaD * self.run.geometry.diameter)

    # --- initial states ---------------------------------------------------------------------

    def set_wall_velocity(self) -> None:
        from ngsolve import CoefficientFunction, sqrt, x, y

        r = sqrt(x * x + y * y)
        e_theta = CoefficientFunction((-y / r, x / r))
        wall = self.sense * self.run.wall_speed / self.speed_scale
        set_boundary_values(self.state.components[U], wall * e_theta, "inner")

    def translation_start(self, decay_length: float = 2.0, stress_ratio: float = 0.385) -> None:
        """Drag start: the intruder's rigid translation decaying away from it, ``P = 1``, and
        the fluidity ``gamma_dot/mu_t`` of that velocity (``mu_t`` just above ``mu_s``)."""
        from ngsolve import IfPos, exp, sqrt, x, y

        cx, cy = self.centre
        dist = sqrt((x - cx) ** 2 + (y - cy) ** 2) - self.run.geometry.diameter / 2
        st = self.state
        speed = self.target_speed.Get()
        st.components[U].Set(speed * self.load_direction * exp(-IfPos(dist, dist, 0) / decay_length))
        self.set_wall_velocity()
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
        self._forms = {}

    def form(self, pseudo_time: bool = False):
        key = (self.speed_scale, pseudo_time, self.regularization)
        forms_ = getattr(self, "_forms", {})
        if key not in forms_:
            self._forms = forms_ = {k: v for k, v in forms_.items() if k[0] == self.speed_scale and k[2] == self.regularization}
            forms_[key] = self.residual_form(pseudo_time=pseudo_time)
        return forms_[key]

    def solve_steady(self, label: str = "newton") -> NewtonRecord:
        """Newton on the steady system from the current state."""
        rec = self.newton(self.form()).solve(label=label)
        self.record.merge(rec)
        return rec

    def solve_pseudo_transient(self, first_step: float = 0.1, max_steps: int = 60, label="ptc") -> NewtonRecord:
        """Pseudo-transient continuation on the fluidity, then plain Newton.

        One Newton step per pseudo-time step; the step ``dtau`` grows with the ratio of
        successive residuals (switched evolution relaxation) until it exceeds 1e8, then the
        steady system is solved by Newton to the tolerance. Like every step of a designed path,
        not added to ``self.record``: the path (``cold_*_solve``) adds its total once.
        """
        total = NewtonRecord()
        augmented = self.newton(self.form(pseudo_time=True))
        dtau, prev = first_step, None
        saved = self.state.vec.CreateVector()
        for _ in range(max_steps):
            self.old_fluidity.vec.data = self.state.components[G_].vec
            self.inverse_step.Set(1.0 / dtau)
            saved.data = self.state.vec
            try:
                rec = augmented.solve(label=f"{label}[dtau={dtau:.2g}]", max_iterations=1, require_convergence=False)
            except ConvergenceError:
                self.state.vec.data = saved  # a failed pseudo step is retried four times shorter
                dtau /= 4
                if dtau < 1e-6 * first_step:
                    raise
                continue
            total.merge(rec)
            rho = rec.residual_history[-1]
            if rho < self.run.solver.tolerance:  # converged in pseudo time: the steady solve finishes
                break
            if prev is not None and np.isfinite(rho):
                dtau = min(dtau * max(min(prev / rho, 4.0), 0.5), 1e9)
            prev = rho
            if dtau >= 1e8:
                break
        self.inverse_step.Set(0.0)
        total.merge(self.newton(self.form()).solve(label=f"{label} newton"))
        return total

    def newton_else_pseudo_transient(self, label: str) -> NewtonRecord:
        """Newton on the steady system; if it fails, pseudo-transient continuation from the
        same start (:meth:`solve_pseudo_transient`). Not added to ``self.record``."""
        saved = self.state.vec.CreateVector()
        saved.data = self.state.vec
        try:
            return self.newton(self.form()).solve(label=f"{label} newton")
        except ConvergenceError as exc:
            self.log(f"{label}: Newton failed ({exc}); pseudo-transient continuation")
            self.state.vec.data = saved
            return self.solve_pseudo_transient(label=f"{label} ptc")

    COLD_FLUIDITY_FLOOR = 1e-3  # relative floor of cold solves; lower floors are reached by continuation

    def cold_drag_solve(self) -> NewtonRecord:
        """Drag (``Omega = 0``) from nothing: the designed continuation.

        1. translation start (:meth:`translation_start`);
        2. at pressure coupling ``beta = 0`` (viscosity and source see ``P_a``, not ``P``: a
           pressure-insensitive nonlocal fluid, well posed), Newton, or if that fails
           pseudo-transient continuation on the fluidity, then Newton;
        3. ``beta`` walked from 0 to 1 (the model) with step control;
        4. if the run asks for a fluidity floor below 1e-3 (relative), the floor is walked down
           in ``log10`` with step control (a cold solve at 1e-4 fails in its first steps).

        Without step 2 the Newton iterates drive the pressure behind the intruder through zero
        (the Newtonian-like pressure field of a start is far from the frictional one) and the
        line search stalls; see docs/intruder.md.
        """
        from .continuation import follow_path

        target = self.run.regularization
        cold = min(max(target.fluidity_floor, self.COLD_FLUIDITY_FLOOR), 1e-2)
        self.regularization = target.model_copy(update={"fluidity_floor": cold})
        self.translation_start()
        total = self.pressure_coupling_path()
        if target.fluidity_floor < cold:

            def floor_at(log_floor):
                self.regularization = target.model_copy(update={"fluidity_floor": 10.0**log_floor})
                return self.newton(self.form()).solve(label=f"g_min={10.0**log_floor:.2g}")

            total.merge(follow_path(floor_at, self.state, np.log10(cold), np.log10(target.fluidity_floor),
                                    first_step=1.0, min_step=1 / 16, log=self.log))
        self.regularization = target
        total.merge(self.release_cap())
        self.record.merge(total)
        return total

    def pressure_coupling_path(self) -> NewtonRecord:
        """From a start, Newton at pressure coupling ``beta = 0`` (pseudo-transient
        continuation if that fails), then ``beta`` walked to 1 (the model) with step control."""
        from .continuation import follow_path

        self.pressure_coupling.Set(0.0)
        total = self.newton_else_pseudo_transient("beta=0")  # at beta = 0 plain Newton often suffices

        def at(beta):
            self.pressure_coupling.Set(beta)
            return self.newton(self.form()).solve(label=f"beta={beta:.3f}")

        total.merge(follow_path(at, self.state, 0.0, 1.0, first_step=0.25, min_step=1 / 512, log=self.log))
        return total

    def cold_rest_solve(self, force_over_PaD: float) -> NewtonRecord:
        """The wall at rest (``Omega = 0``) under force control: the regularized rest state.

        Below ``F_c`` the steady model has no flow; only the fluidity floor ``g_min S`` (an
        absolute rate here, ``S`` is fixed) lets the intruder move, as a viscous body in a
        fluid of viscosity ``P/(g_min S)``. Path: the Stokes problem with the floor as the
        fluidity (``G = 0`` frozen), then :meth:`pressure_coupling_path`. Used to check that
        without the wall's motion there is no creep (``tests/test_creep.py``).
        """
        from ngsolve import GridFunction

        if self.run.wall_speed != 0:
            raise ValueError("cold_rest_solve needs wall_speed = 0")
        self.set_wall_velocity()
        self.set_force(force_over_PaD)
        self.set_pressure(1.0)
        frozen = GridFunction(self.space.components[G_])  # G = 0: the floor alone
        total = self.newton(self.residual_form(frozen=frozen)).solve(label="stokes start (floor viscosity)")
        total.merge(self.pressure_coupling_path())
        self.record.merge(total)
        return total

    FIRST_FORCE_STEP = 1 / 16  # F/(P_a D): loading the carried intruder is stiff at first
    REFERENCE_AMPLITUDE = 1.8  # the paper's A, at which the creep start is verified

    def cold_creep_solve(self, force_over_PaD: float, first_step: float = 0.5) -> NewtonRecord:
        """Creep (``Omega > 0``, force control) from the intruder-free state: the designed path.

        1. :meth:`creep_start` (the 1D annular solution, intruder carried by the flow);
        2. the linear Stokes problem with that fluidity frozen (a velocity in equilibrium
           with it; the interpolated one is not), intruder force-free;
        3. Newton at ``F = 0`` (the intruder moves with the sheared material); if that fails
           at a nonlocal amplitude other than the paper's, steps 1-3 at ``A = 1.8`` and then
           ``A`` walked to the run's (:meth:`amplitude_path`; at ``A = 0.9`` the direct
           start stalls, the walk converges);
        4. the force raised to ``force_over_PaD`` in ``F/(P_a D)`` steps of at most
           ``first_step``, halved on failure, each from the last converged state; the first
           step is ``FIRST_FORCE_STEP`` (on the paper geometry steps of 0.5, 0.25 and 0.125
           from ``F = 0`` each stalled after 6-9 Newton iterations, 1/16 converged in 6).

        With the wall turning, the fluidity is positive everywhere (no floor region), and
        every state on the path is a steady creep state.
        """
        amplitude = self.run.material.A
        try:
            total = self.free_intruder_solve()
        except ConvergenceError as exc:
            if amplitude == self.REFERENCE_AMPLITUDE:
                raise
            self.log(f"free intruder at A = {amplitude:g} failed ({exc}); continuing in A from "
                     f"{self.REFERENCE_AMPLITUDE:g}")
            total = self.amplitude_path(amplitude)
        self.record.merge(total)
        total.merge(walk_force(self, force_over_PaD, first_step, self.FIRST_FORCE_STEP))  # adds itself to the record
        return total

    def free_intruder_solve(self) -> NewtonRecord:
        """Steps 1-3 of :meth:`cold_creep_solve`: the force-free intruder in the sheared bed."""
        from ngsolve import GridFunction

        self.creep_start()
        self.set_force(0.0)
        frozen = GridFunction(self.space.components[G_])
        frozen.vec.data = self.state.components[G_].vec
        total = self.newton(self.residual_form(frozen=frozen)).solve(label="stokes start")
        total.merge(self.newton_else_pseudo_transient("free intruder"))  # PTC needed at L/d = 18 (coarse)
        return total

    def amplitude_path(self, amplitude: float, first_step: float = 0.3) -> NewtonRecord:
        """The force-free intruder at the nonlocal amplitude ``A = amplitude``, continued from
        the paper's ``A = 1.8`` in steps of at most ``first_step``, halved on failure."""
        from .continuation import follow_path

        run = self.run

        def at(A):
            self._set_amplitude(A)
            return self.newton(self.form()).solve(label=f"A={A:.4g}")

        try:
            self._set_amplitude(self.REFERENCE_AMPLITUDE)
            total = self.free_intruder_solve()
            total.merge(follow_path(at, self.state, self.REFERENCE_AMPLITUDE, amplitude, first_step,
                                    first_step / 64, log=self.log))
        finally:
            self.run, self._forms = run, {}
        return total

    def _set_amplitude(self, amplitude: float) -> None:
        material = self.run.material.model_copy(update={"A": amplitude})
        self.run, self._forms = self.run.model_copy(update={"material": material}), {}

    def release_cap(self, growth: float = 1.25, largest: float = 5.0) -> NewtonRecord:
        """Raise the stress-ratio cap until it is inactive at the converged state, if possible.

        The cap only guards Newton iterates against the non-elliptic range; a converged state
        where it binds (``max mu >= 0.98 cap``: fast drag, where the local rheology gives large
        ``mu`` in the low-pressure wake) is re-solved with the cap raised, in steps that shrink
        on failure. If it cannot be released, the last converged state is kept and results
        report ``stress_ratio_cap_active = true``: such a state is a solution of the capped
        model, not of the NGF model, and is labelled so.
        """
        total, saved = NewtonRecord(), self.state.vec.CreateVector()
        active = self.cap_active()
        if active:  # continuation goes on from this state (restore_capped)
            self._capped = (self.state.vec.CreateVector(), self.regularization)
            self._capped[0].data = self.state.vec
        while active and growth > 1.02:
            cap = self.regularization.stress_ratio_cap * growth
            if cap > largest:
                break
            previous = self.regularization
            saved.data = self.state.vec
            self.regularization = previous.model_copy(update={"stress_ratio_cap": cap})
            try:
                total.merge(self.newton(self.form()).solve(label=f"mu_cap={cap:.3g}"))
            except ConvergenceError as exc:
                self.log(f"raising the stress-ratio cap to {cap:.3g} failed ({exc})")
                self.state.vec.data = saved
                self.regularization = previous
                growth = np.sqrt(growth)
            active = self.cap_active()
        return total

    def restore_capped(self) -> None:
        """Back to the state at the base cap, if :meth:`release_cap` raised it.

        A raised cap lets ``mu`` grow in the fast wake (0.86 at ``V = 1e-2``, ``L/d = 18``,
        0.1 d on the intruder) and the pressure there fall to 1e-3 ``P_a``: from such a state
        every Newton step of the next speed drives a wake pressure negative. Continuation
        therefore goes on from the state at the base cap; the released one is only reported.
        """
        capped = getattr(self, "_capped", None)
        if capped is not None:
            self.state.vec.data = capped[0]
            self.regularization, self._capped = capped[1], None

    def cap_active(self, max_stress_ratio: float | None = None) -> bool:
        """Whether the stress-ratio cap binds (``max mu >= 0.98 cap``); pass ``max mu`` if known."""
        if max_stress_ratio is None:
            max_stress_ratio = self.extremes()["max_stress_ratio"]
        return bool(max_stress_ratio >= 0.98 * self.regularization.stress_ratio_cap)

    # --- checkpoints (ngf.checkpoint) ------------------------------------------------------

    PARAMETERS = ("inverse_step", "pressure_coupling", "friction", "force_control", "target_force", "target_speed",
                  "radial_free")

    def snapshot(self) -> tuple[dict, dict]:
        """The converged state as plain data: ``(vectors, settings)``.

        Everything the next continuation step reads: the state (and the state at the base
        stress-ratio cap the next speed walk starts from, :meth:`restore_capped`), the run,
        scale, regularization in use, the control parameters and the work record so far.
        :meth:`restore` on a problem built from the same run resumes the same path.
        """
        from dataclasses import asdict

        vectors = {"state": self.state.vec.FV().NumPy().copy()}
        settings = {"run": self.run.model_dump(mode="json"), "speed_scale": self.speed_scale,
                    "regularization": self.regularization.model_dump(mode="json"),
                    "parameters": {n: getattr(self, n).Get() for n in self.PARAMETERS},
                    "record": asdict(self.record), "capped_regularization": None}
        capped = getattr(self, "_capped", None)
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
        self._capped = None
        if settings.get("capped_regularization") is not None:
            self._capped = (self.state.vec.CreateVector(), Reg.model_validate(settings["capped_regularization"]))
            self._capped[0].FV().NumPy()[:] = vectors["capped"]

    # --- outputs ----------------------------------------------------------------------------

    def force(self) -> float:
        """``F/(P_a D)`` along the load direction: the constraint force ``-int lam (n.e_F) ds``."""
        from ngsolve import Integrate

        st = self.state
        c = st.components
        applied = self.applied_force_density(c[U], c[LAM_C], self.intruder_velocity(c[SPEED], c[RADIAL]))
        return Integrate(applied, self.mesh, definedon=self.mesh.Boundaries("intruder")) / self.run.geometry.diameter

    def forces(self) -> dict[str, float]:
        """Applied force along the load direction, ``F/(P_a D)``, computed three ways.

        ``multiplier``: ``-int lam (n.e_F) ds`` (the constraint force, the reported value);
        ``residual``: the momentum residual tested with the lift of ``e_F`` on the intruder
        (variationally consistent); ``traction``: ``-int (sigma n).e_F ds`` from the fields.
        """
        from ngsolve import BND, BilinearForm, GridFunction

        D, m, st = self.run.geometry.diameter, self.mesh, self.state
        e = self.load_direction
        gamma = m.Boundaries("intruder")
        law = self.law()
        (u, _, G, *_), (w, *_) = trial, test = self.space.TnT()
        a = BilinearForm(self.space)
        a += forms.momentum(law, u, self.bed_pressure(trial), G, w)
        res = st.vec.CreateVector()
        a.Apply(st.vec, res)
        lift = GridFunction(self.space)
        lift.components[U].Set(e, BND, definedon=gamma)
        f_res = float(np.dot(res.FV().NumPy(), lift.vec.FV().NumPy()))
        f_trac = self._traction_force(law)
        return {"multiplier": self.force(), "residual": f_res / D, "traction": f_trac / D}

    def _traction_force(self, law, points: int = 1440) -> float:
        """``-int (sigma n).e_F ds`` by the trapezoid rule on the circle, fields evaluated
        ``1e-3 D/2`` into the granular material: the curved elements approximate the circle
        only to ~1e-5 d, and a point on the wrong side would see the rigid disc (no stress)."""
        from ngsolve import Id, Sym, grad

        a = self.run.geometry.diameter / 2
        theta = np.linspace(0, 2 * np.pi, points, endpoint=False)
        nx, ny = np.cos(theta), np.sin(theta)
        cx, cy = self.centre
        pts = self.mesh(cx + a * (1 + 1e-3) * nx, cy + a * (1 + 1e-3) * ny)
        u, P, G = self.velocity, self.pressure, self.scaled_fluidity
        sigma = -P * Id(2) + 2 * law.viscosity(u, P, G) * Sym(grad(u))
        s = np.asarray(sigma(pts)).reshape(points, 2, 2)
        traction_y = s[:, 1, 0] * nx + s[:, 1, 1] * ny  # (sigma n) . e_y ; e_F = -sense e_y
        return self.sense * float(np.sum(traction_y) * a * 2 * np.pi / points)

    def intruder_speed(self) -> float:
        """Normalized intruder speed, signed along the wall's direction of motion."""
        return -float(self.state.components[SPEED].vec[0]) * self.speed_scale

    def fluidity_at_intruder(self) -> float:
        """Normalized fluidity at the intruder centre (a meshed disc) or mean on its boundary."""
        from ngsolve import Integrate

        G = self.state.components[G_]
        if self.meshed_disc:
            return float(G(self.mesh(*self.centre))) * self.speed_scale
        mean = Integrate(G, self.mesh, definedon=self.mesh.Boundaries("intruder")) / self.intruder_length
        return float(mean) * self.speed_scale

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

    def radial_profile(self, n: int = 401) -> dict[str, np.ndarray]:
        """Fluidity and ``mu`` on the radial line from the inner wall through the intruder centre."""
        g = self.run.geometry
        r = np.linspace(g.inner_radius, g.outer_radius, n)
        zero = np.zeros_like(r)
        fl = self.sample(self.state.components[G_], r, zero, inside=True) * self.speed_scale
        mu = self.sample(self.law().stress_ratio(self.velocity, self.scaled_fluidity), r, zero)
        return {"r_over_d": r, "fluidity": fl, "stress_ratio": mu}

    def near_field(self, half_width: float = 4.0, n: int = 121) -> dict[str, np.ndarray]:
        """``mu`` on an ``n x n`` grid of the square ``c +- half_width`` (NaN inside the disc)."""
        cx, cy = self.centre
        xs = np.linspace(cx - half_width, cx + half_width, n)
        ys = np.linspace(cy - half_width, cy + half_width, n)
        X, Y = np.meshgrid(xs, ys)
        mu = self.sample(self.law().stress_ratio(self.velocity, self.scaled_fluidity), X, Y)
        return {"x_over_d": X.ravel() - cx, "y_over_d": Y.ravel() - cy, "stress_ratio": mu}

    def _sample_points(self) -> np.ndarray:
        if getattr(self, "_samples", None) is None:
            m = self.mesh
            verts = np.array([v.point for v in m.vertices])
            centres = np.array([np.mean([m[v].point for v in el.vertices], axis=0) for el in m.Elements()])
            pts = np.vstack([verts, centres])
            cx, cy = self.centre
            outside = (pts[:, 0] - cx) ** 2 + (pts[:, 1] - cy) ** 2 > (self.run.geometry.diameter / 2) ** 2 * (1 + 1e-6)
            self._samples = pts[outside]
        return self._samples

    def extremes(self) -> dict[str, float]:
        """Largest stress ratio (to show the cap is inactive) and smallest pressure.

        ``mu`` is sampled at the vertices and element centres of the granular region.
        """
        m = self.mesh
        pts = self._sample_points()
        law = self.law()
        mu = np.asarray(law.stress_ratio(self.velocity, self.scaled_fluidity)(m(pts[:, 0], pts[:, 1]))).ravel()
        p = self.state.vec.FV().NumPy()[self.pressure_dofs()]
        return {"max_stress_ratio": float(np.nanmax(mu)), "min_pressure": float(p.min())}


def _walk(problem: IntruderProblem, set_parameter, start: float, stop: float, step: float, min_step: float,
          label, initial_step: float | None = None, predictor: bool = False) -> NewtonRecord:
    """Continue the converged state from ``start`` to ``stop`` in one parameter
    (:func:`follow_path`): ``set_parameter(s)`` puts the problem at ``s``, then Newton on the
    steady system. The work is added to ``problem.record`` (what results report)."""
    from .continuation import follow_path

    def at(s):
        set_parameter(s)
        return problem.newton(problem.form()).solve(label=label(s))

    rec = follow_path(at, problem.state, start, stop, step, min_step, problem.log, initial_step, predictor)
    problem.record.merge(rec)
    return rec


def walk_force(problem: IntruderProblem, force_over_PaD: float, first_step: float = 0.5,
               initial_step: float | None = None) -> NewtonRecord:
    """Force control: continue the current state to ``F/(P_a D)`` = ``force_over_PaD``.

    Starts with a solve at the present target force; steps are at most ``first_step`` in
    ``F/(P_a D)`` (the first one ``initial_step`` if given), halved on failure down to 1/64
    of ``first_step``.
    """
    D = problem.run.geometry.diameter
    current = problem.target_force.Get() / D if problem.force_control.Get() else 0.0
    return _walk(problem, problem.set_force, current, force_over_PaD, first_step, first_step / 64,
                 lambda f: f"F/(P_a D)={f:.4g}", initial_step, problem.force_predictor)


def walk_force_by_speed(problem: IntruderProblem, force_over_PaD: float, decades_per_step: float = 0.5,
                        close: float = 0.05, max_steps: int = 12) -> NewtonRecord:
    """Force control across the stiff stretch near and above ``F_c``, where a few per cent in
    ``F`` move the creep speed by decades and Newton in ``F`` stalls: the speed is walked
    instead (speed control, the force free). Secant steps in ``log10 V`` on the creep curve
    ``F(V)`` (monotone there), each at most ``decades_per_step`` and each continued from the
    last converged state, until the next secant step would be shorter than ``close`` decades
    (or ``F`` is within 1e-3 of the target); then force control at the target from there. (A
    1 % force tolerance left 40 % in ``V`` to the force-controlled Newton near ``F_c``, where
    ``F(V)`` is flat: 11 damped iterations.)

    Falls back to :func:`walk_force` if the intruder does not move along the load.
    """
    from .continuation import follow_path

    along = problem.state.components[SPEED].vec[0] * problem.speed_scale  # speed along e_F
    if along <= 0:
        return walk_force(problem, force_over_PaD)
    rec = NewtonRecord()

    def at(log_v):
        problem.set_speed(10.0**log_v)
        return problem.newton(problem.form()).solve(label=f"V={10.0**log_v:.3g} (speed control)")

    target, x = force_over_PaD, float(np.log10(along))
    rec.merge(at(x))
    f, slope = problem.forces()["multiplier"], None
    for _ in range(max_steps):
        if abs(f - target) <= 1e-3 * abs(target):
            break
        probe = np.sign(target - f) * decades_per_step / 2
        dx = probe if slope is None or slope <= 0 else float(np.clip(slope * (target - f), -decades_per_step,
                                                                     decades_per_step))
        if dx != probe and abs(dx) < close:
            break
        rec.merge(follow_path(at, problem.state, x, x + dx, decades_per_step, decades_per_step / 32, problem.log))
        f_new = problem.forces()["multiplier"]
        slope = dx / (f_new - f) if f_new != f else None
        x, f = x + dx, f_new
    problem.set_force(target)
    rec.merge(problem.newton(problem.form()).solve(label=f"F/(P_a D)={target:.4g}"))
    problem.record.merge(rec)
    return rec


def walk_wall_speed(problem: IntruderProblem, wall_speed: float, max_decades_per_step: float = 0.5) -> NewtonRecord:
    """Creep at fixed force: continue a converged state to the wall speed ``wall_speed`` in
    ``log10 W`` (scale ``S = W``; the scaled fields of the last state are the predictor)."""

    def set_wall_speed(log_w):
        w = 10.0**log_w
        problem.run = problem.run.model_copy(update={"wall_speed": w})
        problem.set_scale(w)

    return _walk(problem, set_wall_speed, np.log10(problem.run.wall_speed), np.log10(wall_speed),
                 max_decades_per_step, 1 / 64, lambda e: f"W={10.0**e:.3g}")


def walk_speed(problem: IntruderProblem, speed: float, max_decades_per_step: float = 0.5) -> NewtonRecord:
    """Speed control: continue a converged drag state to ``speed`` in ``log10 V``, adaptively.

    The scaled fields (``u = v/V``, ``G = g/V``) of the last converged speed are the
    predictor (at the base stress-ratio cap, :meth:`IntruderProblem.restore_capped`); a failed
    step is halved. The stress-ratio cap is then released if it binds.
    """
    problem.restore_capped()

    def set_speed(log_v):
        v = 10.0**log_v
        problem.set_scale(v)
        problem.set_speed(v)

    current = np.log10(problem.target_speed.Get() * problem.speed_scale)
    rec = _walk(problem, set_speed, current, np.log10(speed), max_decades_per_step, 1 / 64,
                lambda e: f"V={10.0**e:.3g}")
    released = problem.release_cap()
    problem.record.merge(released)
    rec.merge(released)
    return rec
