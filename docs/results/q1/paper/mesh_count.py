"""Elements along the intruder and near it, for the Q1 paper meshes at two intruder sizes (docs/results/q1/README.md (5)).

    PYTHONPATH=src python docs/results/q1/paper/mesh_count.py
"""
import numpy as np
from ngf.api import intruder_run
from ngf.geometry import intruder_mesh, intruder_centre
for size in (0.23, 0.17):
    run = intruder_run(L=24.0, speed=1e-2, mesh="coarse", element="q1", mesh_settings={'wall_size': 0.3, 'outer_size': 5.0, 'grading': 0.25, 'curve_order': 3, 'intruder_size': size})
    g = run.geometry
    m = intruder_mesh(g, run.mesh, g.distance, g.diameter, size, True, interior_size=None, quadrilateral=True)
    nb = sum(1 for e in m.Elements(__import__("ngsolve").BND) if e.mat == "intruder")
    c = intruder_centre(g, g.distance)
    near = 0; quads = 0
    for e in m.Elements():
        pts = np.array([m[v].point for v in e.vertices]); cc = pts.mean(axis=0)
        if e.mat == "granular" and np.hypot(*(cc - np.array(c[:2]))) < 2.0: near += 1
    print(f"intruder size {size}: {m.ne} elements, {nb} edges on the intruder circle (mean length {np.pi*g.diameter/nb:.3f} d), {near} bed elements within 2 d of the centre")
