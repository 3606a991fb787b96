"""The paper's route (issue 14): what the paper's method does that ngf's steady default does not.

The question: does a choice of the paper's method move ngf's drag force from its ``F_c``
(the rigid ``filled`` disc, 2.43) to the paper's 2.91, and its creep slope to 1.3e-3? The
hypothesis "no factor does" is refuted by a factor within 3 % of 2.91 (and 15 % of the slope).
``ngf reproduce --full`` measures, on the paper geometry (``L/d = 24``, ``Omega = 0`` for drag):

* **the granular disc** (the paper's supplement: the disc's interior meshed as granular
  material behind a ring that carries the normal constraint; ``intruder_fluidity =
  "material"``), steady: the Fig. 2 chain (``V`` = 1e-2 ... 1e-7) at the coarse preset's
  0.23 d on the intruder and at the paper's fine 0.17 d (coarse elsewhere); then, with the
  0.17 d chain's ``F_c``, the creep family at ``F = 0.75 F_c`` (wall speeds 1e-6, 1e-5, 1e-4:
  the creep slope, Fig. 3) and ``0.95 F_c`` (the fluidity ratio, Fig. 5b): the paper's
  figures the paper's way, beside ngf's converged rigid-disc ones;
* **elasticity** (the time-stepped elasto-viscoplastic law of SPEC §7, from rest under the
  uniform ``P_a``, rigid disc, ``V = 1e-6`` to a travel of 0.1 d, :mod:`ngf.fem.histories`).

Not run here (``ROUTE_CASES`` keeps them; docs/results/transient/route.md has their commands
and committed runs): the decks' compress step first, and the granular disc time-stepped,
from the uniform state (50 min at load 2-4) and after the compress step (12-23 min at 1e-6
and 1e-7, 2026-12-22); `--full` is already over its time budget (issue 15).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from .creep_figures import PAPER_FLUIDITY_RATIO
from .drag import PAPER_CRITICAL_FORCE
from .route_findings import PAPER_FORCE_TOLERANCE, PAPER_SLOPE_TOLERANCE, verdict_lines
from .route_findings import within as _yes

ROUTE_SPEED = 1e-6
ROUTE_TRAVEL = 0.1
ROUTE_CASES = {  # the time-stepped factors (each changes one thing from the uniform filled drag)
    "uniform": ({}, "from rest under the uniform P_a, filled disc (elasticity alone)"),
    "compressed": ({"stepping": {"initial_state": "compressed"}}, "the decks' compress step first"),
    "material": ({"intruder": {"intruder_fluidity": "material"}}, "the disc granular, behind the ring"),
}
REPRODUCE_TRANSIENT = ("uniform",)  # the time-stepped cases `ngf reproduce --full` runs
GRANULAR_SIZES = {"coarse": None, "017": 0.17}  # name -> intruder size [d] on the coarse preset (None: its own)
CREEP_SIZE = "017"  # the granular chain whose F_c the creep family uses (the paper's fine size)
CREEP_RATIO, CREEP_WALL_SPEED = 0.75, 1e-5
CREEP_WALL_SPEEDS, CREEP_FORCE_RATIOS = (1e-6, 1e-4), (0.95,)
COMMITTED_STUDY = "docs/results/transient/route.md"
COMMITTED_Q1_STUDY = "docs/results/q1/README.md, sections (4b) and (5)"  # the element, measured apart


def route_run(name: str):
    """The :class:`~ngf.config.TransientIntruderRun` of the time-stepped case ``name``."""
    from ..api import intruder_run
    from ..transient_api import transient_intruder_run

    overrides, _ = ROUTE_CASES[name]
    intruder = intruder_run(L=24.0, speed=ROUTE_SPEED, mesh="coarse", **overrides.get("intruder", {}))
    stepping = {"steady_tolerance": None, **overrides.get("stepping", {})}
    return transient_intruder_run(intruder, travel=ROUTE_TRAVEL, stepping=stepping)


def granular_run(size: str, L: float = 24.0, geometry: dict | None = None, **fields):
    """The steady granular-disc :class:`~ngf.config.IntruderRun` at intruder size ``size``
    (a key of :data:`GRANULAR_SIZES`); ``geometry`` overrides the paper's (the tests' reduced cell)."""
    from ..api import intruder_run
    from ..config import INTRUDER_MESH_PRESETS

    mesh = INTRUDER_MESH_PRESETS["coarse"].model_dump()
    if GRANULAR_SIZES[size] is not None:
        mesh["intruder_size"] = GRANULAR_SIZES[size]
    return intruder_run(L=L, mesh="coarse", mesh_settings=mesh, intruder_fluidity="material",
                        geometry=geometry or {}, **fields)


def granular_units(speeds, sizes=tuple(GRANULAR_SIZES), **geometry):
    """The Fig. 2 chains of the granular disc, one study unit per intruder size."""
    from .engine import drag_unit

    return [drag_unit(f"route-granular-{s}", granular_run(s, speed=speeds[0], **geometry), speeds, checks=False)
            for s in sizes]


def creep_unit_for(critical_force: float, size: str = CREEP_SIZE, wall_speeds=CREEP_WALL_SPEEDS,
                   ratios=CREEP_FORCE_RATIOS, **geometry):
    """The granular disc's creep family at ``F = 0.75 F_c`` (its own ``F_c``)."""
    from .engine import creep_unit

    run = granular_run(size, force=CREEP_RATIO * critical_force, wall_speed=CREEP_WALL_SPEED, **geometry)
    return creep_unit(f"creep-route-granular-{size}", run, [r * critical_force for r in ratios],
                      list(wall_speeds), critical_force)


