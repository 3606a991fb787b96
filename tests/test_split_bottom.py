"""The split-bottom cell (``ngf split-bottom``, issue 18) on a reduced size: R = 30 d,
R_s = 20 d, lengths in d, stresses in rho_s g d, speeds in sqrt(g d).

What is checked: bad inputs exit 2 naming the field; a reduced cell converges and writes its
result; the surface profile ``omega/Omega`` runs from ~0 at the axis to ~1 at the wall (and the
other way with the disc turning); the fitted centre lies between the axis and ``R_s`` and
moves inward as ``H`` grows, within a factor of two of the experiments'
``(R_s - R_c)/R_s = (H/R_s)^(5/2)`` at ``H/R_s = 0.5``; the centre and width do not depend on the
pressure floor of the free surface; a mesh check (coarse against default).

Measured (2026-12-17, this cell, default mesh, 22 tests in 205 s on the loaded machine): H = 3: R_c = 19.72, W = 1.99; H = 6:
R_c = 18.90, W = 2.92; H = 10: R_c = 16.66, W = 4.42 ((R_s - R_c)/R_s = 0.167 against the
law's 0.177). The numbers the tolerances below rest on are in the docstrings of the tests.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from bad_input import assert_bad_input
from ngf import api, cli
from ngf.config import SplitBottomRun, load_run
from ngf.errors import InputError

CELL = {"R_s": 20.0, "R": 30.0}
_cache: dict = {}


def solve(H: float, mesh: str = "default", turning: str = "outer", **sections):
    key = (H, mesh, turning, json.dumps(sections, sort_keys=True))
    if key not in _cache:
        run = api.split_bottom_run(H, mesh=mesh, turning=turning, solver={"progress": False}, **CELL, **sections)
        _cache[key] = api.run_split_bottom(run, log=lambda m: None)
    return _cache[key]


BAD = [
    (["--R-s", "40", "--R", "30"], ["cell.split_radius", "40"]),
    (["--H", "-2"], ["cell.height", "-2"]),
    (["--H", "0"], ["cell.height"]),
    (["--H-over-Rs", "0"], ["H_over_Rs"]),
    (["--R-s", "0"], ["cell.split_radius"]),
    (["--split-width", "8", "--R-s", "20", "--R", "30"], ["cell.split_width", "2.5"]),
    (["--wall-speed", "-1e-3"], ["wall_speed"]),
    (["--A", "-1"], ["material.A"]),
    (["--mu-s", "0.7"], ["regularization.stress_ratio_cap"]),  # the cap 0.6 must exceed mu_s
    (["--mesh", "huge"], ["mesh", "huge"]),
    (["--mesh-size", "0.01"], ["mesh.size"]),
    (["--pressure-floor", "0"], ["regularization.pressure_floor"]),
]


@pytest.mark.parametrize("argv, words", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_exits_2_naming_the_field(tmp_path, capsys, argv, words):
    assert_bad_input(capsys, ["split-bottom", *argv, "--out", str(tmp_path / "o"), "--quiet"], words, tmp_path / "o")


@pytest.mark.parametrize("argv", [["--H", "3", "--H-over-Rs", "0.2"], ["--turning", "middle"]])
def test_argument_errors_exit_2(tmp_path, argv):
    with pytest.raises(SystemExit) as stop:
        cli.main(["split-bottom", *argv, "--out", str(tmp_path / "o")])
    assert stop.value.code == 2


def test_the_run_model_defaults_and_the_height_as_a_fraction_of_R_s():
    run = SplitBottomRun()
    assert (run.cell.radius, run.cell.split_radius, run.material.A, run.material.mu_s, run.material.b) == (
        105.0, 85.0, 0.48, 0.3819, 0.9377)
    # a material table without A keeps the 3D amplitude (not the plane's 1.8)
    assert SplitBottomRun(material={"mu_s": 0.35}).material.A == 0.48
    assert api.split_bottom_run(H_over_Rs=0.25, R_s=40.0, R=50.0).cell.height == 10.0
    with pytest.raises(InputError) as err:
        api.split_bottom_run(H=3.0, H_over_Rs=0.2)
    assert "H_over_Rs" in str(err.value)


def test_the_example_run_file_is_the_command_s_run():
    """``examples/run-split-bottom.toml`` is a split-bottom run, the same as the flags say."""
    from pathlib import Path

    by_file = load_run(Path(__file__).parents[1] / "examples" / "run-split-bottom.toml")
    by_flags = api.split_bottom_run(12.0, 40.0, 50.0, 0.48, 1e-2, "coarse")
    assert by_file == by_flags


def test_a_reduced_cell_converges_and_writes_its_result(tmp_path):
    out = tmp_path / "sb"
    argv = ["split-bottom", "--H", "6", "--R-s", "20", "--R", "30", "--mesh", "coarse", "--out", str(out), "--quiet"]
    assert cli.main(argv) == 0
    res = json.loads((out / "result.json").read_text())
    assert res["converged"] and res["H_over_d"] == 6.0 and res["R_s_over_d"] == 20.0
    assert {"r_over_d", "v_over_wall_speed"} <= set(res["surface_profile"])
    assert 0 < res["shear_zone_center_over_d"] < 20.0 and res["shear_zone_width_over_d"] > 0
    for key in ("config", "ngf_version", "ngsolve_version", "residual_history", "timings", "dofs", "elements",
                "mesh_size_over_d", "convergence"):
        assert key in res, key
    assert res["convergence"]["final_residual"] < 1e-9
    assert (out / "fields.vtu").exists() and (out / "profile.csv").exists()


def test_the_surface_profile_runs_from_rest_at_the_axis_to_the_wall_speed():
    res = solve(6.0)
    r, v = np.asarray(res.profile["r_over_d"]), np.asarray(res.profile["v_over_wall_speed"])
    assert np.max(np.abs(v[r < 10])) < 1e-3  # the dead zone over the disc at rest
    assert abs(v[-1] - 1) < 1e-12 and np.min(v[r > 25]) > 0.99  # rigid rotation with the wall
    assert np.all(np.diff(v) > -1e-6)  # monotone
    assert res["max_stress_ratio"] < res["config"]["regularization"]["stress_ratio_cap"]  # the cap is inactive
    # the fit describes the profile: its residual is small against the jump of 1
    assert res["shear_zone_fit"]["rms"] < 0.01


def test_the_centre_lies_inside_R_s_and_moves_inward_as_H_grows():
    """Measured: R_c = 19.72 (H = 3), 18.90 (6), 16.66 (10); the law (H/R_s)^(5/2) gives
    (R_s - R_c)/R_s = 0.0087, 0.049, 0.177: at H = 10 the shift is 0.167, 0.94 of the law."""
    centres = [solve(H)["shear_zone_center_over_d"] for H in (3.0, 6.0, 10.0)]
    assert 0 < centres[2] < centres[1] < centres[0] < 20.0
    shift = (20.0 - centres[2]) / 20.0
    assert 0.5 < shift / 0.5**2.5 < 2.0  # a factor of two off the experiments' law fails
    widths = [solve(H)["shear_zone_width_over_d"] for H in (3.0, 6.0, 10.0)]
    assert widths[0] < widths[1] < widths[2]  # the zone widens as H grows


def test_the_disc_turning_gives_the_mirror_profile():
    res = solve(6.0, turning="inner")
    r, v = np.asarray(res.profile["r_over_d"]), np.asarray(res.profile["v_over_wall_speed"])
    assert np.min(v[r < 10]) > 0.99 and abs(v[-1]) < 1e-12
    assert 0 < res["shear_zone_center_over_d"] < 20.0


def test_the_shear_zone_does_not_depend_on_the_pressure_floor():
    """The free surface's ``P_eff = floored(P, P_min)``: measured (2026-12-17, H = 6) against
    P_min = 1e-6 (the default; R_c = 18.8969, W = 2.9172): P_min = 1e-4 moves R_c by -3.6e-5 d
    and W by +3.0e-5 d, 1e-8 by 3.6e-7 and -3.0e-7 d (linear in P_min). Asserted: 1e-2 d."""
    base = solve(6.0)
    for floor in (1e-4, 1e-8):
        other = solve(6.0, regularization={"pressure_floor": floor})
        assert abs(other["shear_zone_center_over_d"] - base["shear_zone_center_over_d"]) < 1e-2
        assert abs(other["shear_zone_width_over_d"] - base["shear_zone_width_over_d"]) < 1e-2


def test_mesh_check_coarse_against_default():
    """The coarse mesh (2 d, 1 d at the split) against the default (1 d, 0.5 d): measured
    (H = 6) R_c +0.018 d, W -0.006 d. Asserted: 0.2 d (a tenth of the zone's width)."""
    coarse, default = solve(6.0, mesh="coarse"), solve(6.0)
    assert abs(coarse["shear_zone_center_over_d"] - default["shear_zone_center_over_d"]) < 0.2
    assert abs(coarse["shear_zone_width_over_d"] - default["shear_zone_width_over_d"]) < 0.2


def test_a_slow_wall_is_reached_by_continuation_in_the_wall_speed():
    """Wall speed 1e-3: the solve starts at 1e-2 and walks log10(wall speed) down (at 1e-3
    from the start the Newton stalled on R = 50, H = 12). Measured on this cell (H = 6,
    coarse mesh, 31 Newton steps against 19 at 1e-2): R_c moves by +0.021 d and W by -0.065 d
    (-2.2 %) from 1e-2 to 1e-3."""
    fast, slow = solve(6.0, "coarse"), solve(6.0, "coarse", wall_speed=1e-3)
    assert slow["wall_speed"] == 1e-3 and slow["newton_iterations"] > fast["newton_iterations"]
    assert abs(slow["shear_zone_center_over_d"] - fast["shear_zone_center_over_d"]) < 0.1
    assert 0.9 < slow["shear_zone_width_over_d"] / fast["shear_zone_width_over_d"] < 0.995  # narrower when slower
