"""Loading histories of the time-stepped route (SPEC §7): what the paper's runs did.

* annular start-up: the inner wall starts at ``t = 0`` and turns until the wall stress is
  steady;
* drag: the intruder moves at ``V`` from ``t = 0``, the wall at rest, until the force is
  steady (or a travel limit);
* creep: the force ``F`` is applied with the wall at rest (at once, or in load steps over a
  ``ramp``) and held (the paper: "the intruder does not creep, and the granular fluidity is
  zero everywhere"), then the wall starts and the run goes on until the intruder speed is
  steady.

Each starts from the uniform state or the decks' elastic "compress" step
(:meth:`~ngf.fem.transient.TimeStepper.compressed_start`). Each phase is one call of
:meth:`~ngf.fem.transient.TimeStepper.advance`; rows of the history carry their phase.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..config import TransientAnnularRun, TransientIntruderRun
from . import intruder_probes as probes
from .transient import RING, SNAPSHOT, U, AnnulusCell, StepControl, TimeStepper


@dataclass
class Outcome:
    """A finished history: the cell, its stepper, how each phase ended, and snapshots."""

    cell: object
    stepper: TimeStepper
    phases: dict = field(default_factory=dict)  # name -> {"ended": "steady"|"time", "time": t, ...}
    start: dict = field(default_factory=dict)  # what the initial state was (compressed: its stress ratios)
    snapshots: list = field(default_factory=list)  # (time, state vector copy) for the field series
    resumed: bool = False  # continued from a checkpoint


def make_stepper(cell, run, log) -> TimeStepper:
    s = run.stepping
    control = StepControl(first_step=s.first_step, max_step=s.max_step, tolerance=s.step_tolerance)
    return TimeStepper(cell, s.shear_modulus, s.bulk_modulus, control, log=log, fluidity_time=s.fluidity_time)


def start(stepper: TimeStepper, initial_state: str, hold_intruder=None) -> dict:
    """Put the stepper at ``t = 0``: uniform, or compressed (the intruder held still by
    ``hold_intruder()`` during the compress step, a context manager). Returns a summary."""
    if initial_state == "uniform":
        stepper.uniform_start()
        return {"initial_state": "uniform"}
    from contextlib import nullcontext

    with hold_intruder() if hold_intruder else nullcontext():
        rec = stepper.compressed_start()
    st = stepper.cell.state  # the compress step's velocity is a displacement rate: not a start for the next
    for i in (U, RING):
        st.components[i].vec[:] = 0.0
    mu = stepper.stress_ratio_field().vec.FV().NumPy()
    pressure = st.vec.FV().NumPy()[stepper.cell.pressure_dofs()]  # the bed's (not a rigid disc's unused DOFs)
    stepper.time = 0.0
    stepper.travel.Set(stepper.control.first_step)  # the next step is the history's first, not the compress increment
    return {"initial_state": "compressed", "compress_newton_iterations": rec.iterations,
            "compressed_stress_ratio_max": float(mu.max()), "compressed_stress_ratio_mean": float(mu.mean()),
            "compressed_pressure_range": [float(pressure.min()), float(pressure.max())]}


class _Snapshots:
    """Field snapshots at roughly every factor ``ratio`` in time (and at phase ends)."""

    def __init__(self, outcome: Outcome, ratio: float = 10.0):
        self.outcome, self.ratio, self.next = outcome, ratio, 0.0

    def __call__(self, stepper: TimeStepper, force: bool = False) -> None:
        if force or stepper.time >= self.next:
            self.outcome.snapshots.append((stepper.time, stepper.snapshot()))
            self.next = max(stepper.time * self.ratio, self.next)


def annular_history(run: TransientAnnularRun, log=print, checkpoint=None) -> Outcome:
    """The annulus from rest: the inner wall turns from ``t = 0`` for ``run.duration``.

    ``checkpoint``: a :class:`~ngf.checkpoint.Checkpointer`; the run saves to it as it goes
    and, if it holds a state of this run, continues from there (:class:`_Resume`).
    """
    cell = AnnulusCell(run.annular, log=log)
    stepper = make_stepper(cell, run, log)
    out = Outcome(cell, stepper)
    resume = _Resume(checkpoint, out, log)
    if not resume.restored():
        out.start = start(stepper, run.stepping.initial_state)
    cell.set_wall_velocity(run.annular.wall_speed)
    snap = _Snapshots(out)

    def monitor():
        return {"phase": "shear", "stress_ratio_wall": stepper.wall_stress_ratio(), "max_fluidity": stepper.max_fluidity()}

    ended = stepper.advance(run.duration, monitor, "stress_ratio_wall", run.stepping.steady_tolerance,
                            on_step=_both(snap, resume.save), since=0.0)
    snap(stepper, force=True)
    out.phases["shear"] = {"ended": ended, "time": stepper.time}
    return out


class _Resume:
    """Checkpoints of a history: the stepper's vectors, its time and step, the history rows,
    the phases done and the monitor's integrals, saved after accepted steps (at the
    checkpointer's interval). A run resumed from them takes the same steps as one that was
    not interrupted; only the field series (``fields.pvd``) starts again at the resume."""

    def __init__(self, checkpoint, outcome: Outcome, log, monitor=None):
        self.ck, self.out, self.log, self.monitor = checkpoint, outcome, log, monitor
        self.meta = {}

    def restored(self) -> bool:
        """Load the checkpoint into the stepper, if there is one of this run."""
        if self.ck is None:
            return False
        st = self.out.stepper
        sizes = {k: len(v) for k, v in zip(SNAPSHOT, st.snapshot())}
        found = self.ck.load(sizes)
        if found is None:
            return False
        st.restore([found.vectors[k] for k in SNAPSHOT])
        self.meta = found.meta
        if "previous" in found.vectors:
            st.set_predictor_state(found.vectors["previous"], self.meta["previous_step"])
        st.time, st.history.rows = self.meta["time"], list(found.history)
        st.travel.Set(self.meta["step"])
        self.out.start, self.out.phases, self.out.resumed = self.meta["start"], self.meta["phases"], True
        if self.monitor is not None:
            self.monitor.travel, self.monitor.last_time = self.meta["travel"], self.meta["time"]
        return True

    def done(self, phase: str) -> bool:
        return phase in self.out.phases

    def save(self, stepper: TimeStepper, force: bool = False) -> None:
        if self.ck is None:
            return
        vectors = dict(zip(SNAPSHOT, stepper.snapshot()))
        meta = {"time": stepper.time, "step": stepper.next_step, "start": self.out.start,
                "phases": self.out.phases, "travel": getattr(self.monitor, "travel", 0.0)}
        predictor = stepper.predictor_state()
        if predictor is not None:
            vectors["previous"], meta["previous_step"] = predictor
        self.ck.save(vectors, meta, stepper.history.rows, force=force)


def _both(*hooks):
    hooks = [h for h in hooks if h is not None]
    return lambda stepper: [h(stepper) for h in hooks]


class IntruderMonitor:
    """One history row of an intruder run; integrates the intruder's travel along the load."""

    def __init__(self, problem, stepper: TimeStepper):
        self.pb, self.stepper, self.travel, self.last_time, self.phase = problem, stepper, 0.0, 0.0, ""

    def __call__(self) -> dict:
        pb, st = self.pb, self.stepper
        speed = probes.intruder_speed(pb)  # along the wall's motion
        self.travel += -speed * (st.time - self.last_time)  # backward Euler: the step's end speed
        self.last_time = st.time
        return {"phase": self.phase, "travel_over_d": self.travel, "force_over_PaD": probes.force(pb),
                "intruder_speed": speed, "fluidity_at_intruder": probes.fluidity_at_intruder(pb),
                "stress_ratio_wall": st.wall_stress_ratio(), "max_fluidity": st.max_fluidity()}


