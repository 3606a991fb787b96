"""Step control of :func:`ngf.fem.continuation.follow_path` on a fake problem (no solve)."""

import pytest

from ngf.errors import ConvergenceError
from ngf.fem.continuation import follow_path
from ngf.fem.newton import NewtonRecord


class _Vec:
    """Enough of an NGSolve vector for the step control: a copy and an assignment."""

    def __init__(self):
        self.data = None

    def CreateVector(self):  # noqa: N802 - NGSolve's name
        return _Vec()


class _State:
    vec = _Vec()


def path(stop, first_step, fails_above=None, min_step=1e-3, once=False):
    """The parameters tried; Newton "fails" above ``fails_above`` (only the first time if ``once``)."""
    trials = []

    def solve_at(s):
        failed_before = any(t > fails_above for t in trials) if fails_above is not None else False
        trials.append(round(s, 6))
        if fails_above is not None and s > fails_above and not (once and failed_before):
            raise ConvergenceError("too far", [])
        return NewtonRecord()

    follow_path(solve_at, _State(), 0.0, stop, first_step=first_step, min_step=min_step, log=lambda m: None)
    return trials


def test_the_last_step_stretches_instead_of_leaving_a_sliver():
    assert path(1.0, 0.32) == [0.0, 0.32, 0.64, 1.0]  # not 0.96 and then 1.0
    assert path(1.0, 0.3) == [0.0, 0.3, 0.6, 0.9, 1.0]  # 0.4 left is more than 1.125 steps


def test_a_failed_step_is_halved_and_a_stall_raises():
    assert path(1.0, 0.8, fails_above=0.5, once=True) == [0.0, 0.8, 0.4, 1.0]  # 0.8 failed: 0.4, then 0.6 to go
    with pytest.raises(ConvergenceError, match="stalled at 0.5"):
        path(1.0, 0.5, fails_above=0.5, min_step=0.1)


def test_only_the_steps_before_the_target_run_in_the_intermediate_context():
    """``intermediate`` (e.g. a looser Newton tolerance) wraps every solve but the one at
    ``stop``, also after a failed step, so the state returned is solved as without it."""
    import contextlib

    relaxed, seen = [False], []

    @contextlib.contextmanager
    def loose():
        relaxed[0] = True
        try:
            yield
        finally:
            relaxed[0] = False

    def solve_at(s):
        seen.append((round(s, 6), relaxed[0]))
        if 0.7 < s < 1.0 and not any(t > 0.7 for t, _ in seen[:-1]):
            raise ConvergenceError("too far", [])
        return NewtonRecord()

    follow_path(solve_at, _State(), 0.0, 1.0, first_step=0.4, min_step=1e-3, log=lambda m: None,
                intermediate=loose)
    assert seen == [(0.0, True), (0.4, True), (0.8, True), (0.6, True), (0.9, True), (1.0, False)]


def test_a_crawling_path_stalls_after_its_failure_budget():
    """A path whose steps fail, halve, succeed, grow and fail again never reaches
    ``min_step``; with ``max_failures`` it is declared stalled at the last converged
    parameter after that many failures (the cold creep path then walks the speed)."""
    converged, failed = [0.0], []

    def solve_at(s):  # a step longer than 0.1 from the last converged parameter fails
        if s - converged[-1] > 0.1 + 1e-12:
            failed.append(s)
            raise ConvergenceError("too far", [])
        converged.append(s)
        return NewtonRecord()

    def run(max_failures):
        converged[:], failed[:] = [0.0], []
        follow_path(solve_at, _State(), 0.0, 1.0, first_step=0.16, min_step=1e-3, log=lambda m: None,
                    max_failures=max_failures)

    run(None)  # crawls to the end: 0.16 fails, 0.08, then 0.2 fails, 0.14, ...
    assert converged[-1] == 1.0 and len(failed) >= 3
    with pytest.raises(ConvergenceError, match=r"stalled at 0\.\d+ \(target 1\): 3 failed steps"):
        run(3)
    assert len(failed) == 3 and converged[-1] < 1.0


