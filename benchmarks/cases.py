"""The named benchmark cases of ``benchmarks/run.py``: each solves one problem and returns
its measurements as a flat dict.

Every case reports the Newton record of the solve it times (iterations, factorizations,
assembly / factorization / solve seconds), the meshing seconds, the wall seconds, and
``one_factorization_s``: one extra factorization of the Jacobian at the converged state,
timed after the solve (the floor: a direct steady solve can not cost less than that).
``ratio_to_factorization`` is ``(wall_s - mesh_s) / one_factorization_s``: the solve, from
the mesh to the converged state, in units of that floor. Meshing is excluded (it is not
a solver cost and is reported separately).
"""

from __future__ import annotations

import os
import sys
import time

# F_c/(P_a D): the drag force at V sqrt(rho_s/P_a) = 1e-7, Omega = 0, L/d = 24, measured per
# mesh preset (docs/intruder.md, Fig. 2 table; computing it costs ~25 min, so it is a constant
# here, not recomputed). default: 0.1 d on the intruder since 2026-12-14 (2.4168 at the old
# 0.2 d); fine: 0.07 d on the intruder (2.4247 at the old 0.17 d).
CRITICAL_FORCE = {"coarse": 2.4138, "default": 2.4298, "fine": 2.4351}
CREEP_RATIO = 0.75  # F/F_c of the `creep` case
WARM_RATIO = 0.85  # F/F_c of `creep-warm`: the next step of the quick-mode force ladder
WALL_SPEED = 1e-5  # Omega R_i sqrt(rho_s/P_a) of `annular`, `creep`, `creep-warm`
DRAG_SPEED = 1e-7  # V sqrt(rho_s/P_a) of `drag`
DRAG_COLD_SPEED = 1e-2  # of `drag-cold`: the speed of the chain's cold solve
L_OVER_D = 24.0
REUSE_PATTERN = True  # SolverSettings.reuse_pattern of every case (run.py --no-reuse-pattern)
SOLVER_OVERRIDES: dict = {}  # further [solver] settings of every case (run.py --solver-set KEY=VALUE)


def solver(linear_solver: str) -> dict:
    """The ``[solver]`` section of every case's run."""
    return {"linear_solver": linear_solver, "reuse_pattern": REUSE_PATTERN, **SOLVER_OVERRIDES}


def _log(quiet: bool):
    if quiet:
        return lambda msg: None
    return lambda msg: print(msg, file=sys.stderr, flush=True)


def one_factorization(form, state, freedofs, linear_solver: str) -> float:
    """Seconds of one factorization of the Jacobian of ``form`` at ``state`` (assembled first,
    not timed): the floor of a direct steady solve."""
    from ngsolve import TaskManager

    from ngf.fem.newton import linear_solver as resolve

    with TaskManager():
        form.AssembleLinearization(state.vec)
        t0 = time.perf_counter()
        inv = form.mat.Inverse(freedofs, inverse=resolve(linear_solver))
        seconds = time.perf_counter() - t0
    del inv
    return seconds


def reset_totals() -> None:
    """Zero the process-wide Newton counters (failed attempts included) before a timed solve."""
    from ngf.fem.newton import TOTALS

    for k in TOTALS:
        TOTALS[k] = 0 if isinstance(TOTALS[k], int) else 0.0


def _totals() -> dict:
    from ngf.fem.newton import TOTALS

    return {"factorizations_all": TOTALS["factorizations"], "assemblies_all": TOTALS["assemblies"],
            "factorization_s_all": TOTALS["factorization"], "assembly_s_all": TOTALS["assembly"],
            "solve_s_all": TOTALS["solve"], "pattern_reuses_all": TOTALS["pattern_reuses"],
            "krylov_directions_all": TOTALS.get("krylov_directions", 0),
            "krylov_iterations_all": TOTALS.get("krylov_iterations", 0), "krylov_s_all": TOTALS.get("krylov", 0.0)}


def _record(rec, wall_s: float, mesh_s: float, floor_s: float, dofs: int, elements: int) -> dict:
    """``factorizations`` etc. count every Newton step taken, failed continuation attempts
    included (``*_all`` of ``ngf.fem.newton.TOTALS``); ``*_converged`` are the steps of the
    converged path only (the solve's NewtonRecord, what result.json reports)."""
    solve_s = wall_s - mesh_s
    t = _totals()
    return {
        "dofs": dofs, "elements": elements,
        **t, "factorizations_converged": rec.factorizations, "newton_iterations_converged": rec.iterations,
        "factorizations": t["factorizations_all"], "linear_solves": t["factorizations_all"],
        # a Newton step is one factorization, or one GMRES direction on an earlier one (solver.krylov)
        "newton_iterations": t["factorizations_all"] + t["krylov_directions_all"],
        "assembly_s": t["assembly_s_all"], "factorization_s": t["factorization_s_all"], "solve_s": t["solve_s_all"],
        "mesh_s": mesh_s, "wall_s": wall_s,
        "one_factorization_s": floor_s, "ratio_to_factorization": solve_s / floor_s,
        "factorization_s_per_factorization": t["factorization_s_all"] / max(t["factorizations_all"], 1),
    }


