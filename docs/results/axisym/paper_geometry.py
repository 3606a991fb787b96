"""The axisymmetric cell without gravity against the 1D annular solver, on the paper's geometry.

Runs, for each mesh, exactly

    ngf annular --dim axisym --H 4 --gravity off --wall-speed 1e-5 --A 1.8 --mesh M [--wall-size S] --out DIR

(R_i = 60 d, R_o = 180 d, the defaults) and writes ``paper_geometry.md`` beside this file:
max |v_theta - v_1D| / (Omega R_i) over the radius at mid-height, ``mu_w`` from the torque
against the 1D ``mu_w``, and the torque balance between the two cylinders.

    PYTHONPATH=src OMP_NUM_THREADS=1 python docs/results/axisym/paper_geometry.py OUT_DIR
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

CASES = [("coarse", []), ("default", []), ("fine", []), ("fine", ["--wall-size", "0.05"]),
         ("fine", ["--outer-size", "1.0"])]
HERE = Path(__file__).parent


def main(out: Path) -> None:
    rows = []
    for mesh, overrides in CASES:
        name = "".join([mesh, *overrides]).replace("--", "-")
        argv = ["ngf", "annular", "--dim", "axisym", "--H", "4", "--gravity", "off", "--wall-speed", "1e-5",
                "--A", "1.8", "--mesh", mesh, *overrides,
                "--out", str(out / name), "--overwrite", "--quiet"]
        subprocess.run([sys.executable, "-m", "ngf.cli", *argv[1:]], check=True)
        res = json.loads((out / name / "result.json").read_text())
        rows.append((" ".join(argv[:-4] + ["--out", f"out/{name}"]), res))
    lines = ["# Axisymmetric cell (gravity off) against the 1D annular solver, paper geometry", "",
             "R_i = 60 d, R_o = 180 d, H = 4 d, A = 1.8, Omega R_i sqrt(rho_s/P_a) = 1e-5, frictionless top and bottom.",
             "Made by `docs/results/axisym/paper_geometry.py` (each row's command below).", "",
             "| mesh | wall size [d] | outer size [d] | elements | DOFs | Newton | max abs(v - v_1D)/(Omega R_i) | mu_w (torque) | mu_w 1D "
             "| mu_w - mu_w 1D | outer/inner torque - 1 | time [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for argv, r in rows:
        m = r["config"]["mesh"]
        lines.append(f"| {r['config']['mesh_preset'] or 'custom'} | {m['wall_size']:g} | {m['outer_size']:g} | {r['elements']} | {r['dofs']} | "
                     f"{r['newton_iterations']} | {r['max_velocity_difference_to_1d']:.2e} | "
                     f"{r['stress_ratio_wall']:.7f} | {r['stress_ratio_wall_1d']:.7f} | "
                     f"{r['stress_ratio_wall'] - r['stress_ratio_wall_1d']:+.2e} | "
                     f"{r['outer_to_inner_torque'] - 1:+.1e} | {r['timings']['total']:.1f} |")
    lines += ["", "The wall size sets mu_w (the yielded layer at the wall is ~0.25 d thick); the velocity error",
              "of the presets comes from the far field's large elements (outer size 3-4 d where v/(Omega R_i) is",
              "still ~1e-2): the last row, outer size 1 d, has it 8x smaller. Issue 18's bar (velocity 1e-3 of the",
              "wall speed, mu_w 1e-4) is met by every row but the coarse preset's mu_w. The torque balance is at the",
              "Newton tolerance (scaled residual 1e-9): round-off where the last step overshot it by decades.", "", "Commands:", ""] + [f"    {argv}" for argv, _ in rows] + [""]
    (HERE / "paper_geometry.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "out/axisym-paper"))
