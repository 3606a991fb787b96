"""The creep speed on the paper geometry does not depend on the regularization (slow: five
cold creep solves on the coarse mesh, about 3 min each on one thread; ``pytest -m slow``).

The floors are relative to the wall speed; a wrong scaling (a floor in natural units, a
smoothing that is felt) would move ``V_c`` at ``F = 0.75 F_c`` by far more than 1 %:
measured 2026-12-14, +2.0e-4 / -1.9e-3 with the fluidity floor x0.1 / x10, below 1e-6 with
the smoothing x0.5 / x2 (``docs/intruder.md``, the creep slope).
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
    return creep_speed()


@pytest.mark.slow
@pytest.mark.parametrize("field, factor, within", [("fluidity_floor", 0.1, 1e-3), ("fluidity_floor", 10.0, 1e-2),
                                                   ("smoothing", 0.5, 1e-4), ("smoothing", 2.0, 1e-4)])
def test_creep_speed_is_independent_of_the_regularization(base_speed, field, factor, within):
    assert base_speed == pytest.approx(-2.248e-8, rel=2e-2)  # it creeps, against the wall
    assert creep_speed(**{field: BASE[field] * factor}) == pytest.approx(base_speed, rel=within)