def annular(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False) -> list[dict]:
    """2D annular shear, no intruder, wall speed 1e-5, from the 1D solution."""
    from ngf.api import annular_run

    run = annular_run(wall_speed=WALL_SPEED, dim=2, mesh=mesh, solver=solver(linear_solver))
    return _annular_case(run, "annular", mesh, linear_solver, quiet)


def _annular_case(run, case: str, mesh: str, linear_solver: str, quiet: bool) -> list[dict]:
    from ngf.fem.annular import _residual_form, solve_annular_2d

    reset_totals()
    t0 = time.perf_counter()
    sol = solve_annular_2d(run, log=_log(quiet))
    wall = time.perf_counter() - t0
    space = sol.state.space
    floor = one_factorization(_residual_form(space, sol.law), sol.state, space.FreeDofs(), linear_solver)
    out = _record(sol.record, wall, sol.timings["mesh"], floor, space.ndof, sol.mesh.ne)
    out.update(case=case, mesh=mesh, stress_ratio_wall=sol.wall_torque_stress_ratio())
    return [out]


def _intruder_outputs(pb) -> dict:
    from ngf.fem import intruder_probes as probes
    return {"intruder_speed": probes.intruder_speed(pb), "force_over_PaD": probes.forces(pb)["multiplier"],
            "L_over_d": pb.run.geometry.distance, "wall_speed": pb.run.wall_speed}


def drag(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False) -> list[dict]:
    """Drag, wall at rest: V sqrt(rho_s/P_a) = 1e-7, L/d = 24, from cold (the designed path:
    solve at 1e-2, walk the speed down)."""
    from ngf.api import intruder_run

    run = intruder_run(L=L_OVER_D, speed=DRAG_SPEED, wall_speed=0.0, mesh=mesh,
                       solver=solver(linear_solver))
    return [_steady_drag(run, "drag", mesh, linear_solver, quiet)]


def drag_cold(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False) -> list[dict]:
    """The first point of the `drag` chain alone: the cold drag solve at V sqrt(rho_s/P_a) =
    1e-2, L/d = 24, wall at rest (``intruder_paths.cold_drag_solve``: Stokes start, the
    pressure coupling, the fluidity floor 1e-3 -> 1e-4, the stress-ratio cap released)."""
    from ngf.api import intruder_run

    run = intruder_run(L=L_OVER_D, speed=DRAG_COLD_SPEED, wall_speed=0.0, mesh=mesh, solver=solver(linear_solver))
    return [_steady_drag(run, "drag-cold", mesh, linear_solver, quiet)]


def _steady_drag(run, case: str, mesh: str, linear_solver: str, quiet: bool) -> dict:
    """The record of the steady drag solve of ``run`` (cold at 1e-2, speed walked down)."""
    from ngf.api import _intruder_problem

    reset_totals()
    t0 = time.perf_counter()
    pb = _intruder_problem(run, _log(quiet))
    wall = time.perf_counter() - t0
    floor = one_factorization(pb.form(), pb.state, pb.space.FreeDofs(), linear_solver)
    out = _record(pb.record, wall, pb.timings["mesh"], floor, pb.space.ndof, pb.mesh.ne)
    out.update(case=case, mesh=mesh, speed=run.speed, **_intruder_outputs(pb))
    return out


def _creep_problem(mesh: str, linear_solver: str, quiet: bool, run_overrides: dict | None = None):
    from ngf.api import intruder_run

    force = CREEP_RATIO * CRITICAL_FORCE[mesh]
    run = intruder_run(L=L_OVER_D, force=force, wall_speed=WALL_SPEED, mesh=mesh,
                       solver=solver(linear_solver), **(run_overrides or {}))
    return run


def creep(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False, _keep: list | None = None,
          predictor: bool = False) -> list[dict]:
    """Creep: L/d = 24, F = 0.75 F_c, wall speed 1e-5, cold (1D annular state, Stokes start,
    F = 0, force steps: ``intruder_paths.cold_creep_solve``)."""
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.intruder_paths import cold_creep_solve

    run = _creep_problem(mesh, linear_solver, quiet)
    reset_totals()
    t0 = time.perf_counter()
    pb = IntruderProblem(run, speed_scale=run.wall_speed, log=_log(quiet), force_predictor=predictor)
    cold_creep_solve(pb, run.force)
    wall = time.perf_counter() - t0
    floor = one_factorization(pb.form(), pb.state, pb.space.FreeDofs(), linear_solver)
    out = _record(pb.record, wall, pb.timings["mesh"], floor, pb.space.ndof, pb.mesh.ne)
    out.update(case="creep", mesh=mesh, force_ratio=CREEP_RATIO, critical_force_over_PaD=CRITICAL_FORCE[mesh],
               creep_speed_over_wall_speed=probes.intruder_speed(pb) / WALL_SPEED, predictor=predictor,
               **_intruder_outputs(pb))
    if _keep is not None:
        _keep.append(pb)
    return [out]


