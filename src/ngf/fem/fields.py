"""Small helpers on NGSolve GridFunctions."""

from __future__ import annotations

import numpy as np


def set_boundary_values(gf, cf, boundary: str, exact: bool = False) -> None:
    """Set ``gf = cf`` on the Dirichlet DOFs of ``boundary``, leaving every other DOF alone.

    ``GridFunction.Set(cf, BND, definedon=...)`` overwrites the whole vector (interior DOFs
    become zero), which silently destroys an initial guess.

    By default only the non-zero values of ``cf`` are written: a zero ``cf`` leaves what the
    start put there (a start must then vanish on the wall itself, as the drag start's cutoff
    does). ``exact`` writes every Dirichlet DOF of ``boundary``, zeros included (a wall stopped).
    """
    from ngsolve import BND, GridFunction

    region = gf.space.mesh.Boundaries(boundary)
    tmp = GridFunction(gf.space)
    tmp.Set(cf, BND, definedon=region)
    fixed = ~np.array(list(gf.space.FreeDofs()), dtype=bool)
    values, new = gf.vec.FV().NumPy(), tmp.vec.FV().NumPy()
    chosen = np.array(list(gf.space.GetDofs(region)), dtype=bool) if exact else new != 0
    touched = fixed & chosen
    values[touched] = new[touched]


def wall_lift(space, cf, boundary: str):
    """A GridFunction of ``space`` equal to ``cf`` on the Dirichlet DOFs of ``boundary`` and
    zero elsewhere (a reaction is a residual tested with it)."""
    from ngsolve import BND, GridFunction

    lift = GridFunction(space)
    lift.Set(cf, BND, definedon=space.mesh.Boundaries(boundary))
    return lift


def radial():
    """``e_r`` (about the origin) as a CoefficientFunction."""
    from ngsolve import CoefficientFunction, sqrt, x, y

    r = sqrt(x * x + y * y)
    return CoefficientFunction((x / r, y / r))


def azimuthal():
    """``e_theta = e_z x e_r`` (counter-clockwise about the origin) as a CoefficientFunction."""
    from ngsolve import CoefficientFunction, sqrt, x, y

    r = sqrt(x * x + y * y)
    return CoefficientFunction((-y / r, x / r))


def block(space, i: int) -> slice:
    """The DOF slice of component ``i`` of a compound space."""
    rng = space.Range(i)
    return slice(rng.start, rng.stop)


def row_scale(space, fixed: dict):
    """Row divisors for the scaled Newton residual of a compound ``space``.

    Rows are divided by ``|J_ii|`` (so they read in units of their unknown), except the rows
    of the components in ``fixed`` (``{component: array or number}``): saddle-point rows
    (pressure, multipliers) have no diagonal and get the given divisors instead.
    """
    import scipy.sparse as sp

    ndof = space.ndof
    slices = [(block(space, i), value) for i, value in fixed.items()]

    def scale(jacobian) -> np.ndarray:
        diag = np.abs(sp.csr_matrix(jacobian.CSR(), shape=(ndof, ndof)).diagonal())
        for rows, value in slices:
            diag[rows] = value
        return np.where(diag > 0, diag, 1.0)

    return scale
