"""The creep protocol time-stepped on the paper geometry: ``V/(Omega R_i)`` against the wall's
travel, the steady solver's creep speed at the same force and the paper's creep slope
marked. Reads the committed history (or RUN_DIR/history.csv) and writes NAME.{csv,png} here.

    python paper_creep_figure.py [RUN_DIR]
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
NAME = "paper-coarse017-material-compressed-creep-F2.1825-W1e-5"
WALL, HOLD = 1e-5, 100.0
STEADY = 1.4846419548233711e-08 / WALL  # docs/results/route/paper-force/paper_force_creep.json, wall 1e-5
PAPER = 1.3e-3  # the paper's creep slope

src = Path(sys.argv[1]) / "history.csv" if len(sys.argv) > 1 else HERE / f"{NAME}.history.csv"
rows = [r for r in csv.DictReader(open(src)) if r["phase"] == "creep"]
X = [(float(r["time"]) - HOLD) * WALL for r in rows]
V = [-float(r["intruder_speed"]) / WALL for r in rows]
with open(HERE / f"{NAME}.csv", "w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["wall_travel_over_d", "creep_speed_over_wall_speed", "fluidity_at_intruder"])
    for x, v, r in zip(X, V, rows):
        w.writerow([x, v, r["fluidity_at_intruder"]])
keep = [(x, v) for x, v in zip(X, V) if v > 0]  # against the load (after the intruder stops moving with the flow)
fig, ax = plt.subplots(figsize=(6, 4))
ax.semilogx([x for x, _ in keep], [v for _, v in keep], ".-", label="after the compress step, F held 100, then the wall")
ax.axhline(STEADY, color="k", ls="--", label=f"steady solver, same force: {STEADY:.3e}")
ax.axhline(PAPER, color="r", ls=":", label=f"paper's creep slope {PAPER:g}")
ax.set_xlabel("wall travel / d")
ax.set_ylabel("creep speed V / (Omega R_i)")
ax.set_ylim(0, 2.5e-3)
ax.set_title("creep: granular disc, 0.17 d, F = 0.75 x 2.91, wall 1e-5", fontsize=10)
ax.legend(fontsize=8)
ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(HERE / f"{NAME}.png", dpi=130)
print(f"{len(rows)} creep rows; last wall travel {X[-1]:.3g} d, V/(Omega R_i) {V[-1]:.4e} ({V[-1] / STEADY - 1:+.1%} of steady)")
