"""Paper Figs. 3 and 4: creep speed against wall speed (fixed force) and against force (fixed
wall speed), inner wall turning, force control.

One cold creep solve per family, then a force ladder and a wall-speed ladder from it
(:func:`ngf.api.creep_curve`); each point is a Result on disk (``DIR/F=<force>,W=<wall
speed>/``, keyed by the prescribed values); the ladder tables, figures and ``summary.json``
are built from those files only. Speeds are reported as magnitudes
``|V_c|`` in the figures (the creep is against the wall's motion: ``intruder_speed < 0``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import plots
from ..api import creep_curve
from ..results import atomic_write_text, write_profile_csv
from .drag import study_checkpoint

PAPER_CREEP_SLOPE = 1.3e-3  # V_c/(Omega R_i) at F/F_c = 0.75, L/d = 24 (Fig. 3)
PAPER_LINEAR_UP_TO = 1e-3  # Omega R_i below which the paper finds V_c linear in the wall speed (Fig. 3)
PAPER_RATE_INDEPENDENT_FORCE_RATIO = 0.95  # F/F_c up to which the paper finds the creep rate-independent (Fig. S3)
RATE_INDEPENDENT_WALL_SPEED = 1e-4  # the slope is fitted on wall speeds up to this
SPEED_WALK_ABOVE = 0.97  # F/F_c above which force steps walk the speed (the stiff stretch)


def point_dir(out: Path, force: float, wall_speed: float) -> Path:
    return out / f"F={force:.4g},W={wall_speed:.3g}"


def creep_study(run, out: str | Path, forces=(), wall_speeds=(), critical_force=None, log=print,
                on_saved=None, restart: bool = False) -> dict:
    """One creep family from the base state ``(run.force, run.wall_speed)``: the force ladder
    (Fig. 4) and the wall-speed ladder (Fig. 3); see :func:`ngf.api.creep_curve`.
    ``on_saved(result, path)`` is called for each point once it is on disk. Checkpointed
    after each point as :func:`ngf.studies.drag.drag_study` (``restart``: ignore it)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)

    def save(res, ladder):
        res.data["critical_force_over_PaD"] = critical_force
        res.data["force_ratio"] = None if critical_force is None else res["force_over_PaD"] / critical_force
        path = res.write(point_dir(out, res["config"]["force"], res["config"]["wall_speed"]))
        if on_saved is not None:
            on_saved(res, path)
        log(f"creep: F/(P_a D) = {res['force_over_PaD']:.4g}, wall speed {res['wall_speed']:.3g}, "
            f"V_c = {res['intruder_speed']:.4g}")

    stiff = None if critical_force is None else SPEED_WALK_ABOVE * critical_force
    config = {"study": "creep", "run": run.model_dump(mode="json"), "forces": list(forces),
              "wall_speeds": list(wall_speeds), "critical_force": critical_force}
    ck = study_checkpoint(out, config, log, restart)
    creep_curve(run, forces=forces, wall_speeds=wall_speeds, log=log, on_point=save, speed_walk_above=stiff,
                checkpoint=ck)
    summary = summarize(out, run.force, run.wall_speed, forces, wall_speeds)
    ck.clear()
    return summary


def creep_slope(wall_speed, creep_speed, largest=RATE_INDEPENDENT_WALL_SPEED) -> float | None:
    """Least-squares ``V_c/(Omega R_i)`` through the origin over wall speeds ``<= largest``
    (relative errors weighted equally: the mean of ``|V_c|/W`` in log space)."""
    w, v = np.asarray(wall_speed), np.abs(np.asarray(creep_speed))
    use = w <= largest * (1 + 1e-9)
    return float(np.exp(np.mean(np.log(v[use] / w[use])))) if use.any() else None


def _table(rows) -> dict:
    return {
        "force_over_PaD": np.array([r["force_over_PaD"] for r in rows]),
        "wall_speed": np.array([r["wall_speed"] for r in rows]),
        "intruder_speed": np.array([r["intruder_speed"] for r in rows]),
        "fluidity_at_intruder": np.array([r["fluidity_at_intruder"] for r in rows]),
        "max_stress_ratio": np.array([r["max_stress_ratio"] for r in rows]),
    }


def summarize(out: Path, force: float, wall_speed: float, forces=(), wall_speeds=()) -> dict:
    """Read the points back; write ``force_ladder.csv``/``fig4.png`` and
    ``wall_speed_ladder.csv``/``fig3.png`` (for the ladders present) and ``summary.json``."""

    def read(f, w):
        return json.loads((point_dir(out, f, w) / "result.json").read_text())

    base = read(force, wall_speed)
    fc = base.get("critical_force_over_PaD")
    summary = {
        "L_over_d": base["L_over_d"], "base_force_over_PaD": force, "base_wall_speed": wall_speed,
        "critical_force_over_PaD": fc, "intruder_fluidity": base["intruder_fluidity"],
        "elements": base["elements"], "dofs": base["dofs"], "mesh_preset": base["config"].get("mesh_preset"),
    }
    label = f"L/d = {base['L_over_d']:g}"
    rows_all = [base]
    if forces:
        rows = sorted([read(f, wall_speed) for f in set(forces) | {force}], key=lambda r: r["force_over_PaD"])
        table = _table(rows)
        write_profile_csv(out / "force_ladder.csv", table)
        x = table["force_over_PaD"] / fc if fc else table["force_over_PaD"]
        plots.creep_against_force(out / "fig4.png", [(label, x, table["intruder_speed"])], ratio=bool(fc))
        summary["force_ladder"] = {k: v.tolist() for k, v in table.items()}
        rows_all += rows
    if wall_speeds:
        rows = sorted([read(force, w) for w in set(wall_speeds) | {wall_speed}], key=lambda r: r["wall_speed"])
        table = _table(rows)
        write_profile_csv(out / "wall_speed_ladder.csv", table)
        slope = creep_slope(table["wall_speed"], table["intruder_speed"])
        plots.creep_against_wall_speed(out / "fig3.png", [(label, table["wall_speed"], table["intruder_speed"])],
                                       slope, PAPER_CREEP_SLOPE)
        summary["wall_speed_ladder"] = {k: v.tolist() for k, v in table.items()}
        summary.update(creep_slope=slope, paper_creep_slope=PAPER_CREEP_SLOPE)
        rows_all += rows
    summary["seconds"] = max(r["timings"]["total"] for r in rows_all)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    return summary
