"""The envelope (issue 15 item 1): one parameter at a time, every case converged or refused.

CI: a reduced envelope on the reduced annulus of test_creep.py (``R_i = 10``, ``R_o = 30``,
``L = 8``, 0.3 d on the intruder), run through the sweep engine as examples/envelope.toml is:
one cold creep solve per class (``L/d``, ``D/d``, ``A``, ``mu_s``, wall speed) at
``F/F_c = 0.75``, the force class as a ladder 0.75 -> 0.95 of the reduced case, force control
with the wall at rest below ``F_c``; each with a physical check. The drag class (``V``) on this
geometry is the chain of tests/test_intruder.py (``test_faster_drag_needs_more_force``, and
force at rest above ``F_c`` there): not solved again here (a cold drag start is 97
factorizations, 149 s at load 10). ``-m slow``: the full envelope of examples/envelope.toml
and examples/envelope-drag.toml on the paper geometry and default mesh (hours;
docs/envelope.md).
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from ngf.sweep import load_spec, parse_spec, run_sweep

ROOT = Path(__file__).resolve().parents[1]
REDUCED_CRITICAL_FORCE = 2.378435  # F(1e-7) on this geometry and mesh (docs/intruder.md, 2026-12-16)
REDUCED = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "distance": 8.0, "diameter": 2.0},
           "mesh": {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3},
           "solver": {"progress": False}}
PAPER = {"geometry.distance": 8.0, "geometry.diameter": 2.0, "material.A": 1.8, "material.mu_s": 0.3819,
         "wall_speed": 1e-5}
# one row per class: the reduced creep case, then each parameter varied alone
ROWS = {
    "base": {},
    "L/d": {"geometry.distance": 12.0},
    "D/d": {"geometry.diameter": 3.0},
    "A": {"material.A": 1.2},
    "mu_s": {"material.mu_s": 0.3},
    "wall speed": {"wall_speed": 1e-4},
    "at rest": {"wall_speed": 0.0},
}
RATIOS = (0.75, 0.95)  # the force class: the base row's ladder


def reduced_specs() -> list[dict]:
    """The force ladder of the base row, then one row per class at F/F_c = 0.75 (its base
    case is the ladder's first, done already: the same configuration, the same key)."""
    header = {"kind": "intruder", "critical_force": REDUCED_CRITICAL_FORCE}
    base = {**REDUCED, "wall_speed": 1e-5}
    zipped = {key: [row.get(key, value) for row in ROWS.values()] for key, value in PAPER.items()}
    return [{"sweep": {**header, "name": "envelope-reduced-force", "ladder": "force_ratio"}, "base": base,
             "axes": {"force_ratio": list(RATIOS)}},
            {"sweep": {**header, "name": "envelope-reduced"}, "base": {**base, "force_ratio": RATIOS[0]}, "zip": [zipped]}]


def results(out: Path) -> list[dict]:
    db = sqlite3.connect(out / "catalog.sqlite")
    db.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in db.execute("SELECT * FROM cases")]
    finally:
        db.close()


def case_result(out: Path, row: dict) -> dict:
    return json.loads((out / row["result_dir"] / "result.json").read_text())


def case_class(config: dict) -> tuple[str, float]:
    """(class, F/F_c) of a case from its configuration."""
    values = {"geometry.distance": config["geometry"]["distance"], "geometry.diameter": config["geometry"]["diameter"],
              "material.A": config["material"]["A"], "material.mu_s": config["material"]["mu_s"],
              "wall_speed": config["wall_speed"]}
    cls = next(name for name, r in ROWS.items() if all(values[k] == r.get(k, PAPER[k]) for k in PAPER))
    return cls, round(config["force"] / REDUCED_CRITICAL_FORCE, 12)


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("envelope") / "out"
    summaries = [run_sweep(parse_spec(spec), out, serial=True, progress=False) for spec in reduced_specs()]
    cases = {}
    for row in results(out):
        config = json.loads(row["config"])
        cases[case_class(config)] = (row, case_result(out, row) if row["status"] == "done" else None)
    return summaries, cases


def speed(reduced, cls, ratio=RATIOS[0]):
    return reduced[1][cls, ratio][1]["intruder_speed"]


def test_every_reduced_case_converges(reduced):
    summaries, cases = reduced
    failed = {k: row["reason"] for k, (row, _) in cases.items() if row["status"] != "done"}
    assert not failed and len(cases) == len(ROWS) + len(RATIOS) - 1
    assert all(s["counts"]["failed"] == 0 for s in summaries)
    for (cls, _), (row, res) in cases.items():
        assert res["converged"] and (cls == "at rest" or res["factorizations"] > 0)


