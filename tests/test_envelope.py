"""The envelope (issue 15 item 1): one parameter at a time, every case converged or refused.

CI: a reduced envelope on the reduced annulus of test_creep.py (``R_i = 10``, ``R_o = 30``,
``L = 8``, 0.3 d on the intruder), run through the sweep engine as examples/envelope.toml is:
one cold creep solve per class (``L/d``, ``D/d``, ``A``, ``mu_s``, wall speed) at
``F/F_c = 0.5`` walked to 0.75, force control with the wall at rest, and a short drag chain,
each with a physical check. ``-m slow``: the full envelope of examples/envelope.toml and
examples/envelope-drag.toml on the paper geometry and default mesh (hours; docs/envelope.md).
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
PAPER = {"geometry.distance": 8.0, "geometry.diameter": 2.0, "material.A": 1.8, "material.mu_s": 0.3819,
         "wall_speed": 1e-5}


def reduced_spec() -> dict:
    zipped = {key: [row.get(key, value) for row in ROWS.values()] for key, value in PAPER.items()}
    return {"sweep": {"name": "envelope-reduced", "kind": "intruder", "ladder": "force_ratio",
                      "critical_force": REDUCED_CRITICAL_FORCE},
            "base": {**REDUCED, "wall_speed": 1e-5}, "axes": {"force_ratio": [0.5, 0.75]}, "zip": [zipped]}


def results(out: Path) -> list[dict]:
    db = sqlite3.connect(out / "catalog.sqlite")
    db.row_factory = sqlite3.Row
    try:
        table = [dict(r) for r in db.execute("SELECT * FROM cases")]
    finally:
        db.close()
    return table


def case_result(out: Path, row: dict) -> dict:
    return json.loads((out / row["result_dir"] / "result.json").read_text())


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("envelope") / "out"
    spec = parse_spec(reduced_spec())
    summary = run_sweep(spec, out, serial=True, progress=False)
    speeds = {}
    for row in results(out):
        params = json.loads(row["params"])
        cls = next(name for name, r in ROWS.items() if all(params[k] == r.get(k, PAPER[k]) for k in PAPER))
        speeds[cls, params["force_ratio"]] = (row, None if row["status"] != "done" else case_result(out, row))
    return summary, speeds


def test_every_reduced_case_converges(reduced):
    summary, speeds = reduced
    failed = {k: row["reason"] for k, (row, _) in speeds.items() if row["status"] != "done"}
    assert not failed and summary["counts"]["done"] == 2 * len(ROWS)
    for (cls, _), (row, res) in speeds.items():
        assert res["converged"] and (cls == "at rest" or res["factorizations"] > 0)


def speed(reduced, cls, ratio):
    return reduced[1][cls, ratio][1]["intruder_speed"]


def test_creep_is_faster_under_the_larger_force_in_every_class(reduced):
    for cls in ROWS:
        if cls != "at rest":
            assert speed(reduced, cls, 0.75) < speed(reduced, cls, 0.5) < 0, cls  # along the load, faster


def test_each_parameter_moves_the_creep_speed_its_way(reduced):
    """At ``F/F_c = 0.75`` (of the reduced case's ``F_c``): farther from the wall, a smaller
    nonlocal amplitude or a larger disc creeps slower; a lower ``mu_s`` (a weaker material
    under the same force) faster; ``V_c/(Omega R_i)`` nearly rate independent (paper Fig. 3)."""
    v = {cls: speed(reduced, cls, 0.75) for cls in ROWS}
    assert abs(v["L/d"]) < abs(v["base"])
    assert abs(v["A"]) < abs(v["base"])
    assert abs(v["D/d"]) < abs(v["base"])
    assert abs(v["mu_s"]) > abs(v["base"])
    ratio = (v["wall speed"] / 1e-4) / (v["base"] / 1e-5)
    assert 0.8 < ratio < 1.0  # measured: the approach to rate independence is from below (test_creep.py)


def test_force_at_rest_below_the_critical_force_is_no_flow(reduced):
    for ratio in (0.5, 0.75):
        res = reduced[1]["at rest", ratio][1]
        assert res["state"] == "at_rest" and res["intruder_speed"] == 0.0
        assert res["critical_force_over_PaD"] == REDUCED_CRITICAL_FORCE


def test_drag_force_grows_with_the_speed_and_exceeds_the_critical_force(tmp_path):
    """The drag class on the reduced geometry: a chain 1e-2 -> 1e-3 (the envelope's walk down),
    the force rate dependent and above the plateau ``F_c``."""
    spec = parse_spec({"sweep": {"name": "drag-reduced", "kind": "intruder", "ladder": "speed"},
                       "base": {**REDUCED, "wall_speed": 0.0}, "axes": {"speed": [1e-2, 1e-3]}})
    summary = run_sweep(spec, tmp_path / "out", serial=True, progress=False)
    assert summary["counts"]["done"] == 2
    table = {json.loads(r["params"])["speed"]: case_result(tmp_path / "out", r) for r in results(tmp_path / "out")}
    assert table[1e-2]["force_over_PaD"] > table[1e-3]["force_over_PaD"] > REDUCED_CRITICAL_FORCE


@pytest.mark.slow
@pytest.mark.parametrize("name", ["envelope.toml", "envelope-drag.toml"])
def test_full_envelope(name, tmp_path):
    """The full envelope on the paper geometry and default mesh (hours of solver time): every
    case of the spec done (a refused case fails at spec load, before this runs)."""
    spec = load_spec(ROOT / "examples" / name)
    summary = run_sweep(spec, tmp_path / "out", serial=True, progress=False)
    failed = {r["label"]: r["reason"] for r in results(tmp_path / "out") if r["status"] != "done"}
    assert not failed and summary["counts"]["done"] == len(spec.cases)