def intruder_history(run: TransientIntruderRun, log=print, checkpoint=None) -> Outcome:
    """Drag (speed given) or the creep protocol (force given); see the module docstring.
    ``checkpoint`` as for :func:`annular_history`: phases already done are not run again."""
    from .intruder import SPEED, IntruderProblem

    r = run.intruder
    drag = r.speed is not None
    scale = r.speed if drag else r.wall_speed
    pb = IntruderProblem(r, speed_scale=scale, log=log, ring=True)
    stepper = make_stepper(pb, run, log)
    out = Outcome(pb, stepper)
    monitor, snap = IntruderMonitor(pb, stepper), _Snapshots(out)
    resume = _Resume(checkpoint, out, log, monitor)
    resumed = resume.restored()
    if not resumed:
        out.start = start(stepper, run.stepping.initial_state, hold_intruder=lambda: _held(pb))
    hooks = _both(snap, resume.save)
    tol = run.stepping.steady_tolerance
    if drag:
        pb.set_speed(r.speed)
        if not resumed:
            pb.state.components[SPEED].vec[:] = pb.target_speed.Get()
        monitor.phase = "drag"
        ended = stepper.advance(run.travel / scale, monitor, "force_over_PaD", tol, on_step=hooks, since=0.0)
        out.phases["drag"] = {"ended": ended, "time": stepper.time}
    else:
        pb.set_force(r.force)
        if run.hold > 0 and not resume.done("hold"):
            monitor.phase = "hold"
            if run.ramp > 0:
                _ramp(stepper, pb, r.force, run.ramp, monitor, hooks, run.stepping.first_step)
            stepper.advance(run.hold, monitor, "travel_over_d", None, on_step=hooks, since=0.0)
            out.phases["hold"] = _hold_summary(stepper, monitor)
            snap(stepper, force=True)
            resume.save(stepper, force=True)
            resumed = False  # the creep phase starts afresh from here
        pb.set_wall_velocity()
        monitor.phase = "creep"
        ended = stepper.advance(run.hold + run.travel / scale, monitor, "intruder_speed", tol, on_step=hooks,
                                since=run.hold, first_step=None if resumed else run.stepping.first_step)
        out.phases["creep"] = {"ended": ended, "time": stepper.time}  # the wall's start is a jump: first_step
    snap(stepper, force=True)
    return out


