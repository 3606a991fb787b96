"""The intruder engine on a reduced annulus (R_i = 10, R_o = 30, L = 8): fast enough for CI.

The paper-scale checks (plateau, L independence, meshes, regularization) are the study
``ngf drag-curve``; these tests check the mechanics of the formulation itself.
"""

import numpy as np
import pytest

from ngf.api import intruder_run
from ngf.cli import main
from ngf.config import IntruderGeometry
from ngf.errors import InputError
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import G_, SPEED, U, IntruderProblem
from ngf.fem.paths.cold import cold_drag_solve
from ngf.fem.paths.walks import walk_speed

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}


@pytest.fixture(scope="module")
def drag():
    """Converged drag at V = 1e-2, walked to 2e-3, 1e-3 and 1e-4.

    Returns the problem (at 1e-4) and, for the force-control check, the 2e-3 state and the
    1e-3 force with the regularization in use there.
    """
    run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    pb.set_speed(1e-2)
    cold_drag_solve(pb)
    caps = {"released_1e2": pb.regularization.stress_ratio_cap}
    walk_speed(pb, 2e-3)
    caps["at_2e3"] = pb.regularization.stress_ratio_cap
    force_2e3 = probes.forces(pb)["multiplier"]
    state_2e3 = pb.state.vec.CreateVector()
    state_2e3.data = pb.state.vec
    walk_speed(pb, 1e-3)
    at_1e3 = {"force": probes.forces(pb)["multiplier"], "regularization": pb.regularization, "state_2e3": state_2e3,
              "caps": caps, "force_2e3": force_2e3}
    walk_speed(pb, 1e-4)
    return pb, at_1e3


def test_speed_walk_continues_at_the_base_cap(drag):
    """At 1e-2 the cap binds and is released (raised); the walk to slower speeds goes on from
    the state at the base cap (``restore_capped``), so where the cap no longer binds the
    run's own cap is back in use."""
    pb, at_1e3 = drag
    base = pb.run.regularization.stress_ratio_cap
    assert at_1e3["caps"]["released_1e2"] > base  # released at 1e-2: the check is not vacuous
    assert at_1e3["caps"]["at_2e3"] > base  # binds again at 2e-3, released from the base cap again
    assert pb.regularization.stress_ratio_cap == base  # at 1e-4 the cap does not bind: not raised


@pytest.mark.parametrize("L", [0.5, 1.5, 2.9, 18.0, 30.0])
def test_intruder_must_lie_inside_with_a_gap(L):
    with pytest.raises(ValueError, match="distance"):
        IntruderGeometry(inner_radius=10, outer_radius=30, distance=L)


def test_cli_rejects_intruder_touching_wall(capsys, tmp_path):
    assert main(["intruder", "--L", "1.5", "--speed", "1e-3", "--out", str(tmp_path / "never")]) == 2
    assert not (tmp_path / "never").exists()
    err = capsys.readouterr().err
    assert "geometry" in err and "Traceback" not in err


def test_normal_points_into_the_material(drag):
    from ngsolve import Integrate, specialcf, x, y

    pb, _ = drag
    cx, cy = pb.centre
    n = specialcf.normal(2)
    radial = Integrate((x - cx) * n[0] + (y - cy) * n[1], pb.mesh, definedon=pb.mesh.Boundaries("intruder"))
    assert radial > 0.99 * 2 * np.pi  # (x - c).n = +1 all around


def test_no_penetration_and_speed_sign(drag):
    from ngsolve import Integrate, InnerProduct, specialcf

    pb, _ = drag
    n = specialcf.normal(2)
    u = pb.velocity
    gap = Integrate((InnerProduct(u, n) - InnerProduct(pb.load_direction, n)) ** 2, pb.mesh,
                    definedon=pb.mesh.Boundaries("intruder"))
    assert np.sqrt(gap / (2 * np.pi)) < 1e-3  # scaled units: the intruder speed is 1
    assert probes.intruder_speed(pb) == pytest.approx(-1e-4, rel=1e-10)  # against the wall direction


def test_force_three_ways_agree(drag):
    pb, _ = drag
    f = probes.forces(pb)
    assert f["multiplier"] > 0
    assert f["residual"] == pytest.approx(f["multiplier"], rel=1e-8)
    assert f["traction"] == pytest.approx(f["multiplier"], rel=0.03)


def test_walls_are_at_rest(drag):
    """Drag has both walls at rest: the start's translation field must not stay on the wall
    DOFs (it did, up to 3 % of V on the inner wall at L/d = 8, until the start's cutoff)."""
    pb, _ = drag
    u = pb.state.components[U]
    for wall in ("inner", "outer"):
        dofs = np.array(list(u.space.GetDofs(pb.mesh.Boundaries(wall))), dtype=bool)
        assert dofs.sum() > 0
        assert np.abs(u.vec.FV().NumPy()[dofs]).max() == 0.0


