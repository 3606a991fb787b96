"""Sensitivity of the steady F_c to the model's own parameters (issue 14, "the study", last
paragraph): A, mu_s and b one at a time from the paper's values, on the paper geometry
(L/d = 24, R_i = 60 d, R_o = 180 d, D = 2 d, wall at rest, filled intruder), coarse mesh.

F_c is defined as ngf defines it (``ngf.api.critical_force``): the drag force at the slowest
speed of the Fig. 2 chain, V sqrt(rho_s/P_a) = 1e-7, reached by a speed-controlled chain from
1e-2 (``walk_speed``, half-decade steps). F at 1e-6 is recorded too.

Two routes to a case's state:

* ``chain``: the chain of ``critical_force`` itself, cold at 1e-2 with the case's material,
  then walked down to 1e-7 (what ``critical_force`` computes; the base case is run this way);
* ``continuation``: the converged state at V = 1e-6 of a neighbouring case (the base, or the
  previous value of the same parameter) continued in the parameter at V = 1e-6 (adaptive
  steps, halved on failure), then walked to 1e-7 like the chain's last half-decades. Same
  steady problem, a shorter path; ``--check`` runs chosen cases both ways to show the route
  does not matter.

Usage (from the repository root; one solve process at a time on a shared machine)::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 PYTHONPATH=src \\
        python docs/results/sensitivity/run_sensitivity.py run [--cases base A=1.5 ...] [--check A=1.2]
    python docs/results/sensitivity/run_sensitivity.py report     # README table + figure

Each case writes ``cases/<name>.json`` (config, ngf version, mesh, forces, residuals, work,
timings) when it is finished; a rerun skips finished cases, and converged states at 1e-6
are kept under ``--states`` (default ``out/sensitivity-states``, not committed) so the
continuation can resume after a kill. A failed case writes its JSON with ``converged:
false`` and where and how it failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CASES_DIR = HERE / "cases"
# "paper": the paper geometry, coarse preset (0.23 d on the intruder); "reduced": the reduced
# geometry of tests/test_intruder.py (R_i 10, R_o 30, L 8) with the same 0.23 d on the intruder,
# for a loaded machine (a case there takes minutes, not tens of minutes)
GEOMETRIES = {
    "paper": {"L": 24.0, "geometry": {"inner_radius": 60.0, "outer_radius": 180.0, "diameter": 2.0}, "mesh": "coarse"},
    "reduced": {"L": 8.0, "geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0},
                "mesh_settings": {"intruder_size": 0.23, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3,
                                  "curve_order": 3}},
}
GEOMETRY = "paper"
PAPER_FC = 2.91
BASE = {"A": 1.8, "mu_s": 0.3819, "b": 0.9377}
SPEED_6, SPEED_7 = 1e-6, 1e-7
CHAIN = [10.0**-k for k in range(2, 8)]  # ngf.api.critical_force: one speed a decade, 1e-2 .. 1e-7

# name -> (parameter, value, predecessor whose 1e-6 state the continuation starts from),
# in the order they are run (the brief's priorities: A = 1.2 and 2.5, mu_s x 1.1 first)
CASES = {
    "base": (None, None, None),
    "A=1.2": ("A", 1.2, "base"),
    "A=2.5": ("A", 2.5, "base"),
    "mu_s*1.1": ("mu_s", round(BASE["mu_s"] * 1.1, 6), "base"),
    "A=1.5": ("A", 1.5, "base"),
    "A=2.1": ("A", 2.1, "base"),
    "mu_s*0.9": ("mu_s", round(BASE["mu_s"] * 0.9, 6), "base"),
    "b*1.1": ("b", round(BASE["b"] * 1.1, 6), "base"),
    "b*0.9": ("b", round(BASE["b"] * 0.9, 6), "base"),
}
# first continuation step in each parameter (halved on failure down to 1/64 of it)
FIRST_STEP = {"A": 0.3, "mu_s": 0.04, "b": 0.1}


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def register_extra_case(name: str) -> None:
    """``A=<x>``, ``mu_s=<x>`` or ``b=<x>`` outside the table: continued from the nearest
    finished case of the same parameter (or the base)."""
    if name in CASES:
        return
    par, _, val = name.partition("=")
    if par not in BASE or not val:
        raise SystemExit(f"unknown case {name!r}: one of {', '.join(CASES)} or A=<x>, mu_s=<x>, b=<x>")
    value = float(val)
    same = [(abs(v - value), n) for n, (p, v, _) in CASES.items() if p == par and (CASES_DIR / f"{_slug(n)}.json").exists()]
    pred = min(same + [(abs(BASE[par] - value), "base")])[1]
    CASES[name] = (par, value, pred)


def _slug(name: str) -> str:
    return name.replace("*", "x").replace("=", "-")


def run_config(par=None, value=None):
    from ngf.api import intruder_run

    material = dict(BASE)
    if par is not None:
        material[par] = value
    g = GEOMETRIES[GEOMETRY]
    extra = {"mesh_settings": g["mesh_settings"]} if "mesh_settings" in g else {"mesh": g["mesh"]}
    return intruder_run(L=g["L"], speed=CHAIN[0], material=material, intruder_fluidity="filled",
                        geometry=dict(g["geometry"]), solver={"progress": True}, **extra)


def material_of(pb) -> dict:
    m = pb.run.material
    return {"A": m.A, "mu_s": m.mu_s, "b": m.b}


def set_material(pb, par: str, value: float) -> None:
    """Change one material constant of a live problem (the forms are rebuilt; they are keyed on
    scale and regularization only, so the cache must be dropped, as ``_set_amplitude`` does)."""
    material = pb.run.material.model_copy(update={par: value})
    pb.run, pb._forms = pb.run.model_copy(update={"material": material}), {}


def save_state(pb, states: Path, name: str) -> None:
    vectors, settings = pb.snapshot()
    states.mkdir(parents=True, exist_ok=True)
    np.savez(states / f"{_slug(name)}.npz", **vectors)
    (states / f"{_slug(name)}.json").write_text(json.dumps(settings))


def load_state(pb, states: Path, name: str) -> bool:
    path = states / f"{_slug(name)}.npz"
    if not path.exists():
        return False
    vectors = dict(np.load(path))
    if vectors["state"].size != pb.space.ndof:
        return False
    pb.restore(vectors, json.loads((states / f"{_slug(name)}.json").read_text()))
    return True


class Work:
    """Work of the problem's record since a mark (converged Newton steps; the iterations of
    failed and retried continuation steps are not in the record, the wall time has them)."""

    def __init__(self, pb):
        self.pb, self.t0 = pb, time.perf_counter()
        r = pb.record
        self.it, self.fac, self.nres = r.iterations, r.factorizations, len(r.residual_history)
        self.tim = dict(r.timings)

    def since(self) -> dict:
        r = self.pb.record
        return {"newton_iterations": r.iterations - self.it, "factorizations": r.factorizations - self.fac,
                "residual_history": r.residual_history[self.nres:],
                "timings": {k: v - self.tim.get(k, 0.0) for k, v in r.timings.items()},
                "wall_seconds": time.perf_counter() - self.t0}


def point(pb) -> dict:
    """The reported quantities of the converged state (``ngf.api.intruder_result``), without
    the cumulative work lists (each case records its own work)."""
    from ngf.api import intruder_result

    data = intruder_result(pb).data
    keep = ("intruder_speed", "force_over_PaD", "force_checks", "fluidity_at_intruder", "max_stress_ratio",
            "min_pressure", "stress_ratio_cap", "stress_ratio_cap_active", "speed_scale", "convergence",
            "dofs", "elements")
    return {k: data[k] for k in keep if k in data}


def chain_case(name: str, par, value, states: Path) -> dict:
    """The ``critical_force`` chain, cold at 1e-2 with the case's material, down to 1e-7."""
    from ngf.api import _intruder_problem
    from ngf.fem.intruder import walk_speed

    run = run_config(par, value)
    t0 = time.perf_counter()
    stage = "cold solve at V = 1e-2"
    out = {"route": "chain", "speeds": {}}
    pb = None
    try:
        pb = _intruder_problem(run, log)
        out["speeds"][f"{CHAIN[0]:g}"] = point(pb)
        for v in CHAIN[1:]:
            stage = f"speed walk to V = {v:g}"
            walk_speed(pb, v)
            pb.run = pb.run.model_copy(update={"speed": v})
            out["speeds"][f"{v:g}"] = point(pb)
            log(f"{name}: V = {v:g}, F/(P_a D) = {out['speeds'][f'{v:g}']['force_over_PaD']:.5f}")
            if v == SPEED_6 and par is None:
                save_state(pb, states, name)
        out["converged"] = True
    except Exception as exc:  # a non-converging case is a result
        out.update(converged=False, failed_at=stage, error=f"{type(exc).__name__}: {exc}",
                   residual_history_of_failure=list(getattr(exc, "residual_history", []))[-40:])
        log(f"{name}: FAILED at {stage}: {exc}")
    out["work"] = {"newton_iterations": pb.record.iterations if pb else None,
                   "factorizations": pb.record.factorizations if pb else None,
                   "timings": dict(pb.record.timings) if pb else None,
                   "wall_seconds": time.perf_counter() - t0}
    out["config"] = run.model_dump(mode="json")
    return out


