"""Which piece of Q1 carries the granular disc's extra drag at plateau speeds: the fluidity's order?

docs/results/q1/README.md (8): on the reduced cell at 0.1 d, Q1's granular disc drags 0.24 %
more than P2's at ``V = 1e-3`` and 4.09 % more at ``1e-6``, the gap growing towards the
plateau, where the fluidity is set by its nonlocal (diffusive) part. Hypothesis: the bilinear
fluidity carries the gap. Refuted if swapping the fluidity's order between the elements
(Q1 velocity and P0 pressure with a biquadratic fluidity; P2 velocity and P1 pressure with a
linear fluidity) leaves each element's force where it was.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/fluidity-order/fluidity_order.py ELEMENT ORDER

runs ``run_q1.py drag ELEMENT 0.1 1e-3 1e-4 1e-5 1e-6 start=1e-3 interior=material`` with the
fluidity space of order ORDER (``Element.fluidity`` patched here; not an option of ngf).
run_q1.py prints one JSON row per speed (and appends it to ``raw.jsonl`` of the tree it runs
in); the committed rows, with ``fluidity_order`` added, are ``fluidity_order.jsonl`` here.
"""
import sys
from pathlib import Path

from ngf.fem import elements

element, order = sys.argv[1], int(sys.argv[2])


def fluidity(self, mesh, **kwargs):
    from ngsolve import H1

    return H1(mesh, order=order, **kwargs)


elements.Element.fluidity = fluidity
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import run_q1  # noqa: E402

run_q1.drag(element, "0.1", "1e-3", "1e-4", "1e-5", "1e-6", "start=1e-3", "interior=material")
