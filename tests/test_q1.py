"""The paper's element: Q1 velocity, P0 (mean-dilatation) pressure and Q1 fluidity on
all-quadrilateral meshes (:mod:`ngf.fem.elements`), beside the default P2/P1.

Reduced geometries (``R_i = 10 d``, ``R_o = 30 d``, ``L = 8 d``); the measured numbers and
the refinement tables are in docs/results/q1/README.md.
"""

import numpy as np
import pytest

from ngf import api
from ngf.cli import main
from ngf.config import AnnularRun, AnnulusGeometry, IntruderGeometry, IntruderMesh, MeshSettings
from ngf.errors import InputError
from ngf.fem.elements import Element, pressure_oscillation

R_I, R_O, L = 10.0, 30.0, 8.0
QUIET = {"progress": False}
W = 1e-5


@pytest.fixture(scope="module")
def quad_mesh():
    from ngf.geometry import intruder_mesh

    g = IntruderGeometry(inner_radius=R_I, outer_radius=R_O, distance=L)
    s = IntruderMesh(intruder_size=0.3, wall_size=0.5, outer_size=3.0, grading=0.3)
    return g, intruder_mesh(g, s, L, 2.0, s.intruder_size, filled=True, quadrilateral=True)


def test_quadrilateral_mesh_is_all_quad_with_its_boundaries_on_the_circles(quad_mesh):
    """Netgen's quad-dominated mesh has triangles; the split one must not. Every boundary
    vertex lies on its circle, every element is positively oriented, the regions and
    boundaries keep their names, and the normal points into the granular material on the
    intruder and the inner wall (the force's sign rests on it)."""
    from ngsolve import BND, CoefficientFunction, Integrate, specialcf, x, y

    g, m = quad_mesh
    assert {str(el.type) for el in m.Elements()} == {"ET.QUAD"}
    assert set(m.GetMaterials()) == {"granular", "intruder"}
    assert {"inner", "outer", "intruder"} <= set(m.GetBoundaries())
    assert np.asarray(Integrate(CoefficientFunction(1.0), m, element_wise=True)).min() > 0
    cx = R_I + L
    circles = {"inner": (0.0, R_I), "outer": (0.0, R_O), "intruder": (cx, 1.0)}
    for el in m.Elements(BND):
        centre, radius = circles[el.mat]
        for v in el.vertices:
            px, py = m[v].point
            assert np.hypot(px - centre, py) == pytest.approx(radius, abs=1e-10)
    n = specialcf.normal(2)
    h = m.Boundaries("intruder")
    assert Integrate((x - cx) * n[0] + y * n[1], m, definedon=h) > 0.97 * Integrate(1, m, definedon=h)
    ring = m.Boundaries("inner")
    assert Integrate((x * n[0] + y * n[1]) / R_I, m, definedon=ring) > 0.99 * Integrate(1, m, definedon=ring)
    assert Integrate(1, m, definedon=h) == pytest.approx(2 * np.pi, rel=5e-3)  # straight edges: a polygon


def test_the_element_spaces():
    """q1: Q1 velocity and fluidity, one pressure per element, 2x2 Gauss points; p2 unchanged."""
    from ngsolve.comp import IntegrationRuleSpace

    from ngf.geometry import annulus_mesh

    m = annulus_mesh(AnnulusGeometry(inner_radius=R_I, outer_radius=R_O), MeshSettings(wall_size=2.0, outer_size=6.0),
                     quadrilateral=True)
    q1 = Element("q1")
    assert q1.pressure(m).ndof == m.ne
    assert q1.fluidity(m).ndof == m.nv and q1.velocity(m).ndof == 2 * m.nv
    assert IntegrationRuleSpace(m, order=q1.quadrature_order).ndof == 4 * m.ne
    assert q1.deviatoric and q1.ring_level
    p2 = Element()
    assert not (p2.quadrilateral or p2.deviatoric or p2.ring_level or p2.discontinuous_pressure)
    with pytest.raises(InputError, match="element"):
        Element("q2")


