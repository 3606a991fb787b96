"""Speed-up of a 16-case sweep on a 2-worker LocalCluster over a 1-worker one.

The sweep: 8 independent ladders (wall speeds) of 2 forces each on the reduced creep annulus
of ``examples/quick-sweep.toml`` (a cold solve, then one warm walk_force step per ladder).
Each configuration runs into a fresh directory; the time is that of ``run_sweep`` end to
end (cluster start-up included) and, separately, the sum of the case times: their ratio is
the mean number of cases in flight. On a machine whose cores are busy with other jobs the
case times grow with the workers (each gets a smaller CPU share) and the speed-up is lost
although the cases do run in parallel; compare ``cases_in_flight`` and the load average.

    PYTHONPATH=src python benchmarks/sweep_speedup.py [--workers 1 2] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sqlite3
import tempfile
import time
from pathlib import Path

from ngf.sweep import parse_spec, run_sweep

SPEC = {
    "sweep": {"name": "speedup", "kind": "intruder", "ladder": "force"},
    "base": {
        "force": 1.0, "wall_speed": 1e-5, "solver": {"progress": False},
        "geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "distance": 8.0, "diameter": 2.0},
        "mesh": {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3},
    },
    "axes": {"wall_speed": [1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4], "force": [1.0, 1.5]},
}


def case_seconds(out: Path) -> float:
    db = sqlite3.connect(out / "catalog.sqlite")
    try:
        return db.execute("SELECT SUM(seconds) FROM cases WHERE status = 'done'").fetchone()[0]
    finally:
        db.close()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    p.add_argument("--keep", default=None, help="keep the sweep directories here")
    args = p.parse_args()
    spec = parse_spec(SPEC)
    base = Path(args.keep or tempfile.mkdtemp(prefix="ngf-speedup-"))
    rows = []
    for n in args.workers:
        out = base / f"workers-{n}"
        load_before = os.getloadavg()
        t0 = time.perf_counter()
        summary = run_sweep(spec, out, n_workers=n, progress=False)
        wall = time.perf_counter() - t0
        assert summary["counts"]["done"] == len(spec.cases), summary
        rows.append({"workers": n, "cases": len(spec.cases), "ladders": len(spec.ladders), "wall_s": wall,
                     "case_s_sum": case_seconds(out),
                     "load_average_before": load_before, "load_average_after": os.getloadavg()})
        print(f"{n} worker(s): {len(spec.cases)} cases in {wall:.1f} s (case time summed {rows[-1]['case_s_sum']:.1f} s)",
              flush=True)
    one = next((r for r in rows if r["workers"] == 1), None)
    for r in rows:
        r["cases_in_flight"] = r["case_s_sum"] / r["wall_s"]  # mean concurrency achieved
        if one is not None:
            r["speedup"] = one["wall_s"] / r["wall_s"]
    report = {"rows": rows, "cpu_count": os.cpu_count(), "load_average_after": os.getloadavg(),
              "platform": platform.platform()}
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