def paper_route(out: Path, log=print, engine: dict | None = None, speeds=None, sizes=tuple(GRANULAR_SIZES),
                creep: bool = True, transient=REPRODUCE_TRANSIENT, **geometry) -> dict:
    """Run (or reuse from ``out/cases``) the granular-disc chains (``sizes``), its creep family
    (with the :data:`CREEP_SIZE` chain's ``F_c``) and the ``transient`` cases; returns the
    numbers of the report's section. ``speeds`` and ``geometry`` (``L``, ``geometry``) shrink
    the study for the tests."""
    from .creep import summarize as creep_summary
    from .drag import DEFAULT_SPEEDS
    from .drag import summarize as drag_summary
    from .engine import finished, run_units

    speeds = list(speeds or DEFAULT_SPEEDS)
    units = granular_units(speeds, sizes, **geometry)
    run_units([u for u in units if not finished(out, u)], out, engine, log)
    L = units[0].run.geometry.distance
    chains = {u.name.rsplit("-", 1)[1]: drag_summary(out / "cases" / u.name, speeds, L) for u in units}
    result = {"granular": chains, "transient": _transient(out, log, transient)}
    if creep and CREEP_SIZE in chains:
        unit = creep_unit_for(chains[CREEP_SIZE]["critical_force_over_PaD"], **geometry)
        run_units([unit] if not finished(out, unit) else [], out, engine, log)
        o = unit.options
        family = creep_summary(out / "cases" / unit.name, unit.run.force, unit.run.wall_speed, o["forces"],
                               o["wall_speeds"])
        result["creep"] = {**family, "fluidity_ratio_095_075": _fluidity_ratio(out / "cases" / unit.name, unit)}
        shutil.copy(out / "cases" / unit.name / "fig3.png", out / "fig_route_creep.png")
    return result


def _fluidity_ratio(case: Path, unit) -> float:
    """``g`` at the intruder, the family's highest force over its base (0.95 over 0.75 F_c)."""
    from .creep import point_dir

    def g(force):
        return json.loads((point_dir(case, force, unit.run.wall_speed) / "result.json").read_text())["fluidity_at_intruder"]

    return g(max(unit.options["forces"])) / g(unit.run.force)