RAMP_STAGES = 16  # equal load steps of the force ramp (TransientIntruderRun.ramp)


def _ramp(stepper: TimeStepper, pb, force: float, ramp: float, monitor, hooks, first_step: float) -> None:
    """The force raised from 0 to ``force`` over the time ``ramp``: ``RAMP_STAGES`` equal load
    steps, each held to its share of the ramp and started afresh (``first_step``: a load step
    is a jump). Why: on the paper geometry with the granular disc the step load 0 -> 2.1825
    from the uniform state did not converge at any step (1e-7 down to 2.4e-11; its elastic
    response does not depend on the step; docs/results/transient/route.md). A resumed run skips
    the stages it has passed and goes on in its own with the checkpoint's step."""
    for k in range(1, RAMP_STAGES + 1):
        begin, end = ramp * (k - 1) / RAMP_STAGES, ramp * k / RAMP_STAGES
        pb.set_force(force * k / RAMP_STAGES)
        if stepper.time < end * (1 - 1e-12):
            fresh = stepper.time <= begin * (1 + 1e-12)
            stepper.advance(end, monitor, "travel_over_d", None, on_step=hooks, since=0.0,
                            first_step=first_step if fresh else None)


def _hold_summary(stepper: TimeStepper, monitor: IntruderMonitor) -> dict:
    """The hold's check: how far the intruder went and the largest fluidity at its end."""
    rows = [row for row in stepper.history.rows if row["phase"] == "hold"]
    return {"ended": "time", "time": stepper.time, "travel_over_d": monitor.travel,
            "intruder_speed": rows[-1]["intruder_speed"] if rows else None,
            "max_fluidity": stepper.max_fluidity()}


class _held:
    """The intruder in the compress step: held along the load (speed control at zero) and free
    radially (no radial force), then restored. Held radially as well, the bed compressing
    towards the rigid inner wall pulls away from the disc's wall side: at ``L/d = 8`` the
    pressure there fell to 0.2 ``P_a``, at ``L/d = 24`` below zero (no admissible state)."""

    def __init__(self, problem):
        self.pb = problem

    def __enter__(self):
        pb = self.pb
        self.saved = (pb.force_control.Get(), pb.target_speed.Get(), pb.target_force.Get())
        pb.force_control.Set(0.0)
        pb.target_speed.Set(0.0)
        pb.radial_free.Set(1.0)

    def __exit__(self, *exc):
        c, v, f = self.saved
        self.pb.force_control.Set(c)
        self.pb.target_speed.Set(v)
        self.pb.target_force.Set(f)
        self.pb.radial_free.Set(0.0)
        return False