def test_a_stress_ratio_cap_that_failed_is_not_tried_again(monkeypatch):
    """``release_cap`` raises the cap in steps that shrink on failure; a cap that failed is
    never tried again (the paper geometry at ``V = 1e-2`` retried 0.938 after 0.839, 4 Newton
    steps lost): the next trial is at most halfway to the lowest failed cap. Here every cap
    above 0.85 fails and the cap always binds. The trials are solved to the path tolerance,
    and the cap kept once more to the full tolerance."""
    from contextlib import contextmanager
    from types import SimpleNamespace

    from ngf.config import Regularization
    from ngf.fem.paths import cap

    tried = []

    class _Problem:
        state = _State()
        regularization = Regularization(stress_ratio_cap=0.75)
        capped = None
        run = SimpleNamespace(solver=SimpleNamespace(path_tolerance=1e-3))
        tolerance = None
        log = staticmethod(lambda m: None)

        def form(self):
            return None

        @contextmanager
        def relaxed(self, tolerance):
            self.tolerance = tolerance
            try:
                yield
            finally:
                self.tolerance = None

        def newton(self, form):
            cap, tolerance = self.regularization.stress_ratio_cap, self.tolerance

            class _Newton:
                def solve(self, label=""):
                    tried.append((round(cap, 4), tolerance))
                    if cap > 0.85:
                        raise ConvergenceError("too far", [])
                    return NewtonRecord()

            return _Newton()

    monkeypatch.setattr(cap.probes, "cap_active", lambda problem: True)
    problem = _Problem()
    cap.release_cap(problem)
    trials = [c for c, tol in tried if tol == 1e-3]
    assert trials == [0.9375, 0.8385, 0.888, 0.8633]  # 0.75 x 1.25, x 1.118, then halfway to the failures
    assert len(set(trials)) == len(trials)
    assert tried[len(trials):] == [(0.8385, None)]  # the cap kept, to the full tolerance
    assert problem.regularization.stress_ratio_cap == pytest.approx(0.8385, abs=1e-4)


def _floor_problem(newton_reaches: float):
    """A fake problem for ``floor_walk``: Newton converges from the last converged floor only
    while the step down is at most ``newton_reaches`` decades and the floor stays above 1e-4."""
    import numpy as np

    from ngf.config import Regularization

    class _Problem:
        state = _State()
        regularization = Regularization(fluidity_floor=1e-3)
        at = -3.0
        tried = []
        log = staticmethod(lambda m: None)

        def form(self):
            return None

        def newton(self, form):
            problem, floor = self, np.log10(self.regularization.fluidity_floor)

            class _Newton:
                def solve(self, label=""):
                    problem.tried.append(("newton", round(floor, 4)))
                    if problem.at - floor > newton_reaches + 1e-9:
                        raise ConvergenceError("too far", [])
                    problem.at = floor
                    return NewtonRecord()

            return _Newton()

    return _Problem()


def test_the_floor_walk_halves_by_newton_before_pseudo_time(monkeypatch):
    """``floor_walk`` (step 5 of the cold drag path): Newton in halving steps first (the coarse
    paper mesh: 1e-3 -> 1e-4 fails, 1e-3 -> 10^-3.5 -> 1e-4 converges in 6 Newton steps where pseudo
    time took 44); after ``FLOOR_NEWTON_FAILURES`` failures, pseudo time from the last floor
    reached (the default mesh: 10^-3.5 -> 1e-4 fails too)."""
    import numpy as np

    from ngf.config import Regularization
    from ngf.fem.paths import cold

    pseudo = []

    def fake_pseudo_time(problem, label):
        floor = round(np.log10(problem.regularization.fluidity_floor), 4)
        pseudo.append(floor)
        problem.at = floor
        return NewtonRecord()

    monkeypatch.setattr(cold, "newton_else_pseudo_transient", fake_pseudo_time)
    target = Regularization(fluidity_floor=1e-4)

    halving_works = _floor_problem(newton_reaches=0.5)
    cold.floor_walk(halving_works, 1e-3, target)
    assert [f for _, f in halving_works.tried] == [-3.0, -4.0, -3.5, -4.0] and pseudo == []
    assert halving_works.regularization.fluidity_floor == pytest.approx(1e-4)

    halving_fails = _floor_problem(newton_reaches=0.0)  # no step down converges by Newton
    cold.floor_walk(halving_fails, 1e-3, target)
    assert [f for _, f in halving_fails.tried] == [-3.0, -4.0, -3.5]  # two failures: the budget
    assert cold.FLOOR_NEWTON_FAILURES == 2
    assert pseudo == [-3.0, -4.0]  # pseudo time from the last floor reached, 1e-3
    assert halving_fails.regularization.fluidity_floor == pytest.approx(1e-4)


