"""The creep speed on the paper geometry does not depend on the regularization (slow: five
cold creep solves on the coarse mesh, minutes each on one thread; ``pytest -m slow``).

The floors are relative to the wall speed; a wrong scaling (a floor in natural units, a
smoothing that is felt) would move ``V_c`` at ``F = 0.75 F_c`` by far more than 1 %. The
limits are the claims of docs/verification.md: under 2e-3 with the fluidity floor x0.1 /
x10, under 1e-6 with the smoothing x0.5 / x2. Each case prints its shift; the raw output of
a run (``pytest -m slow -s -v tests/test_paper_creep_regularization.py``) is committed in
``docs/results/paper-creep-regularization.txt``.
"""

import pytest

from ngf.api import intruder_run, run_intruder
from ngf.config import CREEP_REGULARIZATION

COARSE_CRITICAL_FORCE = 2.4138  # F(1e-7)/(P_a D), L/d = 24, coarse (the absolute force is what matters here)
BASE = CREEP_REGULARIZATION.model_dump()


def creep_speed(**regularization) -> float:
    run = intruder_run(L=24.0, force=0.75 * COARSE_CRITICAL_FORCE, wall_speed=1e-5, mesh="coarse",
                       regularization={**BASE, **regularization})
    return run_intruder(run, log=lambda m: None)["intruder_speed"]


@pytest.fixture(scope="module")
def base_speed():
    speed = creep_speed()
    print(f"\nbase: V_c = {speed:.8e}")
    return speed


@pytest.mark.slow
@pytest.mark.parametrize("field, factor, within", [("fluidity_floor", 0.1, 2e-3), ("fluidity_floor", 10.0, 2e-3),
                                                   ("smoothing", 0.5, 1e-6), ("smoothing", 2.0, 1e-6)])
def test_creep_speed_is_independent_of_the_regularization(base_speed, field, factor, within):
    # it creeps, against the wall: -2.24818e-8 measured 2026-12-14, -2.24798e-8 on 2026-12-16
    # (9e-5 apart, solver changes between them), docs/results/paper-creep-regularization.txt
    assert base_speed == pytest.approx(-2.248e-8, rel=1e-3)
    speed = creep_speed(**{field: BASE[field] * factor})
    print(f"\n{field} x{factor:g}: V_c = {speed:.8e}, relative shift {speed / base_speed - 1:+.2e} (limit {within:g})")
    assert speed == pytest.approx(base_speed, rel=within)
