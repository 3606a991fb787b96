"""``ngf reproduce``: the creep figures (paper Figs. 3, 4, 5, S2b-c, S3).

Each figure is built from creep families (:func:`ngf.studies.creep.creep_study`): one cold
solve at ``F = 0.75 F_c`` and a wall speed, then the force ladder and, for the reference
geometry, the wall-speed ladder. ``F_c`` is our own (the Fig. 2 force at ``V = 1e-7`` of
the same ``L`` and mesh, SPEC §3). Families already on disk are reused.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from .. import plots
from ..errors import ConvergenceError
from ..results import write_curves_csv
from .creep import PAPER_CREEP_SLOPE, point_dir, summarize

PAPER_FLUIDITY_RATIO = 6.0  # g at the intruder, F/F_c = 0.95 over 0.75 (Fig. 5b, "about six")
BASE_RATIO, BASE_WALL_SPEED = 0.75, 1e-5


def plan(full: bool) -> dict:
    """The families: name -> (L, mesh, wall speed, force ratios, wall speeds of the ladder)."""
    if not full:
        return {"L24-coarse-W1e-05": (24.0, "coarse", 1e-5, [0.85, 0.95, 1.05], [1e-6, 1e-4, 1e-3])}
    ratios = [0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15]
    speeds = [10.0 ** (-k / 2) for k in range(4, 13) if k != 10]  # 1e-2 .. 1e-6 without 1e-5
    families = {}
    for L in (18.0, 24.0, 34.0):
        for w in (1e-5, 1e-4, 1e-3):  # Fig. S3; 1e-5 is Fig. 4
            families[f"L{L:g}-default-W{w:g}"] = (L, "default", w, ratios, speeds if (L == 24 and w == 1e-5) else [])
    for mesh in ("coarse", "fine"):  # Fig. S2b-c
        families[f"L24-{mesh}-W1e-05"] = (24.0, mesh, 1e-5, ratios, speeds)
    return families


def figure_creep(out: Path, full: bool, drag_cases: dict, log, engine: dict | None = None) -> dict:
    """Run (or reuse) the families, draw Figs. 3, 4, 5 (and S2b-c, S3), return the numbers.

    ``drag_cases`` maps ``"L<L>-<mesh>"`` to the Fig. 2 summaries (curve and ``F_c``); the
    families run on the sweep engine (:func:`ngf.studies.engine.run_units`, ``engine``).
    """
    from .engine import finished, run_units

    critical_forces = {k: v["critical_force_over_PaD"] for k, v in drag_cases.items()}
    families = {name: family(name, spec, critical_forces) for name, spec in plan(full).items()}
    summary = run_units([u for u in families.values() if not finished(out, u)], out, engine, log, allow_failed=True)
    failed = _failed_families(summary, families)
    reference = "L24-default-W1e-05" if full else "L24-coarse-W1e-05"
    if reference in failed:
        raise ConvergenceError(f"the reference creep family {reference} failed: {failed[reference]}", [])
    results = {name: summarize(out / "cases" / u.name, u.run.force, u.run.wall_speed, u.options["forces"],
                               u.options["wall_speeds"]) for name, u in families.items() if name not in failed}
    return {"families": results, "failed_families": failed, "reference": reference,
            **_figures(out, results, reference, drag_cases)}


def _failed_families(summary, families: dict) -> dict:
    """``{family: reason}`` of the families with a failed point (drawn without them)."""
    from .engine import point_hash

    if not summary:
        return {}
    family_of = {point_hash(u, r): name for name, u in families.items() for r in u.points.values()}
    failed = {}
    for f in summary["failed"]:
        failed.setdefault(family_of[f["case_hash"]], f["reason"])
    return failed


def family(name: str, spec: tuple, critical_forces: dict):
    """The study unit of one family of :func:`plan` (``DIR/cases/creep-<name>``).

    ``F_c`` is that of the same ``L`` and mesh, else of the same ``L`` on the default mesh.
    """
    from ..api import intruder_run
    from .engine import creep_unit

    L, mesh, w, ratios, speeds = spec
    fc = critical_forces.get(f"L{L:g}-{mesh}") or critical_forces.get(f"L{L:g}-default")
    run = intruder_run(L=L, force=BASE_RATIO * fc, wall_speed=w, mesh=mesh)
    return creep_unit(f"creep-{name}", run, [r * fc for r in ratios], speeds, fc)


def _ladder(summary: dict, key: str):
    t = summary[key]
    return np.asarray(t["force_over_PaD"]), np.asarray(t["wall_speed"]), np.asarray(t["intruder_speed"])


def _drag_ratio(drag: dict | None):
    """A Fig. 2 chain as ``(F/F_c, V)``, to overlay on a creep figure (None stays None)."""
    if drag is None:
        return None
    return np.asarray(drag["force_over_PaD"]) / drag["critical_force_over_PaD"], np.asarray(drag["speed"])


def _figures(out: Path, results: dict, reference: str, drag_cases: dict) -> dict:
    ref = results[reference]
    case = out / "cases" / f"creep-{reference}"
    shutil.copy(case / "fig3.png", out / "fig3.png")
    shutil.copy(case / "wall_speed_ladder.csv", out / "fig3.csv")
    mesh = reference.split("-")[1]
    fig4 = []
    for name, s in results.items():
        if name.endswith(f"{mesh}-W1e-05"):
            fig4.append((f"L/d = {s['L_over_d']:g}", *_ratio_ladder(s)))
    curve = _drag_ratio(drag_cases.get(f"L24-{mesh}") or next(iter(drag_cases.values())))
    plots.creep_against_force(out / "fig4.png", fig4, ratio=True, drag=curve)
    write_curves_csv(out / "fig4.csv", fig4 + [("drag, wall at rest", *curve)], "force_ratio", "intruder_speed")
    numbers = {"creep_slope": ref["creep_slope"], "paper_creep_slope": PAPER_CREEP_SLOPE,
               **_supplement(out, results, drag_cases)}
    numbers.update(_figure_5(out, case, ref))
    numbers["rate_independence"] = deviations = _rate_independence(ref)
    numbers["rate_independent_up_to"] = rate_independent_up_to(deviations)
    return numbers


def _supplement(out: Path, results: dict, drag_cases: dict) -> dict:
    """Figs. S2b-c (the L/d = 24 families on every mesh) and S3 (every L and wall speed, a
    panel per L with its drag curve); returns Fig. S3's :func:`rate_dependence`."""
    meshes = {n.split("-")[1]: s for n, s in results.items() if n.startswith("L24-") and n.endswith("W1e-05")}
    if len(meshes) > 1:
        curves = [(f"{m}", *_ladder(s, "wall_speed_ladder")[1:]) for m, s in meshes.items() if "wall_speed_ladder" in s]
        plots.creep_against_wall_speed(out / "fig_s2b.png", curves, None, PAPER_CREEP_SLOPE)
        write_curves_csv(out / "fig_s2b.csv", curves, "wall_speed", "intruder_speed")
        curves = [(m, *_ratio_ladder(s)) for m, s in meshes.items()]
        plots.creep_against_force(out / "fig_s2c.png", curves, ratio=True)
        write_curves_csv(out / "fig_s2c.csv", curves, "force_ratio", "intruder_speed")
    s3 = {n: s for n, s in results.items() if "-default-" in n}
    if len(s3) <= 3:
        return {}
    by_length: dict = {}
    for s in sorted(s3.values(), key=lambda s: s["base_wall_speed"]):
        by_length.setdefault(s["L_over_d"], []).append((f"W = {s['base_wall_speed']:g}", *_ratio_ladder(s)))
    panels = [(f"L/d = {L:g}", curves, _drag_ratio(drag_cases.get(f"L{L:g}-default")))
              for L, curves in sorted(by_length.items())]
    plots.creep_panels(out / "fig_s3.png", panels)
    write_curves_csv(out / "fig_s3.csv", [(f"{t}, {c[0]}", *c[1:]) for t, curves, _ in panels for c in curves],
                     "force_ratio", "intruder_speed")
    return {"rate_dependence_s3": rate_dependence(s3.values())}


