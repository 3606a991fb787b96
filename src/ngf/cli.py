"""The ``ngf`` command: parses, calls :mod:`ngf.api`, prints, exits. No logic of its own.

Exit status: 0 success, 1 a solve did not converge (residual history printed, no result
written), 2 bad input (one line per problem naming the field, the value and the allowed
range; no traceback unless ``--debug``), 130 interrupted (Ctrl-C; no partial result).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

# One BLAS thread unless the user sets it: UMFPACK's BLAS threads spin-wait for a core, and
# with any other process on the machine a factorization took 7-40 s instead of 1.5-3 s
# (docs/benchmarks.md). Set before NumPy and NGSolve load OpenBLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import __version__, api, cli_transient, config  # noqa: E402
from .cli_args import MATERIAL, add_element, add_material_cell, element_section, given, material_cell_sections  # noqa: E402
from .errors import ConvergenceError, InputError, is_storage_fault  # noqa: E402


def _annular_parser(sub) -> None:
    p = sub.add_parser("annular", help="steady annular shear without intruder (paper Fig. S1)")
    p.add_argument("--wall-speed", type=float, default=1e-5, help="Omega R_i sqrt(rho_s/P_a), in (0, 1]")
    p.add_argument("--dim", type=_dimension, default=2, choices=(1, 2, "axisym"),
                   help="1: 1D axisymmetric, 2: planar finite elements, axisym: the cell of height --H on its (r, z) half-plane")
    p.add_argument("--H", type=float, default=None, help="--dim axisym: H/d, the cell height (default 4)")
    p.add_argument("--gravity", choices=("on", "off"), default=None,
                   help="--dim axisym: body force -rho_s g e_z, Bo = rho_s g d/P_a (default off)")
    p.add_argument("--top", choices=("frictionless", "free"), default=None,
                   help="--dim axisym: a frictionless lid (default) or a traction-free surface (needs --gravity on)")
    add_material_cell(p)
    p.add_argument("--mesh", default="default", help="mesh preset: coarse, default, fine")
    p.add_argument("--wall-size", type=float, default=None, help="override: element size at the inner wall [d]")
    p.add_argument("--outer-size", type=float, default=None, help="override: element size far away [d]")
    p.add_argument("--fluidity-floor", type=float, default=None, help="g_min relative to the wall speed (default 1e-7)")
    p.add_argument("--smoothing", type=float, default=None, help="width of the |mu-mu_s| smoothing (default 1e-5)")
    p.add_argument("--max-iterations", type=int, default=None, help="Newton iteration cap (default 30)")
    p.add_argument("--tolerance", type=float, default=None, help="scaled residual tolerance (default 1e-9)")
    add_element(p)
    _output_args(p)


def _dimension(text: str):
    """``--dim``: the integers 1 and 2, or ``axisym`` (anything else fails argparse's choices)."""
    return int(text) if text.strip().lstrip("-").isdigit() else text


def _intruder_common(p, fluidity_flag: bool = True) -> None:
    p.add_argument("--L", type=float, default=24.0, help="L/d, inner wall to intruder centre (default 24)")
    p.add_argument("--D", type=float, default=None, help="D/d, intruder diameter (default 2)")
    p.add_argument("--wall-speed", type=float, default=0.0, help="Omega R_i sqrt(rho_s/P_a), >= 0 (default 0: drag)")
    p.add_argument("--mesh", default="default", help="mesh preset: coarse (0.23 d at the intruder), default (0.1 d), fine (0.07 d)")
    p.add_argument("--intruder-size", type=float, default=None, help="override: element size on the intruder [d]")
    add_material_cell(p)
    if fluidity_flag:
        p.add_argument("--intruder-fluidity", choices=("filled", "neumann", "material"), default="filled",
                       help="the disc: filled (rigid, fluidity solved inside), neumann (a hole, zero flux on its "
                       "boundary) or material (granular, behind the ring that carries the normal constraint)")
    p.add_argument("--fluidity-floor", type=float, default=None, help="g_min relative to the speed scale")
    p.add_argument("--smoothing", type=float, default=None, help="width of the |mu-mu_s| smoothing (default 1e-5)")
    p.add_argument("--max-iterations", type=int, default=None, help="Newton iteration cap per solve (default 30)")
    add_element(p)
    _output_args(p)


def _intruder_sections(args) -> dict:
    cell = material_cell_sections(args)
    sections = {
        **element_section(args),
        "material": cell["material"],
        "geometry": {**given(diameter=args.D), **cell["geometry"]},
        "intruder_fluidity": getattr(args, "intruder_fluidity", "filled"),
        "regularization": given(fluidity_floor=args.fluidity_floor, smoothing=args.smoothing),
        "solver": given(max_iterations=args.max_iterations, progress=not args.quiet),
    }
    if args.intruder_size is not None:
        from .config import INTRUDER_MESH_PRESETS

        base = INTRUDER_MESH_PRESETS.get(args.mesh)
        if base is None:
            raise InputError("mesh", args.mesh, f"one of {', '.join(INTRUDER_MESH_PRESETS)}")
        sections["mesh_settings"] = {**base.model_dump(), "intruder_size": args.intruder_size}
    return sections


def _cmd_intruder(args) -> int:
    force, fc = args.force, None
    if args.force_ratio is not None:
        _check_relative_load(args, [args.force_ratio], [args.wall_speed])
        fc = _critical_force(args, _intruder_sections(args))
        force = args.force_ratio * fc
    run = api.intruder_run(args.L, args.speed, force, args.wall_speed, args.mesh, **_intruder_sections(args))
    if fc is not None:
        return _solve_run(args, run, lambda r, log: _with_ratio(api.run_intruder(r, log=log, critical_force_over_PaD=fc), fc))
    if run.force is not None and run.wall_speed == 0:  # F_c decides (ngf.api.drag_at_force)
        return _solve_run(args, run, lambda r, log: api.run_intruder(r, log=log, cache=not args.no_cache))
    return _solve_run(args, run)


def _solve_run(args, run, solve=None) -> int:
    """One validated run solved by the API function of its kind (or ``solve``) and written
    to ``--out`` (default per kind) with its summary line: ``ngf annular``, ``ngf intruder``
    and ``ngf run`` share it, so a run file gives exactly the per-kind command's outputs."""
    if isinstance(run, config.AnnularRun):
        name = "annular-axisym" if run.dim == "axisym" else f"annular-{run.dim}d"
        default, kind_solve, headline = f"out/{name}", api.run_annular, _annular_headline
    elif isinstance(run, config.SplitBottomRun):
        default, kind_solve, headline = "out/split-bottom", api.run_split_bottom, _split_bottom_headline
    elif isinstance(run, config.InclineRun):
        default, kind_solve, headline = "out/incline", api.run_incline, _incline_headline
    else:
        from .limits import check_resolvable

        check_resolvable(run)  # before meshing (and before F_c's drag chain)
        default, kind_solve, headline = "out/intruder", api.run_intruder, _intruder_headline
    return _solve_and_write(args, solve or kind_solve, run, _output_dir(args, default), headline)


def _annular_headline(d: dict) -> str:
    return f"mu_w = {d['stress_ratio_wall']:.6f}"


def _split_bottom_headline(d: dict) -> str:
    return (f"R_c/d = {d['shear_zone_center_over_d']:.3f}, W/d = {d['shear_zone_width_over_d']:.3f} "
            f"(H/R_s = {d['H_over_R_s']:.3g})")


def _incline_headline(d: dict) -> str:
    return (f"{d['state']}, surface speed {d['surface_speed']:.6g} sqrt(g d) (local {d['surface_speed_local']:.6g}), "
            f"H/d = {d['H_over_d']:g}, theta = {d['theta_deg']:g} deg")


def _stopping_height_headline(d: dict) -> str:
    return (f"H_stop/d = {d['H_stop_over_d']:.6g} (continuation), {d['H_stop_over_d_closed_form']:.6g} (closed form), "
            f"{d['H_stop_over_d_eigen']:.6g} (eigenvalue), theta = {d['theta_deg']:g} deg")


def _intruder_headline(d: dict) -> str:
    return f"F/(P_a D) = {d['force_over_PaD']:.4f}, intruder speed {d['intruder_speed']:.4g}"


def _cmd_run(args) -> int:
    """``ngf run FILE.toml``: one case from a run file (the tables of ``result.json``'s
    ``config``, :func:`ngf.config.load_run`), so that changing any parameter of a case needs
    neither a flag for it nor a one-case sweep. ``--quiet`` turns the file's progress lines off."""
    run = config.load_run(args.file)
    if args.quiet:
        run = run.model_copy(update={"solver": run.solver.model_copy(update={"progress": False})})
    return _solve_run(args, run)


def _check_relative_load(args, ratios, wall_speeds) -> None:
    """Before ``F_c`` is computed (a long drag chain): the ratios, a given ``F_c`` and the
    creep runs themselves (at a placeholder force) must be valid."""
    for r in ratios:
        config.validate(config.RelativeLoad, {"force_ratio": r, "critical_force": getattr(args, "critical_force", None)})
    from .limits import check_resolvable

    for w in wall_speeds:
        run = api.intruder_run(args.L, None, 1.0, w, args.mesh, **_intruder_sections(args))
        check_resolvable(run)  # before F_c's drag chain


def _critical_force(args, sections: dict) -> float:
    """``F_c`` of the run's geometry and mesh: from the cache, or computed (and cached) once;
    ``--no-cache`` computes it afresh without reading or writing the cache."""
    drag = api.intruder_run(args.L, 1e-7, None, 0.0, args.mesh, **sections)
    return api.critical_force(drag, log=_progress_log(args), cache=not args.no_cache)


def _no_cache_arg(p) -> None:
    p.add_argument("--no-cache", action="store_true",
                   help="compute F_c afresh: do not read or write the cache ($NGF_CACHE or ~/.cache/ngf/critical-force)")


def _with_ratio(result, critical_force: float):
    result.data["critical_force_over_PaD"] = critical_force
    result.data["force_ratio"] = result.data["force_over_PaD"] / critical_force
    return result


def _cmd_creep_curve(args) -> int:
    from .studies.creep import creep_study

    for w in args.wall_speeds or [args.wall_speed]:
        if not w > 0:  # NaN too; the schema allows 0 (force control with the wall at rest: ngf intruder)
            raise InputError("wall_speed", w, "> 0 in a creep curve (the wall turning); force control with the wall "
                             "at rest is ngf intruder --force --wall-speed 0")
    sections = _intruder_sections(args)
    fc = args.critical_force
    relative = args.force_ratios or (args.wall_speeds and args.force is None)
    if relative or fc is not None:
        ratios = args.force_ratios or [args.force_ratio or 0.75]
        _check_relative_load(args, ratios, args.wall_speeds or [args.wall_speed])
    if fc is None and relative:
        fc = _critical_force(args, sections)
    if args.wall_speeds:  # every point of a ladder is validated like a single run
        force = args.force if args.force is not None else (args.force_ratio or 0.75) * fc
        run = api.intruder_run(args.L, None, force, min(args.wall_speeds), args.mesh, **sections)
        ladder = config.sweep_runs(run, "wall_speed", args.wall_speeds)
        kw = {"wall_speeds": args.wall_speeds}
    else:
        forces = args.forces or [r * fc for r in args.force_ratios]
        run = api.intruder_run(args.L, None, min(forces), args.wall_speed, args.mesh, **sections)
        ladder = config.sweep_runs(run, "force", forces)
        kw = {"forces": forces}
    from .limits import check_resolvable

    for point in ladder:
        check_resolvable(point)  # before meshing
    out = _output_dir(args, "out/creep-curve")
    log = _progress_log(args)
    print(json.dumps(creep_study(run, out, critical_force=fc, log=log, restart=args.restart, **kw), indent=1))
    return 0


def _solve_and_write(args, solve, run, out: Path, headline) -> int:
    """Run ``solve(run)``, write its Result to ``out``, print one summary line."""
    log = _progress_log(args)
    result = solve(run, log=log)
    result.write(out)
    d = result.data
    if d.get("state") == "at_rest":  # nothing solved (ngf.api.drag_at_force)
        print(f"at rest: F/(P_a D) = {d['force_over_PaD']:.6g} < F_c = {d['critical_force_over_PaD']:.6g} "
              f"({d['critical_force_source']}): {d['note']} -> {out}")
        return 0
    print(
        f"converged: {headline(d)}, {d['newton_iterations']} Newton iterations, "
        f"{d['dofs']} DOFs, {d['timings']['total']:.1f} s -> {out}"
    )
    return 0


def _cmd_drag_curve(args) -> int:
    from .limits import check_resolvable
    from .studies.drag import drag_study

    run = api.intruder_run(args.L, 1e-2, None, 0.0, args.mesh, **_intruder_sections(args))
    for point in config.sweep_runs(run, "speed", args.speeds) if args.speeds else [run]:
        check_resolvable(point)  # before meshing
    out = _output_dir(args, "out/drag-curve")
    log = _progress_log(args)
    summary = drag_study(run, out, speeds=args.speeds, log=log, checks=not args.no_checks, restart=args.restart)
    print(json.dumps(summary, indent=1))
    return 0


def _output_args(p) -> None:
    p.add_argument("--out", default=None, help="output directory")
    p.add_argument("--overwrite", action="store_true", help="replace results already in --out")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def _restart_arg(p) -> None:
    p.add_argument("--restart", action="store_true",
                   help="ignore the checkpoint of a killed run (DIR/checkpoint/): start the chain from its cold solve")


def _progress_log(args):
    """Progress lines to stderr, or nothing with ``--quiet``."""
    return (lambda m: None) if args.quiet else api._stderr


def _cmd_annular(args) -> int:
    sections = {
        **material_cell_sections(args), **element_section(args),
        "axisym": given(height=args.H, gravity=args.gravity, top=args.top),
        "regularization": given(fluidity_floor=args.fluidity_floor, smoothing=args.smoothing),
        "solver": given(max_iterations=args.max_iterations, tolerance=args.tolerance, progress=not args.quiet),
    }
    if sections["axisym"] and args.dim != "axisym":
        raise InputError("--H/--gravity/--top", sections["axisym"], "only with --dim axisym")
    overrides = given(wall_size=args.wall_size, outer_size=args.outer_size)
    if overrides:
        from .config import mesh_preset

        sections["mesh_settings"] = {**mesh_preset(args.mesh).model_dump(), **overrides}
    run = api.annular_run(args.wall_speed, dim=args.dim, mesh=args.mesh, **sections)
    return _solve_run(args, run)


def _split_bottom_parser(sub) -> None:
    from .config import SPLIT_BOTTOM_MATERIAL, SplitBottomCell, SplitBottomRun

    cell, run = SplitBottomCell.model_fields, SplitBottomRun.model_fields
    p = sub.add_parser("split-bottom", help="steady flow in the split-bottom cell under gravity (free surface on top); "
                       "lengths in d, stresses in rho_s g d, speeds in sqrt(g d)")
    height = p.add_mutually_exclusive_group()
    height.add_argument("--H", type=float, default=None, help=f"{cell['height'].description} (default {cell['height'].default:g})")
    height.add_argument("--H-over-Rs", dest="H_over_Rs", type=float, default=None, help="H/R_s, in (0, 10]: the height as a fraction of --R-s")
    p.add_argument("--R-s", dest="R_s", type=float, default=None, help=f"{cell['split_radius'].description} (default {cell['split_radius'].default:g})")
    p.add_argument("--R", type=float, default=None, help=f"{cell['radius'].description} (default {cell['radius'].default:g})")
    p.add_argument("--turning", choices=("outer", "inner"), default=None, help=cell["turning"].description + " (default outer)")
    p.add_argument("--split-width", type=float, default=None, help=f"{cell['split_width'].description} (default {cell['split_width'].default:g})")
    p.add_argument("--wall-speed", type=float, default=None, help=f"{run['wall_speed'].description}, speeds in sqrt(g d) "
                   f"(default {run['wall_speed'].default:g})")
    add_material_cell(p, MATERIAL, {"A": SPLIT_BOTTOM_MATERIAL.A})
    p.add_argument("--mesh", default="default", help="mesh preset: coarse (2 d, 1 d at the split), default (1 d, 0.5 d), fine (0.5 d, 0.25 d)")
    p.add_argument("--mesh-size", type=float, default=None, help="override: element size [d]")
    p.add_argument("--split-size", type=float, default=None, help="override: radial element size near R_s [d]")
    p.add_argument("--fluidity-floor", type=float, default=None, help="g_min relative to the wall speed (default 1e-7)")
    p.add_argument("--pressure-floor", type=float, default=None, help="P_min in rho_s g d inside P/g and sqrt(P) (default 1e-6)")
    p.add_argument("--max-iterations", type=int, default=None, help="Newton iteration cap (default 30)")
    p.add_argument("--tolerance", type=float, default=None, help="scaled residual tolerance (default 1e-9)")
    _output_args(p)


def _incline_parser(sub) -> None:
    from .config import INCLINE_MATERIAL, InclineRun, InclineSolver

    run, solver = InclineRun.model_fields, InclineSolver.model_fields
    p = sub.add_parser("incline", help="steady flow of a layer down a rough incline (periodic, free surface), 1D in "
                       "depth; --stopping-height: H_stop(theta); lengths in d, stresses in rho_s g d, speeds in sqrt(g d)")
    p.add_argument("--H", type=float, default=None, help=f"{run['height'].description} (default {run['height'].default:g})")
    p.add_argument("--theta", type=float, default=None, help=f"{run['theta_deg'].description} (default {run['theta_deg'].default:g})")
    p.add_argument("--stopping-height", action="store_true",
                   help="compute H_stop(theta) (dynamic law, g = 0 at the base): continuation of the flowing branch, "
                   "against the closed form pi A/(2 sqrt(tan theta - mu_s)) and the eigenvalue problem; no --H")
    p.add_argument("--fluidity-law", choices=("dynamic", "steady"), default=None, help=run["fluidity_law"].description)
    p.add_argument("--base-fluidity", choices=("zero", "zero_flux"), default=None, help=run["base_fluidity"].description)
    add_material_cell(p, MATERIAL, {"A": INCLINE_MATERIAL.A})
    p.add_argument("--points", type=int, default=None, help=f"{solver['points'].description} (default 32)")
    p.add_argument("--pressure-floor", type=float, default=None, help=f"{solver['pressure_floor'].description} (default 1e-6)")
    p.add_argument("--tolerance", type=float, default=None, help=f"{solver['tolerance'].description} (default 1e-10)")
    _output_args(p)


def _cmd_incline(args) -> int:
    sections = {"solver": given(points=args.points, pressure_floor=args.pressure_floor, tolerance=args.tolerance)}
    material = material_cell_sections(args, MATERIAL)["material"]
    if args.stopping_height and args.H is not None:
        raise InputError("--H", args.H, "not with --stopping-height (H_stop is the result)")
    run = api.incline_run(args.H, args.theta, law=args.fluidity_law, base=args.base_fluidity, material=material, **sections)
    if not args.stopping_height:
        return _solve_run(args, run)
    from .incline import check_inputs

    check_inputs(run)  # before the output folder is checked
    out = _output_dir(args, "out/incline-stopping-height")
    return _solve_and_write(args, api.run_stopping_height, run, out, _stopping_height_headline)


def _cmd_split_bottom(args) -> int:
    from .config import SPLIT_BOTTOM_MESH_PRESETS

    sections = {
        "material": material_cell_sections(args, MATERIAL)["material"],
        "cell": given(split_width=args.split_width),
        "regularization": given(fluidity_floor=args.fluidity_floor, pressure_floor=args.pressure_floor),
        "solver": given(max_iterations=args.max_iterations, tolerance=args.tolerance, progress=not args.quiet),
    }
    overrides = given(size=args.mesh_size, split_size=args.split_size)
    if overrides:
        if args.mesh not in SPLIT_BOTTOM_MESH_PRESETS:
            raise InputError("mesh", args.mesh, f"one of {', '.join(SPLIT_BOTTOM_MESH_PRESETS)}")
        sections["mesh_settings"] = {**SPLIT_BOTTOM_MESH_PRESETS[args.mesh].model_dump(), **overrides}
    run = api.split_bottom_run(args.H, args.R_s, args.R, None, args.wall_speed, args.mesh, H_over_Rs=args.H_over_Rs,
                               turning=args.turning, **sections)
    return _solve_run(args, run)


def _cmd_calibrate(args) -> int:
    out = _output_dir(args, "out/calibrate")
    material = given(mu_s=args.mu_s, b=args.b)
    fit = api.calibrate(args.profile, wall_speed=args.wall_speed, **material)
    out.mkdir(parents=True, exist_ok=True)
    api.write_calibration(fit, out)
    print(f"A = {fit['A']:.4f} (RMS misfit {fit['rms']:.3g} of the wall speed, {fit['points']} points) -> {out}")
    return 0


def _cmd_reproduce(args) -> int:
    from .studies.reproduce import reproduce

    out = Path(args.out or "out/reproduce")
    engine = {"progress": not args.quiet, "retry_failed": args.retry_failed, "restart": args.restart}
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers", args.workers, "an integer >= 1")
    if args.serial or args.workers is not None or args.scheduler:
        engine.update(serial=args.serial, n_workers=args.workers, scheduler=args.scheduler)
    try:
        if args.only == "split-bottom":
            from .studies.reproduce import add_split_bottom

            mode = "full" if args.full else "quick" if args.quick else None
            summary = add_split_bottom(out, log=_progress_log(args), mode=mode)
        else:
            summary = reproduce(out, full=args.full, log=_progress_log(args), creep=not args.no_creep, engine=engine)
    except KeyboardInterrupt:
        print(f"ngf: interrupted; finished studies are kept in {out}, re-run the same command to resume",
              file=sys.stderr)
        return 130
    print(json.dumps(summary, indent=1))
    print(f"report: {out / 'report.md'}")
    return 0


def _cmd_config(args) -> int:
    """``ngf config schema``: the JSON schema; ``ngf config check FILE``: validate a run file
    or a sweep spec (a file with a ``[sweep]`` table)."""
    if args.action == "schema":
        print(json.dumps(config.schema(), indent=1))
        return 0
    if args.file is None:
        raise InputError("config check FILE", None, "the path of a TOML run file or sweep spec")
    if "sweep" in config.read_toml(args.file):
        from . import sweep

        spec = sweep.load_spec(args.file)
        print(f"{args.file}: a valid {spec.header.kind} sweep, {len(spec.cases)} cases in {len(spec.ladders)} ladders")
        return 0
    run = config.load_run(args.file)
    kind = next(k for k, model in config.RUN_KINDS.items() if isinstance(run, model)).replace("_", "-")
    print(f"{args.file}: a valid {kind} run")
    return 0


def _sweep_parser(sub) -> None:
    s = sub.add_parser("sweep", help="parameter sweep from a TOML spec on Dask; also `sweep status DIR`, "
                       "`sweep export DIR --csv FILE`, `sweep rebuild DIR` (a new catalog from the case folders)")
    s.add_argument("target", help="SPEC.toml to run, or `status` / `export` / `rebuild`")
    s.add_argument("dir", nargs="?", help="the sweep directory (for status, export and rebuild)")
    s.add_argument("--out", default=None, help="sweep directory (catalog.sqlite, cases/); default out/sweep-<name>")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--serial", action="store_true", help="run in this process, one case after another (debugging)")
    where.add_argument("--scheduler", default=None, help="tcp://HOST:PORT of a running dask.distributed scheduler")
    s.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    s.add_argument("--retries", type=int, default=3, help="reruns of a ladder whose task failed or whose worker died")
    s.add_argument("--retry-failed", action="store_true", help="rerun cases recorded as failed")
    s.add_argument("--csv", default=None, help="export: the CSV file to write")
    s.add_argument("--quiet", action="store_true", help="no progress bar")


def _cmd_sweep(args) -> int:
    from . import sweep

    if args.target == "status":
        print(sweep.status_table(_need(args.dir, "DIR", "ngf sweep status DIR")))
        return 0
    if args.target == "rebuild":
        from .sweep.repair import rebuild

        found = rebuild(_need(args.dir, "DIR", "ngf sweep rebuild DIR"))
        c = found["counts"]
        print(f"rebuilt {found['catalog']}: {c['done']} done, {c['pending']} pending, {c['failed']} failed"
              + (f"; the old catalog is kept as {found['set_aside']}" if found["set_aside"] else ""))
        for path in found["unreadable"]:
            print(f"ngf: warning: {path} is unreadable: its case is run again", file=sys.stderr)
        return 0
    if args.target == "export":
        n = sweep.export_csv(_need(args.dir, "DIR", "ngf sweep export DIR --csv FILE"),
                             _need(args.csv, "--csv", "ngf sweep export DIR --csv FILE"))
        print(f"{n} cases -> {args.csv}")
        return 0
    if args.dir is not None:
        raise InputError("sweep", args.dir, "one SPEC.toml (the directory goes to --out)")
    spec = sweep.load_spec(args.target)
    out = Path(args.out or f"out/sweep-{spec.header.name}")
    try:
        summary = sweep.run_sweep(spec, out, serial=args.serial, scheduler=args.scheduler, n_workers=args.workers,
                                  retries=args.retries, retry_failed=args.retry_failed, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"ngf: interrupted; the catalog in {out} is consistent, re-run the same command to resume",
              file=sys.stderr)
        return 130
    if summary["lost"]:
        print(f"ngf: warning: {len(summary['lost'])} finished cases had no files under {out / 'cases'} any more "
              "(deleted?): they were run again", file=sys.stderr)
    print(json.dumps(summary, indent=1))
    return 1 if summary["counts"]["failed"] else 0


def _need(value, name: str, usage: str):
    if value is None:
        raise InputError(name, None, f"required: {usage}")
    return value


def _output_dir(args, default: str) -> Path:
    """The output folder, checked before any solve: writable, and without earlier results
    unless ``--overwrite``."""
    out = Path(args.out or default)
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "a directory path (it names an existing file)")
    parent = next(p for p in (out, *out.parents) if p.exists())
    if not (parent.is_dir() and os.access(parent, os.W_OK | os.X_OK)):
        raise InputError("--out", str(out), f"a folder that can be written ({parent} is not writable)")
    if any((out / name).exists() for name in ("result.json", "calibration.json", "curve.csv")):
        if not args.overwrite:
            raise InputError("--out", str(out), "a directory without earlier results (or pass --overwrite)")
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ngf", description="Nonlocal granular fluidity solver")
    parser.add_argument("--version", action="version", version=f"ngf {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error (anywhere on the line)")
    sub = parser.add_subparsers(dest="command", required=True)
    _annular_parser(sub)
    _split_bottom_parser(sub)
    _incline_parser(sub)
    i = sub.add_parser("intruder", help="rigid frictionless intruder: drag (--speed, or --force against F_c, wall at rest) "
                       "or creep (--force, wall turning)")
    ctl = i.add_mutually_exclusive_group(required=True)
    ctl.add_argument("--speed", type=float, help="V sqrt(rho_s/P_a), > 0, against the wall's direction")
    ctl.add_argument("--force", type=float, help="F/(P_a D), >= 0, against the wall's direction")
    ctl.add_argument("--force-ratio", type=float, help="F/F_c, > 0 (F_c computed once for the geometry and mesh, cached)")
    _intruder_common(i)
    _no_cache_arg(i)
    cc = sub.add_parser("creep-curve", help="paper Figs. 3/4: creep speed against wall speed or force")
    ladder = cc.add_mutually_exclusive_group(required=True)
    ladder.add_argument("--forces", type=float, nargs="+", help="F/(P_a D) ladder at --wall-speed (Fig. 4)")
    ladder.add_argument("--force-ratios", type=float, nargs="+", help="F/F_c ladder at --wall-speed (Fig. 4)")
    ladder.add_argument("--wall-speeds", type=float, nargs="+", help="wall-speed ladder at --force or --force-ratio (Fig. 3)")
    cc.add_argument("--force", type=float, default=None, help="F/(P_a D) of a wall-speed ladder")
    cc.add_argument("--force-ratio", type=float, default=None, help="F/F_c of a wall-speed ladder (default 0.75)")
    cc.add_argument("--critical-force", type=float, default=None, help="F_c/(P_a D) to use (default: computed, cached)")
    _intruder_common(cc)
    _no_cache_arg(cc)
    dc = sub.add_parser("drag-curve", help="paper Fig. 2: drag force against speed, wall at rest")
    dc.add_argument("--speeds", type=float, nargs="+", default=None, help="speeds (default 1e-2 .. 1e-7, two a decade)")
    dc.add_argument("--no-checks", action="store_true",
                    help="skip the checks (regularization x0.5/x2, rough-intruder bracket, force control)")
    for p in (cc, dc):
        _restart_arg(p)
    _intruder_common(dc)
    c = sub.add_parser("calibrate", help="fit A to a measured velocity profile (1D solver)")
    c.add_argument("profile", help="CSV with columns (r-R_i)/d, v/(Omega R_i)")
    c.add_argument("--wall-speed", type=float, default=1e-5, help="Omega R_i sqrt(rho_s/P_a) of the model")
    c.add_argument("--mu-s", type=float, default=None)
    c.add_argument("--b", type=float, default=None)
    _output_args(c)
    r = sub.add_parser("reproduce", help="rebuild the paper's figures with a report")
    mode = r.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="representative subset (default)")
    mode.add_argument("--full", action="store_true", help="all figures at paper resolution")
    r.add_argument("--out", default=None, help="output directory (default out/reproduce)")
    r.add_argument("--quiet", action="store_true")
    r.add_argument("--no-creep", action="store_true", help="only Figs. S1, 2 (and S2a): skip the creep figures")
    r.add_argument("--only", choices=("split-bottom",), default=None,
                   help="split-bottom: add that section to the finished run in --out (its mode) and re-render the report")
    where = r.add_mutually_exclusive_group()
    where.add_argument("--serial", action="store_true", help="run the studies in this process (quick mode's default)")
    where.add_argument("--workers", type=int, default=None, help="LocalCluster workers (full mode: one per core)")
    where.add_argument("--scheduler", default=None, help="tcp://HOST:PORT of a running dask.distributed scheduler")
    r.add_argument("--retry-failed", action="store_true", help="rerun studies whose points are recorded as failed")
    _restart_arg(r)
    rf = sub.add_parser("run", help="one case from a TOML run file (the tables of result.json's config; "
                        "`ngf config schema`): annular 1D/2D/axisym, intruder drag or creep, split-bottom, incline")
    rf.add_argument("file", help="TOML run file, e.g. examples/run-creep.toml")
    _output_args(rf)
    cfg = sub.add_parser("config", help="the run configuration: print its schema, or check a TOML file")
    cfg.add_argument("action", choices=("schema", "check"), help="schema: JSON schema with units and ranges; check: validate FILE")
    cfg.add_argument("file", nargs="?", default=None, help="TOML file with the tables of result.json's config")
    _sweep_parser(sub)
    cli_transient.add_parser(sub, _output_args, _intruder_common)
    return parser


