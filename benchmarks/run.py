"""Benchmark runner: solve named cases, print their costs, end each case with one JSON line.

    PYTHONPATH=src python benchmarks/run.py [CASE ...] [--mesh coarse|default|fine]
                                            [--linear-solver auto|pardiso|umfpack|sparsecholesky]
                                            [--threads N] [--predictor] [--no-reuse-pattern] [--quiet]
                                            [--solver-set KEY=VALUE ...]
                                            [--json-out FILE]

Cases (``benchmarks/cases.py``): ``annular`` (2D, wall speed 1e-5), ``drag`` (L/d = 24,
V sqrt(rho_s/P_a) = 1e-7, Omega = 0, from cold), ``creep`` (L/d = 24, F = 0.75 F_c, wall
speed 1e-5, cold from the annular state), ``creep-warm`` (the next force step, 0.85 F_c,
warm from the creep state; it runs ``creep`` as its set-up and reports it too, so asking for
both costs one creep solve). No case given: all four. Named only: ``drag-cold`` (the `drag`
chain's cold solve at 1e-2 alone) and ``transient-drag`` (L/d = 24, V = 1e-6, the
time-stepped route from rest to a steady force, then the steady drag solve of the same case,
two records side by side).

Each case runs in a fresh Python process, so that its peak resident memory
(``ru_maxrss``) is its own. For each case the report gives DOFs, elements, Newton iterations,
linear solves, assembly / factorization / solve / meshing seconds, total wall seconds, peak
memory, the load average (other jobs on the machine slow every timing: read them with it) and
the ratio of the solve time to one factorization of the final Jacobian. The last line for a
case is one JSON object (``case``, ``wall_s``, ``factorizations``, ``ratio_to_factorization``,
and the rest) for comparisons between commits.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import cases  # noqa: E402

FIELDS = [  # (key, label, format) of the human-readable report
    ("mesh", "mesh", "{}"), ("dofs", "DOFs", "{:d}"), ("elements", "elements", "{:d}"),
    ("newton_iterations", "Newton iterations", "{:d}"), ("factorizations", "factorizations", "{:d}"),
    ("krylov_directions_all", "GMRES directions (no new factorization)", "{:d}"),
    ("krylov_iterations_all", "GMRES iterations", "{:d}"), ("krylov_s_all", "GMRES s", "{:.2f}"),
    ("assembly_s", "assembly s", "{:.2f}"), ("factorization_s", "factorization s", "{:.2f}"),
    ("solve_s", "solve s", "{:.2f}"), ("mesh_s", "meshing s", "{:.2f}"), ("wall_s", "wall s", "{:.2f}"),
    ("peak_mb", "peak memory MB", "{:.0f}"), ("one_factorization_s", "one factorization s", "{:.2f}"),
    ("ratio_to_factorization", "ratio (wall - meshing) / one factorization", "{:.1f}"),
    ("load_average", "load average (1 min) before, after", "{}"),
]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("cases", nargs="*", metavar="CASE",
                   help=f"any of {', '.join(cases.PUBLIC + cases.EXTRA)} (default: {', '.join(cases.PUBLIC)})")
    p.add_argument("--mesh", default="default", choices=["coarse", "default", "fine"], help="mesh preset")
    p.add_argument("--linear-solver", default="auto", choices=["auto", "pardiso", "umfpack", "sparsecholesky"],
                   help="auto: pardiso if MKL is installed, else umfpack")
    p.add_argument("--threads", type=int, default=None, help="NGSolve task-manager and BLAS threads (default: all cores)")
    p.add_argument("--quiet", action="store_true", help="no Newton progress lines (stderr)")
    p.add_argument("--predictor", action="store_true",
                   help="creep cases: secant predictor between force steps (IntruderProblem.force_predictor)")
    p.add_argument("--no-reuse-pattern", action="store_true",
                   help="a new factorization every Newton step (SolverSettings.reuse_pattern = false)")
    p.add_argument("--solver-set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a [solver] setting of every case (VALUE as JSON), e.g. krylov=true; repeatable")
    p.add_argument("--json-out", default=None, help="append every case's JSON line to this file")
    p.add_argument("--worker", default=None, help=argparse.SUPPRESS)  # run one case in this process
    return p


def parse(argv=None) -> argparse.Namespace:
    p = parser()
    args = p.parse_args(argv)
    known = set(cases.CASES)
    bad = [c for c in args.cases if c not in known]
    if bad:
        p.error(f"unknown case(s) {', '.join(bad)}; choose from {', '.join(cases.PUBLIC + cases.EXTRA)}")
    args.cases = args.cases or list(cases.PUBLIC)
    return args


def plan(names: list[str]) -> list[str]:
    """The processes to start: ``creep-warm`` includes ``creep`` (its set-up)."""
    names = list(dict.fromkeys(names))
    if "creep-warm" in names and "creep" in names:
        names.remove("creep")
    return names


def report(rec: dict) -> str:
    lines = [f"== {rec['case']} =="]
    for key, label, fmt in FIELDS:
        if key in rec and rec[key] is not None:
            value = rec[key]
            lines.append(f"  {label:45s} " + (fmt.format(value) if not isinstance(value, list)
                                               else ", ".join(f"{v:.2f}" for v in value)))
    for key in ("force_over_PaD", "intruder_speed", "creep_speed_over_wall_speed", "stress_ratio_wall"):
        if key in rec:
            lines.append(f"  {key:45s} {rec[key]:.6g}")
    return "\n".join(lines)


def solver_overrides(pairs: list[str]) -> dict:
    """``["krylov=true", ...]`` as ``{"krylov": True, ...}`` (values parsed as JSON)."""
    out = {}
    for pair in pairs:
        key, _, value = pair.partition("=")
        out[key.strip()] = json.loads(value)
    return out


def worker(args) -> int:
    """Run one case here; print its report and JSON line(s) (creep-warm: two)."""
    if args.threads:
        import ngsolve

        ngsolve.SetNumThreads(args.threads)
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    extra = {"predictor": True} if args.predictor else {}
    cases.REUSE_PATTERN = not args.no_reuse_pattern
    cases.SOLVER_OVERRIDES.update(solver_overrides(args.solver_set))
    records = cases.CASES[args.worker](mesh=args.mesh, linear_solver=args.linear_solver, quiet=args.quiet, **extra)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    env = {**cases.environment(), "threads": args.threads, "process_s": time.perf_counter() - t0,
           "date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "linear_solver": args.linear_solver,
           "reuse_pattern": cases.REUSE_PATTERN, "solver_overrides": dict(cases.SOLVER_OVERRIDES)}
    load1 = os.getloadavg()[0]
    for rec in records:
        rec.update(peak_mb=peak_mb, load_average=[load0, load1], **env)
        if len(records) > 1:
            rec["peak_shared_with"] = [r["case"] for r in records if r is not rec]
        print(report(rec), flush=True)
        print(json.dumps(rec, sort_keys=True), flush=True)
    return 0


def main(argv=None) -> int:
    args = parse(argv)
    if args.worker:
        return worker(args)
    env = dict(os.environ)
    if args.threads:
        env.update(OMP_NUM_THREADS=str(args.threads), OPENBLAS_NUM_THREADS=str(args.threads))
    failed = 0
    for name in plan(args.cases):
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", name, "--mesh", args.mesh,
               "--linear-solver", args.linear_solver] + (["--threads", str(args.threads)] if args.threads else []) \
            + (["--quiet"] if args.quiet else []) + (["--predictor"] if args.predictor else []) \
            + (["--no-reuse-pattern"] if args.no_reuse_pattern else []) \
            + [f"--solver-set={kv}" for kv in args.solver_set]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, env=env)
        for line in proc.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            if args.json_out and line.startswith("{"):
                with open(args.json_out, "a") as fh:
                    fh.write(line)
        if proc.wait() != 0:
            failed += 1
            print(json.dumps({"case": name, "failed": True, "returncode": proc.returncode}), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
