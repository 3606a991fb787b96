"""What the committed study of the paper's route found (issue 14), for the report.

``ngf reproduce`` runs only a part of the study (``--full``: the granular disc's chains at the
paper's two mesh sizes and one time-stepped case; ``--quick``: none of it). The rest was run by
hand, and its raw outputs are committed under ``docs/results/``. The report quotes them from
:data:`FORCE_FINDINGS` and :data:`CREEP_FINDINGS`, each number with the file and key it was read
from; ``tests/test_route_findings.py`` reads every one of those files and checks the number,
so a re-run that changes a raw output fails the test until this table is brought in line.
"""

from __future__ import annotations

from typing import NamedTuple

from .creep import PAPER_CREEP_SLOPE
from .drag import PAPER_CRITICAL_FORCE

PAPER_FORCE_TOLERANCE, PAPER_SLOPE_TOLERANCE = 0.03, 0.15  # the "reproduces the paper"


class Finding(NamedTuple):
    """One committed number: ``value = scale * source[key]`` (``key`` dotted through the JSON;
    a ``.jsonl`` source is read at its last line)."""

    factor: str
    detail: str
    value: float
    source: str
    key: str
    scale: float = 1.0


_R = "docs/results/"
_OVER_WALL = -1 / 1e-5  # V/(Omega R_i) from the intruder speed of a creep run at wall speed 1e-5 (along the load)
FORCE_FINDINGS = (  # F/(P_a D); paper geometry, L/d = 24, wall at rest
    Finding("none (ngf's default: rigid frictionless disc), steady", "default mesh, 0.1 d", 2.4298,
            _R + "full/summary.json", "critical_force_over_PaD"),
    Finding("the disc granular behind the ring, steady", "0.23 d (the paper's coarse size)", 3.0119,
            _R + "transient/paper-coarse-steady-material-1e-7.result.json", "force_over_PaD"),
    Finding("the disc granular behind the ring, steady", "0.17 d (the paper's fine size)", 2.9856,
            _R + "route/route.json", "granular.017.critical_force_over_PaD"),
    Finding("the disc granular behind the ring, steady", "0.1 d (ngf's default mesh)", 2.9493,
            _R + "route/default-material/summary.json", "critical_force_over_PaD"),
    Finding("the disc granular behind the ring, steady", "0.07 d on the intruder, default bed", 2.9331,
            _R + "route/default-material-intruder007/summary.json", "critical_force_over_PaD"),
    Finding("the disc granular behind the ring, steady", "0.05 d on the intruder, default bed", 2.9276,
            _R + "route/default-material-intruder005/summary.json", "critical_force_over_PaD"),
    Finding("time-stepped from rest (uniform P_a), rigid disc", "coarse, V = 1e-6, travel 0.1 d (steady 2.4557)",
            2.4551, _R + "transient/paper-coarse-drag-1e-6.result.json", "force_over_PaD"),
    Finding("time-stepped from rest, granular disc", "0.17 d, V = 1e-6, travel 0.1 d (steady 3.0268)", 3.0218,
            _R + "transient/paper-coarse017-material-drag-1e-6.result.json", "force_over_PaD"),
    Finding("the compress step, then time-stepped, granular disc", "0.17 d, V = 1e-7, travel 0.1 d "
            "(2.82-2.84 on the plateau from 2e-4 to 1e-2 d; steady 2.9856)", 2.8957,
            _R + "transient/paper-coarse017-material-compressed-drag-1e-7.result.json", "force_over_PaD"),
    Finding("the paper's element (Q1/P0), rigid disc, steady", "0.17 d", 2.3737,
            _R + "q1/paper/fine017-filled/summary.json", "critical_force_over_PaD"),
    Finding("the paper's element (Q1/P0), granular disc, steady", "0.17 d", 3.1573,
            _R + "q1/paper/fine017-material/summary.json", "critical_force_over_PaD"),
    Finding("the paper's element (Q1/P0), granular disc, steady", "0.1 d", 3.1185,
            _R + "q1/paper/q1_chain_from_1e-3_h0.1.jsonl", "force"),
)
CREEP_FINDINGS = (  # V/(Omega R_i); F = 0.75 F_c unless stated, wall speed 1e-5
    Finding("none (rigid disc), steady", "default mesh, creep slope at 0.75 of its F_c", 2.3025e-3,
            _R + "full/summary.json", "creep_slope"),
    Finding("the disc granular, steady", "0.17 d, creep slope at 0.75 of its own F_c (2.9856)", 1.7332e-3,
            _R + "route/route.json", "creep.creep_slope"),
    Finding("the disc granular, steady", "0.17 d, creep slope at the paper's force 0.75 x 2.91", 1.4763e-3,
            _R + "route/paper-force/paper_force_creep.json", "creep_slope"),
    Finding("the disc granular, steady", "0.05 d on the intruder, default bed, creep slope at 0.75 of its own "
            "F_c (2.9276)", 1.7324e-3, _R + "route/default-material-intruder005/creep/walls/summary.json", "creep_slope"),
    Finding("the disc granular, steady", "0.05 d, default bed, creep slope at the paper's force 0.75 x 2.91",
            1.6669e-3, _R + "route/default-material-intruder005/creep/paperforce/summary.json", "creep_slope"),
    Finding("the paper's creep protocol, uniform start, force ramped", "0.17 d, 0.75 x 2.91 held, then the wall; "
            "V at a wall travel of 0.2 d (steady 1.4846e-3)", 1.4927e-3,
            _R + "transient/paper-coarse017-material-creep-uniform-ramp10-F2.1825-W1e-5.result.json",
            "intruder_speed", _OVER_WALL),
    Finding("the paper's creep protocol after the compress step", "0.17 d, as above; V at a wall travel of 0.8 d, "
            "still rising 2 % per doubling", 1.1742e-3,
            _R + "transient/paper-coarse017-material-compressed-creep-F2.1825-W1e-5.result.json",
            "intruder_speed", _OVER_WALL),
)


