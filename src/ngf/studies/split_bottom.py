"""The gravity-driven flows of issue 18 in ``ngf reproduce``: the split-bottom cell and the incline.

Split-bottom cell (:func:`ngf.api.run_split_bottom`; Fenistein & van Hecke, Nature 2003;
Fenistein, van de Meent & van Hecke, PRL 2004): one steady solve per filling height ``H``;
each surface profile ``omega(r)/Omega`` is fitted with ``1/2 + 1/2 erf((r - R_c)/W)`` and the
centre and width are set beside the experiments' laws

    (R_s - R_c)/R_s = (H/R_s)^(5/2),      W ~ H^(2/3)

(the exponent ``n`` of ``W ~ H^n`` by least squares on ``log W`` against ``log H``). The bulk:
the same fit at ten heights of the tallest converged cell (the centre ``R_c(z)`` from the
split at the bottom inward to the surface) over the contours of ``omega/Omega`` in the
meridian plane. Incline (:func:`ngf.api.run_stopping_height`): ``H_stop(theta)`` from the end
of the flowing branch against the closed form ``pi A/(2 sqrt(tan theta - mu_s))``.

Quick mode: a reduced cell (``R = 30 d``, ``R_s = 24 d``, the experiments' ``R_s/R = 0.8``)
on the coarse mesh, three heights, three angles on 16 collocation points a piece. Full
mode: the cell of docs/split-bottom.md (``R = 50 d``, ``R_s = 40 d``, default mesh), five
heights, eight angles on 32 points. Every case is a Result under ``DIR/split-bottom/``,
reused when its ``result.json`` exists; a case whose solve fails is reported as failed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import api, plots
from ..errors import ConvergenceError
from ..results import cached_case, write_curves_csv


@dataclass(frozen=True)
class Plan:
    """What the section computes: the cell (``R``, ``R_s`` in ``d``, mesh preset), the heights
    ``H/R_s``, the incline angles (degrees) and the collocation points of the depth solver."""

    radius: float
    split_radius: float
    mesh: str
    heights: tuple[float, ...]
    angles: tuple[float, ...]
    points: int


QUICK = Plan(30.0, 24.0, "coarse", (0.2, 0.3, 0.4), (22.0, 25.0, 30.0), 16)
FULL = Plan(50.0, 40.0, "default", (0.1, 0.2, 0.3, 0.4, 0.5), (21.5, 22.0, 23.0, 24.0, 25.0, 27.0, 30.0, 33.0), 32)
WIDTH_EXPONENT = 2 / 3  # W ~ H^(2/3), Fenistein & van Hecke
CENTRE_EXPONENT = 5 / 2  # (R_s - R_c)/R_s = (H/R_s)^(5/2)
FIGURES = ("split_bottom_surface", "split_bottom_laws", "split_bottom_bulk", "incline_h_stop")


def _attempt(where: Path, solve, log) -> dict:
    """:func:`~ngf.results.cached_case`, or ``{"converged": False, "error": ...}`` if it fails."""
    try:
        return cached_case(where, solve, log, label=f"{where.parent.name}/{where.name}")
    except ConvergenceError as exc:
        log(f"reproduce: {where.name} failed: {exc}")
        return {"converged": False, "error": str(exc)}


def _cell(out: Path, plan: Plan, h: float, log) -> dict:
    run = api.split_bottom_run(H_over_Rs=h, R_s=plan.split_radius, R=plan.radius, mesh=plan.mesh,
                               solver={"progress": False})
    return _attempt(out / "split-bottom" / f"H{h:g}", lambda: api.run_split_bottom(run, log=log), log)


def _incline(out: Path, plan: Plan, theta: float, log) -> dict:
    run = api.incline_run(theta=theta, solver={"points": plan.points})
    return _attempt(out / "split-bottom" / f"incline-theta{theta:g}", lambda: api.run_stopping_height(run, log=log), log)


def shear_zone_row(h: float, res: dict, split_radius: float) -> dict:
    """One height: the fitted ``R_c``, ``W`` and the centre's shift ``(R_s - R_c)/R_s``
    beside the law ``(H/R_s)^(5/2)``."""
    law = h ** CENTRE_EXPONENT
    if not res.get("converged"):
        return {"H_over_Rs": h, "converged": False, "error": res.get("error", "not converged"), "law_shift": law}
    centre = res["shear_zone_center_over_d"]
    shift = (split_radius - centre) / split_radius
    return {"H_over_Rs": h, "converged": True, "H_over_d": res["H_over_d"], "R_c_over_d": centre,
            "shift": shift, "law_shift": law, "shift_over_law": shift / law, "W_over_d": res["shear_zone_width_over_d"],
            "fit_rms": res["shear_zone_fit"]["rms"], "newton_iterations": res["newton_iterations"],
            "elements": res["elements"], "dofs": res["dofs"], "seconds": res["timings"]["total"]}


def width_exponent(rows: list[dict]) -> float | None:
    """``n`` of ``W ~ H^n``: the least-squares slope of ``log W`` on ``log H`` (converged rows)."""
    ok = [r for r in rows if r["converged"]]
    if len(ok) < 2:
        return None
    return float(np.polyfit(np.log([r["H_over_d"] for r in ok]), np.log([r["W_over_d"] for r in ok]), 1)[0])


def stopping_row(theta: float, res: dict) -> dict:
    """One angle: ``H_stop`` from the flowing branch, the closed form and their relative difference."""
    if not res.get("converged"):
        return {"theta_deg": theta, "converged": False, "error": res.get("error", "not converged")}
    return {"theta_deg": theta, "converged": True, "H_stop_over_d": res["H_stop_over_d"],
            "closed_form": res["H_stop_over_d_closed_form"], "eigen": res["H_stop_over_d_eigen"],
            "relative_difference": res["relative_difference_continuation_closed_form"],
            "seconds": res["timings"]["total"]}


def split_bottom_section(out: str | Path, full: bool, log=print, plan: Plan | None = None) -> dict:
    """Run (or reuse) the section's cases, write its figures and CSVs to ``out``, return its summary."""
    out, plan = Path(out), plan or (FULL if full else QUICK)
    t0 = time.perf_counter()
    cells = {h: _cell(out, plan, h, log) for h in plan.heights}
    rows = [shear_zone_row(h, cells[h], plan.split_radius) for h in plan.heights]
    stops = [stopping_row(t, _incline(out, plan, t, log)) for t in plan.angles]
    ok = [h for h in plan.heights if cells[h].get("converged")]
    section = {"cell": {"R_over_d": plan.radius, "R_s_over_d": plan.split_radius, "mesh": plan.mesh,
                        "A": cells[ok[0]]["config"]["material"]["A"] if ok else None,
                        "wall_speed": cells[ok[0]]["wall_speed"] if ok else None},
               "incline_points": plan.points, "heights": rows, "width_exponent": width_exponent(rows),
               "stopping_heights": stops}
    if ok:
        section["bulk"] = _bulk(out, plan, ok[-1], cells[ok[-1]])
        _surface_figure(out, plan, [(h, cells[h]) for h in ok])
        _laws_figure(out, [r for r in rows if r["converged"]], section["width_exponent"])
    if any(s["converged"] for s in stops):
        _stopping_figure(out, [s for s in stops if s["converged"]])
    section["seconds"] = time.perf_counter() - t0
    section["solve_seconds"] = float(sum(r.get("seconds", 0.0) for r in rows) + sum(s.get("seconds", 0.0) for s in stops))
    return section