def test_the_drag_power_is_dissipated_in_the_bed(drag):
    """Power balance ``F V = int sigma:D dA`` (walls at rest): holds to round-off on the
    assembled quadrature, so a lost factor (of the viscosity, the speed scale, the force's
    ``D``) or a moving wall shows at once."""
    pb, _ = drag
    power = probes.dissipation(pb)
    assert power["intruder"] == 0.0
    assert power["input"] > 0
    assert power["granular"] == pytest.approx(power["input"], rel=1e-8)


def test_converged_state_is_physical(drag):
    pb, _ = drag
    ex = probes.extremes(pb)
    assert ex["min_pressure"] > 0
    assert ex["max_stress_ratio"] < pb.regularization.stress_ratio_cap * 0.98  # cap inactive


def test_force_control_started_at_its_own_state_is_consistent(drag):
    """A consistency check, not an inverse-map check: force control at the force of a
    converged speed-controlled state, started from that very state, keeps its speed (the
    force equation and the reported force are the same functional). The check from a
    neighbouring state is the xfail below (this geometry) and the slow test after it (the
    paper's)."""
    from ngf.fem.drag_checks import force_control_check

    pb, _ = drag
    out = force_control_check(pb, pb.state.vec, pb.speed_scale, steps=1)
    assert out["returned_speed"] == pytest.approx(1e-4, rel=1e-8)
    assert pb.force_control.Get() == 0.0 and probes.intruder_speed(pb) == pytest.approx(-1e-4, rel=1e-12)  # restored


def test_force_control_from_a_neighbour_returns_the_speed(drag):
    """Given the force of the speed-controlled run at V = 1e-3, force control started from the
    2e-3 state comes back to V = 1e-3. (Until the drag start vanished on the walls this landed
    at 1.094e-3: the start's field left on the wall DOFs moved the walls, and rescaling the
    state to another speed scale changed their speed, so "nearby distinct steady states" were
    states with different wall speeds; docs/intruder.md.)"""
    from ngf.fem.drag_checks import trial

    pb, at_1e3 = drag
    with trial(pb):
        pb.regularization = at_1e3["regularization"]
        pb.set_scale(1e-3)
        pb.state.vec.data = at_1e3["state_2e3"]  # scaled by 2e-3 ...
        for i in (U, G_, SPEED):  # ... expressed in units of the scale 1e-3
            pb.state.components[i].vec.data *= 2.0
        pb.set_force(at_1e3["force"])
        pb.solve_steady(label="force control")
        assert probes.forces(pb)["multiplier"] == pytest.approx(at_1e3["force"], rel=1e-9)
        assert probes.intruder_speed(pb) == pytest.approx(-1e-3, rel=1e-6)


@pytest.mark.slow
def test_force_control_from_the_neighbouring_speed_on_the_paper_geometry():
    """The inverse map where it holds (docs/verification.md): on the paper's geometry
    (``L/d = 24``, coarse mesh) force control at the force of the 1e-4 state of the drag
    chain (two speeds a decade from 1e-2), started from the chain's previous state at
    3.16e-4, comes back to 1e-4. ``ngf reproduce --full`` measured 4.1e-5 on the default
    mesh (``docs/results/full/summary.json``, acceptance "force control"); slow: a cold drag
    start and the speed steps to 1e-4 (measured 2026-12-16: +3.53e-5, 1995 s of CPU on one
    thread, 1 h 30 min at load 4-26; ``docs/results/force-control-paper-coarse.txt``)."""
    from ngf.fem.drag_checks import force_control_check
    from ngf.studies.drag import DEFAULT_SPEEDS

    run = intruder_run(L=24.0, speed=1e-2, mesh="coarse")
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    pb.set_speed(1e-2)
    cold_drag_solve(pb)
    chain = [v for v in DEFAULT_SPEEDS if v >= 1e-4]
    for v in chain[1:-1]:
        walk_speed(pb, v)
    previous = pb.state.vec.CreateVector()
    previous.data = pb.state.vec
    scale = pb.speed_scale
    walk_speed(pb, 1e-4)
    out = force_control_check(pb, previous, scale)
    print(f"force control from {out['start_speed']:.4g}: returned {out['returned_speed']:.8g}, "
          f"relative error {out['relative_error']:+.2e}")
    assert out["start_speed"] == pytest.approx(10 ** -3.5, rel=1e-10)
    assert abs(out["relative_error"]) < 1e-3


def test_regularization_does_not_move_the_force(drag):
    from ngf.fem.drag_checks import regularization_sensitivity

    pb, _ = drag
    out = regularization_sensitivity(pb)
    assert abs(out["x0.5"]) < 5e-3 and abs(out["x2"]) < 5e-3
    assert out["force_over_PaD"] == pytest.approx(probes.forces(pb)["multiplier"], rel=1e-12)  # state restored


