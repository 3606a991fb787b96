"""The split-bottom study of issue 18: R_c and W against H, a mesh study and a regularization
study, on a reduced cell (R = 50 d, R_s = 40 d: the experiments' R_s/R = 85/105 = 0.81, at
about half their size in grains), beside the experimental laws of Fenistein & van Hecke
(Nature 2003, PRL 2004): (R_s - R_c)/R_s = (H/R_s)^(5/2) and W ~ H^(2/3).

Run from the repository (one process, one core):

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/split-bottom/study.py [--only NAME ...]

Writes runs/<case>/result.json and profile.csv (raw output, no fields.vtu), cases.json
(the key numbers of every case, failures included) and table.md. ``--table`` rewrites
table.md from cases.json without solving.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from ngf import api
from ngf.errors import ConvergenceError
from ngf.studies.split_bottom import CENTRE_EXPONENT, width_exponent

HERE = Path(__file__).parent
R, RS = 50.0, 40.0
HEIGHTS = [0.1, 0.2, 0.3, 0.4, 0.5]  # H/R_s (0.6 did not finish in 500 s: the A path to 0.48 stalled twice)

CASES = {f"H{h:g}": {"H_over_Rs": h} for h in HEIGHTS}
CASES.update({
    "H0.3-coarse": {"H_over_Rs": 0.3, "mesh": "coarse"},
    "H0.3-Pmin1e-4": {"H_over_Rs": 0.3, "regularization": {"pressure_floor": 1e-4}},
    "H0.3-Pmin1e-8": {"H_over_Rs": 0.3, "regularization": {"pressure_floor": 1e-8}},
    "H0.3-W1e-3": {"H_over_Rs": 0.3, "wall_speed": 1e-3},
    "H0.3-inner": {"H_over_Rs": 0.3, "turning": "inner"},
    "H0.3-split0.5": {"H_over_Rs": 0.3, "cell": {"split_width": 0.5}},
    "H0.3-fine": {"H_over_Rs": 0.3, "mesh": "fine"},
    "H0.3-W3e-3": {"H_over_Rs": 0.3, "wall_speed": 3e-3},
    "H0.3-W3e-4": {"H_over_Rs": 0.3, "wall_speed": 3e-4},
    "H0.3-W1e-4": {"H_over_Rs": 0.3, "wall_speed": 1e-4},
    "H0.3-W3e-2": {"H_over_Rs": 0.3, "wall_speed": 3e-2},
    "H0.3-W1e-1": {"H_over_Rs": 0.3, "wall_speed": 1e-1},
})


def run_case(name: str, spec: dict) -> dict:
    spec = dict(spec)
    kw = {"R_s": RS, "R": R, "mesh": spec.pop("mesh", "default"), "solver": {"progress": False}, **spec}
    t0 = time.perf_counter()
    try:
        res = api.run_split_bottom(api.split_bottom_run(**kw), log=lambda m: None)
    except ConvergenceError as exc:
        return {"case": name, "converged": False, "error": str(exc), "seconds": time.perf_counter() - t0}
    res.writers = {}  # raw output without fields.vtu
    res.write(HERE / "runs" / name)
    d = res.data
    return {"case": name, "converged": True, "H_over_d": d["H_over_d"], "H_over_R_s": d["H_over_R_s"],
            "R_c": d["shear_zone_center_over_d"], "W": d["shear_zone_width_over_d"], "fit_rms": d["shear_zone_fit"]["rms"],
            "mesh": d["config"]["mesh"], "turning": d["turning"], "wall_speed": d["wall_speed"],
            "pressure_floor": d["config"]["regularization"]["pressure_floor"],
            "fluidity_floor": d["config"]["regularization"]["fluidity_floor"],
            "split_width": d["config"]["cell"]["split_width"], "newton_iterations": d["newton_iterations"],
            "dofs": d["dofs"], "elements": d["elements"], "seconds": time.perf_counter() - t0}


def table(cases: dict) -> str:
    lines = ["| H/R_s | H/d | R_c/d | (R_s - R_c)/R_s | law (H/R_s)^(5/2) | ratio | W/d | fit rms | Newton | s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    hs, ws = [], []
    for h in HEIGHTS:
        c = cases.get(f"H{h:g}")
        if c is None or not c["converged"]:
            lines.append(f"| {h:g} | {h * RS:g} | not converged | | {h ** 2.5:.4f} | | | | | |")
            continue
        shift, law = (RS - c["R_c"]) / RS, h ** CENTRE_EXPONENT
        lines.append(f"| {h:g} | {c['H_over_d']:g} | {c['R_c']:.3f} | {shift:.4f} | {law:.4f} | {shift / law:.2f} | "
                     f"{c['W']:.3f} | {c['fit_rms']:.4f} | {c['newton_iterations']} | {c['seconds']:.0f} |")
        hs.append(c["H_over_d"])
        ws.append(c["W"])
    out = "\n".join(lines)
    slope = width_exponent([{"converged": True, "H_over_d": H, "W_over_d": W} for H, W in zip(hs, ws)])
    if slope is not None:
        out += f"\n\nW ~ H^n, least squares over the converged heights: n = {slope:.3f} (experiments: 2/3 = 0.667)\n"
    checks = ["| case | mesh size / split size | P_min | g_min | wall speed | split width | turning | R_c/d | W/d | "
              "dR_c/d | dW/d |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    base = cases.get("H0.3")
    for name, c in cases.items():
        if not name.startswith("H0.3"):
            continue
        if not c["converged"]:
            checks.append(f"| {name} | not converged: {c['error'][:80]} |||||||||| ")
            continue
        d_rc = c["R_c"] - base["R_c"] if base and base["converged"] else float("nan")
        d_w = c["W"] - base["W"] if base and base["converged"] else float("nan")
        checks.append(f"| {name} | {c['mesh']['size']:g} / {c['mesh']['split_size']:g} | {c['pressure_floor']:g} | "
                      f"{c['fluidity_floor']:g} | {c['wall_speed']:g} | {c['split_width']:g} | {c['turning']} | "
                      f"{c['R_c']:.3f} | {c['W']:.3f} | {d_rc:+.3f} | {d_w:+.3f} |")
    return out + "\n" + "\n".join(checks) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--only", nargs="*", default=None)
    p.add_argument("--table", action="store_true", help="only rewrite table.md from cases.json")
    args = p.parse_args(argv)
    path = HERE / "cases.json"
    cases = json.loads(path.read_text()) if path.exists() else {}
    for name, spec in ({} if args.table else CASES).items():
        if args.only and name not in args.only:
            continue
        cases[name] = run_case(name, spec)
        print(json.dumps(cases[name]), flush=True)
        path.write_text(json.dumps(cases, indent=1))
    (HERE / "table.md").write_text(table(cases))
    print(table(cases))
    return 0


if __name__ == "__main__":
    sys.exit(main())