def _bulk(out: Path, plan: Plan, h: float, res: dict) -> dict:
    """The bulk figure of the cell at ``H/R_s = h`` from its ``meridian.csv`` and depth fits."""
    grid = np.genfromtxt(out / "split-bottom" / f"H{h:g}" / "meridian.csv", delimiter=",", names=True)
    d = res["shear_zone_by_depth"]
    depth = {"z": d["z_over_d"], "centre": d["center_over_d"], "width": d["width_over_d"]}
    plots.shear_zone_bulk(out / "split_bottom_bulk.png", grid, depth, plan.split_radius,
                          title=f"H/R_s = {h:g} (H = {res['H_over_d']:g} d), R = {plan.radius:g} d")
    write_curves_csv(out / "split_bottom_bulk.csv", [("R_c(z)", depth["z"], depth["centre"]),
                                                     ("W(z)", depth["z"], depth["width"])], "z_over_d", "value_over_d")
    return {"H_over_Rs": h, "z_over_d": depth["z"], "center_over_d": depth["centre"], "width_over_d": depth["width"]}


def _surface_figure(out: Path, plan: Plan, cells) -> None:
    from ..fem.split_bottom import erf_profile

    curves, fits = [], []
    for h, res in cells:
        p = res["surface_profile"]
        r = np.asarray(p["r_over_d"])
        curves.append((f"H/R_s = {h:g}", r, np.asarray(p["v_over_wall_speed"])))
        fits.append((r, erf_profile(r, res["shear_zone_center_over_d"], res["shear_zone_width_over_d"], res["turning"])))
    plots.shear_zone_profiles(out / "split_bottom_surface.png", curves, fits, plan.split_radius)
    write_curves_csv(out / "split_bottom_surface.csv", curves, "r_over_d", "v_over_wall_speed")


def _laws_figure(out: Path, rows: list[dict], exponent: float | None) -> None:
    col = {k: np.array([r[k] for r in rows]) for k in ("H_over_Rs", "shift", "law_shift", "H_over_d", "W_over_d")}
    plots.shear_zone_laws(out / "split_bottom_laws.png", col["H_over_Rs"], col["shift"], col["law_shift"],
                          col["H_over_d"], col["W_over_d"], exponent)
    write_curves_csv(out / "split_bottom_laws.csv", [("(R_s - R_c)/R_s", col["H_over_Rs"], col["shift"]),
                                                     ("(H/R_s)^(5/2)", col["H_over_Rs"], col["law_shift"]),
                                                     ("W/d against H/d", col["H_over_d"], col["W_over_d"])], "x", "y")


