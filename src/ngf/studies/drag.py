"""Paper Fig. 2 (and S2a): drag force against intruder speed with the inner wall at rest.

One continuation chain per geometry: a cold solve at the fastest speed, then the speed walked
down with the scaled fields as predictor. Each point is a Result on disk
(``DIR/V=<speed>/result.json``, with ``near_field.csv`` for the insets); ``curve.csv`` and
``fig2.png`` are built from those files only.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import plots
from ..api import drag_curve
from ..results import atomic_write_text, write_profile_csv

PAPER_CRITICAL_FORCE = 2.91
DEFAULT_SPEEDS = [10.0 ** (-k / 2) for k in range(4, 15)]  # 1e-2 ... 1e-7, two a decade


def point_dir(out: Path, speed: float) -> Path:
    return out / f"V={speed:.3g}"


def drag_study(run, out: str | Path, speeds=None, log=print, checks: bool = True) -> dict:
    """Run the drag chain for ``run`` (its geometry, mesh, variant) and write the figure.

    ``checks``: see :func:`ngf.api.drag_curve`; their outcome is in ``summary.json``.
    """
    out = Path(out)
    speeds = sorted(speeds or DEFAULT_SPEEDS, reverse=True)
    out.mkdir(parents=True, exist_ok=True)

    def save(res):
        res.write(point_dir(out, abs(res["intruder_speed"])))
        log(f"drag: V = {abs(res['intruder_speed']):.3g}, F/(P_a D) = {res['force_over_PaD']:.4f}")

    drag_curve(run, speeds, log=log, on_point=save, checks=checks)
    return summarize(out, speeds, run.geometry.distance)


def summarize(out: Path, speeds, L: float) -> dict:
    """Read the point results back, write ``curve.csv`` and ``fig2.png``, return the numbers."""
    rows = [json.loads((point_dir(out, v) / "result.json").read_text()) for v in speeds]
    table = {
        "speed": np.array([abs(r["intruder_speed"]) for r in rows]),
        "force_over_PaD": np.array([r["force_over_PaD"] for r in rows]),
        "force_residual": np.array([r["force_checks"]["residual"] for r in rows]),
        "force_traction": np.array([r["force_checks"]["traction"] for r in rows]),
        "fluidity_at_intruder": np.array([r["fluidity_at_intruder"] for r in rows]),
        "max_stress_ratio": np.array([r["max_stress_ratio"] for r in rows]),
    }
    write_profile_csv(out / "curve.csv", table)
    slow = table["speed"] <= 1e-6 * (1 + 1e-9)
    critical = float(table["force_over_PaD"][np.argmin(table["speed"])])
    summary = {
        "L_over_d": L,
        "critical_force_over_PaD": critical,
        "paper_critical_force_over_PaD": PAPER_CRITICAL_FORCE,
        "plateau_spread": float(np.ptp(table["force_over_PaD"][slow]) / critical) if slow.sum() > 1 else None,
        "points": len(rows),
        "intruder_fluidity": rows[0]["intruder_fluidity"],
        "elements": rows[0]["elements"],
        "dofs": rows[0]["dofs"],
        "seconds": max(r["timings"]["total"] for r in rows),
        "checks": {f"V={abs(r['intruder_speed']):.3g}": r["checks"] for r in rows if "checks" in r},
    }
    insets = {}
    for v in (1e-7, 1e-3):
        d = point_dir(out, v) / "near_field.csv"
        if d.exists():
            insets[v] = np.genfromtxt(d, delimiter=",", names=True)
    plots.drag_curve(out / "fig2.png", [(f"L/d = {L:g}", table["speed"], table["force_over_PaD"])],
                     PAPER_CRITICAL_FORCE, insets, rows[0]["config"]["material"]["mu_s"])
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    return summary
