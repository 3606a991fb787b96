"""The Q1/P0 element against the 1D solver, its time-stepped route and P2/P1 (docs/results/q1/).

    cd /work/wt2 && OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/run_q1.py annular q1 0.2 3.0 [variant]
    ... run_q1.py transient q1 0.2 3.0
    ... run_q1.py drag ELEMENT h V1 V2 ... [start=V0] [interior=filled|material]
        (steady chain from V = 1e-2 down to V1, V2, ...; material: the granular disc)

Reduced geometry: ``R_i = 10``, ``R_o = 30`` (annulus, wall speed 1e-5, ``A = 1.8``, grading
0.25); the drag on ``L = 8``, filled disc, intruder size ``h``, wall ``h/0.3 * 0.5``, outer
``h/0.3 * 3`` (grading 0.3). Each run appends one JSON line to ``raw.jsonl`` here.

``variant`` (annular, q1 only; for the diagnosis of the steady/time-stepped gap, not options of
ngf): ``new`` (default: ngf's Q1 law, deviatoric flow rule and the ring's balance as the
pressure level), ``old`` (the previous branch's: ``D`` in the flow rule, ``mean_outer P = 1``
read through skeleton integrals), ``dev`` (deviatoric, skeleton mean), ``ring`` (``D``, ring).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
RAW = HERE / "raw.jsonl"
SMALL = {"inner_radius": 10.0, "outer_radius": 30.0}
W = 1e-5


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def _commit():
    import subprocess

    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def _append(row):
    row = {**row, "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "commit": _commit()}
    with open(RAW, "a") as fh:
        fh.write(json.dumps(row) + "\n")
    print(json.dumps(row), flush=True)


def _variant(name):
    """Patch the Q1 element to one of the diagnosis variants (module docstring)."""
    from ngf.fem import elements, forms

    if name == "new":
        return
    deviatoric, ring = {"old": (False, False), "dev": (True, False), "ring": (False, True)}[name]
    elements.Element.deviatoric = property(lambda self: deviatoric and self.name == "q1")
    if not ring:
        from ngsolve import ds

        def skeleton_mean(self, law, u, P, G, q, lam, nu, velocity_space, outer_length, start=False, region=None):
            return ((lam * q + (P - 1) * nu) / outer_length) * ds("outer", skeleton=True)

        elements.Element.pressure_level = skeleton_mean
    assert forms  # the law reads Element.deviatoric through the discretization


def _annular_run(element, wall, outer):
    from ngf import api

    return api.annular_run(W, 1.8, 2, "coarse", geometry=SMALL, element=element,
                           mesh_settings={"wall_size": wall, "outer_size": outer, "grading": 0.25, "curve_order": 3},
                           solver={"progress": True})


def annular(element, wall, outer, variant="new"):
    from ngf import axisym
    from ngf.fem.annular import solve_annular_2d
    from ngf.fem.elements import pressure_oscillation

    _variant(variant)
    run = _annular_run(element, float(wall), float(outer))
    t0 = time.perf_counter()
    sol = solve_annular_2d(run, log=_log)
    p = sol.radial_profile(401)
    ref = axisym.solve_axisymmetric(W, run.material, SMALL["inner_radius"], SMALL["outer_radius"])
    dv = np.abs(p["v_over_wall_speed"] - ref.velocity_over_wall_speed(p["r"]))
    P = sol.pressure.vec.FV().NumPy()
    _append({"case": "annular", "element": element, "variant": variant, "wall_size": float(wall),
             "outer_size": float(outer), "elements": sol.mesh.ne, "dofs": sol.state.space.ndof,
             "mu_w": sol.wall_torque_stress_ratio(), "mu_w_1d": ref.mu_wall, "max_dv_over_W": float(dv.max()),
             "max_dv_at_r": float(p["r"][int(np.argmax(dv))]), "pressure_range": [float(P.min()), float(P.max())],
             "newton_iterations": sol.record.iterations, "pressure_oscillation": pressure_oscillation(sol.pressure),
             "seconds": time.perf_counter() - t0})


def transient(element, wall, outer):
    from ngf.fem.elements import pressure_oscillation
    from ngf.fem.histories import annular_history
    from ngf.transient_api import transient_annular_run

    run = transient_annular_run(_annular_run(element, float(wall), float(outer)), duration=1e3 / W,
                                stepping={"steady_tolerance": 1e-6})
    t0 = time.perf_counter()
    out = annular_history(run, log=_log)
    rows = out.stepper.history.rows
    P = out.cell.pressure.vec.FV().NumPy()
    _append({"case": "transient-annular", "element": element, "wall_size": float(wall), "outer_size": float(outer),
             "elements": out.cell.mesh.ne, "dofs": out.cell.space.ndof, "mu_w": rows[-1]["stress_ratio_wall"],
             "mu_w_history_last5": [r["stress_ratio_wall"] for r in rows[-5:]],
             "time": rows[-1]["time"], "steps": len(rows), "ended": out.phases["shear"]["ended"],
             "pressure_range": [float(P.min()), float(P.max())],
             "pressure_oscillation": pressure_oscillation(out.cell.pressure), "seconds": time.perf_counter() - t0})


def _drag_mesh(h, curve=3):
    return {"intruder_size": h, "wall_size": 0.5 * h / 0.3, "outer_size": 3.0 * h / 0.3, "grading": 0.3,
            "curve_order": curve}


def interior_at(size):
    """Mesh a granular disc's interior at ``size`` from now on (Netgen's face size then meshes
    the ring at that size too): ngf's ``intruder_mesh`` patched where ``IntruderProblem`` reads it."""
    from ngf.fem import intruder as intruder_module

    mesh_of = intruder_module.intruder_mesh
    intruder_module.intruder_mesh = lambda *a, **k: mesh_of(*a, **{**k, "interior_size": float(size)})