def continuation_case(name: str, par, value, pred: str, states: Path, to_1e7: bool = True) -> dict:
    """From the predecessor's state at 1e-6: walk ``par`` to ``value`` at V = 1e-6, record,
    keep the state, then walk the speed to 1e-7 and record."""
    from ngf.api import _intruder_problem  # noqa: F401  (the same problem class the chain builds)
    from ngf.fem.continuation import follow_path
    from ngf.fem.intruder import IntruderProblem, walk_speed

    t0 = time.perf_counter()
    pb = IntruderProblem(run_config(), speed_scale=SPEED_6, log=log)
    if not load_state(pb, states, pred):
        raise SystemExit(f"{name}: no state of {pred!r} at 1e-6 in {states}; run {pred!r} first")
    pb._capped = None  # the cap is inactive at 1e-6 (max mu 0.385); continue from the state itself
    start = material_of(pb)[par]
    out = {"route": "continuation", "from_case": pred, "from_value": start, "speeds": {}}
    stage = f"{par} walk {start:g} -> {value:g} at V = 1e-6"
    mark = Work(pb)
    path = []  # F(1e-6) at every converged step of the walk (free values between the cases)
    try:

        def at(s):
            set_material(pb, par, s)
            rec = pb.newton(pb.form()).solve(label=f"{par}={s:.5g}")
            path.append({par: s, "force_over_PaD": pb.force()})
            return rec

        rec = follow_path(at, pb.state, start, value, FIRST_STEP[par], FIRST_STEP[par] / 64, log)
        pb.record.merge(rec)
        out["path_at_1e-6"] = path
        out["speeds"][f"{SPEED_6:g}"] = {**point(pb), "work": mark.since()}
        save_state(pb, states, name)
        log(f"{name}: V = 1e-6, F/(P_a D) = {out['speeds']['1e-06']['force_over_PaD']:.5f}")
        if not to_1e7:  # --skip-1e-7: the force at 1e-6 only (a shortened case, said so in the JSON)
            out.update(converged=True, skipped="the walk to 1e-7 (--skip-1e-7)")
            raise StopIteration
        stage = "speed walk 1e-6 -> 1e-7"
        mark7 = Work(pb)
        walk_speed(pb, SPEED_7)
        pb.run = pb.run.model_copy(update={"speed": SPEED_7})
        out["speeds"][f"{SPEED_7:g}"] = {**point(pb), "work": mark7.since()}
        log(f"{name}: V = 1e-7, F/(P_a D) = {out['speeds']['1e-07']['force_over_PaD']:.5f}")
        out["converged"] = True
    except StopIteration:
        pass
    except Exception as exc:
        out.update(converged=False, failed_at=stage, error=f"{type(exc).__name__}: {exc}",
                   residual_history_of_failure=list(getattr(exc, "residual_history", []))[-40:],
                   material_last_tried=material_of(pb), path_at_1e_6=path)
        log(f"{name}: FAILED at {stage}: {exc}")
    out["work"] = {**mark.since(), "wall_seconds": time.perf_counter() - t0}
    out["config"] = {**pb.run.model_dump(mode="json"), "material": {**pb.run.material.model_dump(mode="json"), par: value}}
    return out


