"""The granular disc (0.17 d, paper geometry) creeping at the paper's absolute force.

Hypothesis: ngf's creep slope (1.733e-3 at 0.75 of its own F_c = 2.9856) is above the paper's
1.3e-3 because the creep speed is steep in F (V_c rises 14-fold from 0.75 to 0.95 F_c) and
ngf's F_c is 2.6 % above the paper's 2.91: at the paper's own force, 0.75 x 2.91 = 2.1825
P_a D, the slope is near 1.3e-3 (an exponential interpolation of the family's two forces
gives about 1.35e-3). Refuted if the measured slope at F = 2.1825 is not within 15 % of 1.3e-3.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/route/paper_force_creep.py OUT

The family (wall speeds 1e-6, 1e-5, 1e-4 at F = 2.1825) on the sweep engine, in this process;
``OUT/paper_force_creep.json`` holds its summary.
"""
import json
import sys
import time
from pathlib import Path

from ngf.results import atomic_write_text
from ngf.studies.creep import summarize
from ngf.studies.drag import PAPER_CRITICAL_FORCE
from ngf.studies.engine import creep_unit, finished, run_units
from ngf.studies.paper_route import CREEP_RATIO, CREEP_WALL_SPEED, granular_run

out = Path(sys.argv[1])
t0 = time.time()


def log(msg):
    print(f"[{time.time() - t0:7.0f} s] {msg}", flush=True)


force = CREEP_RATIO * PAPER_CRITICAL_FORCE
run = granular_run("017", force=force, wall_speed=CREEP_WALL_SPEED)
unit = creep_unit("creep-granular-017-paper-force", run, [], [1e-6, 1e-4], PAPER_CRITICAL_FORCE)
run_units([] if finished(out, unit) else [unit], out, {"serial": True}, log)
family = summarize(out / "cases" / unit.name, force, CREEP_WALL_SPEED, [], [1e-6, 1e-4])
atomic_write_text(out / "paper_force_creep.json", json.dumps(family, indent=1))
log(f"creep slope at F = {force:.4f}: {family['creep_slope']:.4e} (paper 1.3e-3)")
