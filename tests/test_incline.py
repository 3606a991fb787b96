"""The incline (``ngf incline``, issue 18): a layer of thickness H down a rough plane at theta,
1D in depth; lengths in d, stresses in rho_s g d, speeds in sqrt(g d).

What is checked: bad inputs exit 2 naming the field; the command, the run file and the API
agree and write their result; the local (Bagnold) limit for thick layers well above the
yield angle; the exact identity of the steady law with zero flux at both ends (surface speed
= Bagnold's at any H and A); the stopping height of the dynamic law from the flowing branch
against the closed form ``pi A/(2 sqrt(tan theta - mu_s))`` and the eigenvalue problem; rest
below it; the profile against ``scipy.integrate.solve_bvp`` (a factor of two in ``b`` moves
the check's number by 0.5, its tolerance is 1e-7); the pressure floor and the points.

Measured (2026-12-18, this machine loaded, each solve under a second): theta = 30 deg, dynamic
law, g(0) = 0: surface speed 4.2 %, 1.05 %, 0.26 % below Bagnold's at H = 50, 200, 800 d (like
1/H: the boundary layer xi = A/sqrt(mu - mu_s) = 1.09 d at the base); H = 10 d at 25 deg
against solve_bvp: velocity 5e-10 of the surface speed for both laws and both bases;
H_stop at 22/25/30 deg: continuation 5e-7 from the closed form, eigenvalue 1e-12; P_min
1e-4 / 1e-6 / 1e-8 (H = 10, 25 deg, dynamic): surface speed 1.206761 / 1.206044 / 1.205980
(the default floor moves it by 5e-5 relative; steady law 2e-7).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from bad_input import assert_bad_input
from ngf import api, cli, incline
from ngf.config import InclineRun, load_run

QUIET = {"log": lambda m: None}

BAD = [
    (["--H", "-2"], ["height", "-2"]),
    (["--H", "0"], ["height"]),
    (["--theta", "90"], ["theta_deg", "90"]),
    (["--theta", "-5"], ["theta_deg"]),
    (["--A", "0"], ["material.A"]),
    (["--mu-s", "1.5"], ["material.mu_s"]),
    (["--points", "4"], ["solver.points"]),
    (["--pressure-floor", "0"], ["solver.pressure_floor"]),
    (["--stopping-height", "--theta", "20"], ["theta_deg", "theta_s"]),  # below the yield angle
    (["--stopping-height", "--fluidity-law", "steady"], ["fluidity_law", "no stopping height"]),
    (["--stopping-height", "--base-fluidity", "zero_flux"], ["base_fluidity"]),
    (["--stopping-height", "--H", "3"], ["--H"]),
]


@pytest.mark.parametrize("argv, words", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_exits_2_naming_the_field(tmp_path, capsys, argv, words):
    assert_bad_input(capsys, ["incline", *argv, "--out", str(tmp_path / "o"), "--quiet"], words, tmp_path / "o")


def test_a_bad_choice_is_an_argument_error(tmp_path):
    with pytest.raises(SystemExit) as stop:
        cli.main(["incline", "--fluidity-law", "local", "--out", str(tmp_path / "o")])
    assert stop.value.code == 2


def test_the_command_writes_its_result(tmp_path):
    out = tmp_path / "inc"
    assert cli.main(["incline", "--H", "10", "--theta", "25", "--out", str(out), "--quiet"]) == 0
    res = json.loads((out / "result.json").read_text())
    assert res["converged"] and res["flowing"] and res["H_over_d"] == 10.0 and res["theta_deg"] == 25.0
    assert {"z_over_d", "velocity", "fluidity"} <= set(res["profile"])
    assert res["surface_speed"] == pytest.approx(res["profile"]["velocity"][-1], rel=1e-12)
    for key in ("config", "ngf_version", "solver_settings", "residual_history", "timings", "convergence"):
        assert key in res, key
    assert res["convergence"]["final_residual"] < 1e-10
    assert (out / "profile.csv").exists()


def test_the_run_file_is_the_command_s_run(tmp_path):
    by_file = load_run(Path(__file__).parents[1] / "examples" / "run-incline.toml")
    assert isinstance(by_file, InclineRun)
    assert by_file == api.incline_run(20.0, 25.0, A=0.48, mu_s=0.3819, b=0.9377)
    assert InclineRun(material={"mu_s": 0.35}).material.A == 0.48  # the 3D amplitude without A
    assert cli.main(["run", str(Path(__file__).parents[1] / "examples" / "run-incline.toml"), "--out",
                     str(tmp_path / "r"), "--quiet"]) == 0


@pytest.mark.parametrize("law", ["dynamic", "steady"])
def test_thick_layers_well_above_yield_approach_the_local_bagnold_profile(law):
    """theta = 30 deg (9 deg above theta_s), g(0) = 0: the velocity profile approaches the local
    v = (2/3)(mu - mu_s)/b sqrt(cos theta) (H^(3/2) - (H - z)^(3/2)) like 1/H (measured 4.2 %
    / 1.05 % at H = 50 / 200 for the dynamic law, 3.4 % / 0.83 % steady)."""
    gaps = []
    for H in (50.0, 200.0):
        run = api.incline_run(H, 30.0, law=law)
        sol = incline.solve_incline(run, **QUIET)
        z = np.linspace(0, H, 401)
        local = incline.bagnold_velocity(z, run)
        gaps.append(np.max(np.abs(sol.velocity(z) - local)) / local[-1])
    assert gaps[1] < 0.015
    assert 3.0 < gaps[0] / gaps[1] < 5.0  # ~ 1/H: a base boundary layer of fixed width


def test_the_steady_law_with_zero_flux_has_the_bagnold_surface_speed_exactly():
    """Integrating A^2 g'' = |mu - mu_s| (g - g_loc) over the layer with g' = 0 at both ends:
    int g = int g_loc, so mu int g is the local surface speed, for any A and H (the floor
    P_min changes the local integral by ~1e-7)."""
    for H, A in ((3.0, 0.48), (10.0, 1.8)):
        run = api.incline_run(H, 25.0, A=A, law="steady", base="zero_flux")
        sol = incline.solve_incline(run, **QUIET)
        assert sol.surface_speed == pytest.approx(float(incline.bagnold_velocity(H, run)), rel=2e-6)
        assert np.ptp(sol.fluidity(np.linspace(0, H, 50))) > 0  # the profile itself is not the local one


@pytest.mark.parametrize("theta", [22.0, 30.0])
def test_the_stopping_height_from_the_flowing_branch_is_the_closed_form(theta):
    """Measured: continuation 5e-7 from pi A/(2 sqrt(tan theta - mu_s)) (5.0688 d at 22 deg,
    1.7055 d at 30 deg), the eigenvalue root 1e-12."""
    res = api.stopping_height(theta, **QUIET)
    closed = math.pi * 0.48 / (2 * math.sqrt(math.tan(math.radians(theta)) - 0.3819))
    assert res["H_stop_over_d_closed_form"] == pytest.approx(closed, rel=1e-14)
    assert res["H_stop_over_d"] == pytest.approx(closed, rel=1e-5)
    assert res["H_stop_over_d_eigen"] == pytest.approx(closed, rel=1e-9)
    H, v = np.asarray(res.profile["H_over_d"]), np.asarray(res.profile["surface_speed"])
    assert np.all(np.diff(H) < 0) and np.all(np.diff(v) < 0) and H[-1] > closed  # walked down, all flowing


def test_below_the_stopping_height_the_layer_is_at_rest_and_above_it_flows():
    hs = incline.stopping_height_closed_form(25.0, api.incline_run().material)
    below = incline.solve_incline(api.incline_run(0.95 * hs, 25.0), **QUIET)
    above = incline.solve_incline(api.incline_run(1.05 * hs, 25.0), **QUIET)
    assert not below.flowing and below.surface_speed == 0.0
    assert above.flowing and 0 < above.surface_speed < 0.05
    # the steady law flows at the same thickness: it has no stopping height
    assert incline.solve_incline(api.incline_run(0.95 * hs, 25.0, law="steady"), **QUIET).surface_speed > 0.05
    # below the yield angle: rest at any thickness, for both laws
    for law in ("dynamic", "steady"):
        assert incline.solve_incline(api.incline_run(100.0, 20.0, law=law), **QUIET).surface_speed == 0.0


@pytest.mark.parametrize("law, base", [("dynamic", "zero"), ("steady", "zero"), ("dynamic", "zero_flux")])
def test_the_profile_matches_an_independent_solve_bvp(law, base):
    """Measured: 5e-10 of the surface speed; with b doubled the same number is 0.5."""
    run = api.incline_run(10.0, 25.0, law=law, base=base)
    sol = incline.solve_incline(run, **QUIET)
    check = incline.solve_bvp_check(run)
    assert check["status"] == 0
    gap = np.max(np.abs(sol.velocity(check["z"]) - check["velocity"])) / sol.surface_speed
    assert gap < 1e-7
    wrong = incline.solve_bvp_check(run.model_copy(update={"material": run.material.model_copy(update={"b": 2 * run.material.b})}))
    assert np.max(np.abs(sol.velocity(wrong["z"]) - wrong["velocity"])) / sol.surface_speed > 100 * 1e-7


def test_the_pressure_floor_and_the_points_do_not_move_the_surface_speed():
    """P_min 1e-6 -> 1e-8 (the free surface's floor): 5e-5 relative for the dynamic law
    (1e-4 -> 1e-6: 6e-4: the change falls like sqrt(P_min)); 16 -> 48 points: 1e-7."""
    speed = {}
    for pmin in (1e-6, 1e-8):
        for n in (16, 32):
            run = api.incline_run(10.0, 25.0, solver={"pressure_floor": pmin, "points": n})
            speed[pmin, n] = incline.solve_incline(run, **QUIET).surface_speed
    assert speed[1e-8, 32] == pytest.approx(speed[1e-6, 32], rel=1e-4)
    assert speed[1e-6, 16] == pytest.approx(speed[1e-6, 32], rel=1e-6)


def test_the_material_knobs_reach_the_run(tmp_path):
    out = tmp_path / "k"
    argv = ["incline", "--H", "8", "--theta", "28", "--A", "1.2", "--mu-s", "0.35", "--b", "0.8", "--fluidity-law",
            "steady", "--base-fluidity", "zero_flux", "--points", "20", "--out", str(out), "--quiet"]
    assert cli.main(argv) == 0
    cfg = json.loads((out / "result.json").read_text())["config"]
    assert (cfg["material"]["A"], cfg["material"]["mu_s"], cfg["material"]["b"]) == (1.2, 0.35, 0.8)
    assert (cfg["fluidity_law"], cfg["base_fluidity"], cfg["solver"]["points"], cfg["theta_deg"]) == ("steady", "zero_flux", 20, 28.0)