def test_rough_intruder_limit_is_reached_and_consistent(drag):
    """No-slip limit of the Navier-slip homotopy at V = 1e-4 (reduced geometry): slip gone,
    force reported consistently; here rough needs more force (at 1e-7 on the paper
    geometry it needs less: docs/intruder.md)."""
    from ngf.fem.drag_checks import rough_limit

    pb, _ = drag
    out = rough_limit(pb)
    assert out["tangential_slip"] < 1e-3  # the no-slip limit is reached
    assert out["rough_force_over_PaD"] > 1.02 * out["frictionless_force_over_PaD"]
    f = out["forces"]  # friction enters the reported force consistently
    assert f["residual"] == pytest.approx(f["multiplier"], rel=1e-8)
    assert f["traction"] == pytest.approx(f["multiplier"], rel=0.05)
    assert pb.friction.Get() == 0.0


def test_faster_drag_needs_more_force(drag):
    pb, _ = drag
    f_slow = probes.forces(pb)["multiplier"]
    saved = pb.state.vec.CreateVector()
    saved.data = pb.state.vec
    try:
        walk_speed(pb, 1e-3)
        assert probes.forces(pb)["multiplier"] > f_slow
    finally:
        pb.set_scale(1e-4)
        pb.set_speed(1e-4)
        pb.state.vec.data = saved


def test_speed_control_with_a_turning_wall_is_an_input_error():
    """Speed control with the wall turning: refused by the schema (before any meshing),
    naming wall_speed. (Force control with the wall at rest is allowed: F_c decides.)"""
    with pytest.raises(InputError, match="wall_speed"):
        intruder_run(L=8.0, mesh_settings=SMALL_MESH, speed=1e-3, wall_speed=1e-5, **SMALL)
    assert intruder_run(L=8.0, mesh_settings=SMALL_MESH, force=2.0, wall_speed=0.0, **SMALL).force == 2.0


# F(1e-7) of this geometry and mesh (drag chain from 1e-2, measured 2026-12-16,
# docs/intruder.md "Force control with the wall at rest"): the F_c the tests below compare
# against where only the decision F < F_c or F >= F_c is tested.
SMALL_CRITICAL_FORCE = 2.378435


def _known_critical_force(monkeypatch, value=SMALL_CRITICAL_FORCE):
    """``ngf.api.critical_force`` replaced by a known value (the calls are recorded)."""
    import ngf.api

    calls = []
    monkeypatch.setattr(ngf.api, "critical_force", lambda run, log=None, cache=True: calls.append(run) or value)
    return calls


def _no_mesh(monkeypatch):
    def reached(*a, **k):
        raise AssertionError("a mesh was built (a solve was started)")

    monkeypatch.setattr(IntruderProblem, "__post_init__", reached)


def test_force_below_fc_with_the_wall_at_rest_is_the_intruder_at_rest(monkeypatch, tmp_path):
    """F < F_c, the wall at rest: the model's answer, no flow, stated as such; nothing is
    meshed or solved; result.json (the only file) carries the full config and provenance."""
    import json

    from ngf.api import run_intruder

    monkeypatch.setenv("NGF_CACHE", str(tmp_path / "cache"))
    calls = _known_critical_force(monkeypatch)
    _no_mesh(monkeypatch)
    run = intruder_run(L=8.0, force=1.8, wall_speed=0.0, mesh_settings=SMALL_MESH, **SMALL)
    res = run_intruder(run, log=lambda m: None)
    assert len(calls) == 1 and calls[0] == run  # F_c of this very configuration
    d = res.data
    assert d["converged"] and d["state"] == "at_rest" and d["control"] == "force"
    assert d["intruder_speed"] == 0.0 and d["force_over_PaD"] == 1.8
    assert d["critical_force_over_PaD"] == SMALL_CRITICAL_FORCE and d["force_ratio"] == pytest.approx(1.8 / SMALL_CRITICAL_FORCE)
    assert "no flow" in d["note"] and "F_c only as V -> 0" in d["note"]
    assert not {"residual_history", "fluidity_at_intruder", "max_stress_ratio"} & set(d)  # nothing as if solved
    res.write(tmp_path / "out")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["result.json"]
    written = json.loads((tmp_path / "out" / "result.json").read_text())
    assert written["config"] == json.loads(json.dumps(run.model_dump()))
    assert written["ngf_version"] and "radial_profile" not in written