def granular_problem(element, ring, interior=None, log=_log):
    """The reduced cell's granular disc (``intruder_fluidity = material``) on ``_drag_mesh(ring)``,
    its interior at ``interior`` (default: the ring's size), at ``V = 1e-2``, speed scale 1e-2."""
    from ngf import api
    from ngf.fem.intruder import IntruderProblem

    if interior is not None:
        interior_at(interior)
    run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=_drag_mesh(ring), geometry={**SMALL, "diameter": 2.0},
                           element=element, intruder_fluidity="material", solver={"progress": True})
    pb = IntruderProblem(run, speed_scale=1e-2, log=log)
    pb.set_speed(1e-2)
    return pb


def experiment(row, solve, element, ring, interior=None):
    """One granular-disc experiment of docs/results/q1 (README (7)): the problem of
    :func:`granular_problem`, then ``solve(pb, row)``, which fills ``row`` as it goes; a
    ``ConvergenceError`` is recorded, not raised. Prints ``row`` as one JSON line with the
    factorizations of all solves (failed ones included, ``newton.TOTALS``) and the seconds."""
    from ngf.errors import ConvergenceError
    from ngf.fem import newton

    t0 = time.perf_counter()
    pb = granular_problem(element, ring, interior)
    row = {**row, "element": element, "ring": ring, "interior": interior, "elements": pb.mesh.ne}
    try:
        solve(pb, row)
        row["converged"] = True
    except ConvergenceError as exc:
        row.update(converged=False, error=str(exc)[:200])
    row.update(factorizations_all=newton.TOTALS["factorizations"], seconds=time.perf_counter() - t0)
    print(json.dumps(row), flush=True)


def _disc_motion(pb):
    """How far a granular disc's ring and interior depart from the rigid translation ``V``:
    the RMS tangential slip ``u - V`` on the ring and the RMS of ``u - V`` over the disc, both
    over ``|V|`` (0 for a disc that moves rigidly)."""
    from ngsolve import InnerProduct, Integrate, specialcf

    from ngf.fem.intruder import SPEED

    m, u, Vs = pb.mesh, pb.velocity, float(pb.state.components[SPEED].vec[0])
    V = Vs * pb.load_direction
    n, s = specialcf.normal(2), u - V
    t = s - InnerProduct(s, n) * n
    ring = Integrate(InnerProduct(t, t), m, definedon=m.Boundaries("intruder"), order=6) / pb.intruder_length
    disc = Integrate(InnerProduct(s, s), m, definedon=m.Materials("intruder"), order=6) / pb.disc_area
    return {"ring_slip_rms_over_V": float(np.sqrt(ring)) / abs(Vs), "disc_rms_over_V": float(np.sqrt(disc)) / abs(Vs)}


