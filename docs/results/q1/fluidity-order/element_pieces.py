"""Which piece of Q1 carries the granular disc's extra drag at plateau speeds (continued).

After the fluidity's order (``fluidity_order.py``: not it), two more swaps on the reduced cell
at 0.1 d, the chain cold at ``1e-3`` and walked to ``1e-6`` (docs/results/q1/README.md (8)):

* ``quad``: ngf's P2 element (velocity order 2, continuous P1 pressure, fluidity order 2, the
  plane-strain flow rule, ``mean_outer P = 1``) on Q1's straight-edged all-quadrilateral mesh,
  i.e. Q2/Q1 Taylor-Hood on the same cells. Hypothesis: the mesh carries the gap; refuted if
  this gives P2's force on triangles.
* ``plain-rule``: Q1 with the flow rule on ``D:D`` (P2's) instead of the plane-strain deviator.
  Hypothesis: the deviator carries the gap at plateau speeds (at ``1e-3`` it was 13 % of it,
  (7)); refuted if the force moves by much less than the gap.

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/fluidity-order/element_pieces.py quad|plain-rule

(``Element``'s properties patched here; not options of ngf.)
"""
import sys
from pathlib import Path

from ngf.fem import elements

piece = sys.argv[1]
if piece == "quad":
    elements.Element.quadrilateral = property(lambda self: True)
    element = "p2"
elif piece == "plain-rule":
    elements.Element.deviatoric = property(lambda self: False)
    element = "q1"
else:
    raise SystemExit(f"unknown piece {piece!r}: quad | plain-rule")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import run_q1  # noqa: E402

run_q1.drag(element, "0.1", "1e-3", "1e-4", "1e-5", "1e-6", "start=1e-3", "interior=material")
