"""Sweeps (issue 5): specification, catalog, serial and Dask runs, interruption, a killed
worker, a failed case. Cheap cases: the 1D annular solver (a wall-speed ladder warm-starts
from the previous wall stress ratio) and one two-point creep ladder on the reduced annulus.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cloudpickle
import pytest
from sigint import default_sigint

from ngf import cli
from ngf.errors import InputError
from ngf.sweep import export_csv, load_spec, parse_spec, run_sweep, status_table
from ngf.sweep.ladder import run_ladder

ROOT = Path(__file__).resolve().parents[1]
cloudpickle.register_pickle_by_value(sys.modules[__name__])  # test tasks run on Dask workers

SPEC_1D = """
[sweep]
name = "t1d"
kind = "annular"
ladder = "wall_speed"

[base]
dim = 1

[axes]
"material.A" = [1.2, 1.8]
wall_speed = {{ start = 1e-6, stop = 1e-3, num = {num}, scale = "log" }}
"""


def write_spec(tmp_path, text, name="spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def rows(out) -> list[dict]:
    db = sqlite3.connect(Path(out) / "catalog.sqlite")
    db.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in db.execute("SELECT * FROM cases")]
    finally:
        db.close()


def results(out) -> dict:
    return {r["case_hash"]: json.loads(r["scalars"]) for r in rows(out) if r["status"] == "done"}


def computed(out) -> dict:
    """How often each case was computed to the end, from the ladders' logs."""
    counts = {}
    for log in (Path(out) / "logs").glob("*.log"):
        for line in log.read_text().splitlines():
            parts = line.split()
            if len(parts) > 3 and parts[1] == "case" and parts[3] == "done":
                h = parts[2].rstrip(":")
                counts[h] = counts.get(h, 0) + 1
    return counts


# --- specification ------------------------------------------------------------------------


def test_spec_expands_products_zips_ranges_into_ladders():
    spec = parse_spec({
        "sweep": {"kind": "annular", "ladder": "wall_speed"},
        "base": {"dim": 1, "mesh": "coarse"},
        "axes": {"material.A": {"start": 1.0, "stop": 2.0, "step": 0.5},
                 "wall_speed": {"start": 1e-6, "stop": 1e-4, "num": 3, "scale": "log"}},
        "zip": [{"geometry.inner_radius": [40.0, 60.0], "geometry.outer_radius": [120.0, 180.0]}],
    })
    assert len(spec.cases) == 3 * 3 * 2 and len(spec.ladders) == 3 * 2
    ladder = spec.ladders[0]
    assert [c.run.wall_speed for c in ladder.cases] == [1e-6, 1e-5, 1e-4]  # in the axis' order
    assert {c.run.material.A for c in ladder.cases} == {1.0}
    assert {(c.run.geometry.inner_radius, c.run.geometry.outer_radius) for c in spec.cases} == {(40, 120), (60, 180)}
    assert spec.cases[0].run.mesh_preset == "coarse" and spec.cases[0].run.mesh.wall_size == 0.4
    assert len({c.hash for c in spec.cases}) == len(spec.cases)


def test_case_hash_is_of_the_normalized_configuration():
    a = parse_spec({"sweep": {"kind": "annular"}, "base": {"dim": 1}, "axes": {"wall_speed": [1e-5]}})
    b = parse_spec({"sweep": {"kind": "annular", "name": "other"}, "base": {"dim": 1, "material": {"A": 1.8}},
                    "axes": {"wall_speed": [1.0e-5]}})
    assert a.cases[0].hash == b.cases[0].hash  # defaults spelled out or not, any sweep name


