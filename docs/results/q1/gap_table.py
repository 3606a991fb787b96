"""Where Q1's extra drag on the granular disc goes: the table of README (7) from raw.jsonl
(and the variants' jumps/jumps.jsonl, deviator/deviator.jsonl), the rows that carry the bed's
power by distance from the ring.

    python docs/results/q1/gap_table.py [SPEED]     (default 1e-3)

Powers in units of 1e-3 (normalized: P_a d^2 sqrt(P_a/rho_s) per unit depth)."""
import json
import sys
from pathlib import Path

HERE = Path(__file__).parent
speed = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-3
rows = {}
for path in (HERE / "raw.jsonl", HERE / "jumps" / "jumps.jsonl", HERE / "deviator" / "deviator.jsonl"):
    if path.exists():
        for line in path.read_text().splitlines():
            r = json.loads(line)
            if "bed_within_2d" in r and r["speed"] == speed and "interior_size" not in r:
                variant = f"jump beta {r['jump_beta']:g}" if "jump_beta" in r else r.get("deviator", "")
                variant = "in-plane deviator" if variant == "in-plane" else variant
                rows[(r["element"], r["intruder_size"], variant)] = r  # the last row of a case
print(f"V = {speed:g}; powers x 1e3")
print("| element, h (d), variant | F | bed | disc | bed < 0.5 d | bed 0.5-2 d | bed > 2 d | ring slip / V | disc RMS (u - V) / V | disc P oscillation (RMS / range) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (el, h, variant), r in sorted(rows.items(), key=lambda kv: (-kv[0][1], kv[0][0] == "q1", kv[0][2])):
    d = r["dissipation"]
    near, mid = r["bed_within_0.5d"], r["bed_within_2d"] - r["bed_within_0.5d"]
    far = d["granular"] - r["bed_within_2d"]
    osc = r["disc_pressure_oscillation"]["rms_over_range"]
    print(f"| {el} {h:g}{f', {variant}' if variant else ''} | {r['force']:.5f} | {1e3 * d['granular']:.4f} | {1e3 * d['intruder']:.4f} | "
          f"{1e3 * near:.4f} | {1e3 * mid:.4f} | {1e3 * far:.4f} | {r['ring_slip_rms_over_V']:.4f} | "
          f"{r['disc_rms_over_V']:.4f} | {'-' if osc != osc else f'{100 * osc:.1f} %'} |")
