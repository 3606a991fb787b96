"""Creep (inner wall turning, force control) on the reduced annulus of test_intruder.py.

R_i = 10, R_o = 30, L = 8, intruder 0.3 d: the paper-scale creep figures are studies; these
tests check the path (1D start, Stokes start, force ladder) and the physics it must show.
"""

import numpy as np
import pytest

from ngf.api import intruder_run
from ngf.fem.drag_checks import trial
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.paths import creep as creep_path, walks  # creep_path: `creep` is the fixture below
from ngf.fem.paths.cold import cold_rest_solve
from ngf.fem.paths.creep import amplitude_path, cold_creep_solve, free_intruder_solve
from ngf.fem.paths.walks import walk_force, walk_force_by_speed, walk_wall_speed

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
FORCES = (0.0, 1.5, 2.0)
REDUCED_CRITICAL_FORCE = 2.3656  # drag F/(P_a D) at V = 1e-7 on this geometry and mesh (2.4156 at 1e-6), measured


def creep_ladder(wall_speed, forces=FORCES):
    run = intruder_run(L=8.0, force=1.0, wall_speed=wall_speed, mesh_settings=SMALL_MESH, **SMALL)
    pb = IntruderProblem(run, speed_scale=wall_speed, log=lambda m: None)
    cold_creep_solve(pb, 0.0)
    speeds = {0.0: probes.intruder_speed(pb)}
    for f in forces[1:]:
        walk_force(pb, f)
        speeds[f] = probes.intruder_speed(pb)
    return pb, speeds


@pytest.fixture(scope="module")
def creep():
    return creep_ladder(1e-5)


def test_force_free_intruder_is_carried_by_the_flow(creep):
    from ngf.axisym import solve_axisymmetric
    from ngf.model import Material

    pb, v = creep
    background = solve_axisymmetric(1e-5, Material(), 10.0, 30.0).velocity(18.0)
    assert 0.5 * background < v[0.0] < background  # along the wall, slowed by the rigid disc


def test_creep_is_along_the_force_and_faster_than_linear(creep):
    _, v = creep
    assert v[1.5] < 0 and v[2.0] < 0  # against the wall's motion
    assert abs(v[2.0]) / abs(v[1.5]) > 2.0 / 1.5 * 1.5  # measured 5.0 at 1e-5


def test_creep_force_three_ways(creep):
    pb, _ = creep
    f = probes.forces(pb)
    assert f["multiplier"] == pytest.approx(2.0, rel=1e-10)
    assert f["residual"] == pytest.approx(2.0, rel=1e-8)
    assert f["traction"] == pytest.approx(2.0, rel=0.03)


def test_speed_control_from_a_neighbouring_creep_state_gives_its_force(creep):
    """The inverse map in creep, from a neighbouring state (not a consistency check at the
    state's own control): speed control at V(1.5), started from the F = 2 state, whose speed
    is five times larger (test_creep_is_along_the_force_and_faster_than_linear), returns
    F = 1.5."""
    pb, v = creep
    with trial(pb):
        pb.set_speed(-v[1.5])  # magnitude along the load direction
        pb.solve_steady(label="speed control")
        assert probes.forces(pb)["multiplier"] == pytest.approx(1.5, rel=1e-6)


def test_creep_speed_is_rate_independent(creep):
    """``V_c/(Omega R_i)`` at wall speeds 1e-5 and 1e-6 agree within 5% (paper Fig. 3).

    The 1e-6 state is continued from the 1e-5 one in the wall speed (``walk_wall_speed``);
    a cold ladder at 1e-6 gave the same -0.03344. Measured at F = 1.5: -0.02975 (1e-4),
    -0.03228 (1e-5), -0.03344 (1e-6): the approach to rate independence is ~W^(1/3)
    (successive differences in the ratio 10^(1/3)), as for the wall stress ratio in annular
    shear.
    """
    pb, v = creep
    with trial(pb):
        walk_force(pb, 1.5)
        walk_wall_speed(pb, 1e-6)
        assert pb.run.wall_speed == 1e-6 and pb.speed_scale == 1e-6
        slow = probes.intruder_speed(pb)
    assert (slow / 1e-6) / (v[1.5] / 1e-5) == pytest.approx(1.0, abs=0.05)
    assert slow / 1e-6 == pytest.approx(-0.03344, rel=1e-3)