def test_creep_is_faster_under_the_larger_force(reduced):
    assert speed(reduced, "base", RATIOS[1]) < 2 * speed(reduced, "base") < 0  # along the load, faster than linear


def test_each_parameter_moves_the_creep_speed_its_way(reduced):
    """At ``F/F_c = 0.75`` (of the reduced case's ``F_c``), against the reduced case
    (measured 2026-12-16: -7.84e-7): farther from the wall (-4.02e-7) or with a smaller
    nonlocal amplitude (-4.29e-7) less fluidity reaches the intruder, it creeps slower; a
    lower ``mu_s`` (a weaker material under the same force, -7.67e-6) faster; a larger disc
    at the same ``F/(P_a D)`` faster (-8.51e-7: smaller is stronger in the nonlocal model, and
    its surface is nearer the wall); ``V_c/(Omega R_i)`` nearly rate independent (paper Fig.
    3), approached from below (0.84 of the 1e-5 value at 1e-4; test_creep.py)."""
    v = {cls: speed(reduced, cls) for cls in ROWS}
    assert abs(v["L/d"]) < 0.75 * abs(v["base"])
    assert abs(v["A"]) < 0.75 * abs(v["base"])
    assert abs(v["D/d"]) > abs(v["base"])
    assert abs(v["mu_s"]) > 2 * abs(v["base"])
    assert 0.7 < (v["wall speed"] / 1e-4) / (v["base"] / 1e-5) < 1.0


def test_force_at_rest_below_the_critical_force_is_no_flow(reduced):
    res = reduced[1]["at rest", RATIOS[0]][1]
    assert res["state"] == "at_rest" and res["intruder_speed"] == 0.0
    assert res["critical_force_over_PaD"] == REDUCED_CRITICAL_FORCE and res["critical_force_source"] == "given"


def test_a_background_fluidity_as_small_as_at_L40_still_converges(monkeypatch):
    """``L/d = 40``'s residual floor on the reduced annulus (docs/envelope.md): at ``A = 0.8``,
    ``L = 16`` the 1D background fluidity at the intruder, ``g/W`` 6.3e-5, is the paper
    geometry's at ``L/d = 40`` (6.0e-5). The force path stalls, the speed walk's first solve
    stops at the floor, and the target force is reached in pseudo time from the force path's
    last state (before: no result, docs/results/envelope/residual-floor/floor_*.log). At
    ``A = 0.8`` step 5 (the amplitude walked at the force, which ``L/d = 40`` at the paper's
    ``A`` never takes) would come first: it is switched off here, so that this stays the test
    of step 6 on the floor it was built for."""
    from ngf.api import intruder_run
    from ngf.errors import ConvergenceError
    from ngf.fem import intruder_probes as probes
    from ngf.fem.intruder import IntruderProblem
    from ngf.fem.paths import creep
    from ngf.fem.paths.creep import cold_creep_solve

    def no_step5(problem, force, why, *args, **kwargs):
        raise ConvergenceError(f"step 5 switched off by the test ({why})", [])

    monkeypatch.setattr(creep, "reference_at_force", no_step5)
    messages = []
    run = intruder_run(L=16.0, force=1.784, wall_speed=1e-5, mesh_settings=REDUCED["mesh"], material={"A": 0.8},
                       geometry={k: v for k, v in REDUCED["geometry"].items() if k != "distance"})
    pb = IntruderProblem(run, speed_scale=1e-5, log=messages.append)
    cold_creep_solve(pb, 1.784)
    assert pb.record.converged and pb.record.final_residual < run.solver.tolerance
    assert probes.forces(pb)["multiplier"] == pytest.approx(1.784, rel=1e-10)
    assert any("in pseudo time from the force path's last converged state" in m for m in messages)
    # measured 2026-12-16: -1.0693487e-9 by this route and -1.0693488e-9 with pseudo time at every step
    assert probes.intruder_speed(pb) == pytest.approx(-1.0693487e-9, rel=1e-6)
    assert probes.extremes(pb)["min_pressure"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["envelope.toml", "envelope-drag.toml"])
def test_full_envelope(name, tmp_path):
    """The full envelope on the paper geometry and default mesh (hours of solver time): every
    case of the spec done (a refused case fails at spec load, before this runs)."""
    spec = load_spec(ROOT / "examples" / name)
    summary = run_sweep(spec, tmp_path / "out", serial=True, progress=False)
    failed = {r["label"]: r["reason"] for r in results(tmp_path / "out") if r["status"] != "done"}
    assert not failed and summary["counts"]["done"] == len(spec.cases)
