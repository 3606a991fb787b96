"""The configuration schema: every run is described by one validated pydantic record.

All lengths are in grain diameters ``d``, stresses in ``P_a``, speeds in ``sqrt(P_a/rho_s)``
(see :mod:`ngf.units`). Field descriptions state units and allowed ranges; a value outside
its range is reported by :func:`validate` as one :class:`~ngf.errors.InputError` that names
the field.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_serializer, model_validator
from pydantic_core import PydanticCustomError

from .errors import InputError
from .model import Material

_STRICT = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

ElementName = Annotated[Literal["p2", "q1"], Field(
    description="finite element of the planar solvers: p2 = Taylor-Hood P2/P1 velocity-pressure with P2 fluidity on "
    "curved triangles; q1 = the paper's bilinear quadrilaterals (straight edges), mean-dilatation (P0) pressure, "
    "bilinear fluidity (ngf.fem.elements)")]



class _ElementChoice(BaseModel):
    """A run with an ``element`` field whose default (``p2``) is left out of its dumps, so that
    the configurations, hashes (checkpoints, caches, sweep keys) and ``result.json`` of every
    P2/P1 run are what they were before the field existed."""

    @model_serializer(mode="wrap")
    def _without_default_element(self, handler):
        data = handler(self)
        if isinstance(data, dict) and data.get("element") == "p2":
            data.pop("element")
        return data


MIN_ELEMENTS_AROUND_INTRUDER = 16  # pi D / intruder_size: fewer cannot resolve the surface flow


def out_of_range(field: str, value, allowed: str) -> PydanticCustomError:
    """A cross-field violation that names its ``field`` (relative to the model raising it).

    Raised from a model validator; :func:`validate` turns it into the line
    ``<model>.<field> = <value> is not allowed: <allowed>``.
    """
    return PydanticCustomError("out_of_range", "{field} = {value} is not allowed: {allowed}",
                               {"field": field, "value": value, "allowed": allowed})


class AnnulusGeometry(BaseModel):
    """Planar annulus with rough walls at ``R_i`` (turning) and ``R_o`` (at rest, confining)."""

    model_config = _STRICT
    inner_radius: float = Field(60.0, gt=0, description="R_i / d, > 0")
    outer_radius: float = Field(180.0, gt=0, description="R_o / d, >= R_i + 4")

    @model_validator(mode="after")
    def _gap(self):
        if not self.outer_radius >= self.inner_radius + 4.0:
            raise out_of_range("outer_radius", self.outer_radius,
                               f">= inner_radius + 4 = {self.inner_radius + 4:g} (R_o/d, a gap of at least 4 d)")
        return self


class MeshSettings(BaseModel):
    """Graded unstructured triangulation: fine at the turning wall, coarse at the outer wall."""

    model_config = _STRICT
    wall_size: float = Field(0.2, gt=0.005, le=5, description="element size at the inner wall [d], in (0.005, 5]")
    outer_size: float = Field(4.0, gt=0.05, le=50, description="element size far from the inner wall [d], in (0.05, 50]")
    grading: float = Field(0.25, gt=0.02, le=1, description="Netgen size grading (growth rate), in (0.02, 1]")
    curve_order: int = Field(3, ge=1, le=6, description="polynomial order of the curved boundary, 1..6")


MESH_PRESETS: dict[str, MeshSettings] = {
    "coarse": MeshSettings(wall_size=0.4, outer_size=6.0),
    "default": MeshSettings(wall_size=0.2, outer_size=4.0),
    "fine": MeshSettings(wall_size=0.1, outer_size=3.0),
}


class Regularization(BaseModel):
    """Explicit regularizations of the 2D Newton solver.

    The two floors are *relative to the speed scale* ``S`` of the run (the wall speed
    ``Omega R_i``, or the intruder speed when the wall is at rest): ``g_min`` is in units of
    ``S/d``, so that a run's scaled problem does not change with its driving rate except
    through the local source. (At wall speed 1e-5 the default ``g_min = 1e-7`` is 1e-12 in
    natural units.)

    * ``fluidity_floor`` ``g_min``: the viscosity and stress ratio use
      ``g_eff = g_min + (g + sqrt(g^2 + g_min^2))/2`` so that ``P/g`` stays finite where the
      fluidity decays to nothing (it falls ~14 decades across the default annulus).
    * ``pressure_floor`` ``P_min``: the same smooth floor on ``P`` inside ``P/g`` and
      ``sqrt(P)``, which keeps the Jacobian definite if a Newton iterate overshoots.
    * ``smoothing`` ``w``: ``|mu - mu_s| -> sqrt((mu-mu_s)^2 + w^2)`` and
      ``H(x) x^2 -> ((x + sqrt(x^2 + w^2))/2)^2`` in the fluidity equation.
    * ``strain_rate_floor``: ``gamma_dot = sqrt(2 D:D + floor^2)``, keeping the derivative
      finite at rest.
    * ``stress_ratio_cap``: the flow rule uses ``max(g_eff, gamma_dot/mu_cap)`` so that Newton
      iterates never reach the stress ratios at which the pressure-dependent viscosity makes
      the momentum balance non-elliptic; inactive (and reported so) at converged states.

    Halving or doubling each must not move the results (``tests/test_annular2d.py``).
    """

    model_config = _STRICT
    fluidity_floor: float = Field(1e-7, gt=0, le=1e-2, description="g_min d/S (relative to the speed scale S), in (0, 0.01]")
    pressure_floor: float = Field(1e-6, gt=0, lt=1e-1, description="P_min [P_a], in (0, 0.1)")
    smoothing: float = Field(1e-5, gt=0, lt=1e-2, description="smoothing width of |mu - mu_s|, in (0, 0.01)")
    strain_rate_floor: float = Field(1e-13, gt=0, le=1e-4, description="gamma_dot floor d/S (relative to the speed scale S), in (0, 1e-4]")
    # bounded below by the run's own material.mu_s (_check_cap), not by the default mu_s here
    stress_ratio_cap: float = Field(0.6, gt=0, le=5, description="cap on mu = gamma_dot/g in the flow rule, in "
                                    "(material.mu_s, 5]; must be inactive at converged states")

    def scaled(self, factor: float) -> "Regularization":
        """All floors and widths multiplied by ``factor`` (for independence studies).

        The stress-ratio cap is not a width; it is varied separately.
        """
        data = {k: v * factor for k, v in self.model_dump().items() if k != "stress_ratio_cap"}
        return Regularization(**data, stress_ratio_cap=self.stress_ratio_cap)


class SolverSettings(BaseModel):
    """Newton iteration controls."""

    model_config = _STRICT
    tolerance: float = Field(1e-9, gt=0, lt=1e-2, description="scaled residual tolerance, in (0, 0.01)")
    max_iterations: int = Field(30, ge=1, le=500, description="Newton iterations per solve, 1..500")
    linear_solver: Literal["auto", "pardiso", "umfpack", "sparsecholesky"] = Field(
        "auto", description="sparse direct solver for the Newton Jacobian: auto = pardiso (MKL) when the mkl "
        "package is installed, else umfpack; sparsecholesky assumes a symmetric matrix (wrong for ours)"
    )
    min_step: float = Field(1.0 / 64, gt=0, le=1, description="smallest line-search step, in (0, 1]")
    reuse_pattern: bool = Field(
        True, description="re-use the symbolic factorization of the last Jacobian with the same sparsity pattern"
    )
    path_tolerance: float | None = Field(
        1e-3, gt=0, lt=1e-2, description="scaled residual tolerance of the force-free start and the intermediate "
        "steps of a force walk (states that only start the next step; the target is always solved to tolerance); "
        "none: every step to tolerance. A cold creep solve of the paper case: 54 Newton steps with none, 31 at "
        "1e-4, 21 at 1e-3, the same V_c to 4e-11 and 1.4e-10 (docs/benchmarks.md)"
    )
    krylov: bool = Field(
        False, description="Newton directions by GMRES preconditioned with the last factorization of the same "
        "Jacobian pattern, refactorizing only when GMRES does not reach its forcing term (ngf.fem.krylov); "
        "13 instead of 31 factorizations in a cold creep solve, the same V_c to 1.3e-9, no wall-time gain "
        "measured (docs/benchmarks.md): opt-in"
    )
    krylov_iterations: int = Field(4, ge=1, le=100, description="GMRES iterations before refactorizing, 1..100")
    native_code: bool = Field(
        True, description="the integrands of the steady intruder and of the time step also compiled to machine code "
        "(NGSolve realcompile, C++ compiler ngscxx) on meshes of 100k unknowns or more, in the background while the "
        "first steps run on the expression program; where no compiler is found, the expression program only. The "
        "same results; measured in docs/benchmarks.md"
    )
    progress: bool = Field(True, description="print one line per Newton iteration")

    @model_serializer(mode="wrap")
    def _without_default_native_code(self, handler):
        """``native_code`` at its default is left out of dumps: it changes no result, and every
        hash (checkpoints, caches, sweep keys) stays what it was before the field existed."""
        data = handler(self)
        if isinstance(data, dict) and data.get("native_code") is True:
            data.pop("native_code")
        return data


STANDARD_GRAVITY = 9.80665  # m/s^2


class AxisymmetricCell(BaseModel):
    """The annular cell of ``dim = "axisym"``: height and gravity (the radii are the geometry's).

    Gravity is the body force ``-rho_s g e_z``; in normalized units its density is the
    number ``Bo = rho_s g d / P_a`` (from the material's dimensional ``rho_s``, ``d``,
    ``P_a``: 0.024 for the default glass beads). The outer wall's mean pressure is ``P_a``.
    The bottom is a frictionless wall (no normal flow, no shear traction); the top either a
    frictionless lid, or a traction-free surface (then no confining pressure: ``P`` is
    hydrostatic from 0 at the top, still in units of ``P_a``, which is then only a unit).
    """

    model_config = _STRICT
    height: float = Field(4.0, gt=0, le=1e4, description="H/d (--H), the height of the cell, in (0, 1e4]")
    gravity: Literal["on", "off"] = Field("off", description="on: body force -rho_s g e_z; off: none (--gravity)")
    acceleration: float = Field(STANDARD_GRAVITY, gt=0, le=1e3,
                                description="g [m/s^2] when gravity is on, in (0, 1000]")
    top: Literal["frictionless", "free"] = Field(
        "frictionless", description="frictionless: a lid (no normal flow, no shear traction; the outer wall's mean "
        "pressure is P_a); free: a traction-free surface where P -> 0 (needs gravity on) (--top)")

    @model_validator(mode="after")
    def _free_surface_needs_gravity(self):
        if self.top == "free" and self.gravity != "on":
            raise out_of_range("top", self.top, "frictionless without gravity (a free surface needs gravity on "
                               "to set the pressure)")
        return self

    def weight(self, material: Material) -> float:
        """``Bo = rho_s g d / P_a`` if gravity is on, else 0."""
        return material.rho_s * self.acceleration * material.d / material.P_a if self.gravity == "on" else 0.0


class AnnularRun(_ElementChoice):
    """Steady annular shear without intruder (paper Fig. S1)."""

    model_config = _STRICT
    wall_speed: float = Field(1e-5, gt=0, le=1, description="Omega R_i sqrt(rho_s/P_a), in (0, 1]")
    dim: Literal[1, 2, "axisym"] = Field(2, description="1: axisymmetric solver, 2: plane-strain finite elements, "
                                         "axisym: finite elements on the (r, z) half-plane of the cell of height "
                                         "axisym.height")
    axisym: AxisymmetricCell = AxisymmetricCell()
    element: ElementName = "p2"
    material: Material = Material()
    geometry: AnnulusGeometry = AnnulusGeometry()
    mesh: MeshSettings = MESH_PRESETS["default"]
    mesh_preset: str | None = Field("default", description="name of the mesh preset used, if any")
    regularization: Regularization = Regularization()
    solver: SolverSettings = SolverSettings()

    @model_validator(mode="after")
    def _cap_above_yield(self):
        return _check_cap(self)

    @model_validator(mode="after")
    def _element_planar(self):
        if self.element != "p2" and self.dim != 2:
            raise out_of_range("element", self.element, f"p2 with dim = {self.dim} (q1 is the planar solver's, dim = 2)")
        return self


class SplitBottomCell(BaseModel):
    """The split-bottom cell (:mod:`ngf.fem.split_bottom`): a cylinder of radius ``R``
    filled to ``H``, free surface on top, the rough bottom split at ``R_s``.

    Lengths in ``d``. Defaults: the cell of Fenistein & van Hecke (Nature 425, 256, 2003;
    PRL 92, 094301, 2004), outer cylinder ``R_o = 105 mm``, split ``R_s = 85 mm``, here with
    ``d = 1 mm`` (their inner cylinder, 65 mm, is left out: the container is a plain
    cylinder, as in the issue).
    """

    model_config = _STRICT
    radius: float = Field(105.0, gt=0, le=2000, description="R/d (--R), the container radius, in (0, 2000]")
    split_radius: float = Field(85.0, gt=0, description="R_s/d (--R-s), the split of the bottom, in (0, R)")
    height: float = Field(30.0, gt=0, le=2000, description="H/d (--H), the filling height, in (0, 2000]")
    split_width: float = Field(1.0, gt=0, le=20, description="w/d: the bottom's speed steps as "
                               "(1 + tanh((r - R_s)/w))/2, in (0, 20] and at most min(R_s, R - R_s)/4")
    turning: Literal["outer", "inner"] = Field(
        "outer", description="outer: the side wall and the bottom ring r > R_s turn, the disc r < R_s is at rest "
        "(Fenistein & van Hecke); inner: the disc turns, ring and wall at rest (--turning)")

    @model_validator(mode="after")
    def _split_inside(self):
        if not self.split_radius < self.radius:
            raise out_of_range("split_radius", self.split_radius, f"< radius = {self.radius:g} (R_s in (0, R))")
        room = min(self.split_radius, self.radius - self.split_radius) / 4
        if not self.split_width <= room:
            raise out_of_range("split_width", self.split_width,
                               f"<= min(R_s, R - R_s)/4 = {room:g} (the smoothed step must fit on the bottom)")
        return self


class SplitBottomMesh(BaseModel):
    """Structured quadrilaterals on the meridian half-plane ``0 < r < R, 0 < z < H``: ``size``
    across the cell, ``split_size`` within ``band`` of ``R_s`` (radially)."""

    model_config = _STRICT
    size: float = Field(1.0, gt=0.05, le=10, description="element size [d], in (0.05, 10]")
    split_size: float = Field(0.5, gt=0.05, le=10, description="radial element size within band of R_s [d], "
                              "in (0.05, 10], at most size")
    band: float = Field(3.0, ge=0, le=100, description="half-width of the refined radial band around R_s [d], in [0, 100]")

    @model_validator(mode="after")
    def _sizes(self):
        if not self.split_size <= self.size:
            raise out_of_range("split_size", self.split_size, f"<= size = {self.size:g}")
        return self


SPLIT_BOTTOM_MESH_PRESETS: dict[str, SplitBottomMesh] = {
    "coarse": SplitBottomMesh(size=2.0, split_size=1.0),
    "default": SplitBottomMesh(size=1.0, split_size=0.5),
    "fine": SplitBottomMesh(size=0.5, split_size=0.25),
}


SPLIT_BOTTOM_MATERIAL = Material(A=0.48)  # glass beads in 3D (Henann & Kamrin 2013)


class SplitBottomRun(BaseModel):
    """Steady flow in the split-bottom cell under gravity (``ngf split-bottom``).

    Units: lengths in ``d``, stresses in ``rho_s g d`` (so the gravity number
    ``Bo = rho_s g d / P_a`` is 1: the material's ``d``, ``rho_s``, ``P_a`` do not enter),
    speeds in ``sqrt(g d)``, fluidity in ``sqrt(g/d)``. ``wall_speed`` is ``Omega R``: the
    speed of the side wall when it turns (``turning = "outer"``), the speed the turning disc
    would have at ``r = R`` otherwise. Material defaults: glass beads in 3D, ``A = 0.48``,
    ``mu_s = 0.3819``, ``b = 0.9377`` (Henann & Kamrin, PNAS 110, 6730, 2013).
    """

    model_config = _STRICT
    wall_speed: float = Field(1e-2, gt=0, le=1, description="Omega R / sqrt(g d) (--wall-speed), in (0, 1]")
    cell: SplitBottomCell = SplitBottomCell()
    material: Material = SPLIT_BOTTOM_MATERIAL
    mesh: SplitBottomMesh = SPLIT_BOTTOM_MESH_PRESETS["default"]
    mesh_preset: str | None = Field("default", description="name of the mesh preset used, if any")
    regularization: Regularization = Regularization()
    solver: SolverSettings = SolverSettings()

    @field_validator("material", mode="before")
    @classmethod
    def _three_dimensional_amplitude(cls, value):
        """A material table without ``A`` gets the 3D ``A = 0.48``, not the plane's 1.8."""
        return {"A": SPLIT_BOTTOM_MATERIAL.A, **value} if isinstance(value, dict) else value

    @model_validator(mode="after")
    def _cap_above_yield(self):
        return _check_cap(self)


class InclineSolver(BaseModel):
    """The depth solver of ``ngf incline`` (:mod:`ngf.incline`): Chebyshev collocation on
    pieces graded toward the base and the free surface, MINPACK's hybrj on the collocation
    residual for the dynamic law (the steady law is linear: one sparse solve)."""

    model_config = _STRICT
    points: int = Field(32, ge=8, le=256, description="Chebyshev points per piece, 8..256")
    pressure_floor: float = Field(1e-6, gt=0, lt=1e-1, description="P_min [rho_s g d]: P_eff = P_min + (P + "
                                  "sqrt(P^2 + P_min^2))/2 inside sqrt(P) at the free surface, in (0, 0.1)")
    tolerance: float = Field(1e-10, gt=0, lt=1e-2, description="scaled residual tolerance, in (0, 0.01)")


INCLINE_MATERIAL = SPLIT_BOTTOM_MATERIAL  # glass beads in 3D: A = 0.48 (Kamrin & Henann 2015 use this calibration)


class InclineRun(BaseModel):
    """Steady fully developed flow of a layer of thickness ``H`` down a rough incline at
    ``theta`` (``ngf incline``), periodic along the slope, free surface on top.

    Units: lengths in ``d``, stresses in ``rho_s g d`` (the bulk density taken as ``rho_s``,
    as in the split-bottom cell), speeds in ``sqrt(g d)``, fluidity in ``sqrt(g/d)``. Material
    defaults: glass beads in 3D, ``A = 0.48``, ``mu_s = 0.3819``, ``b = 0.9377``.
    """

    model_config = _STRICT
    height: float = Field(20.0, gt=0, le=1e4, description="H/d (--H), the layer thickness, in (0, 1e4]")
    theta_deg: float = Field(25.0, gt=0, lt=90, description="theta (--theta), the incline angle in degrees, in (0, 90)")
    fluidity_law: Literal["dynamic", "steady"] = Field(
        "dynamic", description="dynamic: steady states of the dynamic NGF form, A^2 g'' = (mu_s - mu) g + b mu g^2/sqrt(P) "
        "(rest is a solution; Kamrin & Henann 2015); steady: SPEC's A^2 g'' = |mu - mu_s| (g - g_loc) (no stopping "
        "height: flows at every H above theta_s) (--fluidity-law)")
    base_fluidity: Literal["zero", "zero_flux"] = Field(
        "zero", description="fluidity at the rough base: zero (g = 0) or zero_flux (g' = 0); the free surface has zero "
        "flux (--base-fluidity)")
    material: Material = INCLINE_MATERIAL
    solver: InclineSolver = InclineSolver()

    @field_validator("material", mode="before")
    @classmethod
    def _three_dimensional_amplitude(cls, value):
        """A material table without ``A`` gets the 3D ``A = 0.48``."""
        return {"A": INCLINE_MATERIAL.A, **value} if isinstance(value, dict) else value


def _check_cap(run):
    """The stress-ratio cap of the finite-element flow rule must lie above the material's ``mu_s``."""
    if getattr(run, "dim", 2) != 1 and not run.regularization.stress_ratio_cap > run.material.mu_s:
        raise out_of_range("regularization.stress_ratio_cap", run.regularization.stress_ratio_cap,
                           f"> material.mu_s = {run.material.mu_s:g}")
    return run


class IntruderGeometry(AnnulusGeometry):
    """The annulus with a rigid, frictionless circular intruder centred ``L`` from the inner wall."""

    distance: float = Field(24.0, gt=0, description="L/d: inner wall to intruder centre")
    diameter: float = Field(2.0, gt=0, description="D/d, > 0")

    @model_validator(mode="after")
    def _inside(self):
        gap = 2.0  # clear granular layer (in d) required between intruder and each wall
        inner_gap = self.distance - self.diameter / 2
        outer_gap = self.outer_radius - (self.inner_radius + self.distance + self.diameter / 2)
        if inner_gap < gap or outer_gap < gap:
            lo = gap + self.diameter / 2
            hi = self.outer_radius - self.inner_radius - gap - self.diameter / 2
            allowed = (f"{lo:g} <= L <= {hi:g} for D = {self.diameter:g} in this annulus (a clear layer of "
                       f"{gap:g} d between the intruder and each wall)" if lo <= hi else
                       f"none: D = {self.diameter:g} does not fit between the walls with {gap:g} d to spare")
            raise out_of_range("distance", self.distance, allowed)
        return self


class IntruderMesh(MeshSettings):
    """Mesh settings with the intruder's boundary element size."""

    intruder_size: float = Field(0.2, gt=0.01, le=1, description="element size on the intruder boundary [d], in (0.01, 1]")


INTRUDER_MESH_PRESETS: dict[str, IntruderMesh] = {
    "coarse": IntruderMesh(intruder_size=0.23, wall_size=0.3, outer_size=5.0),
    # 0.1 d on the intruder (SPEC §6: 0.05-0.1 d): at 0.2 d the L/d = 34 creep force path
    # stalls where a yielded patch appears on the surface (docs/intruder.md); +2.6 % elements.
    # fine: 0.07 d (at 0.05 d the cold drag start at beta = 0 stalls, residual 11.5)
    "default": IntruderMesh(intruder_size=0.1, wall_size=0.2, outer_size=4.0),
    "fine": IntruderMesh(intruder_size=0.07, wall_size=0.15, outer_size=3.0),
}


INTRUDER_REGULARIZATION = Regularization(fluidity_floor=1e-4, strain_rate_floor=1e-6)
# Creep (inner wall turning, floors relative to the wall speed): the fluidity is positive
# everywhere (1D: g/W = 4e-3 at L = 24, 2e-7 at 60 d from the wall), so the annular floors.
CREEP_REGULARIZATION = Regularization()


class IntruderRun(_ElementChoice):
    """Intruder drag or creep: speed control (``speed``, the wall at rest) or force control
    (``force``: creep with the wall turning, or drag with it at rest, :func:`ngf.api.run_intruder`).

    ``speed`` is ``|V| sqrt(rho_s/P_a)``, ``force`` is ``F/(P_a D)``; both act against the
    inner wall's motion (the paper's set-up), so the reported ``intruder_speed`` (signed along
    the wall's direction) is negative.
    """

    model_config = _STRICT
    speed: float | None = Field(None, gt=0, le=1, description="V sqrt(rho_s/P_a), in (0, 1]")
    force: float | None = Field(None, ge=0, le=50, description="F/(P_a D), in [0, 50] (0: the force-free intruder, "
                                "carried by the flow when the wall turns, at rest when it does not)")
    wall_speed: float = Field(0.0, ge=0, le=1, description="Omega R_i sqrt(rho_s/P_a), in [0, 1]")
    intruder_fluidity: Literal["filled", "neumann", "material"] = Field(
        "filled", description="the disc: filled (rigid, fluidity solved inside; ngf's default), neumann (a hole, "
        "zero fluidity flux on its boundary) or material (meshed as granular material behind the ring that "
        "carries the normal constraint, the paper's supplement)"
    )
    sense: Literal[1, -1] = Field(
        1, description="1: the inner wall turns counter-clockwise, the load points clockwise (the paper); "
        "-1: both reversed (the mirror image; intruder_speed, along the wall's motion, is unchanged)"
    )
    element: ElementName = "p2"
    material: Material = Material()
    geometry: IntruderGeometry = IntruderGeometry()
    mesh: IntruderMesh = INTRUDER_MESH_PRESETS["default"]
    mesh_preset: str | None = Field("default", description="name of the mesh preset used, if any")
    regularization: Regularization = Field(
        INTRUDER_REGULARIZATION,
        description="intruder runs: floors relative to the speed scale (1e-4: the drag force "
        "changes by 0.1% from 1e-3; cold solves start at 1e-3 and continue down)",
    )
    solver: SolverSettings = SolverSettings()

    @model_validator(mode="after")
    def _control(self):
        """Drag: the wall at rest, the speed or the force given; creep: the wall turning, the
        force given (speed control with a turning wall is refused)."""
        if (self.speed is None) == (self.force is None):
            raise out_of_range("speed", self.speed, "give exactly one of speed (V sqrt(rho_s/P_a)) or force (F/(P_a D))")
        if self.speed is not None and self.wall_speed != 0:
            raise out_of_range("wall_speed", self.wall_speed, "0 with speed control (drag); a turning wall needs force control")
        return self

    @model_validator(mode="after")
    def _resolved(self):
        """At least MIN_ELEMENTS_AROUND_INTRUDER elements on the intruder circumference."""
        largest = math.pi * self.geometry.diameter / MIN_ELEMENTS_AROUND_INTRUDER
        if self.mesh.intruder_size > largest:
            raise out_of_range("mesh.intruder_size", self.mesh.intruder_size,
                               f"<= pi D/{MIN_ELEMENTS_AROUND_INTRUDER} = {largest:.3g} d for D = "
                               f"{self.geometry.diameter:g} (at least {MIN_ELEMENTS_AROUND_INTRUDER} elements around the intruder)")
        return self

    @model_validator(mode="after")
    def _cap_above_yield(self):
        return _check_cap(self)


class TimeStepping(BaseModel):
    """The elasto-viscoplastic law and its implicit time steps (the paper's route, SPEC §7).

    Moduli in ``P_a`` (the public decks' ratios by default: ``G/P = 5e4``, ``K/P = 2e5``).
    Steps are measured in travel of the reference speed ``S`` (the intruder speed in drag,
    the wall speed otherwise): ``h = S dt`` in ``d``.
    """

    model_config = _STRICT
    shear_modulus: float = Field(5e4, gt=10, le=1e9, description="G/P_a, in (10, 1e9]")
    bulk_modulus: float = Field(2e5, gt=10, le=1e10, description="K/P_a, in (10, 1e10]")
    initial_state: Literal["uniform", "compressed"] = Field(
        "uniform", description="uniform: at rest under P_a (S = 0); compressed: P_a applied elastically to a "
        "stress-free bed in one increment, as the public decks do")
    first_step: float = Field(1e-7, gt=0, le=1, description="first step, travel S dt in d, in (0, 1]")
    max_step: float = Field(1.0, gt=0, le=1e3, description="largest step, travel S dt in d, in (0, 1000]")
    step_tolerance: float = Field(1e-2, gt=0, lt=1, description="local error of the watched quantity per step, in (0, 1)")
    steady_tolerance: float | None = Field(
        1e-4, gt=0, lt=1, description="stop when the watched quantity changed by less than this (relative) over "
        "the last doubling of time, in (0, 1); none: run the whole duration")
    fluidity_time: float = Field(
        0.0, ge=0, le=1e12, description="t0 of the dynamic fluidity equation t0 dg/dt = A^2 lap g - |mu - mu_s| "
        "(g - g_loc), in d sqrt(rho_s/P_a), in [0, 1e12]; 0: the paper's steady fluidity equation")

    @model_validator(mode="after")
    def _steps(self):
        if not self.max_step >= self.first_step:
            raise out_of_range("max_step", self.max_step, f">= first_step = {self.first_step:g}")
        return self


class TransientAnnularRun(BaseModel):
    """Annular shear time-stepped from rest: the inner wall starts at ``t = 0``."""

    model_config = _STRICT
    annular: AnnularRun = AnnularRun()
    stepping: TimeStepping = TimeStepping()
    duration: float = Field(100.0, gt=0, le=1e12, description="t sqrt(P_a/rho_s)/d, in (0, 1e12]")


class TransientIntruderRun(BaseModel):
    """The intruder time-stepped through the paper's loading history.

    Drag (``intruder.speed``): the intruder moves at ``V`` from ``t = 0``, the wall at rest,
    until the force is steady or the intruder has travelled ``travel``. Creep
    (``intruder.force`` with a wall speed): the force is applied with the wall at rest (at
    once, or over the first ``ramp`` of the hold) and held until ``hold``; then the wall
    starts and the run goes on until the intruder speed is steady or the wall has travelled
    ``travel``.
    """

    model_config = _STRICT
    intruder: IntruderRun
    stepping: TimeStepping = TimeStepping()
    travel: float = Field(1e-2, gt=0, le=1e3, description="largest travel S t [d] (intruder in drag, wall in creep), in (0, 1000]")
    hold: float = Field(0.0, ge=0, le=1e12, description="creep: time the force is held with the wall at rest, "
                        "t sqrt(P_a/rho_s)/d, in [0, 1e12]")
    ramp: float = Field(0.0, ge=0, le=1e12, description="creep: the first part of the hold, over which the force "
                        "rises from 0 in RAMP_STAGES equal load steps (0: applied at once), in [0, hold]")

    @model_validator(mode="after")
    def _creep_needs_the_wall(self):
        if self.intruder.force is not None and self.intruder.wall_speed == 0:
            raise out_of_range("intruder.wall_speed", 0.0, "> 0 with force control in a time-stepped run (the creep "
                               "protocol); force control with the wall at rest is the steady ngf intruder")
        return self

    @model_validator(mode="after")
    def _element_interior(self):
        i = self.intruder
        if i.element == "q1" and i.intruder_fluidity == "material":
            raise out_of_range("intruder.element", "q1", "p2 with the granular disc in a time-stepped run: the Q1 "
                               "granular disc is verified in the steady solver only (docs/results/q1/README.md (4))")
        return self

    @model_validator(mode="after")
    def _ramp_within_the_hold(self):
        if self.ramp > self.hold:
            raise out_of_range("ramp", self.ramp, f"[0, hold = {self.hold:g}]: the force rises during the hold")
        return self

    @model_validator(mode="after")
    def _hold_only_in_creep(self):
        if self.hold and self.intruder.force is None:
            raise out_of_range("hold", self.hold, "0 in drag (speed control); the hold belongs to the creep protocol")
        return self


def mesh_preset(name: str) -> MeshSettings:
    """The named mesh preset, or an InputError listing the allowed names."""
    if name not in MESH_PRESETS:
        raise InputError("mesh", name, f"one of {', '.join(MESH_PRESETS)}")
    return MESH_PRESETS[name]


def default_regularization(wall_speed: float) -> Regularization:
    """The regularization an intruder run starts from: drag floors with the wall at rest,
    the annular ones when it turns (creep)."""
    return INTRUDER_REGULARIZATION if not wall_speed else CREEP_REGULARIZATION


class RelativeLoad(BaseModel):
    """Force control relative to the critical force: ``F = force_ratio * F_c``."""

    model_config = _STRICT
    force_ratio: float | None = Field(None, gt=0, le=20, description="F/F_c, in (0, 20]")
    critical_force: float | None = Field(None, gt=0, le=50, description="F_c/(P_a D), in (0, 50]")


class SweepHeader(BaseModel):
    """The ``[sweep]`` table of a sweep spec (:mod:`ngf.sweep.spec`): its cases are the
    ``[base]`` run with the ``[axes]`` (and ``[[zip]]``) values, each validated as a run."""

    model_config = _STRICT
    name: str = Field("sweep", min_length=1, description="label of the sweep (catalog, default --out)")
    kind: Literal["annular", "intruder", "split_bottom", "incline", "stopping_height"] = Field(
        description="what each case runs: annular, intruder, split_bottom (the split-bottom cell), incline (a flowing "
        "layer) or stopping_height (H_stop(theta) of the incline; its [base] is an incline run, height unused)")
    ladder: str | None = Field(None, description="axis walked in order with warm starts")
    figures: bool = Field(False, description="write the per-case PNG figures")
    critical_force: float | None = Field(
        None, gt=0, le=50, description="F_c/(P_a D) of the [base] configuration, in (0, 50]: a case's force_ratio "
        "(F/F_c) is its force over this F_c, and force control with the wall at rest compares against it (give it "
        "only when those cases share the base's F_c; without it they compute their own, a drag chain each)")


def sweep_runs(run: "IntruderRun", parameter: str, values) -> list["IntruderRun"]:
    """One validated run per value of ``parameter``; the first bad value is an InputError."""
    base = run.model_dump()
    return [validate(type(run), {**base, parameter: v}) for v in values]


RUN_KINDS = {"annular": AnnularRun, "intruder": IntruderRun, "split_bottom": SplitBottomRun, "incline": InclineRun}
# A sweep kind -> the run kind (schema) of its cases: the incline's stopping-height study
# sweeps incline runs.
SWEEP_KINDS = {**{k: k for k in RUN_KINDS}, "stopping_height": "incline"}
_INTRUDER_KEYS = {"speed", "force", "intruder_fluidity", "sense"}
_MESH_PRESETS = {"annular": MESH_PRESETS, "intruder": INTRUDER_MESH_PRESETS, "split_bottom": SPLIT_BOTTOM_MESH_PRESETS}


def run_kind(data: dict) -> str:
    """``annular``, ``intruder``, ``split_bottom`` or ``incline``: the ``kind`` key if given,
    else what the keys imply (a ``[cell]`` table is the split-bottom cell's, ``theta_deg``
    the incline's)."""
    if "kind" in data:
        return data["kind"]
    if "cell" in data:
        return "split_bottom"
    if "theta_deg" in data:
        return "incline"
    nested = {*data.get("geometry", {}), *data.get("mesh", {})} if all(
        isinstance(data.get(k, {}), dict) for k in ("geometry", "mesh")) else set()
    if _INTRUDER_KEYS & data.keys() or {"distance", "diameter", "intruder_size"} & nested:
        return "intruder"
    return "annular"


def read_toml(path: str | Path) -> dict:
    """The tables of a TOML file; an unreadable file or a syntax error is an InputError."""
    path = Path(path)
    if not path.is_file():
        raise InputError("config file", str(path), "an existing TOML file")
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"config file {path.name}", str(path), f"valid TOML ({exc})") from None


def run_from_dict(data: dict) -> BaseModel:
    """A run from a file's tables.

    The tables are those of ``result.json``'s ``config``: top-level controls and the sections
    ``material``, ``geometry`` (``cell`` for the split-bottom cell), ``mesh``, ``regularization``,
    ``solver``. An optional ``kind`` (``annular``, ``intruder``, ``split_bottom`` or ``incline``) says which run; otherwise the keys imply it. A missing
    ``mesh`` comes from ``mesh_preset``; a missing ``regularization`` of an intruder run is
    the default for its wall speed. Every problem found is one line of the InputError.
    """
    data = dict(data)
    kind = run_kind(data)
    data.pop("kind", None)
    _choose("kind", kind, RUN_KINDS)
    if "sweep" in data:
        raise InputError("sweep", data["sweep"], "no [sweep] table in a run file: a sweep spec has [sweep], "
                         "[base] and [axes] (examples/quick-sweep.toml)")
    presets = _MESH_PRESETS.get(kind, {})  # the incline's depth solver has no mesh
    preset = data.get("mesh_preset", "default") if presets else None
    if preset is not None:
        _choose("mesh_preset", preset, presets)
    if preset is not None and isinstance(data.get("mesh", {}), dict):
        mesh = {**presets[preset].model_dump(), **data.get("mesh", {})}
        data["mesh"], data["mesh_preset"] = mesh, preset if mesh == presets[preset].model_dump() else None
    if kind == "intruder" and isinstance(data.get("regularization", {}), dict):
        wall = data.get("wall_speed", 0.0)
        base = default_regularization(wall if isinstance(wall, (int, float)) else 0.0)
        data["regularization"] = {**base.model_dump(), **data.get("regularization", {})}
    return validate(RUN_KINDS[kind], data)


def _choose(field: str, name, allowed: dict) -> None:
    """``name`` must be one of the keys of ``allowed``."""
    if not (isinstance(name, str) and name in allowed):
        raise InputError(field, name, f"one of {', '.join(allowed)}")


def load_run(path: str | Path) -> BaseModel:
    """Read and validate a run file (TOML); see :func:`run_from_dict`."""
    return run_from_dict(read_toml(path))


def schema() -> dict:
    """JSON schemas of every run kind and of a sweep spec's ``[sweep]`` table (units and
    ranges in the descriptions; a spec's ``[base]`` is a run of its ``kind``)."""
    return {"annular": AnnularRun.model_json_schema(), "intruder": IntruderRun.model_json_schema(),
            "split_bottom": SplitBottomRun.model_json_schema(), "incline": InclineRun.model_json_schema(),
            "sweep": SweepHeader.model_json_schema()}


def validate(model: type[BaseModel], data: dict, prefix: str = "") -> BaseModel:
    """Build ``model`` from ``data``; every schema violation becomes one line of an InputError.

    Each line names the field (dotted path), the value and the allowed range: pydantic's
    message followed by the field's description, which states units and range.
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = [_problem(model, err, prefix) for err in exc.errors()]
        raise InputError(*problems[0], more=problems[1:]) from None


def _problem(model: type[BaseModel], err: dict, prefix: str) -> tuple[str, object, str]:
    """(field, value, allowed) of one pydantic error."""
    loc = [str(p) for p in err["loc"]]
    if err["type"] == "out_of_range":
        ctx = err["ctx"]
        return prefix + ".".join([*loc, ctx["field"]]), ctx["value"], ctx["allowed"]
    field = prefix + (".".join(loc) or model.__name__)
    if err["type"] == "extra_forbidden":
        parent = _field_model(model, loc[:-1])
        names = ", ".join(parent.model_fields) if parent else "see `ngf config schema`"
        return field, err.get("input"), f"unknown field; allowed here: {names}"
    description = _description(model, loc)
    allowed = err["msg"] + (f" ({description})" if description else "")
    return field, err.get("input"), allowed


def _field_model(model, loc):
    """The pydantic model class reached by following ``loc`` from ``model`` (or None)."""
    for part in loc:
        info = model.model_fields.get(part) if isinstance(model, type) and issubclass(model, BaseModel) else None
        if info is None:
            return None
        model = info.annotation
    return model if isinstance(model, type) and issubclass(model, BaseModel) else None


def _description(model, loc) -> str | None:
    """The description of the field at ``loc`` (units and range), if any."""
    parent = _field_model(model, loc[:-1]) if loc else None
    info = parent.model_fields.get(loc[-1]) if parent else None
    return info.description if info else None