@pytest.mark.parametrize("data, words", [
    ({"sweep": {"kind": "annular"}, "base": {"dim": 1}, "axes": {"wall_speed": [1e-5, -1.0]}},
     ["wall_speed", "-1.0", "greater than 0"]),
    ({"sweep": {"kind": "annular"}, "base": {"dim": 1, "bogus": 1}}, ["bogus"]),
    ({"sweep": {"kind": "intruder"}, "base": {"wall_speed": 1e-5}, "axes": {"force": [1.0], "speed": [1e-3]}},
     ["exactly one of speed"]),
    ({"sweep": {"kind": "annular", "ladder": "force"}, "axes": {"wall_speed": [1e-5]}}, ["sweep.ladder", "force"]),
    ({"sweep": {"kind": "annular"}, "zip": [{"wall_speed": [1e-5, 1e-4], "material.A": [1.0]}]}, ["zip[0]"]),
    ({"sweep": {"kind": "annular"}, "axes": {"wall_speed": {"start": 1, "stop": 2}}}, ["axes.wall_speed"]),
    ({"sweep": {"kind": "annular"}, "base": {"mesh": "huge"}}, ["mesh", "huge"]),
    ({"sweep": {"kind": "cube"}}, ["sweep.kind"]),
    ({"sweep": {"kind": "intruder"}, "base": {"wall_speed": 1e-5}, "axes": {"force_ratio": [0.75]}},
     ["sweep.critical_force", "force_ratio"]),
    ({"sweep": {"kind": "intruder", "critical_force": 2.4}, "base": {"wall_speed": 1e-5, "force": 1.0},
      "axes": {"force_ratio": [0.75]}}, ["force_ratio", "not both"]),
    ({"sweep": {"kind": "intruder", "critical_force": 2.4}, "base": {"wall_speed": 1e-5},
      "axes": {"force_ratio": [-0.5]}}, ["force_ratio", "-0.5", "[0, 20]"]),
    ({"sweep": {"kind": "annular", "critical_force": 2.4}, "axes": {"force_ratio": [0.5]}}, ["force_ratio", "annular"]),
    ({"sweep": {"kind": "intruder", "critical_force": -1.0}, "base": {"wall_speed": 1e-5, "force": 1.0}},
     ["sweep.critical_force"]),
])
def test_spec_errors_name_the_field(data, words):
    with pytest.raises(InputError) as err:
        parse_spec(data)
    assert all(w in str(err.value) for w in words), str(err.value)


def test_force_ratio_is_relative_to_the_sweep_critical_force():
    """``force_ratio`` sets ``force = ratio * critical_force``; 0 is the force-free intruder; a
    force with the wall at rest (force control at rest) is a case, with the drag floors."""
    spec = parse_spec({"sweep": {"kind": "intruder", "critical_force": 2.5}, "base": {"wall_speed": 1e-5},
                       "zip": [{"force_ratio": [0.0, 0.75, 1.1], "wall_speed": [1e-5, 1e-5, 0.0]}]})
    assert [c.run.force for c in spec.cases] == [0.0, 0.75 * 2.5, 1.1 * 2.5]
    assert [c.params["force_ratio"] for c in spec.cases] == [0.0, 0.75, 1.1]
    at_rest = spec.cases[2].run
    assert at_rest.wall_speed == 0 and at_rest.regularization.fluidity_floor == 1e-4  # the drag floors


def test_envelope_spec_holds_every_class():
    """examples/envelope.toml: one parameter at a time from the paper's creep case, each value
    of issue 15's lists once (the drag speeds are examples/envelope-drag.toml)."""
    cases = load_spec(ROOT / "examples" / "envelope.toml").cases
    paper = {"geometry.distance": 24.0, "geometry.diameter": 2.0, "material.A": 1.8, "material.mu_s": 0.3819,
             "force_ratio": 0.75, "wall_speed": 1e-5}
    varied = {}
    for c in cases:
        changed = [k for k in paper if c.params[k] != paper[k]]
        changed = ["force_ratio"] if changed == ["force_ratio", "wall_speed"] else changed  # at rest: both
        assert len(changed) <= 1, c.label()
        for k in changed:
            varied.setdefault(k, set()).add(c.params[k])
    assert varied["geometry.distance"] == {4.0, 12.0, 34.0, 40.0, 50.0, 60.0, 80.0}
    assert varied["geometry.diameter"] == {1.0, 4.0, 8.0}
    assert varied["material.A"] == {0.48, 0.9, 1.2, 2.5}
    assert varied["material.mu_s"] == {0.2, 0.5}
    assert varied["wall_speed"] == {1e-7, 1e-6, 1e-4, 1e-3, 1e-2}
    assert varied["force_ratio"] == {0.0, 0.5, 0.95, 1.1}
    assert {c.run.force for c in cases if c.run.wall_speed == 0} == {0.5 * 2.429774135380553, 1.1 * 2.429774135380553}
    drag = load_spec(ROOT / "examples" / "envelope-drag.toml")
    assert len(drag.ladders) == 1 and [c.run.speed for c in drag.cases] == [10.0**-k for k in range(1, 9)]


