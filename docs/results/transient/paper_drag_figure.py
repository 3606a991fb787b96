"""F against travel for a time-stepped drag on the paper geometry (L/d = 24, V = 1e-6), the
steady value and the paper's 2.91 marked. Reads the run's history.csv (or, for a run still
going, the history rows of its checkpoint) and writes NAME.{csv,png} here.

    python paper_drag_figure.py RUN_DIR                      # the rigid disc, coarse (paper-coarse-drag-1e-6)
    python paper_drag_figure.py RUN_DIR --material           # the granular disc, 0.17 d (paper-coarse017-material-drag-1e-6)
    python paper_drag_figure.py RUN_DIR --compressed         # the same after the compress step (RUN_DIR: V = 1e-6),
                                                             # beside the uniform start and the committed 1e-7 run
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
CASES = {  # name, steady drag at 1e-6 on the same mesh, the run's label, the title
    False: ("paper-coarse-drag-1e-6", 2.455731946,  # docs/results/full/fig_s2a.csv
            "time-stepped from rest (uniform P_a)", "drag, L/d = 24, coarse, V = 1e-6"),
    True: ("paper-coarse017-material-drag-1e-6", 3.0267921767701225,  # docs/results/route/route.json
           "granular disc, time-stepped from rest (uniform P_a)", "granular disc, L/d = 24, 0.17 d, V = 1e-6"),
}
CASES["compressed"] = ("paper-coarse017-material-compressed-drag-1e-6", CASES[True][1],
                       "granular disc, time-stepped after the compress step, V = 1e-6",
                       "granular disc, L/d = 24, 0.17 d (steady solver at V = 1e-6: black)")
NAME, STEADY, LABEL, TITLE = CASES["compressed" if "--compressed" in sys.argv else "--material" in sys.argv]
PAPER = 2.91  # the paper's F_c (ngf.studies constants)

run = Path(sys.argv[1])
if (run / "history.csv").exists():
    rows = list(csv.DictReader(open(run / "history.csv")))
    source = "history.csv (finished run)"
else:
    rows = json.loads((run / "checkpoint" / "checkpoint.json").read_text())["history"]
    source = "checkpoint.json (the run still going: its rows so far)"
X = [float(r["travel_over_d"]) for r in rows]
F = [float(r["force_over_PaD"]) for r in rows]
with open(HERE / f"{NAME}.csv", "w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["travel_over_d", "force_over_PaD", "fluidity_at_intruder", "time"])
    for r in rows:
        w.writerow([r["travel_over_d"], r["force_over_PaD"], r["fluidity_at_intruder"], r["time"]])
fig, ax = plt.subplots(figsize=(6, 4))
ax.semilogx(X, F, ".-", label=LABEL)
if "--compressed" in sys.argv:  # the uniform start of the same case, and the compressed one at 1e-7, as committed
    uniform = list(csv.DictReader(open(HERE / f"{CASES[True][0]}.csv")))
    ax.semilogx([float(r["travel_over_d"]) for r in uniform], [float(r["force_over_PaD"]) for r in uniform],
                ".-", color="0.6", label=CASES[True][2])
    slow = list(csv.DictReader(open(HERE / "paper-coarse017-material-compressed-drag-1e-7.history.csv")))
    ax.semilogx([float(r["travel_over_d"]) for r in slow], [float(r["force_over_PaD"]) for r in slow],
                ".-", color="C2", label="the same after the compress step, V = 1e-7")
    ax.axhline(2.985612157, color="C2", ls="--", lw=0.8,  # docs/results/route/fig_route_drag.csv
               label="steady solver, V = 1e-7: 2.9856")
ax.axhline(STEADY, color="k", ls="--", label=f"steady solver {STEADY:.4f}")
ax.axhline(PAPER, color="r", ls=":", label=f"paper F_c {PAPER}")
ax.set_xlabel("intruder travel / d")
ax.set_ylabel("F / (P_a D)")
ax.set_title(TITLE)
ax.legend(fontsize=8)
ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(HERE / f"{NAME}.png", dpi=130)
print(f"{len(rows)} rows from {source}; last travel {X[-1]:.3e} d, F {F[-1]:.5f} ({F[-1] / STEADY - 1:+.2%} of steady)")