def _pseudo_time_fake(after):
    """A fake one-unknown problem for ``_pseudo_time_round`` whose steady residual is ``|x|``;
    each pseudo step takes ``x`` to the next value of ``after``. Returns the problem, ``x``
    and the lists of each step's start, ``dtau`` and the log."""
    from ngsolve.la import BaseVector

    x = BaseVector(1)
    x[0] = 1.0
    fluidity = BaseVector(1)
    fluidity[:] = 0.0
    starts, steps, messages = [], [], []
    after = iter(after)

    class Parameter:
        def __init__(self):
            self.value = 0.0

        def Set(self, v):  # noqa: N802 - NGSolve's name
            self.value = v

    class Problem:
        class state:  # noqa: N801 - a fake GridFunction
            vec = x
            components = [None, None, type("G", (), {"vec": fluidity})()]

        old_fluidity = type("G", (), {"vec": BaseVector(1)})()
        inverse_step = Parameter()
        run = type("Run", (), {"solver": type("S", (), {"tolerance": 1e-9})()})()
        log = staticmethod(messages.append)

        def form(self, pseudo_time=False):
            return None

        def newton(self, form):
            problem = self

            class Augmented:
                def solve(self, label, max_iterations, require_convergence):
                    starts.append(x[0])
                    steps.append(1.0 / problem.inverse_step.value)
                    rec = NewtonRecord()
                    start = abs(x[0])
                    x[0] = next(after)
                    rec.residual_history = [start, abs(x[0])]
                    return rec

            return Augmented()

    return Problem(), x, starts, steps, messages


def test_pseudo_time_goes_back_to_its_best_state_when_the_residual_is_thrown_up():
    """The steps take ``x`` 1 -> 2 (kept: 2 <= 4 x 1, the best so far) -> 50; at the next
    step's start the residual 50 is above ``GROWTH_LIMIT`` x the best (1), so the round goes
    back to ``x = 1`` with a quarter of the shorter step; it then converges. Without the guard
    the round would go on from 50 (the granular disc's 1.1 -> 13.5 -> 53 -> 6.7e3)."""
    from ngf.fem import pseudo_time

    problem, x, starts, steps, messages = _pseudo_time_fake([2.0, 50.0, 7.0, 0.0])
    pseudo_time._pseudo_time_round(problem, first_step=0.1, max_steps=10, label="ptc")
    assert starts == [1.0, 2.0, 50.0, 1.0]  # back to the best state, x = 1
    assert steps[3] == pytest.approx(min(steps[2], steps[0]) / 4)
    assert any("back to that state" in m for m in messages)
    assert x[0] == 0.0


def test_a_pseudo_time_round_ends_at_its_best_state_when_every_step_from_it_jumps():
    """From the best state (``x = 1``) every first step jumps to 5, whatever ``dtau`` (the Q1
    granular disc on the paper geometry: 0.114 -> 0.624 down to ``dtau`` 3.5e-8): after
    ``GROWTH_RETRIES`` returns the round ends at the best state, for the caller's Newton and
    next round, instead of shrinking ``dtau`` until it gives up."""
    from ngf.fem import pseudo_time

    assert pseudo_time.GROWTH_RETRIES == 2
    problem, x, starts, steps, messages = _pseudo_time_fake([5.0, 9.0] * 5)  # 9: steps undone
    pseudo_time._pseudo_time_round(problem, first_step=0.1, max_steps=20, label="ptc")
    assert starts == [1.0, 5.0, 1.0, 5.0, 1.0, 5.0]  # two returns, the third ends the round
    assert sum("back to that state" in m for m in messages) == 2
    assert any("the round ends at that state" in m for m in messages)
    assert x[0] == 1.0 and problem.inverse_step.value == 0.0


def test_a_step_starting_far_above_the_last_one_s_residual_is_halved_unsolved():
    """``reject_factor``: the beta path's step to 1 starts 1e3-1e5 times above the last step's
    residual and fails after several factorizations; with the factor such a step is failed at
    its first residual (``newton.first_residual_limit``) and halved like a failed one."""
    from ngf.fem import newton as nw

    def first_residual(s):  # steep near 1, as the pressure factor 1 + beta (P - 1) is
        return 1.0 / (1.01 - s) ** 2

    tried, solved = [], []

    def solve_at(s):
        tried.append(round(s, 6))
        limit = nw._FIRST_RESIDUAL_LIMIT.get()
        nw._FIRST_RESIDUAL_LIMIT.set(None)  # what Newton does: the limit is the first solve's
        if limit is not None and first_residual(s) > limit:
            raise ConvergenceError("first residual above the limit", [first_residual(s)])
        solved.append(round(s, 6))
        return NewtonRecord(residual_history=[first_residual(s)])

    follow_path(solve_at, _State(), 0.0, 1.0, first_step=0.25, min_step=1 / 512, log=lambda m: None,
                reject_factor=100.0)
    # 1.0 starts at 1e4, above 100x the step to 0.75 (15) and to 0.875 (55), not to 0.9375 (190)
    assert tried == [0.0, 0.25, 0.5, 0.75, 1.0, 0.875, 1.0, 0.9375, 1.0]
    assert solved == [0.0, 0.25, 0.5, 0.75, 0.875, 0.9375, 1.0]
    tried.clear(), solved.clear()
    follow_path(solve_at, _State(), 0.0, 1.0, first_step=0.25, min_step=1 / 512, log=lambda m: None)
    assert solved == [0.0, 0.25, 0.5, 0.75, 1.0]  # without the factor every step is solved