def test_examples_parse():
    quick = load_spec(ROOT / "examples" / "quick-sweep.toml")
    assert len(quick.cases) >= 8 and len(quick.ladders) >= 2
    from ngf.config import load_run

    for path in (ROOT / "examples").glob("*.toml"):  # run files (one case, ``ngf run``) are named run-*.toml
        assert load_run(path) if path.name.startswith("run-") else load_spec(path).cases


# --- runs ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def serial_1d(tmp_path_factory):
    """The 1D spec (2 ladders of 4 wall speeds), run serially through the CLI."""
    tmp = tmp_path_factory.mktemp("serial")
    spec = write_spec(tmp, SPEC_1D.format(num=4))
    assert cli.main(["sweep", str(spec), "--out", str(tmp / "out"), "--serial", "--quiet"]) == 0
    return spec, tmp / "out"


def test_serial_sweep_catalog_and_files(serial_1d, tmp_path, capsys):
    spec, out = serial_1d
    table = rows(out)
    assert len(table) == 8 and {r["status"] for r in table} == {"done"}
    by_position = sorted(table, key=lambda r: (r["ladder"], r["position"]))
    assert [r["start"] for r in by_position[:4]] == ["cold", "warm", "warm", "warm"]  # one ladder, chained
    for r in table:
        d = out / r["result_dir"]
        assert {"result.json", "profile.csv", "done.json"} <= set(os.listdir(d))
        assert json.loads((d / "result.json").read_text())["stress_ratio_wall"] == json.loads(r["scalars"])["stress_ratio_wall"]
        assert r["attempts"] == 1 and r["seconds"] > 0 and json.loads(r["provenance"])["ngf_version"]
    # warm starts give the cold numbers
    from ngf.api import annular_run, run_annular

    cold = run_annular(annular_run(1e-3, A=1.8, dim=1))["stress_ratio_wall"]
    warm = [json.loads(r["scalars"]) for r in table if json.loads(r["params"]) == {"material.A": 1.8, "wall_speed": 1e-3}]
    assert warm[0]["stress_ratio_wall"] == pytest.approx(cold, rel=1e-12)
    # status and export
    assert cli.main(["sweep", "status", str(out)]) == 0
    assert "8 cases: 0 pending, 0 running, 8 done, 0 failed" in capsys.readouterr().out
    csv_path = tmp_path / "export.csv"
    assert cli.main(["sweep", "export", str(out), "--csv", str(csv_path)]) == 0
    import csv

    with open(csv_path) as fh:
        exported = list(csv.DictReader(fh))
    assert len(exported) == 8
    assert {"case_hash", "status", "stress_ratio_wall", "wall_speed", "material.A", "seconds"} <= set(exported[0])
    # re-running the same command does nothing
    summary = run_sweep(spec, out, serial=True, progress=False)
    assert summary["run_now"] == 0 and summary["counts"]["done"] == 8 and len(rows(out)) == 8


def test_local_cluster_gives_the_serial_numbers(serial_1d, tmp_path):
    spec, serial_out = serial_1d
    summary = run_sweep(spec, tmp_path / "dask", n_workers=2, progress=False)
    assert summary["workers"] == "LocalCluster(2 workers)" and summary["counts"]["done"] == 8
    assert results(tmp_path / "dask") == results(serial_out)
    assert {r["start"] for r in rows(tmp_path / "dask")} == {"cold", "warm"}


def kill_worker_once(payload, out, report):
    """A ladder task whose worker process is killed (SIGKILL) during its second case (the
    first ladder to get there; once per sweep)."""
    marker = Path(out) / "killed-once"

    def rep(event):
        report(event)
        if event["event"] == "running" and event["case_hash"] == payload["cases"][1]["hash"] and not marker.exists():
            marker.write_text(str(os.getpid()))
            time.sleep(0.5)  # let the event reach the scheduler
            os.kill(os.getpid(), signal.SIGKILL)

    return run_ladder(payload, out, rep)


