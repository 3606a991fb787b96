"""The time-stepped elasto-viscoplastic route (SPEC §7) on a reduced annulus (R_i = 10, R_o = 30).

Each check can fail by a wrong factor: the elastic start against the closed-form Couette
solution, the long-time limit against the steady solvers, the hold phase of the creep
protocol (no creep, no fluidity), drag reaching the steady force, the compress step.
"""

import json

import numpy as np
import pytest

from ngf import api, axisym
from ngf.cli import main
from ngf.config import TimeStepping
from ngf.errors import InputError
from ngf.fem.histories import annular_history, intruder_history
from ngf.fem.transient import AnnulusCell, History, StepControl, TimeStepper
from ngf.transient_api import HISTORY_COLUMNS, transient_annular_run, transient_intruder_run

R_I, R_O, W = 10.0, 30.0, 1e-5
G_M, K_M = 5e4, 2e5
SMALL = {"geometry": {"inner_radius": R_I, "outer_radius": R_O, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
QUIET = {"progress": False}


def _annular(mesh="coarse"):
    return api.annular_run(W, 1.8, 2, mesh, geometry={"inner_radius": R_I, "outer_radius": R_O}, solver=QUIET)


def test_elastic_start_matches_the_couette_solution():
    """Below yield the bed is an elastic annulus: the inner wall turned by a small angle
    ``theta`` carries the shear stress ``2 G theta R_o^2/(R_o^2 - R_i^2)`` (rigid, fixed outer
    ring; uniform P_a), and no fluidity appears."""
    run = _annular()
    cell = AnnulusCell(run, log=lambda m: None)
    st = TimeStepper(cell, G_M, K_M, StepControl(first_step=1e-8), log=lambda m: None)
    st.uniform_start()
    cell.set_wall_velocity(W)
    st.advance(0.05, lambda: {"stress_ratio_wall": st.wall_stress_ratio(), "max_fluidity": st.max_fluidity()},
               "stress_ratio_wall")
    rows = st.history.rows
    assert len(rows) >= 3
    for row in rows:
        theta = W * row["time"] / R_I
        exact = 2 * G_M * theta * R_O**2 / (R_O**2 - R_I**2)
        assert row["stress_ratio_wall"] == pytest.approx(exact, rel=3e-4)  # measured 1.0e-4 (coarse mesh)
        assert row["max_fluidity"] < 1e-15  # no source below yield: g = 0 (to the floors)
    assert rows[-1]["stress_ratio_wall"] < run.material.mu_s  # the check stayed elastic


@pytest.fixture(scope="module")
def long_time():
    run = transient_annular_run(_annular(), duration=1e3 / W, stepping={"steady_tolerance": 1e-6})
    return run, annular_history(run, log=lambda m: None)


def test_long_time_limit_is_the_steady_solution(long_time):
    """Started from rest, annular shear reaches the steady state: the wall stress of the
    steady 2D solver on the same mesh to 1e-4 (measured 3.3e-5, docs/results/transient/annular_limit.txt) and the 1D velocity profile to
    1e-3 of the wall speed (the steady 2D solver's own mesh error here is 7.7e-4)."""
    run, out = long_time
    assert out.phases["shear"]["ended"] == "steady"
    steady = api.run_annular(run.annular, log=lambda m: None)
    mu_w = out.stepper.history.rows[-1]["stress_ratio_wall"]
    assert mu_w == pytest.approx(steady["stress_ratio_wall"], abs=1e-4)
    ref = axisym.solve_axisymmetric(W, run.annular.material, R_I, R_O)
    r = np.linspace(R_I, R_O, 201)
    u = out.cell.state.components[0]
    v = np.array([u(out.cell.mesh(x, 0.0))[1] for x in r])
    assert np.max(np.abs(v - ref.velocity_over_wall_speed(r))) < 1e-3
    assert abs(mu_w - ref.mu_wall) < 2e-3  # and the 1D wall stress (mesh error 5.6e-4 on coarse)


def test_step_control_grows_through_the_elastic_stretch(long_time):
    """An elastic stretch is linear in time: the local error is nil and the step grows, so
    the run from 1e-7 to the steady state takes tens of steps, not thousands."""
    _, out = long_time
    assert len(out.stepper.history.rows) < 60


def test_history_steadiness_and_local_error():
    h = History()
    for t in (1.0, 2.0, 3.0):
        h.append({"time": t, "q": 2 * t})
    assert h.local_error("q") == pytest.approx(0.0, abs=1e-15)  # linear: predicted exactly
    assert not h.steady("q", 1e-3)
    for t in (4.0, 8.0, 16.0):
        h.append({"time": t, "q": 5.0})
    assert h.steady("q", 1e-3)
    assert StepControl(tolerance=1e-2).next_step(1.0, 4e-2, 2) == pytest.approx(0.45)
    assert StepControl(tolerance=1e-2).next_step(1.0, 0.0, 9) == 1.0  # a hard step does not grow


@pytest.fixture(scope="module")
def creep_hold():
    """The creep protocol: F = 1.0 P_a D (below F_c = 2.37 here, test_creep.py) held with the wall at rest for
    t = 100, then the wall turns for a travel of 1e-3 d."""
    intruder = api.intruder_run(L=8.0, force=1.0, wall_speed=W, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET)
    run = transient_intruder_run(intruder, hold=100.0, travel=1e-3)
    return run, intruder_history(run, log=lambda m: None)


def _phase(out, name):
    return [r for r in out.stepper.history.rows if r["phase"] == name]


def test_the_force_ramp_raises_the_force_in_load_steps_and_yields_less(creep_hold):
    """``ramp``: the force rises over the first 1.0 of the hold in ``RAMP_STAGES`` equal load
    steps, each row at its stage's force, then is held; a ramped load yields a smaller patch
    than the step load of ``creep_hold`` (the same case), and the hold ends at rest as there.
    Why a ramp: the step load of 2.1825 on the paper geometry with the granular disc does not
    converge at any step (docs/results/transient/route.md)."""
    import math

    from ngf.fem.histories import RAMP_STAGES

    intruder = api.intruder_run(L=8.0, force=1.0, wall_speed=W, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET)
    out = intruder_history(transient_intruder_run(intruder, hold=100.0, ramp=1.0, travel=1e-4), log=lambda m: None)
    hold = _phase(out, "hold")

    def stage(row):  # the load step a row's time falls in (the ramp is 1.0 long)
        return min(math.ceil(RAMP_STAGES * row["time"] * (1 - 1e-9)), RAMP_STAGES)

    for r in hold:
        assert r["force_over_PaD"] == pytest.approx(stage(r) / RAMP_STAGES, rel=1e-8)
    assert {stage(r) for r in hold} == set(range(1, RAMP_STAGES + 1))  # every stage has its steps
    peak, step_peak = (max(r["max_fluidity"] for r in rows) for rows in (hold, _phase(creep_hold[1], "hold")))
    assert peak < step_peak
    assert out.phases["hold"]["max_fluidity"] < 1e-4 * peak


def test_hold_phase_no_creep_and_the_fluidity_dies_out(creep_hold):
    """Force held with the wall at rest. The sudden load yields a small patch at the intruder
    (measured: max g = 9e-5 at t = 0.01), which relaxes the stress concentration and dies out
    like 1/t (5e-10 at t = 100); the intruder's travel settles at its elastic-plastic value and
    its speed decays by eight decades: no creep, as the paper reports."""
    _, out = creep_hold
    rows = _phase(out, "hold")
    peak = max(r["max_fluidity"] for r in rows)
    assert out.phases["hold"]["max_fluidity"] < 1e-4 * peak
    assert abs(rows[-1]["intruder_speed"]) < 1e-6 * abs(rows[0]["intruder_speed"])
    late = [r["travel_over_d"] for r in rows if r["time"] > 10.0]
    assert abs(late[-1] - late[0]) < 2e-3 * abs(late[-1])  # the travel settles
    assert rows[-1]["force_over_PaD"] == pytest.approx(1.0, rel=1e-8)


def test_wall_start_makes_the_intruder_creep_along_the_force(creep_hold):
    """Once the wall turns, its shear band fluidizes the bed (the fluidity rises by orders of
    magnitude above the hold's) and the intruder, first carried by the flow, creeps against the
    wall's motion: along the force (negative ``intruder_speed``)."""
    _, out = creep_hold
    creep = _phase(out, "creep")
    assert creep[-1]["max_fluidity"] > 1e3 * out.phases["hold"]["max_fluidity"]
    assert max(r["intruder_speed"] for r in creep) > 0  # carried along at first
    assert creep[-1]["intruder_speed"] < 0  # then creeping along the force
    assert creep[-1]["travel_over_d"] > min(r["travel_over_d"] for r in creep)  # moving along the force again


@pytest.mark.slow
def test_creep_protocol_reaches_the_steady_creep_speed():
    """The paper's creep protocol to the end: F = 1.78 P_a D (0.75 F_c) held for t = 100 with the
    wall at rest, then the wall at 1e-5 until the creep speed is steady; against the steady
    solver's creep solve of the same case (measured -0.78 % after a wall travel of 0.083 d, 59
    steps, 343 s at load 5: docs/results/transient/creep_to_steady_L8.txt)."""
    intruder = api.intruder_run(L=8.0, force=1.78, wall_speed=W, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET)
    steady = api.run_intruder(intruder, log=lambda m: None)["intruder_speed"]
    run = transient_intruder_run(intruder, hold=100.0, travel=1.0, stepping={"steady_tolerance": 1e-4})
    out = intruder_history(run, log=lambda m: None)
    assert out.phases["creep"]["ended"] == "steady"
    assert steady < 0 and out.stepper.history.rows[-1]["intruder_speed"] == pytest.approx(steady, rel=1e-2)


@pytest.fixture(scope="module")
def drag_steady():
    """Steady drag at V = 1e-3 on the reduced geometry (the steady solver's chain from 1e-2)."""
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.paths.cold import cold_drag_solve
    from ngf.fem.paths.walks import walk_speed

    run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET)
    pb = IntruderProblem(run, speed_scale=1e-2, log=lambda m: None)
    pb.set_speed(1e-2)
    cold_drag_solve(pb)
    walk_speed(pb, 1e-3)
    return probes.force(pb)


def test_drag_from_rest_reaches_the_steady_force(drag_steady):
    """The intruder started at V = 1e-3 from the uniform state: the force rises elastically,
    yields and settles within 1 % of the steady solver's drag force."""
    intruder = api.intruder_run(L=8.0, speed=1e-3, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET)
    run = transient_intruder_run(intruder, travel=0.1)
    out = intruder_history(run, log=lambda m: None)
    assert out.phases["drag"]["ended"] == "steady"
    force = out.stepper.history.rows[-1]["force_over_PaD"]
    assert force == pytest.approx(drag_steady, rel=1e-2)
    early = out.stepper.history.rows[0]["force_over_PaD"]
    assert 0 < early < 0.1 * force  # it started from rest, elastically


def test_compressed_start_is_the_elastic_state_below_yield():
    """The decks' compress step: P_a applied to the ring of a stress-free bed. The ring's
    balance makes the outer pressure P_a; plane strain puts mu well below mu_s (~0.14 is the
    paper's figure for a uniform compression), and no fluidity."""
    run = transient_annular_run(_annular(), duration=1e-3, stepping={"initial_state": "compressed",
                                                                      "steady_tolerance": None})
    out = annular_history(run, log=lambda m: None)
    s = out.start
    assert s["initial_state"] == "compressed"
    assert s["compressed_stress_ratio_max"] < run.annular.material.mu_s
    lo, hi = s["compressed_pressure_range"]
    assert 0.5 < lo <= hi < 1.5
    # uniform plane-strain compression: sigma_zz = -2 nu P_a, P = (2 + 2 nu)/3 P_a, mu = 0.144
    # (nu = 0.385 from G, K); the rigid inner wall makes the field non-uniform around that
    assert 0.08 < s["compressed_stress_ratio_mean"] < 0.2


def test_cli_writes_history_and_series(tmp_path):
    out = tmp_path / "ta"
    code = main(["transient", "annular", "--wall-speed", "1e-5", "--mesh", "coarse", "--inner-radius", "10",
                 "--outer-radius", "30", "--duration", "0.5", "--steady-tolerance", "0", "--quiet", "--out", str(out)])
    assert code == 0
    header = (out / "history.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == HISTORY_COLUMNS
    data = json.loads((out / "result.json").read_text())
    assert data["route"] == "time-stepped" and data["converged"] and data["steps"] >= 2
    assert (out / "fields.pvd").exists() and (out / "history.png").exists()
    assert data["config"]["stepping"]["shear_modulus"] == G_M


@pytest.mark.parametrize("argv, field", [
    (["transient", "intruder", "--speed", "1e-4", "--element", "q2"], "element"),
    (["transient", "intruder", "--speed", "1e-4", "--element", "q1", "--intruder-interior", "material"], "element"),
    (["transient", "intruder", "--speed", "1e-4", "--hold", "10"], "hold"),
    (["transient", "intruder", "--force", "1", "--wall-speed", "1e-5", "--hold", "10", "--ramp", "20"], "ramp"),
    (["transient", "intruder", "--force", "1", "--wall-speed", "1e-5", "--hold", "10", "--ramp", "-1"], "ramp"),
    (["transient", "annular", "--shear-modulus", "-5"], "shear_modulus"),
    (["transient", "annular", "--steady-tolerance", "2"], "steady_tolerance"),
])
def test_cli_bad_input_exit_2(argv, field, capsys, tmp_path, monkeypatch):
    import ngf.transient_api as ta

    monkeypatch.setattr(ta, "run_transient", lambda *a, **k: pytest.fail("no solve on bad input"))
    assert main([*argv, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err


def test_stepping_schema_names_the_field():
    with pytest.raises(ValueError, match="max_step"):
        TimeStepping(first_step=1e-2, max_step=1e-3)
    with pytest.raises(InputError, match="hold"):
        transient_intruder_run(api.intruder_run(L=8.0, speed=1e-3, mesh_settings=SMALL_MESH, **SMALL), hold=5.0)


class _Killed(Exception):
    pass


def test_killed_run_resumes_from_its_checkpoint(tmp_path):
    """A run stopped after some steps and run again continues from its last checkpoint (no
    step taken twice) and ends where the uninterrupted run ends, to 1e-10."""
    import ngf.transient_api as ta

    run = transient_annular_run(_annular(), duration=2.0, stepping={"steady_tolerance": None, "first_step": 1e-6})
    whole = ta.run_transient(run, log=lambda m: None)
    seen = []

    def killing_log(msg):
        seen.append(msg)
        if sum(" it 0" in m for m in seen) == 4:  # the 4th step begins: three are saved
            raise _Killed

    ck = tmp_path / "checkpoint"
    with pytest.raises(_Killed):
        ta.run_transient(run, log=killing_log, checkpoint_dir=ck, interval=0.0)
    assert (ck / "checkpoint.json").exists()
    resumed = ta.run_transient(run, log=lambda m: None, checkpoint_dir=ck, interval=0.0)
    assert resumed["resumed_from_checkpoint"] and not whole["resumed_from_checkpoint"]
    assert resumed["steps"] == whole["steps"]
    assert resumed["stress_ratio_wall"] == pytest.approx(whole["stress_ratio_wall"], rel=1e-10)
    assert resumed["time"] == pytest.approx(whole["time"], rel=1e-12)
    fresh = ta.run_transient(run, log=lambda m: None, checkpoint_dir=ck, restart=True, interval=0.0)
    assert not fresh["resumed_from_checkpoint"]


def test_dynamic_fluidity_lags_and_reaches_the_same_steady_state(long_time):
    """The dynamic form ``t0 dg/dt = ...`` (``fluidity_time``) changes the yield transient
    (measured: the delayed fluidization lets the stress overshoot and the fluidity at t = 6
    is 3.2e-5 against 1.3e-5 without it) and not the steady state."""
    run, out = long_time
    t0 = 10.0  # yield begins near t = 3.5 (wall travel 3.5e-5 d)
    dyn = annular_history(run.model_copy(update={"stepping": run.stepping.model_copy(update={"fluidity_time": t0})}),
                          log=lambda m: None)
    assert dyn.phases["shear"]["ended"] == "steady"
    final = dyn.stepper.history.rows[-1]["stress_ratio_wall"]
    assert final == pytest.approx(out.stepper.history.rows[-1]["stress_ratio_wall"], abs=2e-5)

    def fluidity_at(history, t):
        rows = history.rows
        times = np.array([r["time"] for r in rows])
        return np.interp(t, times, [r["max_fluidity"] for r in rows])

    lagged, instantaneous = fluidity_at(dyn.stepper.history, 6.0), fluidity_at(out.stepper.history, 6.0)
    assert abs(lagged - instantaneous) > 0.5 * instantaneous


def _disc_mean_pressure(pb):
    from ngsolve import Integrate

    from ngf.fem.intruder import P_IN

    region = pb.mesh.Materials("intruder")
    return Integrate(pb.state.components[P_IN], pb.mesh, definedon=region) / pb.disc_area


def test_granular_disc_keeps_its_mean_pressure():
    """The disc meshed as granular material behind the ring (``material``, the paper's
    supplement) has its own pressure: the ring's constraint force is a jump of the normal
    stress. Its mean dilatation is the ring's normal motion, which integrates to zero, so its
    mean pressure stays at the P_a it starts from while the drag loads it elastically."""
    intruder = api.intruder_run(L=8.0, speed=1e-3, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET,
                                intruder_fluidity="material")
    run = transient_intruder_run(intruder, travel=2e-6, stepping={"steady_tolerance": None})
    out = intruder_history(run, log=lambda m: None)
    pb, rows = out.cell, out.stepper.history.rows
    assert len(rows) >= 3 and 0 < rows[0]["force_over_PaD"] < rows[-1]["force_over_PaD"]
    assert _disc_mean_pressure(pb) == pytest.approx(1.0, abs=1e-8)
    p = pb.state.vec.FV().NumPy()[pb.pressure_dofs()]
    assert p.max() - p.min() > 1e-3  # and yet the pressure field is not uniform: the disc is loaded


@pytest.mark.slow
def test_granular_disc_drag_from_rest_reaches_the_steady_granular_disc():
    """The time-stepped drag of the granular disc at V = 1e-3 from rest settles on the steady
    solver's force for the same disc (measured 3.86792 against 3.86918, -0.03 %; the rigid
    ``filled`` disc's steady force is 3.15715: docs/results/transient/interior_L8.txt)."""
    intruder = api.intruder_run(L=8.0, speed=1e-3, mesh_settings=SMALL_MESH, **SMALL, solver=QUIET,
                                intruder_fluidity="material")
    out = intruder_history(transient_intruder_run(intruder, travel=0.1), log=lambda m: None)
    assert out.phases["drag"]["ended"] == "steady"
    steady = api.run_intruder(intruder, log=lambda m: None)
    assert out.stepper.history.rows[-1]["force_over_PaD"] == pytest.approx(steady["force_over_PaD"], rel=1e-2)
    assert steady["force_over_PaD"] > 1.1 * 3.15715  # not the rigid disc's


@pytest.mark.slow
def test_the_step_residual_in_machine_code_is_the_program_s(machine_code_agrees):
    """``solver.native_code`` for the time step: NGSolve's machine code of the step's residual
    (the stored deviator's return map at the quadrature points, the volumetric law, the
    fluidity balance) gives the expression program's residual and Jacobian-vector product,
    at the annulus's elastic start with the wall moving. Waits for the compile (minutes of
    compiler: ``-m slow``); runs on meshes above ``NATIVE_CODE_MIN_DOFS`` compile it in the
    background."""
    cell = AnnulusCell(_annular(), log=lambda m: None)
    st = TimeStepper(cell, G_M, K_M, StepControl(first_step=1e-3), log=lambda m: None)
    st.uniform_start()
    cell.set_wall_velocity(W)
    machine_code_agrees(st._build_form, cell.state.vec)