def run(args) -> None:
    from ngf.results import provenance

    CASES_DIR.mkdir(parents=True, exist_ok=True)
    for extra in args.cases or []:
        register_extra_case(extra)
    names = args.cases if args.cases is not None else ([] if args.check else list(CASES))
    todo = [(n, "continuation" if CASES[n][0] else "chain") for n in names]
    todo += [(n, "chain") for n in args.check or []]
    for name, route in todo:
        register_extra_case(name)
        par, value, pred = CASES[name]
        path = CASES_DIR / (f"{_slug(name)}.json" if route == "continuation" or par is None else f"{_slug(name)}.chain.json")
        if path.exists():
            log(f"{name} ({route}): done already ({path.name})")
            continue
        log(f"{name} ({route}): start")
        out = chain_case(name, par, value, args.states) if route == "chain" else \
            continuation_case(name, par, value, pred, args.states, to_1e7=not args.skip_1e_7)
        rel = None if par is None else value / BASE[par] - 1
        result = {"case": name, "parameter": par, "value": value, "relative_change": rel,
                  "material": {**BASE, **({par: value} if par else {})},
                  "geometry_name": GEOMETRY,
                  "geometry": {"L_over_d": out["config"]["geometry"]["distance"], **out["config"]["geometry"],
                               "wall_speed": 0.0, "intruder_fluidity": "filled"},
                  "mesh": {"preset": out["config"]["mesh_preset"], **out["config"]["mesh"]},
                  "F_1e-6": out["speeds"].get("1e-06", {}).get("force_over_PaD"),
                  "F_c_1e-7": out["speeds"].get("1e-07", {}).get("force_over_PaD"),
                  **out, **provenance(), "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        path.write_text(json.dumps(result, indent=1, default=float))
        log(f"{name} ({route}): written {path.name}, converged {result['converged']}, "
            f"{result['work']['wall_seconds']:.0f} s")


def _load_all() -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(CASES_DIR.glob("*.json"))]


