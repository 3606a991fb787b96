"""Q1/P0's granular disc with its pressure's jumps penalized: is the Q1-over-P2 gap the disc's
spurious pressure modes? (issue 14; docs/results/q1/README.md (7))

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/jumps/disc_pressure_jumps.py BETA ELEMENT H V1 V2 ... [run_q1 options]

Hypothesis: in the granular disc, enclosed by the ring's normal constraint, the P0 pressure of
Q1/P0 has spurious (checkerboard) modes, about 20 times the bed's (the disc's RMS oscillation
2-4 % of its range against the bed's 0.1-0.7 %, run_q1.py rows of 2026-12-22), and since the
law's viscosity ``P/g`` and source see that pressure, they raise the disc's and the bed's
stress power: Q1's granular disc then drags 3 % more than P2's, on every mesh (README (4b)).
Test: add the local pressure-jump term ``-BETA int_F h [P][q] ds`` over the disc's interior
facets (the classical stabilization of Q1/P0; it removes the checkerboard and is consistent,
its effect vanishing with ``h``) and run ``run_q1.drag``. Refuted if the force does not move
towards P2's (3.8949 / 3.8879 at 0.3 / 0.15 d, ``V = 1e-3``) while the disc's oscillation falls.
Rows go to ``jumps.jsonl`` here, with ``jump_beta``."""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import run_q1  # noqa: E402

from ngf.fem import intruder as intruder_module  # noqa: E402
from ngf.fem.intruder import IntruderProblem  # noqa: E402

beta = float(sys.argv[1])
residual_form = IntruderProblem.residual_form


def with_jump_penalty(self, pseudo_time=False, frozen=None):
    """ngf's residual plus ``-beta int_F h [P_in][q_in]`` over facets with the disc on both sides
    (the sign of the incompressibility rows, ``-int div(u) q``: a negative semi-definite
    pressure block)."""
    from ngsolve import L2, GridFunction, dx, specialcf

    a = residual_form(self, pseudo_time=pseudo_time, frozen=frozen)
    if beta == 0 or not self.material:
        return a
    m = self.mesh
    disc = GridFunction(L2(m, order=0))
    disc.Set(1.0, definedon=m.Materials("intruder"))
    self._disc_indicator = disc  # kept alive with the form
    trial, test = self.space.TnT()
    p, q = trial[intruder_module.P_IN], test[intruder_module.P_IN]
    h = specialcf.mesh_size
    a += -beta * h * disc * disc.Other() * (p - p.Other()) * (q - q.Other()) * dx(skeleton=True)
    return a


IntruderProblem.residual_form = with_jump_penalty
if beta != 0:  # the matrix graph must couple facet neighbours (IntruderProblem imports FESpace at use)
    import ngsolve

    compound = ngsolve.FESpace
    ngsolve.FESpace = lambda spaces, **kw: compound(spaces, **{**kw, "dgjumps": True})
append = run_q1._append
run_q1._append = lambda row: append({**row, "jump_beta": beta})
run_q1.RAW = HERE / "jumps.jsonl"
run_q1.drag(*sys.argv[2:])