def _transient(out: Path, log, names) -> dict:
    """Run (or reuse, from ``out/cases/route-NAME/result.json``) each time-stepped case; a
    killed case resumes from its checkpoint."""
    from ..transient_api import clear_checkpoint, run_transient

    results = {}
    for name in names:
        case_dir = out / "cases" / f"route-{name}"
        done = case_dir / "result.json"
        if not done.exists():
            log(f"reproduce: the paper's route, time-stepped case {name}")
            result = run_transient(route_run(name), log=log, checkpoint_dir=case_dir / "checkpoint")
            result.write(case_dir)
            clear_checkpoint(case_dir / "checkpoint")
        data = json.loads(done.read_text())
        results[name] = {"force_over_PaD": data["force_over_PaD"], "travel_over_d": data["travel_over_d"],
                         "steps": data["steps"], "factorizations": data["factorizations"],
                         "seconds": data["timings"]["total"], "start": data["start"]}
    return results


def route_figure(out: Path, route: dict, rigid: dict | None, mu_s: float) -> None:
    """``fig_route_drag.png``: Fig. 2 with the granular disc's chains beside the rigid disc's."""
    from .. import plots
    from ..results import write_curves_csv

    curves = [(f"rigid disc, coarse (F_c {rigid['critical_force_over_PaD']:.3f})", np.array(rigid["speed"]),
               np.array(rigid["force_over_PaD"]))] if rigid else []
    for size, c in route["granular"].items():
        label = f"granular disc, {size_label(size)} (F_c {c['critical_force_over_PaD']:.3f})"
        curves.append((label, np.array(c["speed"]), np.array(c["force_over_PaD"])))
    plots.drag_curve(out / "fig_route_drag.png", curves, PAPER_CRITICAL_FORCE, {}, mu_s,
                     title="The paper's route: the disc meshed as granular material behind the ring")
    write_curves_csv(out / "fig_route_drag.csv", curves, "speed", "force_over_PaD")


def route_report(route: dict | None, rigid: dict | None, steady_force: float | None, paper_slope: float,
                 rigid_slope: float | None, mode: str = "quick", paper_force: float = PAPER_CRITICAL_FORCE,
                 paper_ratio: float = PAPER_FLUIDITY_RATIO) -> list[str]:
    """The report's section "The paper's route" (``route`` None: not part of this run).

    ``rigid``: ngf's rigid-disc Fig. 2 chain on the coarse mesh; ``steady_force`` its force
    at :data:`ROUTE_SPEED`; ``rigid_slope`` the rigid disc's creep slope of this run; the
    paper's values (``paper_*``) as the report has them."""
    verdict = verdict_lines(paper_force, paper_slope, paper_ratio)
    lines = ["## The paper's route: its granular disc and its time stepping", ""]
    if not route:
        why = ("Not run in quick mode (about 3 hours of solver time, measured at load 2-5: the granular chains 40-50 min each, its creep family 20 min, the time-stepped drag 53 min): `ngf reproduce --full` runs it"
               if mode == "quick" else "Not part of this run (it predates the study, ngf.studies.paper_route)")
        return lines + [f"{why}; the committed study is {COMMITTED_STUDY}, its verdict in docs/intruder.md; "
                        f"the paper's element (Q1/P0): {COMMITTED_Q1_STUDY}.", ""] + verdict
    rigid_fc = rigid["critical_force_over_PaD"] if rigid else None
    lines += ["Paper geometry (`L/d = 24`), steady drag chains, wall at rest; the disc meshed as granular material",
              "behind the ring that carries the normal constraint (`intruder_fluidity = material`), coarse mesh",
              "elsewhere ([figure](fig_route_drag.png), data `fig_route_drag.csv`):", "",
              "![the paper's route, drag](fig_route_drag.png)", "",
              "| disc | size on the intruder | elements | F_c/(P_a D) (V = 1e-7) | vs rigid disc, coarse | vs paper | within 3 % | run time |",
              "|---|---|---|---|---|---|---|---|"]
    if rigid:
        lines.append(f"| rigid (ngf's default) | {size_label('coarse')} | {rigid['elements']} | {rigid_fc:.4f} | - | "
                     f"{rigid_fc / paper_force - 1:+.1%} | {_yes(rigid_fc, paper_force, PAPER_FORCE_TOLERANCE)} | "
                     f"{rigid['seconds']:.0f} s |")
    for size, c in route["granular"].items():
        fc = c["critical_force_over_PaD"]
        lines.append(f"| granular | {size_label(size)} | {c['elements']} | {fc:.4f} | "
                     f"{'-' if rigid_fc is None else format(fc / rigid_fc - 1, '+.1%')} | {fc / paper_force - 1:+.1%} | "
                     f"{_yes(fc, paper_force, PAPER_FORCE_TOLERANCE)} | {c['seconds']:.0f} s |")
    lines += [""] + _route_creep(route.get("creep"), paper_slope, rigid_slope) + _route_transient(route["transient"], steady_force)
    return lines + ["The study behind this section and what was tried beyond it: "
                    f"{COMMITTED_STUDY}, docs/intruder.md.",
                    f"The paper's element (Q1/P0, `--element q1`) is not part of this run: {COMMITTED_Q1_STUDY}.",
                    ""] + verdict