def rate_dependence(families, reference_wall_speed: float = BASE_WALL_SPEED) -> dict:
    """Fig. S3 in numbers: ``(V_c/W) / (V_c/W at the reference wall speed) - 1`` at each
    ``F/F_c`` of the force ladders, ``{"L<L>": {"<W>": {"<F/F_c>": deviation}}}``.

    Zero where the creep is rate-independent (a decade in ``W``, a decade in ``V_c``).
    """
    ladders = {}
    for s in families:
        ladders.setdefault(s["L_over_d"], {})[s["base_wall_speed"]] = speed_by_force_ratio(s)
    table = {}
    for L, by_speed in sorted(ladders.items()):
        ref = by_speed.get(reference_wall_speed)
        if ref is None:
            continue
        table[f"L{L:g}"] = {f"{w:g}": {f"{r:g}": float(v / w / (ref[r] / reference_wall_speed) - 1)
                                        for r, v in row.items() if r in ref}
                            for w, row in sorted(by_speed.items()) if w != reference_wall_speed}
    return table


def _ratio_ladder(s: dict):
    f, _, v = _ladder(s, "force_ladder")
    return f / s["critical_force_over_PaD"], v


def speed_by_force_ratio(s: dict) -> dict:
    """A family's force ladder as ``{F/F_c to 3 digits: |V_c|}`` (keys that match across
    families, whose ``F_c`` differ)."""
    ratios, v = _ratio_ladder(s)
    return dict(zip(np.round(ratios, 3).tolist(), np.abs(v).tolist()))


