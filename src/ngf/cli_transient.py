"""``ngf transient annular|intruder``: the time-stepped route on the command line (thin:
parses, calls :mod:`ngf.transient_api`, prints). Exit codes as for every ``ngf`` command."""

from __future__ import annotations

from .cli_args import add_element, add_material_cell, element_section, given, material_cell_sections

INTERIORS = {"hole": "neumann", "filled": "filled", "material": "material"}  # --intruder-interior -> the steady variants


def _restart(p) -> None:
    p.add_argument("--restart", action="store_true", help="ignore the checkpoint in OUT/checkpoint: start from t = 0")


def add_parser(sub, output_args, intruder_common) -> None:
    t = sub.add_parser("transient", help="time-stepped elasto-viscoplastic route (the paper's): annular or intruder")
    kinds = t.add_subparsers(dest="transient_kind", required=True)
    a = kinds.add_parser("annular", help="annular shear from rest: the wall starts at t = 0")
    a.add_argument("--wall-speed", type=float, default=1e-5, help="Omega R_i sqrt(rho_s/P_a), in (0, 1]")
    a.add_argument("--duration", type=float, default=None, help="t sqrt(P_a/rho_s)/d (default 1e3/wall speed)")
    a.add_argument("--mesh", default="default", help="mesh preset: coarse, default, fine")
    add_material_cell(a)
    add_element(a)
    _stepping(a)
    _restart(a)
    output_args(a)
    i = kinds.add_parser("intruder", help="drag (--speed) or the creep protocol (--force, --hold, then the wall)")
    ctl = i.add_mutually_exclusive_group(required=True)
    ctl.add_argument("--speed", type=float, help="V sqrt(rho_s/P_a), > 0: drag with the wall at rest")
    ctl.add_argument("--force", type=float, help="F/(P_a D), > 0: creep, the wall turning after the hold")
    i.add_argument("--travel", type=float, default=1e-2, help="largest travel S t [d]: the intruder's in drag, the wall's in creep")
    i.add_argument("--hold", type=float, default=0.0, help="creep: time the force is held with the wall at rest")
    i.add_argument("--ramp", type=float, default=0.0,
                   help="creep: the first part of the hold over which the force rises in 16 equal load steps "
                        "(default 0: applied at once)")
    i.add_argument("--intruder-interior", choices=("hole", "filled", "material"), default="filled",
                   help="the disc: a hole (zero fluidity flux), filled (rigid, fluidity solved inside; default), "
                        "material (granular, behind the ring that carries the normal constraint: the paper's)")
    _stepping(i)
    _restart(i)
    intruder_common(i, fluidity_flag=False)


def _stepping(p) -> None:
    p.add_argument("--shear-modulus", type=float, default=None, help="G/P_a (default 5e4)")
    p.add_argument("--bulk-modulus", type=float, default=None, help="K/P_a (default 2e5)")
    p.add_argument("--initial-state", choices=("uniform", "compressed"), default="uniform",
                   help="uniform P_a at rest, or P_a applied elastically to a stress-free bed (the decks' compress step)")
    p.add_argument("--first-step", type=float, default=None, help="first step, travel S dt [d] (default 1e-7)")
    p.add_argument("--step-tolerance", type=float, default=None, help="local error per step (default 1e-2)")
    p.add_argument("--fluidity-time", type=float, default=None,
                   help="t0 of the dynamic fluidity equation t0 dg/dt = ... (default 0: the paper's, no time derivative)")
    p.add_argument("--steady-tolerance", type=float, default=None,
                   help="stop when steady to this over the last doubling of time (default 1e-4; 0: run it all)")


def _sections(args) -> dict:
    steady = args.steady_tolerance
    stepping = given(shear_modulus=args.shear_modulus, bulk_modulus=args.bulk_modulus, initial_state=args.initial_state,
                     first_step=args.first_step, step_tolerance=args.step_tolerance,
                     fluidity_time=args.fluidity_time)
    if steady is not None:
        stepping["steady_tolerance"] = steady or None
    return {"stepping": stepping}


def command(args, api, solve_and_write, output_dir, intruder_sections) -> int:
    from . import transient_api as ta

    if args.transient_kind == "annular":
        annular = api.annular_run(args.wall_speed, dim=2, mesh=args.mesh, **material_cell_sections(args),
                                  **element_section(args), solver={"progress": not args.quiet})
        duration = args.duration if args.duration is not None else 1e3 / args.wall_speed
        run = ta.transient_annular_run(annular, duration=duration, **_sections(args))
        out = output_dir(args, "out/transient-annular")
        return _checkpointed(args, solve_and_write, run, out,
                             lambda d: f"mu_w = {d['stress_ratio_wall']:.6f} after {d['steps']} steps")
    sections = intruder_sections(args)  # with the material and cell flags
    sections["intruder_fluidity"] = INTERIORS[args.intruder_interior]
    intruder = api.intruder_run(args.L, args.speed, args.force, args.wall_speed, args.mesh, **sections)
    run = ta.transient_intruder_run(intruder, travel=args.travel, hold=args.hold, ramp=args.ramp,
                                   **_sections(args))
    out = output_dir(args, "out/transient-intruder")
    return _checkpointed(args, solve_and_write, run, out,
                         lambda d: f"F/(P_a D) = {d['force_over_PaD']:.4f}, intruder speed {d['intruder_speed']:.4g} "
                                   f"after {d['steps']} steps")


def _checkpointed(args, solve_and_write, run, out, headline) -> int:
    """Solve with checkpoints in ``OUT/checkpoint`` (a killed run, run again, goes on from the
    last one; ``--restart`` ignores it), write the result, then remove the checkpoint."""
    from . import transient_api as ta

    def solve(r, log):
        return ta.run_transient(r, log=log, checkpoint_dir=out / "checkpoint", restart=args.restart)

    code = solve_and_write(args, solve, run, out, headline)
    ta.clear_checkpoint(out / "checkpoint")
    return code