def size_label(size: str) -> str:
    """``0.17 d``: the intruder size of a key of :data:`GRANULAR_SIZES`."""
    from ..config import INTRUDER_MESH_PRESETS

    return f"{GRANULAR_SIZES[size] or INTRUDER_MESH_PRESETS['coarse'].intruder_size:g} d"


def _route_creep(creep: dict | None, paper_slope: float, rigid_slope: float | None) -> list[str]:
    if not creep:
        return []
    slope = creep.get("creep_slope")
    rigid = "-" if rigid_slope is None else f"{rigid_slope:.3e}"
    got = "-" if slope is None else f"{slope:.3e}"
    ok = "-" if slope is None else _yes(slope, paper_slope, PAPER_SLOPE_TOLERANCE)
    return ["The granular disc's creep family (0.17 d, `F = 0.75 F_c` with its own `F_c`; wall speeds "
            f"{', '.join(f'{w:g}' for w in creep['wall_speed_ladder']['wall_speed'])}) "
            "([Fig. 3 the paper's way](fig_route_creep.png)):", "",
            "| quantity | granular disc | rigid disc (this run's reference family) | paper | within 15 % |", "|---|---|---|---|---|",
            f"| creep slope V_c/(Omega R_i), wall speeds <= 1e-4 | {got} | {rigid} | {paper_slope:.1e} | {ok} |",
            f"| fluidity at the intruder, 0.95 over 0.75 F_c | {creep['fluidity_ratio_095_075']:.2f} | see Figs. 3-5 | about 6 | - |",
            ""]


def _route_transient(route: dict, steady_force: float | None) -> list[str]:
    if not route:
        return []
    lines = [f"Time-stepped (SPEC §7), rigid disc, `V = {ROUTE_SPEED:g}`, coarse, travel {ROUTE_TRAVEL:g} d (docs/transient.md):", "",
             "| case | what changes | F/(P_a D) | vs steady | vs paper | steps | run time |", "|---|---|---|---|---|---|---|"]
    for name, r in route.items():
        f = r["force_over_PaD"]
        rel = "-" if steady_force is None else f"{f / steady_force - 1:+.2%}"
        lines.append(f"| {name} | {ROUTE_CASES[name][1]} | {f:.4f} | {rel} | {f / PAPER_CRITICAL_FORCE - 1:+.1%} | "
                     f"{r['steps']} | {r['seconds']:.0f} s |")
    if steady_force is not None:
        lines += ["", f"Steady solver, same speed and mesh: {steady_force:.4f}; the paper: {PAPER_CRITICAL_FORCE:g}."]
    return lines + [""]