def report(args) -> None:
    """README table and figure from ``cases/*.json``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _load_all()
    order = {n: i for i, n in enumerate(CASES)}
    rows.sort(key=lambda r: (order.get(r["case"], 99), r["route"]))
    lines = ["| case | route | F(1e-6) | F_c = F(1e-7) | F_c/F_c,base - 1 | F_c/2.91 - 1 | factorizations | "
             "wall time | converged |", "|---|---|---|---|---|---|---|---|---|"]
    base = next(r for r in rows if r["case"] == "base")["F_c_1e-7"]
    for r in rows:
        fc = r.get("F_c_1e-7")
        f6 = r.get("F_1e-6")
        fmt = (lambda x: "-" if x is None else f"{x:.4f}")
        rel = "-" if fc is None else f"{fc / base - 1:+.1%}"
        paper = "-" if fc is None else f"{fc / PAPER_FC - 1:+.1%}"
        conv = "yes" if r["converged"] else f"**no**: {r['failed_at']}"
        lines.append(f"| {r['case']} | {r['route']} | {fmt(f6)} | {fmt(fc)} | {rel} | {paper} | "
                     f"{r['work']['factorizations']} | {r['work']['wall_seconds'] / 60:.1f} min | {conv} |")
    table = "\n".join(lines)
    suffix = "" if GEOMETRY == "paper" else f"-{GEOMETRY}"
    (HERE / f"table{suffix}.md").write_text(table + "\n")
    print(table)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    marks = {"A": "o", "mu_s": "s", "b": "^"}
    base_row = next(r for r in rows if r["case"] == "base")
    for ax, key, speed in ((axes[0], "F_c_1e-7", "10^{-7}"), (axes[1], "F_1e-6", "10^{-6}")):
        for par in ("A", "mu_s", "b"):
            pts = [(r["relative_change"], r[key]) for r in rows
                   if r["parameter"] == par and r["route"] == "continuation" and r.get(key)]
            if not pts:
                continue
            pts = sorted(pts + [(0.0, base_row[key])])
            ax.plot([100 * p[0] for p in pts], [p[1] for p in pts], marker=marks[par], label=par)
        chk = [(r["relative_change"], r[key]) for r in rows if r["route"] == "chain" and r["parameter"] and r.get(key)]
        if chk:
            ax.plot([100 * c[0] for c in chk], [c[1] for c in chk], "kx", ms=9, label="full chain from 1e-2 (check)")
        ax.axhline(PAPER_FC, color="r", ls="--", label="paper's plateau, 2.91")
        ax.set_xlabel("relative change of the parameter from the paper's value [%]")
        ax.set_ylabel(rf"$F/(P_a D)$ at $V\sqrt{{\rho_s/P_a}} = {speed}$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_title("F_c (ngf: the drag force at 1e-7)", fontsize=10)
    axes[1].set_title("F at 1e-6", fontsize=10)
    fig.suptitle(f"steady drag vs the model's parameters: {GEOMETRY} geometry, 0.23 d on the intruder, filled, wall at rest",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(HERE / f"fc-sensitivity{suffix}.png", dpi=130)
    log(f"written table{suffix}.md, fc-sensitivity{suffix}.png")


def _select(name: str) -> None:
    global GEOMETRY, CASES_DIR
    GEOMETRY = name
    CASES_DIR = HERE / ("cases" if name == "paper" else f"cases-{name}")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--cases", nargs="*", help=f"cases to run by continuation (default all: {', '.join(CASES)})")
    r.add_argument("--check", nargs="*", help="cases to run also as a full chain from 1e-2 (the route check)")
    r.add_argument("--skip-1e-7", action="store_true", help="continuation cases: stop at V = 1e-6 (short of time)")
    r.add_argument("--states", type=Path, default=None, help="default out/sensitivity-states[-<geometry>]")
    for q in (r, sub.add_parser("report")):
        q.add_argument("--geometry", choices=sorted(GEOMETRIES), default="paper")
    args = p.parse_args(argv)
    _select(args.geometry)
    if args.cmd == "run" and args.states is None:
        args.states = Path("out/sensitivity-states" + ("" if args.geometry == "paper" else f"-{args.geometry}"))
    run(args) if args.cmd == "run" else report(args)


if __name__ == "__main__":
    main()
