"""The envelope table of docs/envelope.md from the exported catalog (ngf sweep export).

    python docs/results/envelope/table.py docs/results/envelope/envelope.csv [envelope-drag.csv]
"""

import csv
import sys

PAPER = {"geometry.distance": "24.0", "geometry.diameter": "2.0", "material.A": "1.8", "material.mu_s": "0.3819",
         "force_ratio": "0.75", "wall_speed": "1e-05"}
NAMES = {"geometry.distance": "L/d", "geometry.diameter": "D/d", "material.A": "A", "material.mu_s": "mu_s",
         "force_ratio": "F/F_c", "wall_speed": "wall speed", "speed": "drag V"}


def case(row) -> str:
    if "speed" in row and row.get("speed"):
        return f"drag V = {float(row['speed']):g}"
    changed = [k for k in PAPER if k in row and row[k] != PAPER[k]]
    if row.get("wall_speed") == "0.0":
        return f"force at rest, F/F_c = {float(row['force_ratio']):g}"
    if not changed:
        return "paper case"
    return ", ".join(f"{NAMES[k]} = {float(row[k]):g}" for k in changed)


def fmt(row, key, spec="{:.4g}"):
    v = row.get(key, "")
    return spec.format(float(v)) if v not in ("", None) else "-"


def main(paths) -> None:
    print("| case | status | factorizations | Newton iterations | wall time [s] | V (along the wall) | F/(P_a D) | end of the residual history / reason |")
    print("|---|---|---|---|---|---|---|---|")
    for path in paths:
        with open(path) as fh:
            rows = sorted(csv.DictReader(fh), key=lambda r: (r["ladder"], int(r["position"])))
        for r in rows:
            status = r["status"]
            if status == "failed" and r["reason"].startswith("refused"):
                status = "refused"
            reason = r["reason"] or ""
            if status == "done" and r.get("state") == "":
                pass
            note = reason.replace("|", "/")[:400] if status != "done" else ""
            if status == "done" and r.get("factorizations", "") == "":
                note = "at rest: nothing solved (F < F_c)" if r.get("intruder_speed") == "0.0" else note
            seconds = fmt(r, "seconds", "{:.0f}") if status != "pending" else "-"
            print(f"| {case(r)} | {status} | {fmt(r, 'factorizations', '{:.0f}')} | {fmt(r, 'newton_iterations', '{:.0f}')} | "
                  f"{seconds} | {fmt(r, 'intruder_speed')} | {fmt(r, 'force_over_PaD')} | {note} |")


if __name__ == "__main__":
    main(sys.argv[1:])
