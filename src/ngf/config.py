"""The configuration schema: every run is described by one validated pydantic record.

All lengths are in grain diameters ``d``, stresses in ``P_a``, speeds in ``sqrt(P_a/rho_s)``
(see :mod:`ngf.units`). Field descriptions state units and allowed ranges; a value outside
its range is reported by :func:`validate` as one :class:`~ngf.errors.InputError` that names
the field.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .errors import InputError
from .model import Material

_STRICT = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class AnnulusGeometry(BaseModel):
    """Planar annulus with rough walls at ``R_i`` (turning) and ``R_o`` (at rest, confining)."""

    model_config = _STRICT
    inner_radius: float = Field(60.0, gt=0, description="R_i / d, > 0")
    outer_radius: float = Field(180.0, gt=0, description="R_o / d, > R_i + 4")

    @model_validator(mode="after")
    def _gap(self):
        if not self.outer_radius >= self.inner_radius + 4.0:
            raise ValueError(
                f"outer_radius must exceed inner_radius + 4 (= {self.inner_radius + 4:g}) d, "
                f"got {self.outer_radius:g}"
            )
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
    stress_ratio_cap: float = Field(0.6, gt=0.3819, le=5, description="cap on mu = gamma_dot/g in the flow rule, in (0.3819, 5]; must be inactive at converged states")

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
    linear_solver: Literal["umfpack", "pardiso", "sparsecholesky"] = Field(
        "umfpack", description="sparse direct solver for the Newton Jacobian"
    )
    min_step: float = Field(1.0 / 64, gt=0, le=1, description="smallest line-search step, in (0, 1]")
    progress: bool = Field(True, description="print one line per Newton iteration")


class AnnularRun(BaseModel):
    """Steady annular shear without intruder (paper Fig. S1)."""

    model_config = _STRICT
    wall_speed: float = Field(1e-5, gt=0, le=1, description="Omega R_i sqrt(rho_s/P_a), in (0, 1]")
    dim: Literal[1, 2] = Field(2, description="1: axisymmetric solver, 2: plane-strain finite elements")
    material: Material = Material()
    geometry: AnnulusGeometry = AnnulusGeometry()
    mesh: MeshSettings = MESH_PRESETS["default"]
    mesh_preset: str | None = Field("default", description="name of the mesh preset used, if any")
    regularization: Regularization = Regularization()
    solver: SolverSettings = SolverSettings()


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
            raise ValueError(
                f"distance L = {self.distance:g} d puts the intruder within {gap:g} d of a wall; "
                f"allowed: {lo:g} <= L <= {hi:g} for D = {self.diameter:g}"
            )
        return self


class IntruderMesh(MeshSettings):
    """Mesh settings with the intruder's boundary element size."""

    intruder_size: float = Field(0.2, gt=0.01, le=1, description="element size on the intruder boundary [d], in (0.01, 1]")


INTRUDER_MESH_PRESETS: dict[str, IntruderMesh] = {
    "coarse": IntruderMesh(intruder_size=0.23, wall_size=0.3, outer_size=5.0),
    "default": IntruderMesh(intruder_size=0.2, wall_size=0.2, outer_size=4.0),
    "fine": IntruderMesh(intruder_size=0.17, wall_size=0.15, outer_size=3.0),
}


INTRUDER_REGULARIZATION = Regularization(fluidity_floor=1e-4, strain_rate_floor=1e-6)
# Creep (inner wall turning, floors relative to the wall speed): the fluidity is positive
# everywhere (1D: g/W = 4e-3 at L = 24, 2e-7 at 60 d from the wall), so the annular floors.
CREEP_REGULARIZATION = Regularization()


class IntruderRun(BaseModel):
    """Intruder drag or creep: speed control (``speed``) or force control (``force``).

    ``speed`` is ``|V| sqrt(rho_s/P_a)``, ``force`` is ``F/(P_a D)``; both act against the
    inner wall's motion (the paper's set-up), so the reported ``intruder_speed`` (signed along
    the wall's direction) is negative.
    """

    model_config = _STRICT
    speed: float | None = Field(None, gt=0, le=1, description="V sqrt(rho_s/P_a), in (0, 1]")
    force: float | None = Field(None, gt=0, le=50, description="F/(P_a D), in (0, 50]")
    wall_speed: float = Field(0.0, ge=0, le=1, description="Omega R_i sqrt(rho_s/P_a), in [0, 1]")
    intruder_fluidity: Literal["filled", "neumann"] = Field(
        "filled", description="fluidity solved inside the disc (paper) or zero flux on its boundary"
    )
    sense: Literal[1, -1] = Field(
        1, description="1: the inner wall turns counter-clockwise, the load points clockwise (the paper); "
        "-1: both reversed (the mirror image; intruder_speed, along the wall's motion, is unchanged)"
    )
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
        if (self.speed is None) == (self.force is None):
            raise ValueError("give exactly one of speed (V sqrt(rho_s/P_a)) or force (F/(P_a D))")
        return self


def mesh_preset(name: str) -> MeshSettings:
    """The named mesh preset, or an InputError listing the allowed names."""
    if name not in MESH_PRESETS:
        raise InputError("mesh", name, f"one of {', '.join(MESH_PRESETS)}")
    return MESH_PRESETS[name]


def validate(model: type[BaseModel], data: dict) -> BaseModel:
    """Build ``model`` from ``data``; any schema violation becomes one InputError."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"]) or model.__name__
        raise InputError(loc, err.get("input"), err["msg"]) from None