@pytest.fixture(scope="module")
def cluster():
    """A 2-worker cluster reached by address, as with ``--scheduler tcp://...``."""
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": 3}):
        c = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None, env={"OMP_NUM_THREADS": "1"})
    yield c
    c.close()


def test_killed_worker_is_replaced_and_its_case_retried(serial_1d, cluster, tmp_path):
    spec, serial_out = serial_1d
    out = tmp_path / "killed"
    one_ladder = load_spec(spec)
    summary = run_sweep(one_ladder, out, scheduler=cluster.scheduler_address, task=kill_worker_once, progress=False)
    assert (out / "killed-once").exists()
    assert summary["counts"] == {"pending": 0, "running": 0, "done": 8, "failed": 0}
    table = rows(out)
    assert len(table) == 8
    for h, value in results(out).items():
        assert value["stress_ratio_wall"] == pytest.approx(results(serial_out)[h]["stress_ratio_wall"], rel=1e-12)
    assert sorted(r["attempts"] for r in table) == [1] * 7 + [2]  # the killed case, run twice
    assert set(computed(out).values()) == {1}  # the first case of the ladder was not redone
    assert {r["start"] for r in table if r["attempts"] == 2} == {"cold"}  # no warm state after the restart


def test_failed_case_is_recorded_with_its_reason(tmp_path, capsys):
    spec = write_spec(tmp_path, """
        [sweep]
        name = "fail"
        kind = "annular"
        ladder = "wall_speed"
        [base]
        dim = 1
        [axes]
        wall_speed = [1e-5, 1e-300, 1e-4, 1e-3]
    """)
    out = tmp_path / "out"
    assert cli.main(["sweep", str(spec), "--out", str(out), "--serial", "--quiet"]) == 1
    table = {json.loads(r["params"])["wall_speed"]: r for r in rows(out)}
    assert table[1e-300]["status"] == "failed" and "not converged" in table[1e-300]["reason"]
    assert "outside the range reachable" in table[1e-300]["reason"]
    assert [table[w]["status"] for w in (1e-5, 1e-4, 1e-3)] == ["done"] * 3
    assert table[1e-4]["start"] == "cold" and table[1e-3]["start"] == "warm"  # restart after the failure
    assert "1 failed" in status_table(out)
    export_csv(out, tmp_path / "e.csv")
    assert "outside the range reachable" in (tmp_path / "e.csv").read_text()
    assert run_sweep(spec, out, serial=True, progress=False)["run_now"] == 0  # failed: finished
    summary = run_sweep(spec, out, serial=True, progress=False, retry_failed=True)
    assert summary["run_now"] == 1 and summary["counts"]["failed"] == 1
    assert len(rows(out)) == 4


SLOW_RUNNER = """
import sys, time
from ngf.sweep import run_sweep
from ngf.sweep.ladder import run_ladder

def slow(payload, out, report):  # each case takes 0.4 s longer: time to interrupt
    def rep(event):
        report(event)
        if event["event"] == "running":
            time.sleep(0.4)
    return run_ladder(payload, out, rep)

if __name__ == "__main__":  # worker processes are spawned: they import this file
    try:
        run_sweep(sys.argv[1], sys.argv[2], serial=sys.argv[3] == "serial", n_workers=2, task=slow, progress=False)
    except KeyboardInterrupt:
        sys.exit(130)
"""


def _interrupt(tmp_path, mode: str, sig):
    spec = write_spec(tmp_path, SPEC_1D.format(num=6))
    script = tmp_path / "slow.py"
    script.write_text(SLOW_RUNNER)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, str(script), str(spec), str(out), mode], env=env,
                            start_new_session=True, stderr=subprocess.DEVNULL, preexec_fn=default_sigint)
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            try:
                if sum(r["status"] == "done" for r in rows(out)) >= 3:
                    break
            except sqlite3.OperationalError:  # not created yet
                pass
            assert proc.poll() is None, "the sweep ended before it could be interrupted"
            time.sleep(0.05)
        if sig == signal.SIGKILL:
            os.killpg(proc.pid, sig)  # the client and the worker processes it started
        else:
            os.kill(proc.pid, sig)
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    before = {r["case_hash"]: r for r in rows(out)}
    assert 3 <= sum(r["status"] == "done" for r in before.values()) < 12
    return spec, out, rc, before


