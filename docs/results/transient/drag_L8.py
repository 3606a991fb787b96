import time, sys
from ngf.api import intruder_run
from ngf.fem import intruder_probes as probes
from ngf.fem.intruder import IntruderProblem
from ngf.fem.transient import TimeStepper, StepControl
SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}
V = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-4
run = intruder_run(L=8.0, speed=V, mesh_settings=SMALL_MESH, **SMALL, solver={"progress": False})
pb = IntruderProblem(run, speed_scale=V, log=lambda m: None, ring=True)
pb.set_speed(V)
st = TimeStepper(pb, 5e4, 2e5, StepControl(first_step=1e-7, max_step=1.0), log=print)
st.uniform_start()
pb.state.components[5].vec[:] = V / V
t0 = time.time()
D = run.geometry.diameter
def mon():
    f = probes.force(pb)
    return {"force_over_PaD": f, "max_fluidity": st.max_fluidity(), "fluidity_at_intruder": probes.fluidity_at_intruder(pb)}
why = st.advance(until_time=1e-1 / V, monitor=mon, watch="force_over_PaD", steady_tolerance=1e-4)
for r in st.history.rows[::2]:
    print(f"X={r['time']*V:.3e} F {r['force_over_PaD']:.6f} gI {r['fluidity_at_intruder']:.3e} gmax {r['max_fluidity']:.3e}")
print(why, len(st.history.rows), time.time() - t0, st.record.iterations, st.record.factorizations, pb.space.ndof)
