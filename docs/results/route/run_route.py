"""The paper's route of ``ngf reproduce --full`` (``ngf.studies.paper_route``), run on its own.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/route/run_route.py OUT [--sizes 017 coarse]
                                                                        [--no-creep] [--transient uniform]
                                                                        [--retry-failed]

Runs (or resumes, from ``OUT/cases``) the granular disc's drag chains on the paper geometry,
its creep family and the named time-stepped cases in this process, then writes
``OUT/route.json`` and ``OUT/route.md`` (the report's section). The rigid-disc reference is
ngf's committed quick run (``docs/results/quick/summary.json``: the coarse L/d = 24 chain and
its creep slope), the same engine and mesh.
"""
import argparse
import json
import time
from pathlib import Path

from ngf.model import Material
from ngf.results import atomic_write_text
from ngf.studies.creep import PAPER_CREEP_SLOPE
from ngf.studies.paper_route import paper_route, route_figure, route_report

QUICK = Path(__file__).resolve().parents[1] / "quick" / "summary.json"

p = argparse.ArgumentParser()
p.add_argument("out")
p.add_argument("--sizes", nargs="+", default=["017"])
p.add_argument("--no-creep", action="store_true")
p.add_argument("--transient", nargs="*", default=[])
p.add_argument("--retry-failed", action="store_true", help="run again the points the catalog records as failed")
args = p.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
t0 = time.time()


def log(msg):
    print(f"[{time.time() - t0:7.0f} s] {msg}", flush=True)


quick = json.loads(QUICK.read_text())
rigid = quick["fig_2"]["cases"]["L24-coarse"]
route = paper_route(out, log, {"serial": True, "retry_failed": args.retry_failed}, sizes=tuple(args.sizes), creep=not args.no_creep,
                    transient=tuple(args.transient))
route_figure(out, route, rigid, Material().mu_s)
atomic_write_text(out / "route.json", json.dumps(route, indent=1))
steady = dict(zip(rigid["speed"], rigid["force_over_PaD"])).get(1e-6)
atomic_write_text(out / "route.md", "\n".join(route_report(route, rigid, steady, PAPER_CREEP_SLOPE,
                                                           quick.get("creep_slope"), mode="full")))
log(f"done: {out / 'route.md'}")