def _resume_and_check(spec, out, before):
    assert cli.main(["sweep", str(spec), "--out", str(out), "--serial", "--quiet"]) == 0
    after = rows(out)
    assert len(after) == 12 and len({r["case_hash"] for r in after}) == 12  # no duplicate rows
    assert {r["status"] for r in after} == {"done"}
    for r in after:
        if before[r["case_hash"]]["status"] == "done":  # finished before: untouched
            assert r["finished_at"] == before[r["case_hash"]]["finished_at"] and r["attempts"] == 1
    counts = computed(out)
    assert sorted(counts) == sorted(r["case_hash"] for r in after) and set(counts.values()) == {1}


@pytest.mark.parametrize("mode", ["serial", "dask"])
def test_ctrl_c_leaves_a_consistent_catalog_and_the_rerun_resumes(tmp_path, mode):
    spec, out, rc, before = _interrupt(tmp_path, mode, signal.SIGINT)
    assert rc == 130
    assert {r["status"] for r in before.values()} <= {"done", "pending"}  # nothing left running
    _resume_and_check(spec, out, before)


def test_killed_dask_sweep_resumes(tmp_path):
    spec, out, rc, before = _interrupt(tmp_path, "dask", signal.SIGKILL)
    assert rc == -signal.SIGKILL
    _resume_and_check(spec, out, before)


def test_concurrent_sweeps_on_one_directory_are_refused(tmp_path):
    from ngf.sweep.runner import _lock

    spec = write_spec(tmp_path, SPEC_1D.format(num=1))
    with _lock(tmp_path):
        with pytest.raises(InputError, match="no other sweep"):
            run_sweep(spec, tmp_path, serial=True, progress=False)


def test_creep_ladder_warm_starts(tmp_path):
    """Two forces on the reduced annulus of test_creep.py: a cold solve, then walk_force."""
    spec = write_spec(tmp_path, """
        [sweep]
        name = "creep"
        kind = "intruder"
        ladder = "force"
        [base]
        wall_speed = 1e-5
        geometry = { inner_radius = 10.0, outer_radius = 30.0, distance = 8.0, diameter = 2.0 }
        mesh = { intruder_size = 0.3, wall_size = 0.5, outer_size = 3.0, grading = 0.3, curve_order = 3 }
        [axes]
        force = [1.5, 2.0]
    """)
    summary = run_sweep(spec, tmp_path / "out", serial=True, progress=False)
    assert summary["counts"]["done"] == 2
    table = sorted(rows(tmp_path / "out"), key=lambda r: r["position"])
    assert [r["start"] for r in table] == ["cold", "warm"]
    s = [json.loads(r["scalars"]) for r in table]
    assert [x["force_over_PaD"] for x in s] == pytest.approx([1.5, 2.0], rel=1e-10)
    assert s[1]["intruder_speed"] < s[0]["intruder_speed"] < 0  # faster creep under the larger force
    assert (tmp_path / "out" / table[1]["result_dir"] / "fields.vtu").exists()


def test_force_at_rest_below_the_critical_force_is_a_done_case(tmp_path):
    """Force control with the wall at rest in a sweep (it was refused there): below the
    sweep's ``critical_force`` the case is done at once, the intruder at rest, nothing solved."""
    spec = write_spec(tmp_path, """
        [sweep]
        name = "rest"
        kind = "intruder"
        critical_force = 2.3656
        [base]
        wall_speed = 0.0
        geometry = { inner_radius = 10.0, outer_radius = 30.0, distance = 8.0, diameter = 2.0 }
        mesh = { intruder_size = 0.3, wall_size = 0.5, outer_size = 3.0, grading = 0.3, curve_order = 3 }
        [axes]
        force_ratio = [0.0, 0.5]
    """)
    summary = run_sweep(spec, tmp_path / "out", serial=True, progress=False)
    assert summary["counts"]["done"] == 2
    for r in rows(tmp_path / "out"):
        result = json.loads((tmp_path / "out" / r["result_dir"] / "result.json").read_text())
        assert result["state"] == "at_rest" and result["intruder_speed"] == 0.0 and result["dofs"] == 0
        assert result["critical_force_over_PaD"] == 2.3656 and result["critical_force_source"] == "given"
        assert json.loads(r["scalars"])["force_ratio"] == pytest.approx(json.loads(r["params"])["force_ratio"])


