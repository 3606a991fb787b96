"""The steady drag cold start on a finer mesh of the reduced geometry (issue 15).

``R_i = 10``, ``R_o = 30``, ``L = 8``, ``D = 2``, filled disc, walls at rest, ``V = 1e-2``,
P2/P1 with docs/results/q1/run_q1.py's mesh recipe at 0.15 d on the intruder (wall
``0.25``, outer ``1.5``, grading 0.3). There the old cold start (translation start, then
Newton at ``beta = 0``) wandered and the pseudo-transient fallback failed at every ``dtau``
(docs/results/q1/drag_p2_h0.15_wallfix_failed.log); measured before/after in
docs/results/cold-start/README.md.
"""

import pytest

from ngf import api
from ngf.fem import continuation
from ngf.fem.intruder import IntruderProblem
from ngf.fem.paths.cold import cold_drag_solve

H = 0.15
MESH = {"intruder_size": H, "wall_size": 0.5 * H / 0.3, "outer_size": 3.0 * H / 0.3, "grading": 0.3,
        "curve_order": 3}


class _ReachedBetaWalk(Exception):
    """Raised in place of the ``beta`` walk: the start and the ``beta = 0`` solve are done."""


def test_cold_drag_start_converges_at_beta_zero_on_the_finer_mesh(monkeypatch):
    """``cold_drag_solve`` up to the ``beta`` walk (steps 1-3: translation start, the
    frozen-fluidity Stokes step, the ``beta = 0`` solve): the ``beta = 0`` Newton converges
    from the Stokes state without pseudo time. The old path raised a ConvergenceError here
    (Newton failed, then pseudo-transient continuation failed). The run is stopped where
    the ``beta`` walk would start (``follow_path`` replaced), to keep the test short; the
    whole chain on this mesh is a recorded run (docs/results/cold-start/)."""
    run = api.intruder_run(L=8.0, speed=1e-2, mesh_settings=MESH, solver={"progress": False},
                           geometry={"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0})
    messages = []
    pb = IntruderProblem(run, speed_scale=1e-2, log=messages.append)
    pb.set_speed(1e-2)

    def beta_walk(*args, **kwargs):
        raise _ReachedBetaWalk

    monkeypatch.setattr(continuation, "follow_path", beta_walk)
    with pytest.raises(_ReachedBetaWalk):
        cold_drag_solve(pb)
    assert pb.pressure_coupling.Get() == 0.0
    assert not any("pseudo-transient" in m for m in messages)  # Newton at beta = 0 converged directly