def test_creep_study_writes_the_curve(tmp_path):
    from ngf.studies.creep import creep_study

    run = intruder_run(L=8.0, force=1.5, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
    summary = creep_study(run, tmp_path, forces=[2.0], wall_speeds=[1e-6], log=lambda m: None)
    assert summary["creep_slope"] == pytest.approx(np.sqrt(0.03344 * 0.03228), rel=2e-3)  # both W <= 1e-4
    assert summary["force_ladder"]["force_over_PaD"] == pytest.approx([1.5, 2.0])
    assert summary["force_ladder"]["intruder_speed"][1] / 1e-5 == pytest.approx(-0.16289, rel=1e-3)
    for name in ("fig3.png", "fig4.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    rows = np.genfromtxt(tmp_path / "wall_speed_ladder.csv", delimiter=",", names=True)
    assert np.all(rows["intruder_speed"] < 0) and np.allclose(rows["wall_speed"], [1e-6, 1e-5])


@pytest.mark.parametrize("argv, field", [
    (["intruder", "--L", "24", "--force-ratio", "-0.5", "--wall-speed", "1e-5"], "force_ratio"),
    (["intruder", "--L", "24", "--force", "2.0", "--wall-speed", "-1e-5"], "wall_speed"),
    (["creep-curve", "--L", "24", "--forces", "1.0", "2.0", "--wall-speed", "0"], "wall_speed"),
    (["creep-curve", "--L", "24", "--forces", "1.0", "-2.0", "--wall-speed", "1e-5"], "force"),
    (["creep-curve", "--L", "1.0", "--forces", "1.0", "--wall-speed", "1e-5"], "geometry"),
])
def test_creep_cli_rejects_bad_input(argv, field, capsys, tmp_path):
    from ngf.cli import main

    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err


def test_reversing_wall_and_force_reverses_the_creep(creep):
    """The mirror image (wall clockwise, load counter-clockwise): the same creep speed along
    the wall's motion, i.e. the lab-frame velocity reversed, same magnitude (the mesh is not
    mirror-symmetric, so this also bounds its asymmetry)."""
    _, v = creep
    run = intruder_run(L=8.0, force=1.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, sense=-1, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    cold_creep_solve(pb, 2.0)
    assert probes.intruder_speed(pb) == pytest.approx(v[2.0], rel=5e-3)
    f = probes.forces(pb)
    assert f["multiplier"] == pytest.approx(2.0) and f["traction"] == pytest.approx(2.0, rel=0.03)
    u = np.asarray(pb.velocity(pb.mesh(pb.centre[0] - 3.0, 0.0)))  # lab frame, between wall and intruder
    assert u.ravel()[1] < 0  # the material moves clockwise with the reversed wall


def test_jacobian_is_the_derivative_of_the_residual(creep):
    """Finite differences of the residual along a Newton step match the assembled Jacobian,
    with the O(h) error of one-sided differences (measured 4.7e-4, 4.7e-5 at h = 1e-3, 1e-4):
    the symbolic linearization of the full coupled creep system is exact."""
    pb, _ = creep
    free = np.array(list(pb.space.FreeDofs()), dtype=bool)
    with trial(pb):
        a, x = pb.form(), pb.state.vec
        pb.set_force(2.05)
        r0, r1, jv, d, x0 = (x.CreateVector() for _ in range(5))
        a.AssembleLinearization(x)
        a.Apply(x, r0)
        d.data = a.mat.Inverse(pb.space.FreeDofs(), inverse="umfpack") * r0
        a.mat.Mult(d, jv)
        x0.data = x
        errors = []
        for h in (1e-3, 1e-4):
            x.data = x0 + h * d
            a.Apply(x, r1)
            fd = (r1.FV().NumPy() - r0.FV().NumPy()) / h
            errors.append(np.linalg.norm((fd - jv.FV().NumPy())[free]) / np.linalg.norm(jv.FV().NumPy()[free]))
        x.data = x0
    assert errors[1] < 1e-3
    assert errors[0] / errors[1] == pytest.approx(10.0, rel=0.2)  # first-order: the error is the curvature


def test_ladder_work_is_in_the_record(creep):
    """Results report ``pb.record``: a force step's Newton work must be added to it once."""
    pb, _ = creep
    with trial(pb):
        before = pb.record.factorizations
        rec = walk_force(pb, 1.8)
        assert rec.factorizations > 0 and pb.record.factorizations == before + rec.factorizations


NO_CREEP_FLOORS = (1e-2, 5e-3, 2.5e-3)  # g_min d/S at Omega = 0 (S = 1e-5, the creep runs' scale)


def test_no_creep_without_the_wall_turning(creep):
    """Omega = 0 at F = 0.75 F_c = 1.774 (F_c of this geometry, drag at 1e-7:
    REDUCED_CRITICAL_FORCE): the intruder moves only through the fluidity floor, like a body
    in a viscous fluid of viscosity P/g_min. Three things are asserted: nowhere is mu above
    mu_s (no fluidity source); the speed is proportional to the floor at the three floors
    NO_CREEP_FLOORS, a factor 4 apart (V/g_min equal to 2 %; measured -1.2868, -1.2938,
    -1.2990 d, i.e. 0.95 % apart); and, extrapolating that proportionality to the creep runs'
    floor (1e-7 S), the speed there (1.3e-12) is over five decades below the creep speed with
    the wall turning at 1e-5 (3.2e-7 at F = 1.5 < 1.774, a lower bound of the creep at
    1.774)."""
    from ngf.config import Regularization

    _, v = creep
    force = 0.75 * REDUCED_CRITICAL_FORCE
    per_floor = {}
    for floor in NO_CREEP_FLOORS:
        run = intruder_run(L=8.0, force=1.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
        run = run.model_copy(update={"wall_speed": 0.0, "regularization": Regularization(fluidity_floor=floor)})
        pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
        cold_rest_solve(pb, force)
        assert probes.forces(pb)["multiplier"] == pytest.approx(force, rel=1e-10)
        assert probes.extremes(pb)["max_stress_ratio"] < run.material.mu_s
        per_floor[floor] = probes.intruder_speed(pb) / (floor * 1e-5)  # V/g_min [d], g_min = floor S/d
    print("V/g_min at Omega = 0:", {f"{k:g}": f"{val:.5g}" for k, val in per_floor.items()})
    ratios = np.array(list(per_floor.values()))
    assert np.all(ratios < 0)  # along the force, against the wall direction
    assert np.ptp(ratios) < 0.02 * np.abs(ratios).min()  # proportional to the floor
    assert ratios == pytest.approx([-1.2868, -1.2938, -1.2990], rel=1e-3)  # what we measured
    at_creep_floor = ratios[-1] * 1e-7 * 1e-5  # the proportionality extrapolated to g_min = 1e-7 S/d
    assert abs(at_creep_floor) < 1e-5 * abs(v[1.5])


def test_force_by_speed_walk_reaches_the_same_state(creep):
    """Above F = 2 the force is reached once by walking the speed (secant steps in log V,
    then force control) and once by force steps: the same steady state (measured: V at
    F = 2.3 equal to 6 digits, -5.24885e-6)."""

    pb, _ = creep
    speeds = []
    for walk in (walk_force_by_speed, walk_force):
        with trial(pb):
            walk_force(pb, 2.0)
            walk(pb, 2.3)
            assert pb.force_control.Get() == 1.0 and probes.forces(pb)["multiplier"] == pytest.approx(2.3, rel=1e-10)
            speeds.append(probes.intruder_speed(pb))
    assert speeds[0] == pytest.approx(speeds[1], rel=1e-6)
    assert speeds[0] == pytest.approx(-5.24885e-6, rel=1e-4)


def test_the_speed_walk_s_relaxed_states_leave_the_target_state(creep):
    """The speed-controlled states of walk_force_by_speed solved to ``path_tolerance`` (the
    default) or to the full tolerance: the same state at the target force (measured: the speed
    to 3e-13), in fewer Newton iterations (9 against 13 factorizations)."""
    pb, _ = creep
    out = {}
    for relax in (False, True):
        with trial(pb):
            walk_force(pb, 2.0)
            rec = walk_force_by_speed(pb, 2.3, relax=relax)
            out[relax] = (rec.iterations, probes.intruder_speed(pb))
    assert out[True][1] == pytest.approx(out[False][1], rel=1e-9)
    assert out[True][0] < out[False][0]


def test_amplitude_path_reaches_the_state_of_the_direct_start():
    """The force-free intruder at A = 1.2 reached directly and by continuation in A from the
    paper's 1.8 (the fallback of cold_creep_solve): the same steady state to the 1e-4 level at
    which two paths on this coarse reduced mesh reach nearby discrete states (measured:
    2.6e-4 in the speed; docs/intruder.md, "nearby steady states"); the run's A is restored."""
    run = intruder_run(L=8.0, force=1.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, material={"A": 1.2}, **SMALL)
    direct = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    free_intruder_solve(direct)
    walked = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    rec = amplitude_path(walked, 1.2)
    assert walked.run is run and rec.iterations > 0
    assert probes.intruder_speed(walked) == pytest.approx(probes.intruder_speed(direct), rel=1e-3)
    g_walked, g_direct = (pb.state.components[2].vec.FV().NumPy() for pb in (walked, direct))
    assert np.max(np.abs(g_walked - g_direct)) < 1e-3 * np.max(np.abs(g_direct))


def test_relaxed_path_tolerance_reaches_the_same_creep_state():
    """``solver.path_tolerance`` (the force-free state and the intermediate force steps solved
    only to it, the target to ``solver.tolerance``): the same creep state as every step at the
    full tolerance, in fewer Newton steps (docs/benchmarks.md, issue 15 item 2)."""
    speeds, records = {}, {}
    for tol in (None, 1e-4, 1e-3):
        run = intruder_run(L=8.0, force=2.0, wall_speed=1e-5, mesh_settings=SMALL_MESH,
                           solver={"path_tolerance": tol}, **SMALL)
        pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
        cold_creep_solve(pb, 2.0)
        speeds[tol], records[tol] = probes.intruder_speed(pb), pb.record
        assert pb.record.converged and pb.record.final_residual < run.solver.tolerance
    assert speeds[1e-4] == pytest.approx(speeds[None], rel=1e-7)
    assert speeds[1e-3] == pytest.approx(speeds[None], rel=1e-7)  # the default
    assert records[1e-3].iterations <= records[1e-4].iterations < records[None].iterations


def test_intermediate_states_have_a_looser_tolerance_and_a_smaller_iteration_cap(creep):
    """``IntruderProblem.relaxed(tolerance, max_iterations)``: the Newton solves inside it
    (the force steps before the target, ``FORCE_STEP_ITERATIONS``) stop sooner; outside it
    the run's own settings hold again."""
    from ngf.fem.paths.walks import FORCE_STEP_ITERATIONS

    pb, _ = creep
    form, own = pb.form(), pb.run.solver
    assert FORCE_STEP_ITERATIONS < own.max_iterations
    with pb.relaxed(1e-3, FORCE_STEP_ITERATIONS):
        inside = pb.newton(form).settings
        with pb.relaxed(None):  # nested: the inner context's (no) change, then the outer's again
            assert pb.newton(form).settings.max_iterations == own.max_iterations
        assert pb.newton(form).settings.max_iterations == FORCE_STEP_ITERATIONS
    assert (inside.tolerance, inside.max_iterations) == (1e-3, FORCE_STEP_ITERATIONS)
    after = pb.newton(form).settings
    assert (after.tolerance, after.max_iterations) == (own.tolerance, own.max_iterations)


def _replace_walk_force(monkeypatch, fake):
    """``walk_force`` replaced by ``fake`` wherever the creep path reads it: in
    ``ngf.fem.paths.creep`` (``cold_creep_solve``) and in ``ngf.fem.paths.walks``
    (``walk_force_by_speed``'s fallback), as patching the one module ``intruder_paths`` did."""
    monkeypatch.setattr(creep_path, "walk_force", fake)
    monkeypatch.setattr(walks, "walk_force", fake)


def test_a_stalled_force_path_continues_by_the_speed(creep, monkeypatch):
    """cold_creep_solve: when the force steps stall (here made to stall above F = 1.5) with
    the intruder moving along the load, the rest of the way is walked in the speed
    (walk_force_by_speed) from the last converged state: it ends at the target force in the
    state the force steps reach (the creep fixture's F = 2)."""
    from ngf.errors import ConvergenceError

    _, v = creep
    real = walks.walk_force
    calls = []

    def stalls_above(problem, force, *args, **kw):
        calls.append(force)
        real(problem, min(force, 1.5), *args, **kw)
        if force > 1.5:
            raise ConvergenceError("continuation stalled at 1.5 (test)", [1e-5])

    _replace_walk_force(monkeypatch, stalls_above)
    run = intruder_run(L=8.0, force=2.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    cold_creep_solve(pb, 2.0)
    assert calls == [2.0]  # the speed walk did not fall back to force steps
    assert pb.force_control.Get() == 1.0 and probes.forces(pb)["multiplier"] == pytest.approx(2.0, rel=1e-10)
    assert probes.intruder_speed(pb) == pytest.approx(v[2.0], rel=1e-4)


def test_above_its_own_yield_force_the_force_path_hands_over_to_the_speed():
    """``mu_s = 0.2`` at ``F = 1.784`` (0.75 of the paper material's ``F_c`` here, above this
    material's own): the force steps fail at 1.299, 1.417 and 1.506 (the same three as on the
    paper geometry, where they crawled for 50 min, docs/envelope.md), the path is declared
    stalled after ``FORCE_PATH_FAILURES`` and the speed walk reaches the force: a drag faster
    than the wall by two decades, at the target force."""
    messages = []
    run = intruder_run(L=8.0, force=1.784, wall_speed=1e-5, mesh_settings=SMALL_MESH, material={"mu_s": 0.2}, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-5, log=messages.append)
    cold_creep_solve(pb, 1.784)
    assert pb.record.converged and pb.record.final_residual < run.solver.tolerance
    assert probes.forces(pb)["multiplier"] == pytest.approx(1.784, rel=1e-9)
    assert any("3 failed steps" in m and "walking the speed" in m for m in messages)
    v = probes.intruder_speed(pb)
    assert v < -100 * 1e-5  # along the load, far faster than the wall: above yield
    assert v == pytest.approx(-2.039095e-3, rel=1e-3)  # measured 2026-12-16


def test_where_force_and_speed_walks_both_fail_the_target_is_reached_in_pseudo_time(creep, monkeypatch):
    """The last resort of :func:`cold_creep_solve` (``L/d = 40``'s residual floor,
    docs/envelope.md): here the force path is made to stop at 1.5 and the speed walk to fail,
    so the target 2.0 is reached in pseudo time from the state at 1.5. It must be the creep
    state the plain force ladder reaches (the fixture), and be recorded as converged."""
    from ngf.errors import ConvergenceError

    real_walk = walks.walk_force

    def stalling_walk(problem, force, *args, **kwargs):
        real_walk(problem, 1.5)
        raise ConvergenceError("continuation stalled at 1.5 (target 2): 3 failed steps (made so by the test)", [])

    def failing_speed_walk(problem, force):
        raise ConvergenceError("speed walk failed (made so by the test)", [])

    _replace_walk_force(monkeypatch, stalling_walk)
    monkeypatch.setattr(creep_path, "walk_force_by_speed", failing_speed_walk)
    _, v = creep
    messages = []
    run = intruder_run(L=8.0, force=2.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-5, log=messages.append)
    cold_creep_solve(pb, 2.0)
    assert any("in pseudo time from the force path's last converged state" in m for m in messages)
    assert pb.record.converged and pb.record.final_residual < run.solver.tolerance
    assert pb.force_control.Get() == 1.0 and probes.forces(pb)["multiplier"] == pytest.approx(2.0, rel=1e-10)
    assert probes.intruder_speed(pb) == pytest.approx(v[2.0], rel=1e-6)


def _stalled_off_the_paper_case(monkeypatch, run):
    """``cold_creep_solve(run)`` with the force path made to stall at 1.0 wherever the run is
    not at the paper's ``A`` and wall speed (step 5 solves there): the problem and its log."""
    from ngf.errors import ConvergenceError

    real_walk = walks.walk_force

    def stalling_walk(problem, force, *args, **kwargs):
        if not any(creep_path.off_reference(problem.run)):
            return real_walk(problem, force, *args, **kwargs)
        real_walk(problem, 1.0)
        raise ConvergenceError("continuation stalled at 1 (target 2): 3 failed steps (made so by the test)", [])

    _replace_walk_force(monkeypatch, stalling_walk)
    messages = []
    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=messages.append)
    cold_creep_solve(pb, run.force)
    return pb, messages


def test_where_the_force_path_stalls_at_another_amplitude_the_amplitude_is_walked_at_the_force(creep, monkeypatch):
    """Step 5 of :func:`cold_creep_solve` at ``A`` other than the paper's (``A = 0.9`` on the
    paper geometry, docs/envelope.md): here the force path at ``A = 1.5`` is made to stall at
    1.0, so the target 2.0 is solved at ``A = 1.8`` and ``A`` walked to 1.5 at that force.
    It must be the creep state of the direct path at ``A = 1.5``, at the run's own ``A``: to
    1e-3, not 1e-6, because the two paths end on two discrete solutions (each with a residual
    of 1e-14 in the other's form) whose creep speeds differ by 1.3e-4, their fluidity by 7e-5
    on the intruder's surface where ``mu`` is within 0.01 of ``mu_s`` (measured 2026-12-17,
    docs/envelope.md "The amplitude at the force")."""
    run = intruder_run(L=8.0, force=2.0, wall_speed=1e-5, mesh_settings=SMALL_MESH, material={"A": 1.5}, **SMALL)
    direct = IntruderProblem(run, speed_scale=1e-5, log=lambda m: None)
    cold_creep_solve(direct, 2.0)
    pb, messages = _stalled_off_the_paper_case(monkeypatch, run)
    assert any("then A walked to the run's (A = 1.5, wall speed 1e-05)" in m for m in messages)
    assert pb.run.material.A == 1.5 and pb.record.converged and pb.record.final_residual < run.solver.tolerance
    assert probes.forces(pb)["multiplier"] == pytest.approx(2.0, rel=1e-10)
    v = probes.intruder_speed(pb)
    assert v == pytest.approx(probes.intruder_speed(direct), rel=1e-3)
    _, v_paper = creep
    assert abs(v / v_paper[2.0] - 1) > 0.1  # A = 1.5 creeps at another speed than A = 1.8: the walk reached it


def test_where_the_force_path_stalls_at_another_wall_speed_the_wall_speed_is_walked_at_the_force(monkeypatch):
    """Step 5 of :func:`cold_creep_solve` at a wall speed other than the paper's 1e-5 (wall
    speed 1e-7 on the paper geometry: the force path fails its first step, docs/envelope.md):
    here the force path at 1e-6 is made to stall at 1.0, so the target 2.0 is solved at 1e-5
    and the wall speed walked down to 1e-6 at that force. It must be the creep state of the
    direct path at 1e-6, at the run's own wall speed and speed scale (to 1e-3: two paths can
    end on two discrete states, the amplitude test above)."""
    run = intruder_run(L=8.0, force=2.0, wall_speed=1e-6, mesh_settings=SMALL_MESH, **SMALL)
    direct = IntruderProblem(run, speed_scale=1e-6, log=lambda m: None)
    cold_creep_solve(direct, 2.0)
    pb, messages = _stalled_off_the_paper_case(monkeypatch, run)
    assert any("then the wall speed walked to the run's (A = 1.8, wall speed 1e-06)" in m for m in messages)
    assert not any("pseudo time" in m or "walking the speed" in m for m in messages)  # step 5 did it
    assert pb.run.wall_speed == 1e-6 and pb.speed_scale == 1e-6
    assert pb.record.converged and pb.record.final_residual < run.solver.tolerance
    assert probes.forces(pb)["multiplier"] == pytest.approx(2.0, rel=1e-10)
    assert probes.intruder_speed(pb) == pytest.approx(probes.intruder_speed(direct), rel=1e-3)
