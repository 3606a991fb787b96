"""Field output of 2D solutions: VTU for ParaView, in normalized (not scaled) units."""

from __future__ import annotations

from pathlib import Path


def write_vtu(solution, path: Path) -> None:
    """Write velocity, pressure, fluidity, stress ratio and strain rate to ``path`` (.vtu).

    For the axisymmetric cell the mesh is the (r, z) half-plane and the velocity has the
    components ``(v_r, v_z, v_theta)``.
    """
    from ngsolve import VTKOutput

    law = solution.law() if callable(solution.law) else solution.law
    W = law.speed_scale
    u, P, G = solution.velocity, solution.pressure, solution.scaled_fluidity
    # the axisymmetric cell's velocity is a tuple (u_r, u_z, u_theta); VTK gets one vector
    coefs = [W * getattr(solution, "velocity_vector", u), P, W * G, law.stress_ratio(u, G), W * law.strain_rate(u)]
    names = ["velocity", "pressure", "fluidity", "stress_ratio", "strain_rate"]
    stem = str(Path(path).with_suffix(""))
    VTKOutput(ma=solution.mesh, coefs=coefs, names=names, filename=stem, subdivision=1).Do()
