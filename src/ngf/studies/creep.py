"""Paper Figs. 3 and 4: creep speed against wall speed (fixed force) and against force (fixed
wall speed), inner wall turning, force control.

One continuation chain per curve (:func:`ngf.api.creep_curve`); each point is a Result on
disk (``DIR/F=<force>/`` or ``DIR/W=<wall speed>/``); ``curve.csv``, the figure and
``summary.json`` are built from those files only. Speeds are reported as magnitudes
``|V_c|`` in the figures (the creep is against the wall's motion: ``intruder_speed < 0``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import plots
from ..api import creep_curve
from ..results import atomic_write_text, write_profile_csv

PAPER_CREEP_SLOPE = 1.3e-3  # V_c/(Omega R_i) at F/F_c = 0.75, L/d = 24 (Fig. 3)
RATE_INDEPENDENT_WALL_SPEED = 1e-4  # the slope is fitted on wall speeds up to this


def point_dir(out: Path, key: str, value: float) -> Path:
    return out / f"{'F' if key == 'force' else 'W'}={value:.4g}"


def creep_study(run, out: str | Path, forces=None, wall_speeds=None, critical_force=None, log=print) -> dict:
    """Run one creep chain (forces at ``run.wall_speed``, or wall speeds at ``run.force``)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    key = "force" if forces is not None else "wall_speed"

    def save(res):
        value = res["force_over_PaD"] if key == "force" else res["wall_speed"]
        res.data["critical_force_over_PaD"] = critical_force
        res.data["force_ratio"] = None if critical_force is None else res["force_over_PaD"] / critical_force
        res.write(point_dir(out, key, value))
        log(f"creep: F/(P_a D) = {res['force_over_PaD']:.4g}, wall speed {res['wall_speed']:.3g}, "
            f"V_c = {res['intruder_speed']:.4g}")

    creep_curve(run, forces=forces, wall_speeds=wall_speeds, log=log, on_point=save)
    return summarize(out, key, sorted(forces or wall_speeds))


def creep_slope(wall_speed, creep_speed, largest=RATE_INDEPENDENT_WALL_SPEED) -> float | None:
    """Least-squares ``V_c/(Omega R_i)`` through the origin over wall speeds ``<= largest``
    (relative errors weighted equally: the mean of ``|V_c|/W`` in log space)."""
    w, v = np.asarray(wall_speed), np.abs(np.asarray(creep_speed))
    use = w <= largest * (1 + 1e-9)
    return float(np.exp(np.mean(np.log(v[use] / w[use])))) if use.any() else None


def summarize(out: Path, key: str, values) -> dict:
    rows = [json.loads((point_dir(out, key, v) / "result.json").read_text()) for v in values]
    table = {
        "force_over_PaD": np.array([r["force_over_PaD"] for r in rows]),
        "wall_speed": np.array([r["wall_speed"] for r in rows]),
        "intruder_speed": np.array([r["intruder_speed"] for r in rows]),
        "fluidity_at_intruder": np.array([r["fluidity_at_intruder"] for r in rows]),
        "max_stress_ratio": np.array([r["max_stress_ratio"] for r in rows]),
    }
    write_profile_csv(out / "curve.csv", table)
    fc = rows[0].get("critical_force_over_PaD")
    summary = {
        "L_over_d": rows[0]["L_over_d"], "ladder": key, "points": len(rows),
        "critical_force_over_PaD": fc, "intruder_fluidity": rows[0]["intruder_fluidity"],
        "elements": rows[0]["elements"], "dofs": rows[0]["dofs"],
        "seconds": max(r["timings"]["total"] for r in rows),
        **{k: v.tolist() for k, v in table.items()},
    }
    label = f"L/d = {rows[0]['L_over_d']:g}"
    if key == "wall_speed":
        slope = creep_slope(table["wall_speed"], table["intruder_speed"])
        summary.update(creep_slope=slope, paper_creep_slope=PAPER_CREEP_SLOPE)
        plots.creep_against_wall_speed(out / "fig3.png", [(label, table["wall_speed"], table["intruder_speed"])],
                                       slope, PAPER_CREEP_SLOPE)
    else:
        x = table["force_over_PaD"] / fc if fc else table["force_over_PaD"]
        plots.creep_against_force(out / "fig4.png", [(label, x, table["intruder_speed"])], ratio=bool(fc))
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    return summary