def _cmd_transient(args) -> int:
    return cli_transient.command(args, api, _solve_and_write, _output_dir, _intruder_sections)


COMMANDS = {
    "annular": _cmd_annular,
    "split-bottom": _cmd_split_bottom,
    "incline": _cmd_incline,
    "calibrate": _cmd_calibrate,
    "reproduce": _cmd_reproduce,
    "intruder": _cmd_intruder,
    "drag-curve": _cmd_drag_curve,
    "creep-curve": _cmd_creep_curve,
    "config": _cmd_config,
    "run": _cmd_run,
    "sweep": _cmd_sweep,
    "transient": _cmd_transient,
}


_NEGATIVE_NUMBER = re.compile(r"^-(\d|\.\d)")


def _attach_negative_values(argv: list[str]) -> list[str]:
    """``--opt -1e-5`` -> ``--opt=-1e-5``.

    argparse takes a token such as ``-1e-5`` (exponent notation) for an option, so
    ``--wall-speed -1e-5`` would fail with "expected one argument" instead of reaching the
    range check that names the field. Negative numbers further down a list option get a
    leading space instead (argparse then takes them as values).
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if (
            tok.startswith("--")
            and "=" not in tok
            and i + 1 < len(argv)
            and _NEGATIVE_NUMBER.match(argv[i + 1])
        ):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
        else:  # a later value of a list option (--speeds 1e-3 -1e-4): a leading space hides the
            out.append(f" {tok}" if _NEGATIVE_NUMBER.match(tok) else tok)  # dash, float() ignores it
            i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    args = build_parser().parse_args(_attach_negative_values([a for a in argv if a != "--debug"]))
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        _report(debug, *(f"ngf: error: {line}" for line in exc.lines))
        return 2
    except ConvergenceError as exc:
        history = ", ".join(f"{r:.3e}" for r in exc.residual_history)
        _report(debug, f"ngf: not converged: {exc}", f"residual history: [{history}]", "no result written")
        return 1
    except KeyboardInterrupt:
        _report(debug, "ngf: interrupted; no partial result written")
        return 130
    except OSError as exc:  # e.g. an output folder that cannot be written, a full disk
        remedy = "; nothing half-written is kept: free space (or fix the permissions) and run the same command " \
                 "again (a drag chain or creep family goes on from its checkpoint)" if is_storage_fault(exc) else ""
        _report(debug, f"ngf: error: {exc}{remedy}")
        return 2


def _report(debug: bool, *lines: str) -> None:
    """The one-line (per problem) message on stderr; with ``--debug`` the traceback first."""
    if debug:
        import traceback

        traceback.print_exc()
    print("\n".join(lines), file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
