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


def drag_study(run, out: str | Path, speeds=None, log=print, checks: bool = True, on_saved=None,
               restart: bool = False) -> dict:
    """Run the drag chain for ``run`` (its geometry, mesh, variant) and write the figure.

    ``checks``: see :func:`ngf.api.drag_curve`; their outcome is in ``summary.json``.
    ``on_saved(result, path)`` is called for each point once it is on disk. The chain is
    checkpointed in ``DIR/checkpoint/`` after each point: a killed study run again goes on
    from its last point (``restart``: from the cold start); the checkpoint is removed at the end.
    """
    out = Path(out)
    speeds = sorted(speeds or DEFAULT_SPEEDS, reverse=True)
    out.mkdir(parents=True, exist_ok=True)

    def save(res):
        path = res.write(point_dir(out, abs(res["intruder_speed"])))
        if on_saved is not None:
            on_saved(res, path)
        log(f"drag: V = {abs(res['intruder_speed']):.3g}, F/(P_a D) = {res['force_over_PaD']:.4f}")

    ck = study_checkpoint(out, {"study": "drag", "run": run.model_dump(mode="json"), "speeds": speeds,
                                "checks": checks}, log, restart)
    drag_curve(run, speeds, log=log, on_point=save, checks=checks, checkpoint=ck)
    summary = summarize(out, speeds, run.geometry.distance)
    ck.clear()
    return summary


def study_checkpoint(out: Path, config: dict, log, restart: bool):
    """The checkpoint of the study in ``out`` (``out/checkpoint``), removed first on ``restart``."""
    from ..checkpoint import Checkpointer, config_hash

    ck = Checkpointer(out / "checkpoint", config_hash(config), log=log)
    if restart and ck.clear():
        log(f"{ck.path}: removed (--restart)")
    return ck


def insets(out: Path, speeds=(1e-7, 1e-3)) -> dict:
    """The ``mu`` near-field tables of the Fig. 2 insets that exist in a drag study."""
    found = {}
    for v in speeds:
        d = point_dir(out, v) / "near_field.csv"
        if d.exists():
            found[v] = np.genfromtxt(d, delimiter=",", names=True)
    return found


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
        "speed": table["speed"].tolist(),
        "force_over_PaD": table["force_over_PaD"].tolist(),
    }
    plots.drag_curve(out / "fig2.png", [(f"L/d = {L:g}", table["speed"], table["force_over_PaD"])],
                     PAPER_CRITICAL_FORCE, insets(out), rows[0]["config"]["material"]["mu_s"])
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    return summary


# The acceptance thresholds for Fig. 2 / S2a (relative).
THRESHOLDS = {"plateau": 0.01, "L_independence": 0.01, "mesh": 0.01, "regularization": 0.005,
              "force_control": 0.01, "paper_critical_force": 0.03}


def _max_relative_difference(a: dict, b: dict, slowest_only: bool = False) -> float:
    """Largest ``|F_a/F_b - 1|`` over the speeds both curves have (or the slowest one)."""
    fa = dict(zip(np.round(np.log10(a["speed"]), 6), a["force_over_PaD"]))
    fb = dict(zip(np.round(np.log10(b["speed"]), 6), b["force_over_PaD"]))
    common = sorted(set(fa) & set(fb))
    if slowest_only:
        common = common[:1]
    return float(max(abs(fa[k] / fb[k] - 1) for k in common))


def acceptance(cases: dict[str, dict], reference: str) -> list[dict]:
    """The checks of Fig. 2 / S2a against :data:`THRESHOLDS`, one row each (measured, limit, pass).

    ``cases`` maps ``"L<L>-<mesh>"`` to :func:`summarize` outputs; ``reference`` is the case the
    plateau, regularization and force-control checks are read from (its checks, if run).
    """
    ref = cases[reference]
    rows = []

    def row(name, what, measured, limit_key):
        limit = THRESHOLDS[limit_key]
        rows.append({"check": name, "what": what, "measured": measured, "limit": limit,
                     "pass": None if measured is None else bool(abs(measured) <= limit)})

    row("plateau", f"F(1e-6)/F(1e-7) - 1, {reference}", ref["plateau_spread"], "plateau")
    mesh = reference.split("-", 1)[1]
    for k, v in cases.items():
        if k != reference and k.endswith(f"-{mesh}"):
            row("L independence", f"max abs(F/F_ref - 1) over the curve, {k} vs {reference}",
                _max_relative_difference(v, ref), "L_independence")
    L = reference.split("-", 1)[0]
    if f"{L}-coarse" in cases and f"{L}-fine" in cases:
        row("mesh", f"max abs(F_coarse/F_fine - 1) over the curve, {L}",
            _max_relative_difference(cases[f"{L}-coarse"], cases[f"{L}-fine"]), "mesh")
    def first_check(kind):
        """The first case that ran check ``kind``: (case name, speed key, outcome)."""
        return next(((name, v, c[kind]) for name, case in cases.items()
                     for v, c in case.get("checks", {}).items() if kind in c), (None, None, None))

    where, at, reg = first_check("regularization")
    if reg is not None:
        worst = max((abs(reg[k]) for k in ("x0.5", "x2") if reg.get(k) is not None), default=None)
        row("regularization", f"max abs(F(x0.5 or x2)/F - 1), {where} at {at}", worst, "regularization")
    where, at, fc = first_check("force_control")
    if fc is not None:
        row("force control", f"returned speed / {fc['speed']:.3g} - 1 (start {fc['start_speed']:.3g}), {where}",
            fc.get("relative_error"), "force_control")
    row("F_c vs paper", f"F_c/{PAPER_CRITICAL_FORCE:g} - 1, {reference}", ref["critical_force_over_PaD"] / PAPER_CRITICAL_FORCE - 1,
        "paper_critical_force")
    where, at, rough = first_check("rough_intruder")
    if rough is not None and rough.get("rough_force_over_PaD") is not None:
        rows.append({"check": "rough intruder (no slip)", "what": f"F/(P_a D) with no slip, {where} at {at}",
                     "measured": rough["rough_force_over_PaD"], "limit": None, "pass": None})
    return rows