def creep_warm(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False,
               predictor: bool = False) -> list[dict]:
    """The next force step, warm: from the converged `creep` state (0.75 F_c) to 0.85 F_c by
    ``walk_force``. The `creep` solve is the set-up and is reported as its own record first
    (so one process measures both; its peak memory is the shared one)."""
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder_paths import walk_force
    from ngf.fem.newton import NewtonRecord

    keep: list = []
    records = creep(mesh, linear_solver, quiet, _keep=keep, predictor=predictor)
    pb = keep[0]
    pb.record = NewtonRecord()  # count the warm step alone
    force = WARM_RATIO * CRITICAL_FORCE[mesh]
    reset_totals()
    t0 = time.perf_counter()
    walk_force(pb, force)
    wall = time.perf_counter() - t0
    floor = one_factorization(pb.form(), pb.state, pb.space.FreeDofs(), linear_solver)
    out = _record(pb.record, wall, 0.0, floor, pb.space.ndof, pb.mesh.ne)
    out.update(case="creep-warm", mesh=mesh, force_ratio=WARM_RATIO, from_force_ratio=CREEP_RATIO,
               critical_force_over_PaD=CRITICAL_FORCE[mesh],
               creep_speed_over_wall_speed=probes.intruder_speed(pb) / WALL_SPEED, predictor=predictor,
               **_intruder_outputs(pb))
    return records + [out]


def tiny(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False) -> list[dict]:
    """A seconds-long 2D annular case (R_i = 10, R_o = 16, coarse mesh): the runner's contract
    in the tests, not a benchmark."""
    from ngf.api import annular_run

    run = annular_run(wall_speed=WALL_SPEED, dim=2, geometry={"inner_radius": 10.0, "outer_radius": 16.0},
                      mesh_settings={"wall_size": 0.8, "outer_size": 3.0},
                      solver=solver(linear_solver))
    return _annular_case(run, "tiny", "tiny", linear_solver, quiet)


TRANSIENT_DRAG_SPEED = 1e-6  # V sqrt(rho_s/P_a) of `transient-drag` and its steady twin


def transient_drag(mesh: str = "default", linear_solver: str = "auto", quiet: bool = False) -> list[dict]:
    """The paper's route against ngf's steady one on the same engine: drag at V = 1e-6,
    L/d = 24, time-stepped from the uniform state until the force is steady (``ngf transient
    intruder``, default stepping), then the steady drag solve of the same case (cold at 1e-2,
    speed walked down). Two records: ``transient-drag`` and ``steady-drag``."""
    from ngf.api import intruder_run
    from ngf.fem.histories import intruder_history
    from ngf.transient_api import transient_intruder_run

    run = intruder_run(L=L_OVER_D, speed=TRANSIENT_DRAG_SPEED, wall_speed=0.0, mesh=mesh, solver=solver(linear_solver))
    reset_totals()
    t0 = time.perf_counter()
    out = intruder_history(transient_intruder_run(run, travel=0.1), log=_log(quiet))
    wall = time.perf_counter() - t0
    pb = out.cell
    rec = _record(out.stepper.record, wall, pb.timings["mesh"], float("nan"), pb.space.ndof, pb.mesh.ne)
    rows = out.stepper.history.rows
    rec.update(case="transient-drag", mesh=mesh, speed=TRANSIENT_DRAG_SPEED, steps=len(rows),
               force_over_PaD=rows[-1]["force_over_PaD"], travel_over_d=rows[-1]["travel_over_d"],
               ended=out.phases["drag"]["ended"])
    srec = _steady_drag(run, "steady-drag", mesh, linear_solver, quiet)
    rec["one_factorization_s"] = srec["one_factorization_s"]  # the same mesh and unknowns: the same floor
    rec["ratio_to_factorization"] = (rec["wall_s"] - rec["mesh_s"]) / srec["one_factorization_s"]
    rec["force_over_steady"] = rec["force_over_PaD"] / srec["force_over_PaD"] - 1
    return [rec, srec]


CASES = {"annular": annular, "drag": drag, "creep": creep, "creep-warm": creep_warm, "tiny": tiny,
         "transient-drag": transient_drag, "drag-cold": drag_cold}
PUBLIC = ("annular", "drag", "creep", "creep-warm")  # the default set; `tiny` is for the tests
EXTRA = ("transient-drag", "drag-cold")  # run when named (transient-drag solves its case twice)


def environment() -> dict:
    import platform

    import ngsolve

    return {"ngsolve": ngsolve.__version__, "cpu_count": os.cpu_count(), "platform": platform.platform(),
            "threads": int(os.environ.get("NGF_BENCH_THREADS", "0")) or None}
