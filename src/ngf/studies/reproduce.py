"""``ngf reproduce``: rebuild the paper's figures and a report beside the paper's numbers.

Present so far: Fig. S1 (annular shear without intruder: velocity profile, rate independence,
2D against the 1D solution). The intruder figures (2–5, S2, S3) come with the intruder and
creep solvers; the report lists them as not yet reproduced rather than leaving them out.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .. import plots
from ..api import annular_run, run_annular
from ..results import atomic_write_text

PENDING = ["Fig. 2 (drag curve, F_c = 2.91)", "Fig. 3 (creep slope 1.3e-3)", "Fig. 4", "Fig. 5", "Fig. S2", "Fig. S3"]


def _case(out: Path, name: str, log, **kwargs):
    """Run one annular case, or reuse its result.json if it already exists."""
    case_dir = out / "cases" / name
    if (case_dir / "result.json").exists():
        return json.loads((case_dir / "result.json").read_text())
    log(f"reproduce: running {name}")
    result = run_annular(annular_run(**kwargs), log=log)
    result.write(case_dir)
    return result.to_json()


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


def _report(summary: dict) -> str:
    s1 = summary["fig_s1"]
    lines = [
        "# ngf reproduction of Henann & Kamrin, *mechanically-induced creep*",
        "",
        f"mode: {summary['mode']}, ngf {summary['ngf_version']}, {summary['seconds']:.0f} s",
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
        "## Not yet reproduced",
        "",
        *[f"- {p}: needs the intruder solver (not implemented in this version)" for p in PENDING],
        "",
    ]
    return "\n".join(lines)


def reproduce(out: str | Path, full: bool = False, log=print) -> dict:
    """Run the studies, write ``report.md``, ``summary.json`` and the figures to ``out``."""
    from .. import __version__

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summary = {"mode": "full" if full else "quick", "ngf_version": __version__, "fig_s1": figure_s1(out, full, log)}
    summary["seconds"] = time.perf_counter() - t0
    summary["not_yet_reproduced"] = PENDING
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    atomic_write_text(out / "report.md", _report(summary))
    return summary
