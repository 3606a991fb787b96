"""The Python API: the same functions the ``ngf`` command calls, usable in a notebook.

>>> import ngf
>>> res = ngf.solve_annular(wall_speed=1e-5, A=1.8, dim=1)
>>> round(res["stress_ratio_wall"], 4)
0.3849

Every function validates its input once (:mod:`ngf.config`), returns a
:class:`~ngf.results.Result` of a converged solve, or raises
:class:`~ngf.errors.InputError` / :class:`~ngf.errors.ConvergenceError`.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from . import axisym, plots
from .config import AnnularRun, mesh_preset, validate
from .results import Result, provenance, read_velocity_profile

PROFILE_POINTS = 401
SHEAR_ZONE_LEVELS = 10  # heights of the split-bottom cell's bulk shear-zone fits


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def annular_run(
    wall_speed: float = 1e-5,
    A: float = 1.8,
    dim: int = 2,
    mesh: str = "default",
    **sections,
) -> AnnularRun:
    """Build a validated :class:`AnnularRun` from keyword arguments.

    ``sections`` may hold ``material``, ``geometry``, ``axisym``, ``regularization``, ``solver``
    (dicts of their fields) or a full ``mesh_settings`` dict overriding the preset ``mesh``.
    """
    material = {"A": A, **sections.pop("material", {})}
    settings = sections.pop("mesh_settings", None)
    data = {
        "wall_speed": wall_speed,
        "dim": dim,
        "material": material,
        "mesh": settings if settings is not None else mesh_preset(mesh).model_dump(),
        "mesh_preset": None if settings is not None else mesh,
        **sections,
    }
    return validate(AnnularRun, data)


def run_annular(run: AnnularRun, log=_stderr, warm: Result | None = None) -> Result:
    """Solve steady annular shear (1D axisymmetric, 2D finite elements, or the axisymmetric
    cell of height ``axisym.height`` on its (r, z) half-plane, ``dim = "axisym"``).

    ``warm``: the Result of a neighbouring run (a ladder's previous point); the 1D solver
    starts its root search from its wall stress ratio (``data["start"]`` says ``"warm"``).
    2D runs start from the 1D solution in any case.
    """
    if run.dim == 1:
        return _annular_1d(run, warm)
    return _annular_axisym(run, log) if run.dim == "axisym" else _annular_2d(run, log)


def solve_annular(wall_speed: float = 1e-5, A: float = 1.8, dim: int = 2, mesh: str = "default", log=_stderr, **sections) -> Result:
    """Steady annular shear (paper Fig. S1); see :func:`annular_run` for the arguments."""
    return run_annular(annular_run(wall_speed, A, dim, mesh, **sections), log)


def _common(run: AnnularRun) -> dict:
    return {"converged": True, "dim": run.dim, "wall_speed": run.wall_speed, "config": run.model_dump(), **provenance()}


def _profile_1d(sol: axisym.AxisymmetricSolution) -> dict:
    r = np.linspace(sol.inner_radius, sol.outer_radius, PROFILE_POINTS)
    return {
        "r_over_d": r,
        "distance_over_d": r - sol.inner_radius,
        "v_over_wall_speed": sol.velocity_over_wall_speed(r),
        "fluidity": sol.fluidity(r),
        "stress_ratio": sol.stress_ratio(r),
    }


def _profile_plot(profile: dict, title: str):
    curves = [("ngf", profile["distance_over_d"], profile["v_over_wall_speed"])]
    if "v_over_wall_speed_1d" in profile:
        curves.append(("1D axisymmetric", profile["distance_over_d"], profile["v_over_wall_speed_1d"]))
    return lambda path: plots.velocity_profile(path, curves, title=title)


def _annular_1d(run: AnnularRun, warm: Result | None = None) -> Result:
    t0 = time.perf_counter()
    g = run.geometry
    guess = None if warm is None else warm.data.get("stress_ratio_wall")
    sol = axisym.solve_axisymmetric(run.wall_speed, run.material, g.inner_radius, g.outer_radius,
                                    mu_wall_guess=guess)
    profile = _profile_1d(sol)
    data = {
        **_common(run),
        "stress_ratio_wall": sol.mu_wall,
        "yield_radius_over_d": sol.yield_radius,
        "method": "Chebyshev collocation (48 points a piece) + Brent root of the wall speed",
        "start": "cold" if guess is None else "warm",
        "newton_iterations": 0,
        "residual_history": [],
        "convergence": {"converged": True, "criterion": "Brent root of the log wall-speed mismatch in log(mu_w - mu_s) (xtol, rtol 1e-14) "
                        "of a Chebyshev collocation solution"},
        "dofs": 49 * len(sol.fluidity.coefficients),
        "elements": len(sol.fluidity.coefficients),
        "timings": {"total": time.perf_counter() - t0},
    }
    title = f"1D annular shear, A = {run.material.A:g}, wall speed {run.wall_speed:g}"
    return Result(data, profile, {"profile.png": _profile_plot(profile, title)})


def _annular_2d(run: AnnularRun, log) -> Result:
    from .fem.annular import solve_annular_2d

    sol = solve_annular_2d(run, log=log)
    title = f"2D annular shear, A = {run.material.A:g}, wall speed {run.wall_speed:g}, {sol.mesh.ne} elements"
    return _annular_fe(run, sol, sol.radial_profile(PROFILE_POINTS), title)


def _annular_axisym(run: AnnularRun, log) -> Result:
    from .fem.annular_axisym import solve_annular_axisym

    sol = solve_annular_axisym(run, log=log)
    p = sol.radial_profile(PROFILE_POINTS)
    cell = {"H_over_d": run.axisym.height, "gravity": run.axisym.gravity, "top": run.axisym.top,
            "gravity_number": sol.weight,
            "profile_z_over_d": float(p["z"][0]), "outer_to_inner_torque": sol.wall_torque("outer") / sol.wall_torque("inner")}
    title = (f"axisymmetric cell, A = {run.material.A:g}, wall speed {run.wall_speed:g}, H/d = {run.axisym.height:g}, "
             f"gravity {run.axisym.gravity}, at z = {p['z'][0]:g} d")
    return _annular_fe(run, sol, p, title, compare_1d=run.axisym.gravity == "off", extra=cell)


def _annular_fe(run: AnnularRun, sol, p: dict, title: str, compare_1d: bool = True, extra: dict | None = None) -> Result:
    """The Result of a finite-element annular solve (2D or axisymmetric cell): the radial
    profile, ``mu_w`` from the wall torque and, when they solve the same problem, the 1D
    solution beside them."""
    from .fem.output import write_vtu

    g = run.geometry
    profile = {
        "r_over_d": p["r"],
        "distance_over_d": p["r"] - g.inner_radius,
        "v_over_wall_speed": p["v_over_wall_speed"],
        "fluidity": p["fluidity"],
        "stress_ratio": p["stress_ratio"],
    }
    data = {**_common(run), "stress_ratio_wall": sol.wall_torque_stress_ratio(), **(extra or {})}
    if compare_1d:
        ref = axisym.solve_axisymmetric(run.wall_speed, run.material, g.inner_radius, g.outer_radius)
        profile["v_over_wall_speed_1d"] = ref.velocity_over_wall_speed(p["r"])
        data["stress_ratio_wall_1d"] = ref.mu_wall
        data["max_velocity_difference_to_1d"] = float(
            np.max(np.abs(profile["v_over_wall_speed"] - profile["v_over_wall_speed_1d"])))
    data.update(_solve_record(run, sol))
    writers = {"profile.png": _profile_plot(profile, title), "fields.vtu": lambda path: write_vtu(sol, path)}
    return Result(data, profile, writers)


def _solve_record(run, sol) -> dict:
    """What a finite-element steady solve did (for ``result.json``): Newton record, sizes, times."""
    rec = sol.record
    return {
        "newton_iterations": rec.iterations,
        "residual_history": rec.residual_history,
        "convergence": rec.convergence(run.solver),
        "step_lengths": rec.step_lengths,
        "factorizations": rec.factorizations,
        "dofs": sol.state.space.ndof,
        "elements": sol.mesh.ne,
        "timings": sol.timings,
    }


# --- split-bottom cell ------------------------------------------------------------------


def split_bottom_run(H: float | None = None, R_s: float | None = None, R: float | None = None, A: float | None = None,
                     wall_speed: float | None = None, mesh: str = "default", H_over_Rs: float | None = None,
                     turning: str | None = None, **sections):
    """Build a validated :class:`~ngf.config.SplitBottomRun` (lengths in ``d``, ``wall_speed``
    = ``Omega R / sqrt(g d)``); give the filling height as ``H`` or as ``H_over_Rs`` (times
    ``R_s``), not both. ``sections`` may hold ``material``, ``cell``, ``regularization``,
    ``solver`` (dicts of their fields) or a full ``mesh_settings`` dict overriding the preset."""
    from .cli_args import given
    from .config import SPLIT_BOTTOM_MESH_PRESETS, SplitBottomCell, SplitBottomRun
    from .errors import InputError

    if H is not None and H_over_Rs is not None:
        raise InputError("H/H_over_Rs", {"H": H, "H_over_Rs": H_over_Rs}, "give the filling height one way, not both")
    cell = {**given(split_radius=R_s, radius=R, turning=turning), **sections.pop("cell", {})}
    if H_over_Rs is not None:
        if not (isinstance(H_over_Rs, (int, float)) and 0 < H_over_Rs <= 10):
            raise InputError("H_over_Rs", H_over_Rs, "in (0, 10] (H/R_s, the filling height over the split radius)")
        split = cell.get("split_radius", SplitBottomCell.model_fields["split_radius"].default)
        H = H_over_Rs * split if isinstance(split, (int, float)) else None  # a bad R_s is named by validation
    if H is not None:
        cell["height"] = H
    settings = sections.pop("mesh_settings", None)
    if settings is None and mesh not in SPLIT_BOTTOM_MESH_PRESETS:
        raise InputError("mesh", mesh, f"one of {', '.join(SPLIT_BOTTOM_MESH_PRESETS)}")
    data = {
        **given(wall_speed=wall_speed),
        "cell": cell,
        "material": {**given(A=A), **sections.pop("material", {})},
        "mesh": settings if settings is not None else SPLIT_BOTTOM_MESH_PRESETS[mesh].model_dump(),
        "mesh_preset": None if settings is not None else mesh,
        **sections,
    }
    return validate(SplitBottomRun, data)


def run_split_bottom(run, log=_stderr) -> Result:
    """Steady flow in the split-bottom cell (:mod:`ngf.fem.split_bottom`): the surface
    profile ``omega/Omega`` with its erf fit (centre ``R_c``, width ``W``) and the fields."""
    from .fem.output import write_vtu
    from .fem.split_bottom import solve_split_bottom

    sol = solve_split_bottom(run, log=log)
    cell = run.cell
    p = sol.surface_profile(PROFILE_POINTS)
    fit = sol.shear_zone(PROFILE_POINTS)
    depth = sol.shear_zone_by_depth(SHEAR_ZONE_LEVELS, PROFILE_POINTS)
    profile = {
        "r_over_d": p["r"],
        "v_over_wall_speed": p["omega_over_Omega"],
        "v_theta_over_Omega_R": p["v_over_wall_speed"],
        "fluidity": p["fluidity"],
        "stress_ratio": p["stress_ratio"],
    }
    data = {
        "converged": True, "turning": cell.turning, "wall_speed": run.wall_speed,
        "H_over_d": cell.height, "R_s_over_d": cell.split_radius, "R_over_d": cell.radius,
        "H_over_R_s": cell.height / cell.split_radius,
        "shear_zone_center_over_d": fit["centre"], "shear_zone_width_over_d": fit["width"],
        "shear_zone_fit": {"model": "v/(Omega r) = 1/2 + 1/2 erf((r - R_c)/W)" if cell.turning == "outer"
                           else "v/(Omega r) = 1/2 - 1/2 erf((r - R_c)/W)",
                           "method": "scipy.optimize.curve_fit on the surface profile", "rms": fit["rms"],
                           "points": PROFILE_POINTS},
        "shear_zone_by_depth": {"z_over_d": depth["z"].tolist(), "center_over_d": depth["centre"].tolist(),
                                "width_over_d": depth["width"].tolist(), "fit_rms": depth["rms"].tolist(),
                                "note": "the same erf fit of omega(r)/Omega at each height z (z = H: the surface)"},
        "surface_profile_note": "v_over_wall_speed is omega(r)/Omega = v_theta/(Omega r) at z = H (the papers' "
                                "quantity); v_theta_over_Omega_R is v_theta/(Omega R)",
        "units": "lengths in d, stresses in rho_s g d, speeds in sqrt(g d), fluidity in sqrt(g/d)",
        "mesh_size_over_d": run.mesh.size, "split_mesh_size_over_d": run.mesh.split_size,
        "max_stress_ratio": float(np.max(sol.sample(sol.stress_ratio_cf(), *_cell_grid(cell)))),
        "config": run.model_dump(), **provenance(), **_solve_record(run, sol),
    }
    writers = {"fields.vtu": lambda path: write_vtu(sol, path),
               "meridian.csv": lambda path: _write_meridian(sol, path)}
    return Result(data, profile, writers, profile_key="surface_profile")


def _write_meridian(sol, path: Path) -> None:
    """``r_over_d, z_over_d, v_over_wall_speed`` (``omega/Omega``) on a grid of the meridian plane."""
    from .results import write_profile_csv

    m = sol.meridian()
    write_profile_csv(path, {"r_over_d": m["r"], "z_over_d": m["z"], "v_over_wall_speed": m["omega_over_Omega"]})


def _cell_grid(cell, n: int = 61):
    """Sample points ``(r, z)`` across the cell (for field extremes)."""
    r, z = np.meshgrid(np.linspace(cell.radius / n, cell.radius, n), np.linspace(0.0, cell.height, n))
    return r.ravel(), z.ravel()


def solve_split_bottom(H: float | None = None, R_s: float | None = None, R: float | None = None, A: float | None = None,
                       wall_speed: float | None = None, mesh: str = "default", log=_stderr, **kw) -> Result:
    """The split-bottom cell in one call; see :func:`split_bottom_run` for the arguments."""
    return run_split_bottom(split_bottom_run(H, R_s, R, A, wall_speed, mesh, **kw), log)


# --- incline ----------------------------------------------------------------------------


def incline_run(H: float | None = None, theta: float | None = None, A: float | None = None, mu_s: float | None = None,
                b: float | None = None, law: str | None = None, base: str | None = None, **sections):
    """Build a validated :class:`~ngf.config.InclineRun`: thickness ``H`` (in ``d``), angle
    ``theta`` (degrees), material ``A``, ``mu_s``, ``b`` (3D glass beads by default),
    ``law`` (``"dynamic"`` or ``"steady"``), ``base`` (``"zero"`` or ``"zero_flux"``);
    ``sections`` may hold ``material`` and ``solver`` dicts."""
    from .cli_args import given
    from .config import InclineRun

    data = {**given(height=H, theta_deg=theta, fluidity_law=law, base_fluidity=base),
            "material": {**given(A=A, mu_s=mu_s, b=b), **sections.pop("material", {})}, **sections}
    return validate(InclineRun, data)


def _incline_common(run, units: bool = True) -> dict:
    from . import incline

    return {"converged": True, "theta_deg": run.theta_deg, "fluidity_law": run.fluidity_law,
            "base_fluidity": run.base_fluidity, "stress_ratio": incline.stress_ratio(run),
            "yield_angle_deg": incline.yield_angle_deg(run.material),
            "H_stop_over_d_closed_form": incline.stopping_height_closed_form(run.theta_deg, run.material, run.base_fluidity)
            if run.fluidity_law == "dynamic" else None,
            "units": "lengths in d, stresses in rho_s g d, speeds in sqrt(g d), fluidity in sqrt(g/d)",
            "config": run.model_dump(), **provenance()}


def run_incline(run, log=_stderr) -> Result:
    """Steady flow of a layer down a rough incline (:mod:`ngf.incline`): the depth profile of
    velocity and fluidity, the surface speed beside the local (Bagnold) one."""
    from . import incline

    sol = incline.solve_incline(run, log=log)
    p = sol.profile(PROFILE_POINTS)
    rec = sol.record
    profile = {"z_over_d": p["z_over_d"], "velocity": p["velocity"], "fluidity": p["fluidity"],
               "local_fluidity": p["local_fluidity"], "velocity_local": p["velocity_local"], "pressure": p["pressure"]}
    final = rec.get("final_residual", rec["residual_history"][-1] if rec["residual_history"] else 0.0)
    data = {
        **_incline_common(run), "H_over_d": run.height, "state": sol.state, "flowing": sol.flowing,
        "surface_speed": sol.surface_speed, "surface_speed_local": float(incline.bagnold_velocity(run.height, run)),
        "growth_rate_of_rest": rec["growth_rate_of_rest"], "method": rec["method"],
        "solver_settings": run.solver.model_dump(),
        "newton_iterations": rec["function_evaluations"], "residual_history": rec["residual_history"],
        "convergence": {"converged": True, "final_residual": final, "tolerance": run.solver.tolerance,
                        "criterion": "max |row-equilibrated collocation residual| / max |g| (0 at rest, exact)"},
        "dofs": (run.solver.points + 1) * (len(sol.fluidity.edges) - 1), "elements": len(sol.fluidity.edges) - 1,
        "piece_edges_over_d": sol.fluidity.edges.tolist(), "timings": rec["timings"],
    }
    return Result(data, profile)


def solve_incline(H: float | None = None, theta: float | None = None, log=_stderr, **kw) -> Result:
    """The incline in one call; see :func:`incline_run` for the arguments."""
    return run_incline(incline_run(H, theta, **kw), log)


def run_stopping_height(run, log=_stderr) -> Result:
    """``H_stop(theta)`` of the dynamic law with ``g(0) = 0`` three ways: the closed form
    ``pi A/(2 sqrt(tan theta - mu_s))``, the root of the growth rate of rest
    (:func:`ngf.incline.stopping_height_eigen`) and the flowing branch walked down from
    three times the closed form (:func:`ngf.incline.stopping_height_continuation`, the
    reported ``H_stop_over_d``). ``run.height`` is not used."""
    from . import incline

    incline.check_inputs(run)
    t0 = time.perf_counter()
    closed = incline.stopping_height_closed_form(run.theta_deg, run.material, run.base_fluidity)
    eigen = incline.stopping_height_eigen(run)
    t_eigen = time.perf_counter() - t0
    cont = incline.stopping_height_continuation(run, 3 * closed, log=log)
    H, v = (np.array(c) for c in zip(*cont["branch"]))
    data = {
        **_incline_common(run), "H_stop_over_d": cont["H_stop"], "H_stop_over_d_eigen": eigen,
        "H_stop_over_d_linear_extrapolation": cont["H_stop_linear"],
        "relative_difference_continuation_closed_form": cont["H_stop"] / closed - 1,
        "relative_difference_eigen_closed_form": eigen / closed - 1,
        "lowest_flowing_height_over_d": cont["lowest_flowing_height"], "start_height_over_d": 3 * closed,
        "method": "continuation of the flowing branch (hybrj at each H, warm started), root of the quadratic through "
                  "the last three (H, surface speed) points",
        "solver_settings": run.solver.model_dump(),
        "branch_points": len(cont["branch"]), "newton_iterations": cont["function_evaluations"],
        "residual_history": cont["final_residuals"],
        "dofs": (run.solver.points + 1) * (len(incline._edges(3 * closed)) - 1),
        "timings": {"eigen": t_eigen, "total": time.perf_counter() - t0},
    }
    return Result(data, {"H_over_d": H, "surface_speed": v}, profile_key="branch")


def stopping_height(theta: float, log=_stderr, **kw) -> Result:
    """``H_stop(theta)`` in one call (:func:`run_stopping_height`); ``kw`` as for :func:`incline_run`."""
    return run_stopping_height(incline_run(None, theta, **kw), log)


def calibrate(profile_csv: str | Path, wall_speed: float = 1e-5, **material) -> dict:
    """Fit the nonlocal amplitude ``A`` to a measured profile (CSV of ``(r-R_i)/d, v/(Omega R_i)``)."""
    run = annular_run(wall_speed=wall_speed, dim=1, material=material)
    x, v = read_velocity_profile(profile_csv)
    g = run.geometry
    if x.max() > g.outer_radius - g.inner_radius:
        from .errors import InputError

        raise InputError("profile (r-R_i)/d", float(x.max()), f"<= R_o - R_i = {g.outer_radius - g.inner_radius:g}")
    fit = axisym.calibrate_amplitude(x, v, run.wall_speed, run.material, g.inner_radius, g.outer_radius)
    return {**fit, "wall_speed": run.wall_speed, "material": run.material.model_dump(), "data": {"distance_over_d": x.tolist(), "v_over_wall_speed": v.tolist()}, **provenance()}


def write_calibration(fit: dict, out_dir: str | Path) -> None:
    """Write ``calibration.png`` (data and fitted profile), then ``calibration.json``, atomically."""
    from .model import Material
    from .results import atomic_path, atomic_write_text

    out_dir = Path(out_dir)
    mat = Material(**{**fit["material"], "A": fit["A"]})
    sol = axisym.solve_axisymmetric(fit["wall_speed"], mat)
    x = np.linspace(0, 40, 400)
    data = fit["data"]
    curve = [(f"1D model, A = {fit['A']:.3f}", x, sol.velocity_over_wall_speed(sol.inner_radius + x))]
    with atomic_path(out_dir / "calibration.png") as png:
        plots.velocity_profile(png, curve, points=("data", np.array(data["distance_over_d"]), np.array(data["v_over_wall_speed"])),
                               title="calibration of the nonlocal amplitude A")
    atomic_write_text(out_dir / "calibration.json", __import__("json").dumps(fit, indent=1))  # last: marks completion


# --- intruder ---------------------------------------------------------------------------

COLD_DRAG_SPEED = 1e-2  # drag solves start here (rate-dependent, widely fluidized) and walk down


def intruder_run(L: float = 24.0, speed=None, force=None, wall_speed: float = 0.0, mesh: str = "default", **sections):
    """Build a validated :class:`IntruderRun` (``speed`` = ``V sqrt(rho_s/P_a)``, ``force`` = ``F/(P_a D)``)."""
    from .config import INTRUDER_MESH_PRESETS, IntruderRun, default_regularization
    from .errors import InputError

    base = default_regularization(wall_speed)
    sections["regularization"] = {**base.model_dump(), **sections.get("regularization", {})}
    settings = sections.pop("mesh_settings", None)
    if settings is None and mesh not in INTRUDER_MESH_PRESETS:
        raise InputError("mesh", mesh, f"one of {', '.join(INTRUDER_MESH_PRESETS)}")
    geometry = {"distance": L, **sections.pop("geometry", {})}
    data = {
        "speed": speed, "force": force, "wall_speed": wall_speed, "geometry": geometry,
        "mesh": settings if settings is not None else INTRUDER_MESH_PRESETS[mesh].model_dump(),
        "mesh_preset": None if settings is not None else mesh, **sections,
    }
    return validate(IntruderRun, data)


def _intruder_problem(run, log):
    """A converged intruder problem: drag (``Omega = 0``, speed control) or creep
    (``Omega > 0``, force control); other combinations are refused with an InputError."""
    from .errors import InputError
    from .fem.intruder import IntruderProblem
    from .fem.paths.cold import cold_drag_solve
    from .fem.paths.creep import cold_creep_solve
    from .fem.paths.walks import walk_speed
    from .limits import check_resolvable

    check_resolvable(run)  # before meshing
    if run.wall_speed > 0 and run.force is not None:
        pb = IntruderProblem(run, speed_scale=run.wall_speed, log=log)
        cold_creep_solve(pb, run.force)
        return pb
    if run.wall_speed != 0 or run.speed is None:
        raise InputError(
            "wall_speed/force", {"wall_speed": run.wall_speed, "force": run.force},
            "drag: wall_speed = 0 with --speed; creep: wall_speed > 0 with --force (force control with the wall "
            "at rest is run_intruder's: F_c decides, then a drag chain)",
        )
    start = max(run.speed, COLD_DRAG_SPEED)
    pb = IntruderProblem(run, speed_scale=start, log=log)
    pb.set_speed(start)
    cold_drag_solve(pb)
    if run.speed != start:
        walk_speed(pb, run.speed)
    return pb


def intruder_result(pb) -> Result:
    """The Result of a converged intruder problem (any control)."""
    from .fem import intruder_probes as probes
    from .fem.output import write_vtu

    run = pb.run
    forces = probes.forces(pb)
    rec = pb.record
    data = {
        "converged": True, "control": "speed" if run.speed is not None else "force",
        "intruder_speed": probes.intruder_speed(pb), "force_over_PaD": forces["multiplier"],
        "force_checks": forces, "wall_speed": run.wall_speed, "L_over_d": run.geometry.distance,
        "intruder_fluidity": run.intruder_fluidity, "fluidity_at_intruder": probes.fluidity_at_intruder(pb),
        **probes.extremes(pb), "stress_ratio_cap_active": None, "speed_scale": pb.speed_scale,
        "newton_iterations": rec.iterations, "residual_history": rec.residual_history,
        "convergence": rec.convergence(run.solver), "factorizations": rec.factorizations, "dofs": pb.space.ndof, "elements": pb.mesh.ne,
        "timings": {**pb.timings, **rec.timings}, "config": run.model_dump(), **provenance(),
    }
    data["stress_ratio_cap"] = pb.regularization.stress_ratio_cap
    data["stress_ratio_cap_active"] = probes.cap_active(pb, data["max_stress_ratio"])
    from .results import write_profile_csv

    near = probes.near_field(pb)
    profile = probes.radial_profile(pb)
    title = f"F/(P_a D) = {data['force_over_PaD']:.4g}, V = {data['intruder_speed']:.3g}, wall {run.wall_speed:g}"
    writers = {
        "fields.vtu": lambda path: write_vtu(pb, path),
        "near_field.csv": lambda path: write_profile_csv(path, near),
        "fields.png": lambda path: plots.intruder_fields(path, near, profile, run.material.mu_s,
                                                          run.geometry.inner_radius, title),
    }
    return Result(data, profile, writers, profile_key="radial_profile")


def run_intruder(run, log=_stderr, critical_force_over_PaD: float | None = None, cache: bool = True) -> Result:
    """Solve one intruder case: drag (``Omega = 0``, speed or force) or creep (``Omega > 0``, force).

    Force with the wall at rest: :func:`drag_at_force` (``critical_force_over_PaD``: the
    ``F_c`` to compare against, if known; otherwise :func:`critical_force`, ``cache`` as there).
    """
    if run.wall_speed == 0 and run.force is not None:
        return drag_at_force(run, log, critical_force_over_PaD, cache)
    t0 = time.perf_counter()
    pb = _intruder_problem(run, log)
    res = intruder_result(pb)
    res.data["timings"]["total"] = time.perf_counter() - t0
    return res


AT_REST_NOTE = ("below the critical force with the wall at rest the model's steady state is no flow: the intruder at "
                "rest (the drag curve reaches F_c only as V -> 0); no field was solved")


def drag_at_force(run, log=_stderr, critical_force_over_PaD: float | None = None, cache: bool = True) -> Result:
    """Force control with the wall at rest (``run.force``, ``run.wall_speed = 0``).

    ``F_c`` (:func:`critical_force`: the drag force at ``V = 1e-7``, cached) of the same
    configuration decides:

    * ``F < F_c``: the model's answer is no flow; the Result says so (``state: "at_rest"``,
      ``intruder_speed: 0``, the ``F_c`` compared against, a ``note``) and holds no field
      (only ``result.json``): nothing is solved. Forces between the drag curve's ``V -> 0``
      limit (about 2 % below ``F(1e-7)`` on the paper geometry, docs/intruder.md) and
      ``F_c`` would be drags slower than 1e-7; ngf does not resolve them and reports rest.
    * ``F >= F_c``: a drag chain from ``V = 1e-2`` down in half decades until ``F(V) <= F``
      (:func:`~ngf.fem.paths.drag_at_force.walk_to_force_bracket`), then false position in
      ``log V`` under speed control and force control at ``F`` from there
      (:func:`~ngf.fem.paths.drag_at_force.drag_force_solve`): the usual Result, ``control:
      "force"``, ``intruder_speed`` the drag speed, ``state: "drag"``.

    Refused with an :class:`InputError` naming ``force`` (exit 2): ``F`` above ``F(1e-2)``
    (faster drag is outside the designed path: give the speed), and ``F`` at or above
    ``F_c`` but below this chain's own ``F(1e-7)`` (the chain and the cached ``F_c`` agree
    to round-off when they come from the same code; a gap means the drag speed would be
    below 1e-7, where the chain ends). Between ``F_c = F(1e-7)`` and ``F(10^-6.5)`` (0.9 %
    higher on the paper geometry) the bracket is the chain's last half decade and the speed
    lies in ``[1e-7, 3.2e-7]``; there ``d ln F/d ln V`` is about 0.006, so the speed is only
    as well determined as the force (a relative force error ``e`` is ``e/0.006`` in ``V``),
    and a force-controlled Newton that does not converge raises ConvergenceError.
    """
    from .errors import InputError
    from .fem import intruder_probes as probes
    from .fem.paths.drag_at_force import drag_force_solve, walk_to_force_bracket

    t0 = time.perf_counter()
    force, fc, source = run.force, critical_force_over_PaD, "given"
    if fc is None:
        source = "cache" if cache and critical_force_file(run).exists() else "computed"
        log(f"force control with the wall at rest: F_c ({'from the cache' if source == 'cache' else 'computing'})")
        fc = critical_force(run, log=log, cache=cache)
    t_fc = time.perf_counter() - t0
    below = force < fc
    log(f"F/(P_a D) = {force:.6g} {'<' if below else '>='} F_c = {fc:.6g}: "
        f"{'the intruder at rest, no flow' if below else 'drag: the chain from V = 1e-2'}")
    common = {"critical_force_over_PaD": fc, "force_ratio": force / fc, "critical_force_source": source,
              "critical_force_speed": CRITICAL_FORCE_SPEED}
    if below:
        data = {"converged": True, "control": "force", "state": "at_rest", "intruder_speed": 0.0,
                "force_over_PaD": force, **common, "note": AT_REST_NOTE, "wall_speed": 0.0,
                "L_over_d": run.geometry.distance, "intruder_fluidity": run.intruder_fluidity,
                "newton_iterations": 0, "dofs": 0, "timings": {"critical_force": t_fc, "total": time.perf_counter() - t0},
                "config": run.model_dump(), **provenance()}
        return Result(data, {})
    pb = _intruder_problem(run.model_copy(update={"speed": COLD_DRAG_SPEED, "force": None}), log)
    fastest = probes.forces(pb)["multiplier"]
    if force > fastest:
        raise InputError("force", force, f"<= F(V = {COLD_DRAG_SPEED:g}) = {fastest:.6g} with the wall at rest (the drag "
                         f"path starts at V = {COLD_DRAG_SPEED:g}; faster drag: give the speed)")
    chain = walk_to_force_bracket(pb, force, CRITICAL_FORCE_SPEED)
    if chain[-1][1] > force:
        raise InputError("force", force, f"< F_c = {fc:.8g} (at rest) or >= F(V = {CRITICAL_FORCE_SPEED:g}) = "
                         f"{chain[-1][1]:.8g} of the drag chain: between the two the drag speed would be below "
                         f"{CRITICAL_FORCE_SPEED:g}, where the chain ends")
    visited = drag_force_solve(pb, force, (chain[-1], chain[-2] if len(chain) > 1 else chain[-1]))
    pb.run = run
    res = intruder_result(pb)
    res.data.update(state="drag", **common, drag_chain=[{"speed": v, "force_over_PaD": f} for v, f in chain],
                    false_position=[{"speed": v, "force_over_PaD": f} for v, f in visited])
    res.data["timings"].update(critical_force=t_fc, total=time.perf_counter() - t0)
    return res


FORCE_CONTROL_CHECK_SPEED = 1e-4  # where F depends clearly on V (the inverse map is conditioned)


def drag_curve(run, speeds, log=_stderr, on_point=None, checks: bool = False, checkpoint=None) -> list[Result]:
    """Fig. 2: the drag force at each of ``speeds`` (descending order is walked in one chain).

    With ``checks``, results carry ``"checks"``: at the slowest speed the regularization
    sensitivity (floors and widths x0.5, x2) and the rough-intruder bracket; at
    ``FORCE_CONTROL_CHECK_SPEED`` (if in ``speeds``) force control started from the previous
    speed of the chain. Each check restores the converged state before the chain goes on.

    ``checkpoint`` (a :class:`ngf.checkpoint.Checkpointer`): the state is saved after each
    point's ``on_point``; a chain that finds a checkpoint of its configuration goes on from
    there (the same sequence of solves: the points before it are not recomputed or returned).
    """
    from .fem import drag_checks
    from .fem.paths.walks import walk_speed

    speeds = sorted(speeds, reverse=True)
    first = run.model_copy(update={"speed": speeds[0]})
    t0 = time.perf_counter()
    pb, meta = resume_problem(checkpoint, log)
    done = -1 if pb is None else meta["position"]
    pb = pb or _intruder_problem(first, log)
    results, previous = [], None
    for i, v in enumerate(speeds):
        if i <= done:
            continue
        if v != speeds[0]:
            previous = (pb.state.vec.CreateVector(), pb.speed_scale)
            previous[0].data = pb.state.vec
            walk_speed(pb, v)
        pb.run = run.model_copy(update={"speed": v})
        res = intruder_result(pb)
        if checks and previous is not None and np.isclose(v, FORCE_CONTROL_CHECK_SPEED):
            log(f"check: force control at F({v:g})")
            res.data["checks"] = {"force_control": drag_checks.force_control_check(pb, *previous)}
        if checks and v == speeds[-1]:
            log(f"check: regularization x0.5, x2 and rough intruder at V = {v:g}")
            res.data["checks"] = {**res.data.get("checks", {}),
                                  "regularization": drag_checks.regularization_sensitivity(pb),
                                  "rough_intruder": drag_checks.rough_limit(pb)}
        res.data["timings"]["total"] = time.perf_counter() - t0
        results.append(res)
        if on_point is not None:
            on_point(res)
        save_problem(checkpoint, pb, i)
    return results


def save_problem(checkpoint, pb, position: int, base: tuple | None = None) -> None:
    """Checkpoint a converged problem after point ``position`` of its chain (and the state a
    family's next ladder starts from, ``base``: a :meth:`snapshot`)."""
    if checkpoint is None:
        return
    vectors, settings = pb.snapshot()
    meta = {"position": position, "problem": settings}
    if base is not None:
        vectors = {**vectors, **{f"base.{k}": v for k, v in base[0].items()}}
        meta["base"] = base[1]
    checkpoint.save(vectors, meta, force=True)


def resume_problem(checkpoint, log):
    """``(problem, meta)`` at the checkpoint's state, or ``(None, None)`` without a usable one
    (none saved, another configuration, or a state of another mesh size)."""
    from .fem.intruder import IntruderProblem
    from .config import IntruderRun

    found = None if checkpoint is None else checkpoint.load()
    if found is None:
        return None, None
    settings = found.meta["problem"]
    pb = IntruderProblem(IntruderRun.model_validate(settings["run"]), speed_scale=settings["speed_scale"], log=log)
    if found.state.size != pb.space.ndof:
        log(f"checkpoint {checkpoint.path} ignored: {found.state.size} unknowns, the mesh has {pb.space.ndof}")
        return None, None
    pb.restore(found.vectors, settings)
    meta = dict(found.meta)
    if "base" in meta:
        meta["base"] = ({k[5:]: v for k, v in found.vectors.items() if k.startswith("base.")}, meta["base"])
    return pb, meta


def creep_curve(run, forces=(), wall_speeds=(), log=_stderr, on_point=None, speed_walk_above=None,
                checkpoint=None) -> list[Result]:
    """Creep ladders (``Omega > 0``, force control) from one cold solve at ``run.force``,
    ``run.wall_speed`` (the base state), one Result per point.

    ``forces`` (``F/(P_a D)``): the force ladder at the base wall speed (paper Fig. 4);
    ``wall_speeds``: the wall-speed ladder at the base force (Fig. 3). Each ladder walks away
    from the base state on both sides (each side from the base state, nearest first), every
    point continued from the previous one. ``on_point(result, ladder)`` gets each Result
    with ``ladder`` = ``"force"``, ``"wall_speed"`` or ``"base"``. Forces above
    ``speed_walk_above`` (near and above ``F_c``, where the creep speed changes by decades
    per step) are reached by walking the speed (:func:`~ngf.fem.paths.walks.walk_force_by_speed`).

    ``checkpoint``: as for :func:`drag_curve`; it holds the last point's state and the base
    state (each side starts there), so a resumed family repeats no solve.
    """
    from .fem.drag_checks import trial
    from .fem.paths.walks import walk_force, walk_force_by_speed, walk_wall_speed

    def to_force(pb, f):
        stiff = speed_walk_above is not None and f > speed_walk_above
        return (walk_force_by_speed if stiff else walk_force)(pb, f)

    t0 = time.perf_counter()
    pb, meta = resume_problem(checkpoint, log)
    results = []

    def emit(ladder, position):
        res = intruder_result(pb)
        res.data["timings"]["total"] = time.perf_counter() - t0
        results.append(res)
        if on_point is not None:
            on_point(res, ladder)
        save_problem(checkpoint, pb, position, base)

    if pb is None:
        pb, done = _intruder_problem(run, log), 0
        base = pb.snapshot()
        emit("base", 0)
    else:  # at the base state, with the work record of the checkpoint's point
        done, base, last, record = meta["position"], meta["base"], pb.snapshot(), pb.record
        pb.restore(*base)
        pb.record = record
    position = 0
    for key, values, walk in (("force", forces, to_force), ("wall_speed", wall_speeds, walk_wall_speed)):
        centre = getattr(run, key)
        for side in (sorted(v for v in values if v < centre)[::-1], sorted(v for v in values if v > centre)):
            first, position = position + 1, position + len(side)
            if position <= done:
                continue  # this side was finished before the checkpoint
            with trial(pb):
                if first <= done:
                    pb.restore(*last)  # the checkpoint is inside this side
                for j, v in enumerate(side, start=first):
                    if j <= done:
                        continue
                    walk(pb, v)
                    pb.run = pb.run.model_copy(update={key: v})
                    emit(key, j)
    return results


CRITICAL_FORCE_SPEED = 1e-7  # the slowest speed of Fig. 2: "F_c" is the drag force there


def critical_force_cache() -> Path:
    """Where computed critical forces are kept: ``$NGF_CACHE/critical-force`` or
    ``~/.cache/ngf/critical-force``, one JSON file per key (delete the folder to clear it;
    ``--no-cache`` bypasses it for one run)."""
    import os

    return Path(os.environ.get("NGF_CACHE", Path.home() / ".cache" / "ngf")) / "critical-force"


def source_hash(package: Path = Path(__file__).parent) -> str:
    """SHA-256 of every ``*.py`` file of the ngf package (relative path and content, sorted).

    ``F_c`` is a number of the solver code, not of ``__version__``: a change to a form, to
    Newton or to a preset without a version bump must not reuse an old value.
    """
    import hashlib

    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def critical_force_key(drag) -> dict:
    """What ``F_c`` depends on: the drag run (geometry, material, mesh, variant, floors; not
    the solver's progress switches) and the source of the code that computes it."""
    keyed = {k: v for k, v in drag.model_dump(mode="json").items() if k not in ("solver", "mesh_preset")}
    return {"run": keyed, "ngf_source_sha256": source_hash()}


def _critical_force_run(run):
    from .config import INTRUDER_REGULARIZATION

    return run.model_copy(update={"wall_speed": 0.0, "force": None, "speed": CRITICAL_FORCE_SPEED,
                                  "regularization": INTRUDER_REGULARIZATION})


def critical_force_file(run) -> Path:
    """The cache file of ``F_c`` for the configuration of ``run`` (it may not exist)."""
    return _cache_file(critical_force_key(_critical_force_run(run)))


def _cache_file(key: dict) -> Path:
    import hashlib
    import json

    return critical_force_cache() / f"{hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]}.json"


def critical_force(run, log=_stderr, cache: bool = True) -> float:
    """``F_c/(P_a D)`` for the geometry, material, mesh and variant of ``run``: the drag force
    at ``V = 1e-7`` with the wall at rest, computed once (a drag chain from 1e-2, one speed a
    decade) and cached under a hash of :func:`critical_force_key`. ``cache=False`` computes
    it afresh and neither reads nor writes the cache."""
    import json

    from . import __version__

    drag = _critical_force_run(run)
    key = critical_force_key(drag)
    path = _cache_file(key)
    if cache and path.exists():
        return json.loads(path.read_text())["critical_force_over_PaD"]
    log(f"critical force for L/d = {run.geometry.distance:g} {'not cached' if cache else '(--no-cache)'}: "
        "computing the drag chain to 1e-7")
    value = drag_curve(drag, [10.0**-k for k in range(2, 8)], log=log)[-1]["force_over_PaD"]
    if cache:
        from .results import atomic_write_text

        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps({"critical_force_over_PaD": value, **key, "ngf_version": __version__}, indent=1))
    return value
