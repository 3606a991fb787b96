"""The paper's studies on the sweep engine (``ngf.studies.engine``): two creep families of the
reduced geometry as units on a 2-worker LocalCluster, recorded in the catalog, identical to
the direct study, and not rerun when the reproduction is run again."""

import json

import pytest

from ngf.api import intruder_run
from ngf.studies.creep import summarize
from ngf.studies.engine import creep_unit, finished, run_units
from ngf.sweep.catalog import Catalog, open_existing

SMALL = {"geometry": {"inner_radius": 10.0, "outer_radius": 30.0, "diameter": 2.0}}
SMALL_MESH = {"intruder_size": 0.3, "wall_size": 0.5, "outer_size": 3.0, "grading": 0.3, "curve_order": 3}


def family(wall_speed):
    run = intruder_run(L=8.0, force=1.5, wall_speed=wall_speed, mesh_settings=SMALL_MESH, **SMALL)
    return creep_unit(f"creep-W{wall_speed:g}", run, [2.0], [wall_speed / 10], critical_force=None)


def test_families_run_on_two_workers_and_resume(tmp_path):
    units = [family(1e-5), family(1e-4)]
    engine = {"serial": False, "n_workers": 2, "progress": False}
    Catalog(tmp_path).close()  # an earlier reproduction's folder: its catalog, then its stale point
    stale = tmp_path / "cases" / "creep-W1e-05" / "F=9,W=1e-05"  # a point of an earlier configuration
    stale.mkdir(parents=True)
    (stale / "done.json").write_text("{}")
    (tmp_path / "cases" / "creep-W1e-05" / "notes").mkdir()  # not the engine's: kept
    summary = run_units(units, tmp_path, engine, log=lambda m: None)
    assert summary["counts"]["done"] == 6 and summary["run_now"] == 6
    rows = open_existing(tmp_path).rows()
    assert len(rows) == 6 and {r["status"] for r in rows} == {"done"}
    assert not stale.exists() and (stale.parent / "notes").is_dir()
    for r in rows:  # every point's Result and its record beside it
        assert (tmp_path / r["result_dir"] / "result.json").exists()
        assert json.loads((tmp_path / r["result_dir"] / "done.json").read_text())["case_hash"] == r["case_hash"]
    s = summarize(tmp_path / "cases" / "creep-W1e-05", 1.5, 1e-5, [2.0], [1e-6])
    assert s["force_ladder"]["intruder_speed"][1] / 1e-5 == pytest.approx(-0.16289, rel=1e-3)  # as test_creep
    assert s["wall_speed_ladder"]["intruder_speed"][0] / 1e-6 == pytest.approx(-0.03344, rel=1e-3)
    again = run_units(units, tmp_path, engine, log=lambda m: None)
    assert again["run_now"] == 0 and again["counts"]["done"] == 6
    assert len(open_existing(tmp_path).rows()) == 6
    # a finished directory is reused only by the configuration that wrote it
    assert all(finished(tmp_path, u) for u in units)
    changed = creep_unit(units[0].name, units[0].run.model_copy(update={"mesh": units[0].run.mesh.model_copy(
        update={"intruder_size": 0.25})}), [2.0], [1e-6], critical_force=None)
    assert not finished(tmp_path, changed)
    assert not finished(tmp_path, creep_unit(units[0].name, units[0].run, [2.0, 2.2], [1e-6], critical_force=None))


def test_a_failed_family_is_recorded_and_named(tmp_path, monkeypatch):
    """A family whose solve does not converge is recorded as failed with its reason, writes
    no point, and is named so the figures are drawn without it. The cold creep solve is made
    to raise as a stalled continuation does (what is tested is the engine's record; with a
    one-iteration Newton cap instead, the real solver took 206 s at load 6 to exhaust its
    fallbacks, 2026-12-16)."""
    from ngf.errors import ConvergenceError
    from ngf.studies.creep_figures import _failed_families

    def stalls(problem, force, *args, **kw):
        raise ConvergenceError("continuation stalled at 0 (target 1.5)", [1e-3, 9e-4])

    monkeypatch.setattr("ngf.fem.paths.creep.cold_creep_solve", stalls)
    run = intruder_run(L=8.0, force=1.5, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
    unit = creep_unit("creep-bad", run, [2.0], [], critical_force=None)
    summary = run_units([unit], tmp_path, {"serial": True, "progress": False, "echo": False},
                        log=lambda m: None, allow_failed=True)
    assert summary["counts"]["failed"] == 2 and summary["counts"]["done"] == 0
    failed = _failed_families(summary, {"bad": unit})
    assert list(failed) == ["bad"] and "stopped" in failed["bad"]
    assert not list((tmp_path / "cases").rglob("result.json"))
    with pytest.raises(Exception, match="points failed"):
        run_units([unit], tmp_path / "again", {"serial": True, "progress": False, "echo": False}, log=lambda m: None)