def test_cli_bad_input_exits_2(tmp_path, capsys):
    bad = write_spec(tmp_path, '[sweep]\nkind = "annular"\n[base]\ndim = 1\n[axes]\nwall_speed = [1e-5, 2.0]\n')
    assert cli.main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "wall_speed (case wall_speed=2)" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()  # nothing run, nothing written
    assert cli.main(["sweep", "status"]) == 2
    assert cli.main(["sweep", "status", str(tmp_path)]) == 2
    assert cli.main(["sweep", "export", str(tmp_path)]) == 2


def test_split_bottom_sweep_runs_each_height_cold(tmp_path):
    """Two heights of the reduced cell (R = 30 d, R_s = 24 d, coarse mesh): the shear zone's
    centre moves inward as H grows (measured R_c = 23.43 d at H = 4.8 d, 22.72 d at 7.2 d)."""
    spec = write_spec(tmp_path, """
        [sweep]
        name = "sb"
        kind = "split_bottom"
        [base]
        mesh = "coarse"
        cell = { radius = 30.0, split_radius = 24.0 }
        [axes]
        "cell.height" = [4.8, 7.2]
    """)
    summary = run_sweep(spec, tmp_path / "out", serial=True, progress=False)
    assert summary["counts"]["done"] == 2 and summary["ladders"] == 2
    table = sorted(rows(tmp_path / "out"), key=lambda r: json.loads(r["params"])["cell.height"])
    assert [r["start"] for r in table] == ["cold", "cold"] and [r["kind"] for r in table] == ["split_bottom"] * 2
    low, high = (json.loads(r["scalars"]) for r in table)
    assert 24.0 > low["shear_zone_center_over_d"] > high["shear_zone_center_over_d"]
    assert high["shear_zone_width_over_d"] > low["shear_zone_width_over_d"]
    assert (tmp_path / "out" / table[0]["result_dir"] / "meridian.csv").exists()


def test_incline_and_stopping_height_sweeps(tmp_path):
    """Flowing layers (faster when thicker) and H_stop against its closed form (5e-7 measured)."""
    flow = write_spec(tmp_path, """
        [sweep]
        name = "incline"
        kind = "incline"
        [axes]
        height = [5.0, 10.0]
    """, "flow.toml")
    stop = write_spec(tmp_path, """
        [sweep]
        name = "hstop"
        kind = "stopping_height"
        [base]
        solver = { points = 16 }
        [axes]
        theta_deg = [25.0]
    """, "stop.toml")
    assert run_sweep(flow, tmp_path / "flow", serial=True, progress=False)["counts"]["done"] == 2
    thin, thick = sorted((json.loads(r["scalars"]) for r in rows(tmp_path / "flow")), key=lambda s: s["H_over_d"])
    assert thick["surface_speed"] > thin["surface_speed"] > 0
    assert run_sweep(stop, tmp_path / "stop", serial=True, progress=False)["counts"]["done"] == 1
    (s,) = results(tmp_path / "stop").values()
    assert s["H_stop_over_d"] == pytest.approx(s["H_stop_over_d_closed_form"], rel=1e-5)


@pytest.mark.parametrize("base, words", [({"theta_deg": 20.0}, ["theta_deg", "theta_s"]),
                                         ({"base_fluidity": "zero_flux"}, ["base_fluidity"]),
                                         ({"fluidity_law": "steady"}, ["fluidity_law"])])
def test_a_stopping_height_sweep_without_a_stopping_height_is_refused(base, words):
    with pytest.raises(InputError) as err:
        parse_spec({"sweep": {"kind": "stopping_height"}, "base": base})
    assert all(w in str(err.value) for w in words), str(err.value)
