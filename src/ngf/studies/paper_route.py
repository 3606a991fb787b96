"""The paper's route, one factor at a time: time-stepped drag on the paper's geometry.

The question (issue 14): does any choice of the paper's method, absent from ngf's steady
solve, move the drag force from ngf's ``F_c`` towards the paper's 2.91? Each case is a
time-stepped drag (:mod:`ngf.fem.histories`, the elasto-viscoplastic law of SPEC §7) at
``V = 1e-6``, ``L/d = 24``, coarse mesh, ``Omega = 0``, run to a travel of ``0.1 d``, and
changes one thing from ngf's steady ``filled`` case:

* ``uniform``: from rest under the uniform pressure ``P_a`` (elasticity alone);
* ``compressed``: the decks' compress step first (``P_a`` applied elastically to a
  stress-free bed; the intruder held along the load, free radially);
* ``material``: the disc meshed as granular material behind the ring that carries the
  normal constraint (the paper's supplement), from the uniform state.

Beside each, the steady solver's force at the same speed on the same mesh (the Fig. 2
chain's ``F(1e-6)``). The hypothesis, that no single factor makes 2.91, is refuted by a case
whose force comes within 3 % of 2.91. In full mode ``ngf reproduce`` runs the cases (each
15-30 minutes on one core); quick mode points to the committed study.
"""

from __future__ import annotations

import json
from pathlib import Path

ROUTE_SPEED = 1e-6
ROUTE_TRAVEL = 0.1
ROUTE_CASES = {
    "uniform": ({}, "from rest under the uniform P_a, filled disc (elasticity alone)"),
    "compressed": ({"stepping": {"initial_state": "compressed"}}, "the decks' compress step first"),
    "material": ({"intruder": {"intruder_fluidity": "material"}}, "the disc granular, behind the ring"),
}
COMMITTED_STUDY = "docs/results/transient/route.md"


def route_run(name: str):
    """The :class:`~ngf.config.TransientIntruderRun` of case ``name``."""
    from ..api import intruder_run
    from ..transient_api import transient_intruder_run

    overrides, _ = ROUTE_CASES[name]
    intruder = intruder_run(L=24.0, speed=ROUTE_SPEED, mesh="coarse", **overrides.get("intruder", {}))
    stepping = {"steady_tolerance": None, **overrides.get("stepping", {})}
    return transient_intruder_run(intruder, travel=ROUTE_TRAVEL, stepping=stepping)


def paper_route(out: Path, log=print, cases=tuple(ROUTE_CASES)) -> dict:
    """Run (or reuse, from ``out/cases/route-NAME/result.json``) each case; a killed case
    resumes from its checkpoint. Returns ``{name: summary}``."""
    from ..transient_api import clear_checkpoint, run_transient

    results = {}
    for name in cases:
        case_dir = out / "cases" / f"route-{name}"
        done = case_dir / "result.json"
        if not done.exists():
            log(f"reproduce: the paper's route, case {name}")
            result = run_transient(route_run(name), log=log, checkpoint_dir=case_dir / "checkpoint")
            result.write(case_dir)
            clear_checkpoint(case_dir / "checkpoint")
        data = json.loads(done.read_text())
        results[name] = {"force_over_PaD": data["force_over_PaD"], "travel_over_d": data["travel_over_d"],
                         "steps": data["steps"], "factorizations": data["factorizations"],
                         "seconds": data["timings"]["total"], "start": data["start"]}
    return results


def route_report(route: dict | None, steady_force: float | None, paper_force: float, mode: str = "quick") -> list[str]:
    """The report's section "The paper's route" (``route`` None: not part of this run)."""
    lines = ["## The paper's route: time-stepped drag, one factor at a time", ""]
    if not route:
        why = ("Not run in quick mode (each case takes 15-30 minutes): `ngf reproduce --full` runs it"
               if mode == "quick" else "Not part of this run (it predates the study, ngf.studies.paper_route)")
        return lines + [f"{why}; the committed study is {COMMITTED_STUDY}.", ""]
    lines += [f"`V = {ROUTE_SPEED:g}`, `L/d = 24`, coarse mesh, travel {ROUTE_TRAVEL:g} d (docs/transient.md).", "",
              "| case | what changes | F/(P_a D) | vs steady | vs paper | steps | run time |", "|---|---|---|---|---|---|---|"]
    for name, r in route.items():
        f = r["force_over_PaD"]
        rel = "-" if steady_force is None else f"{f / steady_force - 1:+.2%}"
        lines.append(f"| {name} | {ROUTE_CASES[name][1]} | {f:.4f} | {rel} | {f / paper_force - 1:+.1%} | "
                     f"{r['steps']} | {r['seconds']:.0f} s |")
    if steady_force is not None:
        lines += ["", f"Steady solver, same speed and mesh: {steady_force:.4f}; the paper: {paper_force:g}."]
    return lines + [""]