def _stopping_figure(out: Path, stops: list[dict]) -> None:
    from ..config import InclineRun
    from ..incline import stopping_height_closed_form, yield_angle_deg

    material = InclineRun().material
    theta = np.array([s["theta_deg"] for s in stops])
    line = np.linspace(yield_angle_deg(material) + 0.3, max(theta.max(), 35.0), 200)
    closed = np.array([stopping_height_closed_form(t, material) for t in line])
    plots.stopping_height(out / "incline_h_stop.png", theta, [s["H_stop_over_d"] for s in stops], line, closed,
                          yield_angle_deg(material))
    write_curves_csv(out / "incline_h_stop.csv", [("continuation", theta, [s["H_stop_over_d"] for s in stops]),
                                                  ("closed form", line, closed)], "theta_deg", "H_stop_over_d")


def _fmt_row(r: dict) -> str:
    if not r["converged"]:
        return f"| {r['H_over_Rs']:g} | **not converged**: {r['error'][:90]} | | | {r['law_shift']:.4f} | | | | |"
    return (f"| {r['H_over_Rs']:g} | {r['H_over_d']:g} | {r['R_c_over_d']:.3f} | {r['shift']:.4f} | {r['law_shift']:.4f} | "
            f"{r['shift_over_law']:.2f} | {r['W_over_d']:.3f} | {r['fit_rms']:.4f} | {r['newton_iterations']} |")


def _fmt_stop(s: dict) -> str:
    if not s["converged"]:
        return f"| {s['theta_deg']:g} | **failed**: {s['error'][:90]} | | | |"
    return (f"| {s['theta_deg']:g} | {s['H_stop_over_d']:.6f} | {s['closed_form']:.6f} | {s['eigen']:.6f} | "
            f"{s['relative_difference']:+.1e} |")


def split_bottom_report(section: dict | None) -> list[str]:
    """The report's section (Markdown lines) from :func:`split_bottom_section`'s summary."""
    title = "## Split-bottom cell and incline (issue 18; gravity, free surface)"
    if not section:
        return [title, "", "Not in this run (it predates the section); see docs/split-bottom.md and docs/incline.md.", ""]
    c, n, bulk = section["cell"], section["width_exponent"], section.get("bulk")
    centres = bulk and (f"from {bulk['center_over_d'][0]:.2f} d at z = {bulk['z_over_d'][0]:.3g} d to "
                        f"{bulk['center_over_d'][-1]:.2f} d at the surface (H/R_s = {bulk['H_over_Rs']:g})")
    return [
        title, "",
        f"Cell R = {c['R_over_d']:g} d, R_s = {c['R_s_over_d']:g} d, {c['mesh']} mesh, A = {c['A']}, wall speed "
        f"Omega R = {c['wall_speed']} sqrt(g d), the outer ring and wall turning; lengths in d. The section took "
        f"{section['seconds']:.0f} s ({section['solve_seconds']:.0f} s in the solves)"
        + (f"; it was added to this run afterwards by `{section['added_by']}` (not in the run time above)."
           if section.get("added_by") else "."), "",
        "![surface profiles](split_bottom_surface.png) ![laws](split_bottom_laws.png)", "",
        "| H/R_s | H/d | R_c/d | (R_s - R_c)/R_s | experiments (H/R_s)^(5/2) | ratio | W/d | erf fit rms | Newton |",
        "|---|---|---|---|---|---|---|---|---|",
        *[_fmt_row(r) for r in section["heights"]], "",
        f"W ~ H^n over the converged heights: n = {'-' if n is None else format(n, '.3f')} "
        f"(experiments: 2/3 = {WIDTH_EXPONENT:.3f}).", "",
        *(["![bulk](split_bottom_bulk.png)", "",
           f"The shear zone in the bulk: contours of omega/Omega and the erf fit at ten heights; the centre moves {centres}.",
           ""] if bulk else []),
        f"Incline: H_stop(theta) of the dynamic law (g = 0 at the base), {section['incline_points']} points a piece.", "",
        "![H_stop](incline_h_stop.png)", "",
        "| theta [deg] | H_stop/d (flowing branch) | closed form pi A/(2 sqrt(tan theta - mu_s)) | eigenvalue | branch/closed - 1 |",
        "|---|---|---|---|---|",
        *[_fmt_stop(s) for s in section["stopping_heights"]], "",
        "Data: split_bottom_*.csv and incline_h_stop.csv beside the figures; every case's result.json under "
        "split-bottom/. Mesh, regularization and wall-speed studies: docs/split-bottom.md.", "",
    ]
