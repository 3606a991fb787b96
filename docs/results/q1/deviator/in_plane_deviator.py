"""Q1's granular disc with the flow rule on the in-plane deviator: does the 3 % Q1-over-P2
gap come from the pointwise dilatation of Q1's velocity? (issue 14; docs/results/q1/README.md (7))

    OMP_NUM_THREADS=1 PYTHONPATH=src python docs/results/q1/deviator/in_plane_deviator.py ELEMENT H V1 V2 ... [run_q1 options]

Q1/P0's velocity is divergence-free only in each element's mean, so its pointwise ``tr D`` is
not zero. ngf's Q1 law uses the plane-strain deviator (``dev D:dev D = D:D - tr(D)^2/3``,
``D_zz = 0``), which still counts a pointwise dilatation ``e`` as a shear ``e^2/6``. In the
granular disc, which barely deforms (its interior moves at ``V`` to 22 % RMS), that spurious
shear is not small against the real one and raises the disc's strain rate, hence its stress
ratio and its stress power. Hypothesis: the gap is that. Test: the flow rule on the in-plane
deviator, ``D - tr(D)/2 I`` (``D:D - tr(D)^2/2``), which is blind to any in-plane dilatation
and equal to ngf's for a divergence-free velocity (P2's, and the model's). Refuted if Q1's
force does not move towards P2's by a good part of the gap. Rows go to ``deviator.jsonl``
here, with ``"deviator": "in-plane"``."""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import run_q1  # noqa: E402

from ngsolve import InnerProduct, Sym, Trace, div, grad  # noqa: E402

from ngf import model  # noqa: E402
from ngf.fem import forms  # noqa: E402


def strain_rate(self, u):
    D = self.kinematics(u)
    if self.deviatoric:
        return model._sqrt(2 * (InnerProduct(D, D) - Trace(D) ** 2 / 2) + self.regularization.strain_rate_floor**2)
    return model.equivalent_strain_rate(D, self.regularization.strain_rate_floor)


def rate_product(self, u, w):
    product = InnerProduct(Sym(grad(u)), Sym(grad(w)))
    return product - div(u) * div(w) / 2 if self.deviatoric else product


forms.ScaledLaw.strain_rate = strain_rate
forms.ScaledLaw.rate_product = rate_product
append = run_q1._append
run_q1._append = lambda row: append({**row, "deviator": "in-plane"})
run_q1.RAW = HERE / "deviator.jsonl"
run_q1.drag(*sys.argv[1:])
