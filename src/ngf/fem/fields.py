"""Small helpers on NGSolve GridFunctions."""

from __future__ import annotations

import numpy as np


def set_boundary_values(gf, cf, boundary: str) -> None:
    """Set ``gf = cf`` on the Dirichlet DOFs of ``boundary``, leaving every other DOF alone.

    ``GridFunction.Set(cf, BND, definedon=...)`` overwrites the whole vector (interior DOFs
    become zero), which silently destroys an initial guess.
    """
    from ngsolve import BND, GridFunction

    tmp = GridFunction(gf.space)
    tmp.Set(cf, BND, definedon=gf.space.mesh.Boundaries(boundary))
    fixed = ~np.array(list(gf.space.FreeDofs()), dtype=bool)
    values, new = gf.vec.FV().NumPy(), tmp.vec.FV().NumPy()
    touched = fixed & (new != 0)
    values[touched] = new[touched]
