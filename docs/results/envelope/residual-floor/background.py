# 1D background fluidity g/W at the intruder centre, reduced annulus R_i = 10, R_o = 30, wall speed 1e-5
# (ngf.limits.background_fluidity); run: PYTHONPATH=src python docs/results/envelope/residual-floor/background.py
from ngf.api import intruder_run
from ngf.limits import background_fluidity
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
for A, L in [(1.8, 8), (0.9, 12), (0.9, 16), (0.8, 16), (0.7, 12), (0.7, 16), (0.6, 16)]:
    try:
        run = intruder_run(L=float(L), force=1.0, wall_speed=1e-5, material={"A": A}, mesh_settings=SMALL_MESH, **SMALL)
        print(A, L, background_fluidity(run))
    except Exception as e:
        print(L, e)