def _bed_power_near_ring(pb, widths=(0.25, 0.5, 1.0, 2.0)):
    """The bed's stress power within ``w`` d of the ring, for each ``w`` (the integrand of
    ``intruder_probes.dissipation``, cut off by the distance from the ring): where in the
    bed a difference of the drag's work sits."""
    from ngsolve import IfPos, Integrate, div, sqrt, x, y

    from ngf.fem.intruder import U

    law, m, W = pb.law(), pb.mesh, pb.speed_scale
    u, P, G = pb.velocity, pb.pressure, pb.scaled_fluidity
    density = W * (2 * law.viscosity(u, P, G) * law.rate_product(u, u) - P * div(u))
    cx, cy = pb.centre
    dist = sqrt((x - cx) ** 2 + (y - cy) ** 2) - pb.run.geometry.diameter / 2
    order = 2 * pb.space.components[U].globalorder
    return {f"bed_within_{w:g}d": float(Integrate(IfPos(w - dist, density, 0), m, order=order,
                                                   definedon=m.Materials("granular"))) for w in widths}


def drag(element, h, *speeds):
    """``speeds``: the speeds to record, after ``cold_drag_solve`` at 1e-2; optional
    ``start=V0`` (the cold solve at the speed ``V0`` instead, then the speed walk to 1e-2 and
    on). ``start=stokes`` is accepted and changes nothing: the frozen-fluidity Stokes step it
    used to add here after the translation start is, since issue 15, step 2 of ngf's
    ``cold_drag_solve`` (``intruder_paths.frozen_stokes_start``); rows of raw.jsonl from
    before that commit with ``"start": "translation"`` are the old cold start, rows from
    after it are ``"start": "cold_drag_solve"`` (or ``V0``). ``curve=1`` (P2 only): straight
    boundary edges, the ring a polygon as Q1's is (default 3, ngf's curved boundaries); rows
    without ``curve_order`` are at 3. ``interior_h=H``: the granular disc's interior meshed at
    ``H`` (default: ngf's, the ring's size). Granular-disc rows carry the stress power of the
    bed and of the disc (``intruder_probes.dissipation``), from 2026-12-22 on."""
    from ngf import api
    from ngf.fem import intruder_probes as probes
    from ngf.fem.elements import pressure_oscillation
    from ngf.fem.intruder import P_IN, IntruderProblem
    from ngf.fem.intruder_paths import cold_drag_solve, walk_speed

    h = float(h)
    options = dict(s.split("=", 1) for s in speeds if "=" in s)
    start = options.get("start", "cold_drag_solve")
    start = "cold_drag_solve" if start == "stokes" else start
    interior = options.get("interior", "filled")
    curve = int(options.get("curve", 3))
    interior_h = options.get("interior_h")  # the disc's interior size, if not ngf's (the ring's size)
    if interior_h is not None:
        interior_at(interior_h)
    speeds = [float(s) for s in speeds if "=" not in s]
    run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=_drag_mesh(h, curve), geometry={**SMALL, "diameter": 2.0},
                           element=element, intruder_fluidity=interior, solver={"progress": True})
    t0 = time.perf_counter()
    pb = IntruderProblem(run, speed_scale=1e-2, log=_log)
    first = 1e-2
    if start != "cold_drag_solve":
        first = float(start)
    pb.set_speed(first)
    cold_drag_solve(pb)
    for v in speeds:
        if v != first:
            walk_speed(pb, v)
        f = probes.forces(pb)
        _append({"case": "drag", "element": element, "interior": interior, "intruder_size": h, "speed": v, "start": start,
                 **({"curve_order": curve} if curve != 3 else {}),
                 **({"interior_size": float(interior_h)} if interior_h is not None else {}), "elements": pb.mesh.ne,
                 "dofs": pb.space.ndof, "force": f["multiplier"], "force_checks": f, **probes.extremes(pb),
                 "pressure_oscillation": pressure_oscillation(pb.state.components[1], "granular"),
                 **({"dissipation": probes.dissipation(pb),
                     "disc_pressure_oscillation": pressure_oscillation(pb.state.components[P_IN], "intruder"),
                     **_disc_motion(pb), **_bed_power_near_ring(pb)}
                    if interior == "material" else {}),
                 "newton_iterations": pb.record.iterations, "factorizations": pb.record.factorizations, "seconds": time.perf_counter() - t0})


if __name__ == "__main__":
    {"annular": annular, "transient": transient, "drag": drag}[sys.argv[1]](*sys.argv[2:])
