"""``ngf reproduce``: rebuild the paper's figures and a report beside the paper's numbers.

Fig. S1 (annular shear without intruder: velocity profile, rate independence, 2D against
the 1D solution); Fig. 2 (drag force against speed with the wall at rest; quick: ``L/d = 24``
on the coarse mesh, one speed a decade; full: ``L/d`` = 18, 24, 34 on the default mesh, two
speeds a decade, plus Fig. S2a on the coarse and fine meshes); the creep figures 3, 4, 5
(and in full mode S2b-c, S3) from creep families at ``F = 0.75 F_c`` with our own ``F_c``
(:mod:`ngf.studies.creep_figures`); in full mode the paper's route (:mod:`ngf.studies.paper_route`):
Figs. 2 and 3 with the paper's granular disc, and the time-stepped drag from rest. A figure whose solves fail is reported as
failed, never replaced by a number.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .. import plots
from ..api import annular_run, run_annular
from ..errors import ConvergenceError
from ..results import atomic_write_text, cached_case, write_curves_csv, write_html
from .creep import PAPER_CREEP_SLOPE, PAPER_LINEAR_UP_TO, PAPER_RATE_INDEPENDENT_FORCE_RATIO
from .creep_figures import PAPER_FLUIDITY_RATIO
from .drag import PAPER_CRITICAL_FORCE
from .beside import start_beside, wait_beside
from .paper_route import ROUTE_SPEED, paper_route, route_figure, route_report
from .route_findings import paper_number as _short
from .split_bottom import split_bottom_section, split_bottom_report



def _case(out: Path, name: str, log, **kwargs):
    """Run one annular case, or reuse its result.json if it already exists."""
    return cached_case(out / "cases" / name, lambda: run_annular(annular_run(**kwargs), log=log), log)


def figure_s1(out: Path, full: bool, log) -> dict:
    """Fig. S1: ``v/(Omega R_i)`` against ``(r-R_i)/d`` at wall speed 1e-5, A = 1.8."""
    meshes = ["coarse", "default", "fine"] if full else ["default"]
    runs = {m: _case(out, f"s1-2d-{m}", log, wall_speed=1e-5, dim=2, mesh=m) for m in meshes}
    fast = _case(out, "s1-2d-default-1e-4", log, wall_speed=1e-4, dim=2, mesh="default")
    one_d = {w: _case(out, f"s1-1d-{w:g}", log, wall_speed=w, dim=1) for w in (1e-5, 1e-4, 1e-3)}
    curves = [
        (f"1D, wall speed {w:g}", np.array(r["profile"]["distance_over_d"]), np.array(r["profile"]["v_over_wall_speed"]))
        for w, r in one_d.items()
    ]
    for m, r in runs.items():
        curves.append((f"2D {m} ({r['elements']} el.), 1e-5", np.array(r["profile"]["distance_over_d"]), np.array(r["profile"]["v_over_wall_speed"])))
    plots.velocity_profile(out / "fig_s1.png", curves, title="Fig. S1: annular shear, A = 1.8")
    write_curves_csv(out / "fig_s1.csv", curves, "distance_over_d", "v_over_wall_speed")
    base = runs["default"]
    v_slow, v_fast = np.array(base["profile"]["v_over_wall_speed"]), np.array(fast["profile"]["v_over_wall_speed"])
    return {
        "stress_ratio_wall_1d": one_d[1e-5]["stress_ratio_wall"],
        "stress_ratio_wall_2d": base["stress_ratio_wall"],
        "max_velocity_difference_2d_1d": base["max_velocity_difference_to_1d"],
        "rate_dependence_1e-5_1e-4": float(np.max(np.abs(v_fast - v_slow))),
        "solve_seconds_2d_default": base["timings"]["total"],
        "newton_iterations_2d_default": base["newton_iterations"],
        "dofs_2d_default": base["dofs"],
        "meshes": {m: {"elements": r["elements"], "dofs": r["dofs"], "max_velocity_difference_2d_1d": r["max_velocity_difference_to_1d"]} for m, r in runs.items()},
    }


FIG2_FULL_CASES = [(18.0, "default"), (24.0, "default"), (34.0, "default"), (24.0, "coarse"), (24.0, "fine")]


def figure_2(out: Path, full: bool, log, engine: dict | None = None) -> dict:
    """Fig. 2 and, in full mode, Fig. S2a: one drag chain per geometry and mesh, reused if done.

    Full mode runs the checks (regularization, rough bracket, force control) on the
    ``L/d = 24`` default-mesh chain and evaluates the acceptance table of
    :func:`ngf.studies.drag.acceptance`.
    """
    from ..api import intruder_run
    from ..model import Material
    from .drag import DEFAULT_SPEEDS, acceptance, summarize
    from .engine import drag_unit, finished, run_units

    speeds = DEFAULT_SPEEDS if full else [10.0 ** -k for k in range(2, 8)]
    cases = FIG2_FULL_CASES if full else [(24.0, "coarse")]
    reference = "L24-default" if full else "L24-coarse"
    names = {f"L{L:g}-{mesh}": L for L, mesh in cases}
    units = [drag_unit(f"fig2-{name}", intruder_run(L=L, speed=speeds[0], mesh=name.split("-")[1]), speeds,
                       checks=full and name == reference) for name, L in names.items()]
    run_units([u for u in units if not finished(out, u)], out, engine, log)
    results = {name: summarize(out / "cases" / f"fig2-{name}", speeds, L) for name, L in names.items()}
    import shutil

    curves = [(f"L/d = {v['L_over_d']:g}, {k.split('-')[1]}", np.array(v["speed"]), np.array(v["force_over_PaD"]))
              for k, v in results.items() if k.endswith(reference.split("-")[1])]
    shutil.copy(out / "cases" / f"fig2-{reference}" / "fig2.png", out / "fig2.png")
    write_curves_csv(out / "fig2.csv", curves, "speed", "force_over_PaD")
    if len(curves) > 1:  # all L on one figure, insets from the reference case
        from .drag import insets

        plots.drag_curve(out / "fig2.png", curves, PAPER_CRITICAL_FORCE, insets(out / "cases" / f"fig2-{reference}"),
                         Material().mu_s, title="Fig. 2: drag, inner wall at rest")
    meshes = [(f"L/d = 24, {m}", np.array(results[f"L24-{m}"]["speed"]), np.array(results[f"L24-{m}"]["force_over_PaD"]))
              for m in ("coarse", "default", "fine") if f"L24-{m}" in results]
    if len(meshes) > 1:
        plots.drag_curve(out / "fig_s2a.png", meshes, PAPER_CRITICAL_FORCE, {}, Material().mu_s,
                         title="Fig. S2a: mesh study")
        write_curves_csv(out / "fig_s2a.csv", meshes, "speed", "force_over_PaD")
    return {"cases": results, "acceptance": acceptance(results, reference), "reference": reference}


def _fmt(x) -> str:
    return "-" if x is None else (f"{x:.4g}" if abs(x) >= 0.1 else f"{x:.2e}")


def _creep_report(summary: dict) -> list[str]:
    creep = summary.get("creep")
    if not creep:
        return ["## Figs. 3-5: creep", "", f"**failed or not run:** {summary.get('creep_error', 'Fig. 2 gave no F_c')}", ""]
    ref = creep["families"][creep["reference"]]
    rates = ", ".join(f"{w}: {d:+.1%}" for w, d in creep["rate_independence"].items())
    g = creep["fluidity_at_intruder"]
    return [
        f"## Figs. 3-5: creep (reference family {creep['reference']}, F_c = {ref['critical_force_over_PaD']:.4f})",
        "",
        "![Fig. 3](fig3.png) ![Fig. 4](fig4.png)",
        "",
        "![Fig. 5](fig5.png)",
        "",
        "| quantity | ngf | paper |",
        "|---|---|---|",
        f"| creep slope V_c/(Omega R_i) at F/F_c = 0.75 (wall speeds <= 1e-4) | {creep['creep_slope']:.3e} | {_short(PAPER_CREEP_SLOPE)} |",
        f"| fluidity at the intruder, F/F_c = 0.95 over 0.75 | {creep['fluidity_ratio_095_075']:.2f} "
        f"({g['0.95']:.3e} / {g['0.75']:.3e}) | about {PAPER_FLUIDITY_RATIO:g} |",
        f"| V_c/(Omega R_i) relative to the slope, by wall speed | {rates} | linear up to ~{_short(PAPER_LINEAR_UP_TO)} |",
        f"| rate-independent range (every V_c/(Omega R_i) within 5 % of the slope) | "
        f"Omega R_i <= {creep['rate_independent_up_to']:g} | Omega R_i <~ {_short(PAPER_LINEAR_UP_TO)} |",
        "",
        *_creep_mesh_study(creep),
        *_creep_rate_dependence(creep),
        *_settings(creep),
        *[f"**Family {k} failed** (not in the figures): {v}" for k, v in creep.get("failed_families", {}).items()],
        "",
        "Speeds in the figures are magnitudes; the creep is against the wall's motion.",
        "Data: figN.csv beside each figN.png; every point's result.json under cases/, the catalog in catalog.sqlite.",
        "",
    ]


def _creep_mesh_study(creep: dict) -> list[str]:
    """Figs. S2b-c: the L/d = 24 families (wall speed 1e-5) on every mesh, against the finest."""
    from .creep_figures import speed_by_force_ratio

    meshes = {n.split("-")[1]: f for n, f in creep["families"].items() if n.startswith("L24-") and n.endswith("W1e-05")}
    if len(meshes) < 2:
        return []
    finest = max(meshes.values(), key=lambda f: f["elements"])
    rows = ["### Figs. S2b-c: the creep on three meshes (L/d = 24, wall speed 1e-5)", "",
            "![Fig. S2b](fig_s2b.png) ![Fig. S2c](fig_s2c.png)", "",
            f"| mesh | elements | F_c | creep slope | V_c at F/F_c = 0.75 | 0.95 | 1.05 | max change from {finest['mesh_preset']}, F/F_c <= 0.95 |",
            "|---|---|---|---|---|---|---|---|"]
    ref = speed_by_force_ratio(finest)
    for m, f in sorted(meshes.items(), key=lambda kv: kv[1]["elements"]):
        v = speed_by_force_ratio(f)
        change = max(abs(v[r] / ref[r] - 1) for r in v if r in ref and r <= 0.95)
        rows.append(f"| {m} | {f['elements']} | {f['critical_force_over_PaD']:.4f} | {_fmt(f.get('creep_slope'))} | "
                    + " | ".join(_fmt(v.get(r)) for r in (0.75, 0.95, 1.05)) + f" | {change:.1%} |")
    return rows + ["", "Speeds `|V_c| sqrt(rho_s/P_a)`; each mesh's ratio is to its own F_c.", ""]


def _creep_rate_dependence(creep: dict) -> list[str]:
    """Fig. S3: ``(V_c/W)/(V_c/W at 1e-5) - 1`` by geometry, wall speed and force."""
    table = creep.get("rate_dependence_s3")
    if not table:
        return []
    ratios = sorted({r for by_w in table.values() for row in by_w.values() for r in row}, key=float)
    rows = ["### Fig. S3: rate dependence (L/d = 18, 24, 34; wall speeds 1e-5, 1e-4, 1e-3)", "",
            "![Fig. S3](fig_s3.png)", "",
            "(V_c/W) / (V_c/W at W = 1e-5) - 1 (zero: a decade in wall speed gives a decade in V_c;",
            f"the paper: rate-independent for F/F_c <= {PAPER_RATE_INDEPENDENT_FORCE_RATIO:g}, converging to the drag curve above 1):", "",
            "| L/d, W | " + " | ".join(f"{r}" for r in ratios) + " |", "|---" * (len(ratios) + 1) + "|"]
    for L, by_w in table.items():
        for w, row in by_w.items():
            rows.append(f"| {L[1:]}, {w} | " + " | ".join(f"{row[r]:+.1%}" if r in row else "-" for r in ratios) + " |")
    return rows + [""]


def _settings(creep: dict) -> list[str]:
    """Mesh, solver settings and run time of every creep family (from its points' results)."""
    rows = ["Creep families (mesh, size, wall time of the whole family):", "",
            "| family | mesh | elements | DOFs | F_c used | run time |", "|---|---|---|---|---|---|"]
    for name, s in creep["families"].items():
        rows.append(f"| {name} | {s['mesh_preset']} | {s['elements']} | {s['dofs']} | "
                    f"{s['critical_force_over_PaD']:.4f} | {s['seconds']:.0f} s |")
    settings = creep.get("solver_settings")
    if settings:
        rows += ["", "Solver settings: " + ", ".join(f"{k} = {v}" for k, v in settings["solver"].items()),
                 "", "Regularization (floors relative to the wall speed): "
                 + ", ".join(f"{k} = {v:g}" for k, v in settings["regularization"].items())]
    return rows + [""]


def _report(summary: dict) -> str:
    s1, fig2 = summary["fig_s1"], summary["fig_2"]
    lines = [
        "# ngf reproduction of Henann & Kamrin, *mechanically-induced creep*",
        "",
        f"mode: {summary['mode']}, ngf {summary['ngf_version']}; this run {summary['seconds']:.0f} s; the drag chains'",
        f"and creep families' own run times add up to {summary.get('study_seconds', study_seconds(summary)):.0f} s "
        "(studies found finished",
        "on disk are reused, not rerun; with several workers they overlap)",
        "",
        "## Fig. S1: annular shear without intruder (A = 1.8, wall speed 1e-5)",
        "",
        "![Fig. S1](fig_s1.png)",
        "",
        "| quantity | ngf | paper |",
        "|---|---|---|",
        f"| wall stress ratio mu_w, 1D | {s1['stress_ratio_wall_1d']:.6f} | not reported |",
        f"| wall stress ratio mu_w, 2D (torque) | {s1['stress_ratio_wall_2d']:.6f} | not reported |",
        f"| max abs(v_2D - v_1D)/(Omega R_i) | {s1['max_velocity_difference_2d_1d']:.2e} | - |",
        f"| max change of v/(Omega R_i), wall speed 1e-5 -> 1e-4 | {s1['rate_dependence_1e-5_1e-4']:.2e} | \"rate-independent\" |",
        f"| 2D solve (default mesh) | {s1['solve_seconds_2d_default']:.1f} s, {s1['newton_iterations_2d_default']} Newton steps, {s1['dofs_2d_default']} DOFs | - |",
        "",
        "The paper chose A = 1.8 to match the experiments of Reddy et al. (2011); their data are",
        "not distributed with the paper, so only the model curve is compared here.",
        "",
        "## Fig. 2: drag force, inner wall at rest",
        "",
        "![Fig. 2](fig2.png)",
        "",
        "| case | F_c/(P_a D) at the slowest speed | paper | spread for V <= 1e-6 | elements | run time |",
        "|---|---|---|---|---|---|",
        *[
            f"| {k} ({v['intruder_fluidity']}) | {v['critical_force_over_PaD']:.3f} | {PAPER_CRITICAL_FORCE:g} | "
            f"{'-' if v['plateau_spread'] is None else format(v['plateau_spread'], '.2%')} | {v['elements']} | {v['seconds']:.0f} s |"
            for k, v in fig2.get("cases", {}).items()
        ],
        "",
        *(["![Fig. S2a](fig_s2a.png)", ""] if len(fig2.get("cases", {})) > 1 else []),
        "Checks (relative; the issue's limits):",
        "",
        "| check | measured | limit | pass |",
        "|---|---|---|---|",
        *[
            f"| {r['check']}: {r['what']} | {_fmt(r['measured'])} | {_fmt(r['limit'])} | "
            f"{'-' if r['pass'] is None else ('yes' if r['pass'] else '**no**')} |"
            for r in fig2.get("acceptance", [])
        ],
        "",
        *([f"**Fig. 2 failed:** {summary['fig_2_error']}"] if summary.get("fig_2_error") else []),
        f"Why our F_c (the rigid disc) differs from {PAPER_CRITICAL_FORCE:g}: the paper's disc is granular behind",
        "its ring (the section \"The paper's route\" below); mesh, L, regularization and the surface move the",
        "rigid disc's F_c by under 8 % (docs/intruder.md). Why the plateau is approached like V^(1/3): the same page.",
        "",
        *_creep_report(summary),
        *route_report(summary.get("paper_route"), _rigid_coarse(summary), _steady_route_force(summary),
                      PAPER_CREEP_SLOPE, summary.get("creep_slope"), summary.get("mode", "quick"),
                      PAPER_CRITICAL_FORCE, PAPER_FLUIDITY_RATIO),
        *([f"**The paper's route failed:** {summary['paper_route_error']}", ""] if summary.get("paper_route_error") else []),
        *split_bottom_report(summary.get("split_bottom")),
    ]
    return "\n".join(lines)


def _rigid_coarse(summary: dict) -> dict | None:
    """ngf's rigid-disc Fig. 2 chain on the paper geometry's coarse mesh (the route's reference)."""
    return summary.get("fig_2", {}).get("cases", {}).get("L24-coarse")


def _steady_route_force(summary: dict) -> float | None:
    """The steady drag force at the route's speed on its mesh (the coarse Fig. 2 chain)."""
    chain = _rigid_coarse(summary)
    if not chain:
        return None
    speeds = [float(v) for v in chain["speed"]]
    hits = [i for i, v in enumerate(speeds) if abs(v / ROUTE_SPEED - 1) < 1e-9]
    return float(chain["force_over_PaD"][hits[0]]) if hits else None


def study_seconds(summary: dict) -> float:
    """The summed wall times of the drag chains and creep families in ``summary`` (however
    many runs of ``ngf reproduce`` computed them)."""
    chains = summary.get("fig_2", {}).get("cases", {}).values()
    families = (summary.get("creep") or {}).get("families", {}).values()
    route = summary.get("paper_route") or {}
    route_seconds = [*(r["seconds"] for r in route.get("transient", {}).values()),
                     *(c["seconds"] for c in route.get("granular", {}).values()),
                     *([route["creep"]["seconds"]] if "creep" in route else [])]
    return float(sum(c["seconds"] for c in chains) + sum(f["seconds"] for f in families) + sum(route_seconds))


def reproduce(out: str | Path, full: bool = False, log=print, creep: bool = True, engine: dict | None = None) -> dict:
    """Run the studies, write ``report.md``, ``summary.json`` and the figures to ``out``.

    ``creep=False`` stops after Figs. S1, 2 (and S2a): the report says the creep figures
    were not run. The drag chains and creep families run on the sweep engine
    (:mod:`ngf.studies.engine`); ``engine`` selects where (default: in this process for
    quick mode, a LocalCluster with a worker per core for full mode).
    """
    from .. import __version__

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    engine = {"serial": not full, **(engine or {})}
    t0 = time.perf_counter()
    beside = start_beside(side_studies, (str(out), full), out / "side-studies.log", log) if engine["serial"] else None
    summary = {"mode": "full" if full else "quick", "ngf_version": __version__}
    if beside is None:
        summary["fig_s1"] = figure_s1(out, full, log)
    try:
        summary["fig_2"] = figure_2(out, full, log, engine)
        fig2 = summary["fig_2"]
        summary["critical_force_over_PaD"] = fig2["cases"][fig2["reference"]]["critical_force_over_PaD"]
    except ConvergenceError as exc:  # reported, never replaced by a number
        log(f"reproduce: Fig. 2 failed: {exc}")
        summary["fig_2"], summary["fig_2_error"] = {}, str(exc)
        summary["critical_force_over_PaD"] = None
    if not creep:
        summary["creep_error"] = "not run (--no-creep)"
    elif summary["critical_force_over_PaD"] is not None:
        from .creep_figures import figure_creep

        try:
            summary["creep"] = creep = figure_creep(out, full, summary["fig_2"]["cases"], log, engine)
            summary["creep_slope"] = creep["creep_slope"]
            summary["fluidity_ratio_095_075"] = creep["fluidity_ratio_095_075"]
        except ConvergenceError as exc:
            log(f"reproduce: creep figures failed: {exc}")
            summary["creep"], summary["creep_error"] = {}, str(exc)
    if full:
        try:
            from ..model import Material

            summary["paper_route"] = route = paper_route(out, log, engine)
            route_figure(out, route, _rigid_coarse(summary), Material().mu_s)
        except ConvergenceError as exc:
            log(f"reproduce: the paper's route failed: {exc}")
            summary["paper_route_error"] = str(exc)
    if beside is not None:
        wait_beside(beside, log)
        summary["fig_s1"] = figure_s1(out, full, log)  # the child's cases reused
    summary["split_bottom"] = split_bottom_section(out, full, log)
    summary["seconds"] = time.perf_counter() - t0
    summary["study_seconds"] = study_seconds(summary)
    _write(out, summary)
    return summary


def side_studies(out: str, full: bool, log) -> None:
    """Fig. S1 and the split-bottom section (they need neither the drag chain nor the creep)"""
    figure_s1(Path(out), full, log)
    split_bottom_section(Path(out), full, log)


def _write(out: Path, summary: dict) -> None:
    """``summary.json``, ``report.md`` and ``report.html`` of ``summary``."""
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    report = _report(summary)
    atomic_write_text(out / "report.md", report)
    write_html(out / "report.html", report, "ngf reproduction of Henann & Kamrin")


def add_split_bottom(out: str | Path, log=print, mode: str | None = None) -> dict:
    """``ngf reproduce --only split-bottom``: run the split-bottom section alone in the mode
    of the existing run in ``out`` (its ``summary.json``), add it to that summary and render
    the report again. The run's other sections and its own ``seconds`` are kept as they were;
    the section states its own run time."""
    from ..errors import InputError

    out = Path(out)
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        raise InputError("--out", str(out), "the directory of a finished `ngf reproduce` run (its summary.json) "
                         "for --only split-bottom") from None
    if mode is not None and mode != summary.get("mode"):
        raise InputError("--only", "split-bottom", f"the mode of the run in {out} ({summary.get('mode')}), not --{mode}")
    section = split_bottom_section(out, summary.get("mode") == "full", log)
    summary["split_bottom"] = {**section, "added_by": "ngf reproduce --only split-bottom"}
    _write(out, summary)
    return summary
