"""The time-stepped route from Python and the CLI: build a run, step it, write its Result.

Every time-stepped run writes ``result.json`` (the final state, the phases and how each
ended, the start, provenance), ``history.csv`` (one row per accepted step: ``time``,
``travel_over_d``, ``force_over_PaD``, ``intruder_speed``, ``fluidity_at_intruder``,
``stress_ratio_wall``, ``max_fluidity``, ``phase``), ``history.png``, ``profile.csv`` and a
ParaView time series ``fields.pvd`` (+ one ``.vtu`` per snapshot, about one per decade of
time). Normalized units throughout: time in ``d sqrt(rho_s/P_a)``.
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np

from .config import TransientAnnularRun, TransientIntruderRun, validate
from .results import Result, provenance

HISTORY_COLUMNS = ("time", "travel_over_d", "force_over_PaD", "intruder_speed", "fluidity_at_intruder",
                   "stress_ratio_wall", "max_fluidity", "phase")


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def transient_annular_run(annular, **sections) -> TransientAnnularRun:
    """A validated annular run (``annular``: an :class:`~ngf.config.AnnularRun`)."""
    return validate(TransientAnnularRun, {"annular": annular.model_dump(), **sections})


def transient_intruder_run(intruder, **sections) -> TransientIntruderRun:
    """A validated intruder run (``intruder``: an :class:`~ngf.config.IntruderRun`)."""
    return validate(TransientIntruderRun, {"intruder": intruder.model_dump(), **sections})


CHECKPOINT_INTERVAL = 60.0  # seconds between checkpoints of a time-stepped run


def run_transient(run, log=_stderr, checkpoint_dir=None, restart: bool = False,
                  interval: float = CHECKPOINT_INTERVAL) -> Result:
    """Step ``run`` through its loading history; raises ConvergenceError if a step cannot be
    taken (the step fell below its minimum).

    With ``checkpoint_dir`` the run saves its state there every ``interval`` seconds and, run
    again after a kill, continues from the last save (``restart``: from the start); the
    checkpoint is removed when the run has finished.
    """
    from .checkpoint import Checkpointer, config_hash
    from .fem.histories import annular_history, intruder_history

    t0 = time.perf_counter()
    ck = None
    if checkpoint_dir is not None:
        ck = Checkpointer(Path(checkpoint_dir), config_hash(run), interval=interval, log=log)
        if restart and ck.clear():
            log(f"{ck.path}: removed (--restart)")
    history = annular_history if isinstance(run, TransientAnnularRun) else intruder_history
    out = history(run, log=log, checkpoint=ck)
    result = _result(run, out)
    result.data["timings"]["total"] = time.perf_counter() - t0
    result.data["resumed_from_checkpoint"] = bool(out.resumed)
    return result


def clear_checkpoint(checkpoint_dir) -> bool:
    """Remove a run's checkpoint (called once its result is written)."""
    from .checkpoint import clear

    return clear(Path(checkpoint_dir))


def _result(run, out) -> Result:
    st, cell = out.stepper, out.cell
    rows = st.history.rows
    final = {k: v for k, v in rows[-1].items() if k != "phase"} if rows else {}
    intruder = isinstance(run, TransientIntruderRun)
    data = {
        "converged": True, "route": "time-stepped", **final, "phases": out.phases, "start": out.start,
        "steps": len(rows), "newton_iterations": st.record.iterations, "factorizations": st.record.factorizations,
        "residual_history": st.record.residual_history[-20:], "convergence": st.record.convergence(st.settings),
        "dofs": cell.space.ndof, "elements": cell.mesh.ne, "speed_scale": cell.law().speed_scale,
        "timings": dict(st.record.timings), "config": run.model_dump(), **provenance(),
        "small_strain": _small_strain(run, rows, cell) if intruder else None,
    }
    profile = _radial_profile(out)
    writers = {"history.csv": lambda p: _write_history(p, rows), "history.png": lambda p: _plot_history(p, rows, intruder),
               "fields.pvd": lambda p: _write_series(out, p)}
    return Result(data, profile, writers)


def _small_strain(run, rows, cell) -> dict:
    """The fixed-mesh limit: the intruder's travel against its diameter (the geometry error
    of not moving the mesh is of this order)."""
    travel = abs(rows[-1]["travel_over_d"]) if rows else 0.0
    return {"intruder_travel_over_D": travel / run.intruder.geometry.diameter,
            "note": "small strain on a fixed mesh: the intruder's displacement is not applied to the mesh"}


def _radial_profile(out, n: int = 401) -> dict:
    """Velocity, fluidity and ``mu`` (of the stored stress) on the radius through ``(R_i, 0)``."""
    from .fem.transient import G_, RING, U

    cell, st = out.cell, out.stepper
    g = cell.run.geometry
    r = np.linspace(g.inner_radius, g.outer_radius, n)
    zero = np.zeros_like(r)
    S = cell.law().speed_scale
    u, _ = st.velocity_of(cell.state.components[U], cell.state.components[RING])
    mu = st.stress_ratio_field()
    v = np.asarray(cell.sample(u[1], r, zero)) * S  # on the x axis e_theta = e_y
    return {"r_over_d": r, "distance_over_d": r - g.inner_radius, "velocity_theta": v,
            "fluidity": np.asarray(cell.sample(cell.state.components[G_], r, zero, inside=True)) * S,
            "stress_ratio": np.asarray(cell.sample(mu, r, zero))}


def _write_history(path: Path, rows) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HISTORY_COLUMNS)
        for row in rows:
            w.writerow([row.get(k, "") for k in HISTORY_COLUMNS])


def _plot_history(path: Path, rows, intruder: bool) -> None:
    from . import plots

    t = np.array([r["time"] for r in rows])
    series = ([("F/(P_a D)", [r["force_over_PaD"] for r in rows]), ("|V| sqrt(rho_s/P_a)", [abs(r["intruder_speed"]) for r in rows])]
              if intruder else [("mu_w", [r["stress_ratio_wall"] for r in rows])])
    series.append(("max g d sqrt(rho_s/P_a)", [r["max_fluidity"] for r in rows]))
    plots.history(path, t, series)


def _write_series(out, path: Path) -> None:
    """The snapshots as a ParaView time series (``.pvd`` and one ``.vtu`` each)."""
    from ngsolve import VTKOutput

    from .fem.transient import G_, RING, U

    st, cell = out.stepper, out.cell
    S = cell.law().speed_scale
    final = st.snapshot()
    u, _ = st.velocity_of(cell.state.components[U], cell.state.components[RING])
    mu = st.stress_ratio_field()
    vtk = VTKOutput(ma=cell.mesh, coefs=[S * u, cell.pressure, S * cell.state.components[G_], mu],
                    names=["velocity", "pressure", "fluidity", "stress_ratio"], filename=str(Path(path).with_suffix("")),
                    subdivision=1)
    try:
        for t, snap in out.snapshots:
            st.restore(snap)
            mu.vec.data = st.stress_ratio_field().vec
            vtk.Do(time=t)
    finally:
        st.restore(final)
