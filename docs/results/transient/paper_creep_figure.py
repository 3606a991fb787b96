"""The creep protocol time-stepped on the paper geometry: ``V/(Omega R_i)`` against the wall's
travel for the two starts (the compress step with the force applied at once; the uniform
``P_a`` with the force ramped over the first 10 of the hold), the steady solver's creep speed
at the same force and the paper's creep slope marked. Reads the committed histories (or
RUN_DIR/history.csv for the compressed run) and writes NAME.csv for each run and one figure
(the compressed run's NAME.png) here.

    python paper_creep_figure.py [RUN_DIR]
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
RUNS = {  # name: label
    "paper-coarse017-material-compressed-creep-F2.1825-W1e-5": "compress step, F applied at once and held 100",
    "paper-coarse017-material-creep-uniform-ramp10-F2.1825-W1e-5": "uniform P_a, F ramped over 10, held to 100",
}
WALL, HOLD = 1e-5, 100.0
STEADY = 1.4846419548233711e-08 / WALL  # docs/results/route/paper-force/paper_force_creep.json, wall 1e-5
PAPER = 1.3e-3  # the paper's creep slope


def creep_curve(name: str, src: Path):
    """The creep phase's wall travel and ``V/(Omega R_i)``, also written to NAME.csv."""
    rows = [r for r in csv.DictReader(open(src)) if r["phase"] == "creep"]
    X = [(float(r["time"]) - HOLD) * WALL for r in rows]
    V = [-float(r["intruder_speed"]) / WALL for r in rows]
    with open(HERE / f"{name}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["wall_travel_over_d", "creep_speed_over_wall_speed", "fluidity_at_intruder"])
        for x, v, r in zip(X, V, rows):
            w.writerow([x, v, r["fluidity_at_intruder"]])
    print(f"{name}: {len(rows)} creep rows; last wall travel {X[-1]:.3g} d, V/(Omega R_i) {V[-1]:.4e} "
          f"({V[-1] / STEADY - 1:+.1%} of steady)")
    return X, V


fig, ax = plt.subplots(figsize=(6, 4))
for i, (name, label) in enumerate(RUNS.items()):
    src = Path(sys.argv[1]) / "history.csv" if (i == 0 and len(sys.argv) > 1) else HERE / f"{name}.history.csv"
    X, V = creep_curve(name, src)
    keep = [(x, v) for x, v in zip(X, V) if v > 0]  # against the load (after the intruder stops moving with the flow)
    ax.semilogx([x for x, _ in keep], [v for _, v in keep], ".-", label=label)
ax.axhline(STEADY, color="k", ls="--", label=f"steady solver, same force: {STEADY:.3e}")
ax.axhline(PAPER, color="r", ls=":", label=f"paper's creep slope {PAPER:g}")
ax.set_xlabel("wall travel / d")
ax.set_ylabel("creep speed V / (Omega R_i)")
ax.set_ylim(0, 2.5e-3)
ax.set_title("creep: granular disc, 0.17 d, F = 0.75 x 2.91, wall 1e-5", fontsize=10)
ax.legend(fontsize=8)
ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(HERE / f"{next(iter(RUNS))}.png", dpi=130)