def test_element_is_validated_and_named(capsys, tmp_path):
    """A bad element and q1 off the planar solver are refused naming ``element``; the p2 default is left out of the dumps
    (so every P2 hash, checkpoint and cache key is what it was)."""
    with pytest.raises(InputError, match="element"):
        api.annular_run(1e-5, element="q2")
    with pytest.raises(InputError, match="element.*dim"):
        api.annular_run(1e-5, dim=1, element="q1")
    assert AnnularRun().element == "p2" and "element" not in AnnularRun().model_dump()
    q1 = AnnularRun(element="q1")
    assert AnnularRun.model_validate(q1.model_dump(mode="json")).element == "q1"
    for argv in (["annular", "--element", "q3"], ["intruder", "--speed", "1e-3", "--element", "tri"],
                 ["drag-curve", "--element", "x"], ["creep-curve", "--forces", "1", "--wall-speed", "1e-5",
                                                    "--element", "x"],
                 ["transient", "annular", "--element", "q2"],
                 ["transient", "intruder", "--speed", "1e-3", "--element", "q2"]):
        assert main([*argv, "--out", str(tmp_path / "never")]) == 2
        err = capsys.readouterr().err
        assert "element" in err and "Traceback" not in err
    assert not (tmp_path / "never").exists()


def test_pressure_oscillation_reads_a_checkerboard():
    """The indicator: small for a smooth P0 field, about 0.5 of the range for a checkerboard."""
    from ngsolve import GridFunction, L2, x
    from ngsolve.meshes import MakeStructured2DMesh

    m = MakeStructured2DMesh(quads=True, nx=10, ny=10)
    p = GridFunction(L2(m, order=0))
    p.Set(x)
    assert pressure_oscillation(p)["rms_over_range"] < 0.05
    ids = [(el.nr % 10 + el.nr // 10) % 2 for el in m.Elements()]
    p.vec.FV().NumPy()[:] = ids
    assert pressure_oscillation(p)["rms_over_range"] > 0.4 and pressure_oscillation(p)["max_jump"] == pytest.approx(1)


def test_a_q1_granular_disc_has_its_own_p0_pressure_and_both_pressures_are_shifted():
    """q1 with ``intruder_fluidity = material``: the disc's pressure is one value per disc
    element (its free unknowns), and the zero-pressure block factorized with the shift
    (:mod:`ngf.fem.saddle`) covers the bed's and the disc's pressures."""
    from ngf.fem.intruder import P_, P_IN, IntruderProblem

    mesh = {"intruder_size": 0.39, "wall_size": 0.65, "outer_size": 3.9, "grading": 0.3, "curve_order": 3}
    run = api.intruder_run(L=L, speed=1e-2, mesh_settings=mesh, element="q1", intruder_fluidity="material",
                           solver=QUIET, geometry={"inner_radius": R_I, "outer_radius": R_O, "diameter": 2.0})
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    free = np.array(list(pb.space.FreeDofs()), dtype=bool)
    disc = pb.space.Range(P_IN)
    assert free[disc.start:disc.stop].sum() == sum(1 for el in pb.mesh.Elements() if el.mat == "intruder")
    shifted = pb.element.zero_pressure_block(pb.space, pb.pressure_components)
    bed = pb.space.Range(P_)
    assert set(shifted) == set(range(bed.start, bed.stop)) | set(range(disc.start, disc.stop))


# --- solves: Q1 against the 1D solver, the time-stepped Q1 against the steady Q1 ---------------

TINY = {"wall_size": 1.0, "outer_size": 4.0, "grading": 0.25, "curve_order": 3}  # 609 quadrilaterals
Q1_ANNULUS = {"wall_size": 0.2, "outer_size": 3.0, "grading": 0.25, "curve_order": 3}  # 3792 quadrilaterals


def _q1_annular(mesh=TINY):
    return api.annular_run(W, 1.8, 2, "coarse", geometry={"inner_radius": R_I, "outer_radius": R_O},
                           mesh_settings=mesh, element="q1", solver=QUIET)


@pytest.fixture(scope="module")
def tiny_q1():
    from ngf.fem.annular import solve_annular_2d

    return solve_annular_2d(_q1_annular(), log=lambda m: None)


def test_q1_annular_shear_on_a_tiny_mesh(tiny_q1):
    """Steady Q1/P0 on 609 quadrilaterals (1 d on the wall): measured ``mu_w`` 0.425993
    against the 1D 0.391248 (docs/results/q1/: the error falls to 4.5e-3 at 0.2 d, 6.0e-4 at
    0.05 d). A wrong factor in the stress or the level would move it by far more than 1e-4."""
    sol = tiny_q1
    assert sol.mesh.ne == 609
    assert sol.wall_torque_stress_ratio() == pytest.approx(0.425993, abs=1e-4)
    assert sol.pressure.vec.FV().NumPy().min() > 0.8


def test_q1_time_stepped_annulus_reaches_the_steady_q1_solution(tiny_q1):
    """The Q1 time-stepped route from rest tends to the steady Q1 solution on the same mesh:
    both see the deviatoric flow rule, the element-mean dilatation and the outer ring's
    balance. Measured at 0.2 d on the wall: 1.6e-9 apart (docs/results/q1/)."""
    from ngsolve import ET

    from ngf.fem.histories import annular_history
    from ngf.transient_api import transient_annular_run

    run = transient_annular_run(_q1_annular(), duration=1e3 / W, stepping={"steady_tolerance": 1e-6})
    out = annular_history(run, log=lambda m: None)
    assert out.cell.element.name == "q1" and len(out.stepper.measure_rules[ET.QUAD].points) == 4  # 2x2 Gauss
    assert out.phases["shear"]["ended"] == "steady"
    assert out.stepper.history.rows[-1]["stress_ratio_wall"] == pytest.approx(tiny_q1.wall_torque_stress_ratio(),
                                                                              abs=2e-6)


@pytest.mark.slow
def test_q1_annular_converges_under_refinement():
    """0.2 -> 0.1 d on the wall: the ``mu_w`` error against 1D falls from 4.55e-3 to 1.52e-3
    (measured, docs/results/q1/); asserted: above 1D both times and down by at least 2.5."""
    from ngf import axisym
    from ngf.fem.annular import solve_annular_2d

    errors = []
    for wall in (0.2, 0.1):
        sol = solve_annular_2d(_q1_annular({**Q1_ANNULUS, "wall_size": wall}), log=lambda m: None)
        ref = axisym.solve_axisymmetric(W, sol.run.material, R_I, R_O)
        errors.append(sol.wall_torque_stress_ratio() - ref.mu_wall)
    assert 0 < errors[1] < errors[0] / 2.5 and errors[0] == pytest.approx(4.5456e-3, rel=1e-3)


# --- drag: Q1 against P2 under refinement -------------------------------------------------------


def _drag_mesh(h):
    """The mesh recipe of docs/results/q1/run_q1.py: intruder ``h``, wall ``h/0.3 * 0.5``, outer
    ``h/0.3 * 3``, grading 0.3."""
    return {"intruder_size": h, "wall_size": 0.5 * h / 0.3, "outer_size": 3.0 * h / 0.3, "grading": 0.3,
            "curve_order": 3}


def _drag_force(element, h, speed=1e-2):
    """``F/(P_a D)`` of the steady drag on the reduced geometry (filled disc, walls at rest),
    ``cold_drag_solve`` at ``speed``, on :func:`_drag_mesh`."""
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.paths.cold import cold_drag_solve

    run = api.intruder_run(L=L, speed=speed, mesh_settings=_drag_mesh(h), element=element, solver=QUIET,
                           geometry={"inner_radius": R_I, "outer_radius": R_O, "diameter": 2.0})
    pb = IntruderProblem(run, speed_scale=speed, log=lambda m: None)
    pb.set_speed(speed)
    cold_drag_solve(pb)
    return probes.forces(pb)["multiplier"]


@pytest.mark.slow
def test_q1_drag_approaches_p2_under_refinement():
    """At ``V = 1e-2`` the Q1 - P2 drag gap shrinks from 0.39 d to 0.3 d on the intruder:
    measured (docs/results/q1/README.md) Q1 4.183493 / 4.182622 against P2 4.219607 /
    4.207456, gaps -0.856 % and -0.590 % (and -0.119 % at 0.2 d, not run here: 8 min).
    Asserted: Q1 below P2 at both sizes, the gap down by at least 1.25 (measured 1.45) and
    below 0.8 % at 0.3 d: a Q1 force tending to a value off P2's fails the ratio (its gap
    does not shrink) or the bound. Slow: four cold drag solves, about 6 min on one core."""
    gaps = []
    for h in (0.39, 0.3):
        q1, p2 = _drag_force("q1", h), _drag_force("p2", h)
        gaps.append((q1 - p2) / p2)
    assert gaps[0] < 0 and gaps[1] < 0  # Q1 below P2 at both sizes (measured)
    assert abs(gaps[1]) < abs(gaps[0]) / 1.25
    assert abs(gaps[1]) < 8e-3


def _granular_q1_problem(h, interior=None, log=None):
    """The Q1 granular disc (``intruder_fluidity = material``) on run_q1.py's mesh recipe at
    ``h``, the disc's interior at ``interior`` (Netgen then meshes the ring at that size too)."""
    from ngf.fem.intruder import IntruderProblem

    run = api.intruder_run(L=L, speed=1e-2, mesh_settings=_drag_mesh(h), element="q1", intruder_fluidity="material",
                           solver=QUIET, geometry={"inner_radius": R_I, "outer_radius": R_O, "diameter": 2.0})
    from ngf.fem import intruder as intruder_module

    mesh_of, log = intruder_module.intruder_mesh, log or (lambda m: None)
    if interior is not None:
        intruder_module.intruder_mesh = lambda *a, **k: mesh_of(*a, **{**k, "interior_size": interior})
    try:
        return IntruderProblem(run, speed_scale=1e-2, log=log)
    finally:
        intruder_module.intruder_mesh = mesh_of


def test_the_fluidity_at_a_frozen_velocity_moves_only_the_fluidity():
    """``paths.cold.fluidity_at_frozen_velocity`` after the Stokes start: every unknown but the
    fluidity's is left bit for bit, the fluidity changes, and its rows of the steady residual
    are solved (a solve on the wrong unknowns, or on all of them, fails one of the three)."""
    from ngf.fem.intruder import G_
    from ngf.fem.paths.cold import fluidity_at_frozen_velocity, stokes_start

    pb = _granular_q1_problem(0.39)
    pb.set_speed(1e-2)
    stokes_start(pb)
    before = pb.state.vec.FV().NumPy().copy()
    fluidity_at_frozen_velocity(pb)
    after = pb.state.vec.FV().NumPy()
    g = pb.space.Range(G_)
    others = np.ones(len(after), dtype=bool)
    others[g.start:g.stop] = False
    assert np.array_equal(after[others], before[others])
    assert np.max(np.abs(after[g.start:g.stop] - before[g.start:g.stop])) > 1e-3
    form = pb.form()
    res = pb.state.vec.CreateVector()
    form.Apply(pb.state.vec, res)
    form.AssembleLinearization(pb.state.vec)
    scaled = res.FV().NumPy() / pb.row_scale()(form.mat)
    free = np.array(list(pb.space.FreeDofs()), dtype=bool)
    assert np.max(np.abs(scaled[g.start:g.stop][free[g.start:g.stop]])) < pb.run.solver.tolerance


def test_the_q1_granular_disc_cold_start_converges_without_pseudo_time():
    """The reproducer of docs/results/q1/README.md (7): the Q1 granular disc with its interior
    (and so its ring) at 0.15 d in the 0.3 d bed. Its cold start failed before the fluidity was
    made consistent with the Stokes velocity (``paths.cold.consistent_disc_start``): the
    ``beta = 0`` Newton stalled with a quarter of the disc at the stress-ratio cap, and pseudo
    time failed after it (70 factorizations). Now the ``beta = 0`` Newton converges directly
    (no pseudo time in the log), and the drag is consistent: the multiplier's force equals the
    residual's, and it lies 0-3 % above P2's granular disc on the same mesh (4.998832,
    ``raw.jsonl``; Q1's granular disc is 1-3 % above P2's on every mesh, README (4b), (7))."""
    from ngf.fem import intruder_probes as probes
    from ngf.fem.paths.cold import cold_drag_solve

    lines = []
    pb = _granular_q1_problem(0.3, interior=0.15, log=lines.append)
    pb.set_speed(1e-2)
    cold_drag_solve(pb)
    assert not any("ptc" in line for line in lines)
    f = probes.forces(pb)
    assert f["residual"] == pytest.approx(f["multiplier"], rel=1e-8)
    assert 0 < f["multiplier"] / 4.998832 - 1 < 0.03


def test_a_consistent_disc_start_that_fails_leaves_the_path_its_last_iterate(monkeypatch):
    """``consistent_disc_start`` only builds a start: when its fluidity solve does not converge
    (Q1 at 0.1 d on the paper geometry stalled at 3-6e-3), the path goes on from the last
    iterate, which the Stokes solve then balances, instead of the whole cold solve failing."""
    from ngf.errors import ConvergenceError
    from ngf.fem.paths import cold

    lines = []
    pb = _granular_q1_problem(0.39, log=lines.append)
    pb.set_speed(1e-2)
    cold.stokes_start(pb)

    def stalls(problem):
        problem.newton(problem.form(), only=cold.G_).solve(label="fluidity", max_iterations=2, require_convergence=False)
        raise ConvergenceError("fluidity at the frozen velocity: no convergence (made to stall)", [1.0])

    monkeypatch.setattr(cold, "fluidity_at_frozen_velocity", stalls)
    record = cold.consistent_disc_start(pb)
    assert record.factorizations >= 1  # the Stokes solve after it ran
    assert any("last iterate is kept" in line for line in lines)
    assert np.all(np.isfinite(pb.state.vec.FV().NumPy()))