def _figure_5(out: Path, case: Path, ref: dict) -> dict:
    """Fig. 5 from the reference family's points at F/F_c = 0.75 and 0.95 (wall speed 1e-5)."""
    fc, w = ref["critical_force_over_PaD"], ref["base_wall_speed"]
    cases, g = [], {}
    for ratio in (0.75, 0.95):
        d = point_dir(case, ratio * fc, w)
        res = json.loads((d / "result.json").read_text())
        near = np.genfromtxt(d / "near_field.csv", delimiter=",", names=True)
        cases.append((f"F/F_c = {ratio}", near, res["radial_profile"]))
        g[ratio] = res["fluidity_at_intruder"]
    geo = res["config"]["geometry"]
    plots.creep_fields(out / "fig5.png", cases, res["config"]["material"]["mu_s"],
                       geo["inner_radius"] + geo["distance"], geo["inner_radius"])
    radial = [(label, np.asarray(p["r_over_d"]) - geo["inner_radius"], np.asarray(p["fluidity"], dtype=float))
              for label, _, p in cases]
    write_curves_csv(out / "fig5.csv", radial, "distance_over_d", "fluidity")
    return {"fluidity_ratio_095_075": g[0.95] / g[0.75], "paper_fluidity_ratio": PAPER_FLUIDITY_RATIO,
            "fluidity_at_intruder": {str(k): v for k, v in g.items()},
            "solver_settings": {k: res["config"][k] for k in ("solver", "regularization")}}


def rate_independent_up_to(deviations: dict, within: float = 0.05) -> float | None:
    """The largest wall speed below which every ``V_c/(Omega R_i)`` is within ``within`` of
    the slope (the paper: nominally rate-independent for ``Omega R_i <~`` :data:`~ngf.studies.creep.PAPER_LINEAR_UP_TO`)."""
    largest = None
    for w, d in sorted((float(k), v) for k, v in deviations.items()):
        if abs(d) > within:
            break
        largest = w
    return largest


def _rate_independence(ref: dict) -> dict:
    """``V_c/(Omega R_i)`` at each wall speed of the ladder, relative to the fitted slope."""
    _, w, v = _ladder(ref, "wall_speed_ladder")
    slope = ref["creep_slope"]
    return {f"{x:.3g}": float(abs(y) / x / slope - 1) for x, y in zip(w, v)}