def test_cli_force_with_the_wall_at_rest_below_fc(monkeypatch, tmp_path, capsys):
    """``ngf intruder --force F --wall-speed 0`` below F_c: exit 0, result.json, the F_c step
    in the progress lines and the summary line saying the intruder is at rest."""
    import json

    monkeypatch.setenv("NGF_CACHE", str(tmp_path / "cache"))
    _known_critical_force(monkeypatch)
    _no_mesh(monkeypatch)
    out = tmp_path / "rest"
    argv = ["intruder", "--force", "2.0", "--wall-speed", "0", "--L", "8", "--inner-radius", "10", "--outer-radius", "30",
            "--intruder-size", "0.3", "--out", str(out)]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "F_c" in captured.err and "at rest" in captured.out
    d = json.loads((out / "result.json").read_text())
    assert d["state"] == "at_rest" and d["critical_force_over_PaD"] == SMALL_CRITICAL_FORCE
    assert d["config"]["force"] == 2.0 and d["config"]["wall_speed"] == 0.0


def test_force_above_fc_with_the_wall_at_rest_returns_the_drag_speed(drag, monkeypatch, tmp_path):
    """F = F(2e-3) of the speed-controlled chain (the ``drag`` fixture), the wall at rest:
    the drag chain from 1e-2 brackets it between 1e-3 and 10^-2.5, false position in log V
    and force control come back to V = 2e-3. (At F(1e-3), a point of the half-decade chain
    itself, the check was nearly vacuous: measured 2026-12-16, the chain's 1e-3 force was
    above the target by round-off, false position landed back on 1e-3 and force control
    converged at iteration 0.)"""
    from ngf.api import run_intruder

    _, at_1e3 = drag
    monkeypatch.setenv("NGF_CACHE", str(tmp_path / "cache"))
    _known_critical_force(monkeypatch)
    run = intruder_run(L=8.0, force=at_1e3["force_2e3"], wall_speed=0.0, mesh_settings=SMALL_MESH, **SMALL)
    res = run_intruder(run, log=lambda m: None)
    d = res.data
    print(f"recovered V = {d['intruder_speed']:.10g} (relative error {abs(d['intruder_speed']) / 2e-3 - 1:+.2e}), "
          f"{d['newton_iterations']} Newton iterations, {d['timings']['total']:.1f} s, false position {d['false_position']}")
    assert d["control"] == "force" and d["state"] == "drag" and d["critical_force_over_PaD"] == SMALL_CRITICAL_FORCE
    assert d["force_over_PaD"] == pytest.approx(at_1e3["force_2e3"], rel=1e-9)
    assert [p["speed"] for p in d["drag_chain"]] == pytest.approx([1e-2, 10**-2.5, 1e-3], rel=1e-12)
    assert len(d["false_position"]) >= 1
    assert d["intruder_speed"] == pytest.approx(-2e-3, rel=1e-4)


def test_neumann_variant_solves_and_reports(tmp_path):
    """The zero-flux intruder (a hole in the fluidity mesh too): cold drag at 1e-2 and a full
    result (profiles sampled only outside the hole)."""
    from ngf.api import intruder_result

    run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, intruder_fluidity="neumann", **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    pb.set_speed(1e-2)
    cold_drag_solve(pb)
    res = intruder_result(pb)
    assert res["intruder_fluidity"] == "neumann" and res["force_over_PaD"] > 0
    r, g = res.profile["r_over_d"], res.profile["fluidity"]
    inside = np.abs(r - pb.centre[0]) < 1.0
    outside = np.abs(r - pb.centre[0]) > 1.001
    assert np.all(np.isnan(g[inside])) and np.all(np.isfinite(g[outside]))
    res.write(tmp_path)
    assert (tmp_path / "result.json").exists() and (tmp_path / "fields.png").stat().st_size > 10_000


@pytest.mark.slow
def test_the_integrands_in_machine_code_give_the_program_s_residual_and_jacobian(machine_code_agrees):
    """``solver.native_code``: NGSolve's machine code of the steady residual (``realcompile``)
    gives the residual and the Jacobian of the expression program ngf used before, at a state
    with flow around the intruder (the reduced drag case's translation start); a wrongly
    generated integrand would not. Waits for the compile here (about 2 min of compiler on a
    loaded machine, so `-m slow`: CI's suite is at its time limit, and its reduced meshes are
    below ``NATIVE_CODE_MIN_DOFS``, where runs do not use machine code); runs compile in the
    background."""
    run = intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL)
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    pb.set_speed(1e-2)
    pb.translation_start()
    residual = machine_code_agrees(pb.residual_form, pb.state.vec)
    assert residual > 1.0  # a state far from equilibrium: every term is exercised


def test_native_code_at_its_default_is_left_out_of_dumps():
    """The field changes no result: every hash (checkpoints, caches, sweep keys) stays as it was."""
    from ngf.config import SolverSettings

    assert "native_code" not in SolverSettings().model_dump()
    assert SolverSettings(native_code=False).model_dump()["native_code"] is False
    assert SolverSettings.model_validate(SolverSettings(native_code=False).model_dump()).native_code is False
