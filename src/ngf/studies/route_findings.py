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
from .creep_figures import PAPER_FLUIDITY_RATIO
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


def verdict_lines(paper_force: float = PAPER_CRITICAL_FORCE, paper_slope: float = PAPER_CREEP_SLOPE,
                  paper_ratio: float = PAPER_FLUIDITY_RATIO) -> list[str]:
    """The report's account of the committed study: two tables and the verdict, every
    comparison against the paper's values given here (one source: the studies' constants)."""
    lines = ["### What the committed study found (runs under docs/results/, not repeated by this run)", "",
             f"| factor (the paper's choice) | case | F or F_c /(P_a D) | vs {paper_force:g} | within "
             f"{PAPER_FORCE_TOLERANCE:.0%} | raw output |", "|---|---|---|---|---|---|"]
    lines += [_row(f, paper_force, PAPER_FORCE_TOLERANCE, "{:.4f}") for f in FORCE_FINDINGS]
    lines += ["", f"| factor | case | V/(Omega R_i) | vs {paper_number(paper_slope)} | within {PAPER_SLOPE_TOLERANCE:.0%} | "
              "raw output |", "|---|---|---|---|---|---|"]
    lines += [_row(f, paper_slope, PAPER_SLOPE_TOLERANCE, "{:.4e}") for f in CREEP_FINDINGS]
    return lines + ["", verdict(paper_force, paper_slope, paper_ratio), ""]


def _row(f: Finding, paper: float, tolerance: float, fmt: str) -> str:
    return (f"| {f.factor} | {f.detail} | {fmt.format(f.value)} | {f.value / paper - 1:+.1%} | "
            f"{within(f.value, paper, tolerance)} | `{f.source}` |")


def within(value: float, paper: float, tolerance: float) -> str:
    """``yes`` if ``value`` is within ``tolerance`` (relative) of the paper's, else a bold no."""
    return "yes" if abs(value / paper - 1) <= tolerance else "**no**"


def paper_number(x: float) -> str:
    """``1.3e-3``, ``1e-3``: a paper value as the paper writes it (no padded exponent)."""
    mantissa, exponent = f"{x:.3e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def _find(findings, source_part: str) -> Finding:
    """The one finding whose raw output's path contains ``source_part``."""
    (hit,) = (x for x in findings if source_part in x.source)
    return hit


GRANULAR_LIMIT = 2.924  # F_c/(P_a D) of the granular disc extrapolated from 0.1, 0.07, 0.05 d (docs/intruder.md)
FLUIDITY_RATIO_005 = (_R + "route/default-material-intruder005/creep/forces/summary.json", 8.96)  # g(0.95 F_c)/g(0.75 F_c)


def verdict(paper_force: float, paper_slope: float, paper_ratio: float) -> str:
    """The verdict's prose, its numbers from the findings (relative to the paper's values)."""
    g023, g017 = _find(FORCE_FINDINGS, "paper-coarse-steady-material"), _find(FORCE_FINDINGS, "route/route.json")
    g005 = _find(FORCE_FINDINGS, "intruder005/summary")
    q1_017, q1_01 = _find(FORCE_FINDINGS, "fine017-material"), _find(FORCE_FINDINGS, "q1_chain_from_1e-3")
    rigid = _find(CREEP_FINDINGS, "full/summary.json").value
    own017, at_paper017 = _find(CREEP_FINDINGS, "route/route.json").value, _find(CREEP_FINDINGS, "paper-force/").value
    own005, at_paper005 = _find(CREEP_FINDINGS, "creep/walls/").value, _find(CREEP_FINDINGS, "creep/paperforce/").value

    def rel(value, paper):
        return f"{value / paper - 1:+.1%}"

    return (
        "**Verdict.** One factor moves ngf's `F_c` to the paper's: the disc meshed as granular material behind a "
        "ring that carries only the normal constraint (the paper's supplement). With it the steady force is "
        f"{rel(g023.value, paper_force)} from the paper's {paper_force:g} at the paper's coarse mesh size and "
        f"{rel(g017.value, paper_force)} at its fine one, and it converges under refinement "
        f"({rel(g005.value, paper_force)} at 0.05 d; a limit near {GRANULAR_LIMIT:g}, {rel(GRANULAR_LIMIT, paper_force)}, "
        "extrapolated from three meshes). Elasticity and the time stepping leave the steady force as it is (they "
        "approach it from below); the compress step lowers the force read at a finite travel by 3-5 %; the paper's "
        f"element (Q1/P0) gives the granular disc {rel(q1_017.value, paper_force)} at 0.17 d and {rel(q1_01.value, paper_force)} "
        "at 0.1 d, its gap to P2 growing towards the plateau speeds. **The creep slope is not reproduced by any "
        f"factor**: at 0.75 of its own `F_c` the granular disc creeps at {rel(own017, paper_slope)} from the "
        f"paper's {paper_number(paper_slope)} at 0.17 d and {rel(own005, paper_slope)} at 0.05 d (the rigid disc "
        f"{rel(rigid, paper_slope)}); at the paper's absolute force it is {rel(at_paper017, paper_slope)} at 0.17 d "
        f"but {rel(at_paper005, paper_slope)} at 0.05 d, where `F_c` has converged (the creep speed rises "
        "about 10 % per 1 % of force). The time-stepped protocol from the uniform start reaches the steady creep "
        "(+0.5 %); after the compress step it is 21 % below the steady creep after a wall travel of 0.8 d and still "
        f"rising, a transient. The fluidity ratio (0.95 over 0.75 `F_c`) is {FLUIDITY_RATIO_005[1]:g} at 0.05 d "
        f"against the paper's about {paper_ratio:g}. ngf's default stays the rigid disc, the intruder the paper's "
        "text describes; `--intruder-fluidity material` is the paper's disc. The reasoning and every run: "
        "docs/intruder.md (\"Verdict\"), docs/results/transient/route.md, docs/results/route/.")
