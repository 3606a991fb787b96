"""The axisymmetric annular cell (``ngf annular --dim axisym``) against the 1D solver, and
the exact properties of its gravity-loaded state (reduced size: R_i = 20, R_o = 50).

Gravity off, nothing depends on ``z``: the cell must reproduce the 1D annular solution
(issue 18: velocity to 1e-3 of the wall speed, ``mu_w`` to 1e-4). Gravity on, with
frictionless top and bottom, the exact state is still a pure swirl with the hydrostatic
pressure ``P = 1 - Bo (z - H/2)`` (P1 represents it exactly), and in both cases the torques
on the two cylinders balance (no torque on frictionless lids): a wrong factor ``r`` in
the measure or a wrong hoop term breaks one of these.

Measured (2026-12-16, default mesh, wall speed 1e-4, H = 2 d): max |v - v_1D|/W 2.0e-4,
mu_w - mu_w(1D) = -2.6e-6, v_theta(top) - v_theta(bottom) 3e-16
(shown on the paper's geometry in docs/results/axisym/).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from ngf import cli
from ngf.api import annular_run
from ngf.axisym import solve_axisymmetric
from ngf.fem.annular_axisym import solve_annular_axisym

GEOMETRY = {"inner_radius": 20.0, "outer_radius": 50.0}
WALL_SPEED = 1e-4
_cache: dict = {}


def solve(gravity="off", height=2.0, acceleration=None, top="frictionless", pressure_floor=None):
    key = (gravity, height, acceleration, top, pressure_floor)
    if key not in _cache:
        cell = {"height": height, "gravity": gravity, "top": top,
                **({} if acceleration is None else {"acceleration": acceleration})}
        reg = {} if pressure_floor is None else {"regularization": {"pressure_floor": pressure_floor}}
        run = annular_run(wall_speed=WALL_SPEED, dim="axisym", geometry=GEOMETRY, axisym=cell, **reg)
        _cache[key] = solve_annular_axisym(run, log=lambda m: None)
    return _cache[key]


def reference():
    return solve_axisymmetric(WALL_SPEED, solve().run.material, GEOMETRY["inner_radius"], GEOMETRY["outer_radius"])


def test_without_gravity_equals_the_1d_solution():
    sol, ref = solve(), reference()
    for z in (0.0, 0.3, 1.0, 2.0):
        p = sol.radial_profile(n=301, height=z)
        err = np.max(np.abs(p["v_over_wall_speed"] - ref.velocity_over_wall_speed(p["r"])))
        assert err < 1e-3, (z, err)
    assert abs(sol.wall_torque_stress_ratio() - ref.mu_wall) < 1e-4


def test_the_outer_wall_is_at_rest():
    """No slip at ``R_o`` exactly: the interpolated 1D start is not 0 there (2.6e-6 of the wall
    speed here before the start wrote the zeros) and Newton never moves Dirichlet values."""
    sol = solve()
    assert np.max(np.abs(sol.sample(sol.velocity[2], [50.0, 50.0], [0.0, 1.0]))) < 1e-14


def test_without_gravity_nothing_depends_on_z_and_there_is_no_meridional_flow():
    sol = solve()
    r = np.linspace(20.0, 50.0, 61)
    bottom, top = (sol.sample(sol.velocity[2], r, np.full_like(r, z)) for z in (0.0, 2.0))
    assert np.max(np.abs(top - bottom)) < 1e-8
    for component in sol.velocity[:2]:
        assert np.max(np.abs(sol.sample(component, r, np.full_like(r, 1.0)))) < 1e-8
    assert np.max(np.abs(sol.sample(sol.pressure, r, np.full_like(r, 0.5)) - 1)) < 1e-8


@pytest.mark.parametrize("gravity", ["off", "on"])
def test_torques_on_the_two_cylinders_balance(gravity):
    sol = solve(gravity, height=2.0 if gravity == "off" else 10.0)
    assert sol.wall_torque("outer") / sol.wall_torque("inner") == pytest.approx(1.0, abs=1e-9)


def test_gravity_gives_the_hydrostatic_pressure():
    sol = solve("on", height=10.0)
    bo = sol.weight
    assert bo == pytest.approx(2450 * 9.80665 * 1e-3 / 1e3)  # rho_s g d / P_a of the glass beads
    r, z = np.meshgrid(np.linspace(20.5, 49.5, 13), np.linspace(0.2, 9.8, 9))
    P = sol.sample(sol.pressure, r, z)
    np.testing.assert_allclose(P, 1 - bo * (z.ravel() - 5.0), atol=1e-8)  # heavier at the bottom
    for component in sol.velocity[:2]:
        assert np.max(np.abs(sol.sample(component, r, z))) < 1e-8


def test_gravity_makes_the_swirl_depend_on_height():
    """With gravity the swirl depends on ``z``, weakly: ``v/W`` is nearly independent of the
    pressure level in the rate-independent regime, so the pressure range 0.88-1.12 moves it by
    1.5e-4 at most (measured; the top, under less pressure, reaches farther out), far above
    the 3e-16 of the gravity-free cell. A tiny ``g`` gives back the gravity-free state."""
    sol = solve("on", height=10.0)
    r = np.linspace(21.0, 30.0, 10)
    bottom, top = (sol.sample(sol.velocity[2], r, np.full_like(r, z)) for z in (0.0, 10.0))
    assert 1e-4 < np.max(top - bottom) < 1e-3
    assert np.all(top > bottom)
    light = solve("on", height=2.0, acceleration=1e-6)
    p, q = light.radial_profile(n=101), solve().radial_profile(n=101)
    assert np.max(np.abs(p["v_over_wall_speed"] - q["v_over_wall_speed"])) < 1e-6


def test_cli_writes_the_same_profile_as_the_other_dimensions(tmp_path):
    out = tmp_path / "axisym"
    argv = ["annular", "--dim", "axisym", "--H", "2", "--inner-radius", "20", "--outer-radius", "50",
            "--wall-speed", "1e-4", "--mesh", "coarse", "--out", str(out), "--quiet"]
    assert cli.main(argv) == 0
    res = json.loads((out / "result.json").read_text())
    assert res["dim"] == "axisym" and res["H_over_d"] == 2.0 and res["gravity"] == "off"
    assert set(res["profile"]) == {"r_over_d", "distance_over_d", "v_over_wall_speed", "fluidity", "stress_ratio",
                                   "v_over_wall_speed_1d"}
    assert res["max_velocity_difference_to_1d"] < 2e-3
    assert (out / "profile.csv").exists() and (out / "fields.vtu").exists()


# --- free surface (issue 18 item 1, first step): traction-free top, P -> 0 there -------------


def test_free_surface_pressure_is_hydrostatic_from_zero_and_torques_balance():
    sol = solve("on", height=10.0, top="free")
    bo = sol.weight
    r, z = np.meshgrid(np.linspace(20.5, 49.5, 13), np.linspace(0.0, 10.0, 11))
    np.testing.assert_allclose(sol.sample(sol.pressure, r, z), bo * (10.0 - z.ravel()), atol=1e-8)
    for component in sol.velocity[:2]:
        assert np.max(np.abs(sol.sample(component, r, z))) < 1e-8
    assert sol.wall_torque("outer") / sol.wall_torque("inner") == pytest.approx(1.0, abs=1e-9)


def test_free_surface_does_not_depend_on_the_pressure_floor():
    """``P_eff = floored(P, P_min)`` where ``P -> 0``: measured (2026-12-16, H = 10 d,
    Bo = 0.024, P from 0 to 0.24): mu_w = 0.3997230 (P_min 1e-4), 0.3993952 (1e-6), 0.3993919
    (1e-8); v_theta at 2 d from the wall the same to 1e-7 between 1e-6 and 1e-8. The floor
    of the default regularization, 1e-6, is converged to 4e-6 in mu_w."""
    default, low = solve("on", height=10.0, top="free"), solve("on", height=10.0, top="free", pressure_floor=1e-8)
    assert abs(default.wall_torque_stress_ratio() - low.wall_torque_stress_ratio()) < 1e-5
    r = np.linspace(20.0, 50.0, 121)
    for z in (0.0, 5.0, 10.0):
        zz = np.full_like(r, z)
        assert np.max(np.abs(default.sample(default.velocity[2], r, zz) - low.sample(low.velocity[2], r, zz))) < 1e-6