def verdict_lines() -> list[str]:
    """The report's account of the committed study: two tables and the verdict."""
    lines = ["### What the committed study found (runs under docs/results/, not repeated by this run)", "",
             "| factor (the paper's choice) | case | F or F_c /(P_a D) | vs 2.91 | within 3 % | raw output |",
             "|---|---|---|---|---|---|"]
    lines += [_row(f, PAPER_CRITICAL_FORCE, PAPER_FORCE_TOLERANCE, "{:.4f}") for f in FORCE_FINDINGS]
    lines += ["", "| factor | case | V/(Omega R_i) | vs 1.3e-3 | within 15 % | raw output |", "|---|---|---|---|---|---|"]
    lines += [_row(f, PAPER_CREEP_SLOPE, PAPER_SLOPE_TOLERANCE, "{:.4e}") for f in CREEP_FINDINGS]
    return lines + ["", VERDICT, ""]


def _row(f: Finding, paper: float, tolerance: float, fmt: str) -> str:
    return (f"| {f.factor} | {f.detail} | {fmt.format(f.value)} | {f.value / paper - 1:+.1%} | "
            f"{within(f.value, paper, tolerance)} | `{f.source}` |")


def within(value: float, paper: float, tolerance: float) -> str:
    """``yes`` if ``value`` is within ``tolerance`` (relative) of the paper's, else a bold no."""
    return "yes" if abs(value / paper - 1) <= tolerance else "**no**"


VERDICT = (
    "**Verdict.** One factor moves ngf's `F_c` to the paper's: the disc meshed as granular material "
    "behind a ring that carries only the normal constraint (the paper's supplement). With it the steady "
    "force is +3.5 % from 2.91 at the paper's coarse mesh size and +2.6 % at its fine one, and it "
    "converges under refinement towards about 2.924 (+0.6 % at 0.05 d; the limit extrapolated from three "
    "meshes). Elasticity and the time stepping leave the steady force as it is (they approach it from "
    "below); the compress step lowers the force read at a finite travel by 3-5 %; the paper's element "
    "(Q1/P0) raises the granular disc's force by 5-6 % above P2's at the paper's sizes. **The creep slope "
    "is not reproduced by any factor**: at 0.75 of its own `F_c` the granular disc creeps at +33 % from "
    "1.3e-3, the same at 0.17 d and at 0.05 d; at the paper's absolute force it is +14 % at 0.17 d but "
    "+28 % at 0.05 d, where `F_c` has converged (the creep speed rises about 10 % per 1 % of force). The "
    "time-stepped protocol from the uniform start reaches the steady creep (+0.5 %); after the compress "
    "step it is 21 % below the steady creep after a wall travel of 0.8 d and still rising, so its -10 % "
    "from the paper is a transient. The fluidity ratio (0.95 over 0.75 `F_c`) is 8.96 at 0.05 d against "
    "the paper's about 6. ngf's default stays the rigid disc, the intruder the paper's text describes; "
    "`--intruder-fluidity material` is the paper's disc. The reasoning and every run: docs/intruder.md "
    "(\"Verdict\"), docs/results/transient/route.md, docs/results/route/.")
