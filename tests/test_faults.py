"""Faults that lose nothing (issue 17): a damaged, foreign or missing catalog, a deleted case
folder, a full disk or read-only folder, a kill in the middle of a write, and checkpoints of
a killed continuation. Each asserts the outcome: the message and exit status, the cases
recovered, the numbers equal. Cheap cases: the 1D annular sweep of test_sweep.py (4 cases)
and one creep family on the reduced annulus."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_sweep import SPEC_1D, computed, rows, write_spec

from ngf import checkpoint, cli
from ngf.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[1]


def sweep(spec, out, *extra) -> int:
    return cli.main(["sweep", str(spec), "--out", str(out), "--serial", "--quiet", *extra])


@pytest.fixture
def finished(tmp_path):
    """A finished 1D sweep (2 ladders of 2 wall speeds)."""
    spec = write_spec(tmp_path, SPEC_1D.format(num=2))
    assert sweep(spec, tmp_path / "out") == 0
    return spec, tmp_path / "out"


def done_counts(out) -> dict:
    table = rows(out)
    return {s: sum(r["status"] == s for r in table) for s in ("done", "pending", "failed")}


def refused(capsys, argv, *words) -> str:
    """``argv`` exits 2 with one message naming the catalog and the rebuild, no traceback."""
    capsys.readouterr()
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and all(w in err for w in words), err
    return err


# --- the catalog ----------------------------------------------------------------------------


def test_truncated_catalog_is_refused_and_rebuilt(finished, capsys):
    spec, out = finished
    cat = out / "catalog.sqlite"
    with open(cat, "r+b") as fh:  # a full disk or an interrupted copy: the file cut short
        fh.truncate(cat.stat().st_size // 2)
    for argv in (["sweep", "status", str(out)], ["sweep", str(spec), "--out", str(out), "--serial", "--quiet"],
                 ["sweep", "export", str(out), "--csv", str(out / "x.csv")]):
        refused(capsys, argv, str(cat), "damaged", f"ngf sweep rebuild {out}")
    assert cli.main(["sweep", "rebuild", str(out)]) == 0
    assert "4 done, 0 pending" in capsys.readouterr().out
    assert list(out.glob("catalog.sqlite.broken-*"))  # the damaged file is kept aside
    assert done_counts(out) == {"done": 4, "pending": 0, "failed": 0}
    assert {r["label"] for r in rows(out)} >= {"material.A=1.2, wall_speed=1e-06"}  # rows as before
    assert run_sweep(spec, out, serial=True, progress=False)["run_now"] == 0  # nothing recomputed
    assert set(computed(out).values()) == {1}


def test_rebuild_lists_unfinished_cases_as_pending(finished, capsys):
    spec, out = finished
    victim = next(r for r in rows(out) if r["position"] == 1)
    (out / victim["result_dir"] / "done.json").unlink()  # unfinished: no done.json
    (out / "catalog.sqlite").write_bytes(b"not a database" * 100)
    refused(capsys, ["sweep", "status", str(out)], "damaged")
    assert cli.main(["sweep", "rebuild", str(out)]) == 0
    assert done_counts(out) == {"done": 3, "pending": 1, "failed": 0}  # from the spec kept in DIR/specs
    assert sweep(spec, out) == 0 and done_counts(out)["done"] == 4


def test_catalog_of_another_sweep_is_refused(finished, tmp_path, capsys):
    spec, out = finished
    other = write_spec(tmp_path, SPEC_1D.format(num=1).replace('"t1d"', '"other"'), "other.toml")
    assert sweep(other, tmp_path / "other") == 0
    shutil.copy(tmp_path / "other" / "catalog.sqlite", out / "catalog.sqlite")
    for suffix in ("-wal", "-shm"):
        (out / f"catalog.sqlite{suffix}").unlink(missing_ok=True)
    refused(capsys, ["sweep", "status", str(out)], "not this folder's catalog", "rebuild")
    refused(capsys, ["sweep", str(spec), "--out", str(out), "--serial", "--quiet"], "not this folder's catalog")
    assert cli.main(["sweep", "rebuild", str(out)]) == 0
    assert done_counts(out)["done"] == 4 and sweep(spec, out) == 0
    assert set(computed(out).values()) == {1}


def test_missing_catalog_is_refused_and_rebuilt(finished, capsys):
    spec, out = finished
    for p in out.glob("catalog.sqlite*"):
        p.unlink()
    refused(capsys, ["sweep", "status", str(out)], "missing", "4 finished cases", "rebuild")
    refused(capsys, ["sweep", str(spec), "--out", str(out), "--serial", "--quiet"], "missing")
    assert cli.main(["sweep", "rebuild", str(out)]) == 0
    assert done_counts(out)["done"] == 4


def test_deleted_case_folder_is_run_again(finished, capsys):
    spec, out = finished
    victim = rows(out)[0]
    shutil.rmtree(out / victim["result_dir"])
    capsys.readouterr()
    assert sweep(spec, out) == 0
    assert "1 finished cases had no files" in capsys.readouterr().err
    assert done_counts(out)["done"] == 4 and (out / victim["result_dir"] / "result.json").exists()
    counts = computed(out)
    assert counts[victim["case_hash"]] == 2 and sum(counts.values()) == 5  # only the lost case again


def test_reproduce_folder_is_rebuilt_from_its_points(tmp_path):
    """A ``reproduce`` folder keeps no spec: its finished points come back as done rows
    (their ``done.json`` names them), which the next ``ngf reproduce`` does not rerun."""
    point = tmp_path / "cases" / "creep-L8" / "F=1.5,W=1e-05"
    point.mkdir(parents=True)
    (point / "result.json").write_text(json.dumps({"config": {"geometry": {"distance": 8.0}}}))
    rec = {"case_hash": "abc", "status": "done", "result_dir": "cases/creep-L8/F=1.5,W=1e-05", "scalars": {"x": 1.0},
           "case": {"sweep": "reproduce", "kind": "intruder", "ladder": "l1", "position": 0, "label": "point=...",
                    "params": {}, "config": {}}}
    (point / "done.json").write_text(json.dumps(rec))
    assert cli.main(["sweep", "rebuild", str(tmp_path)]) == 0
    (row,) = rows(tmp_path)
    assert row["status"] == "done" and row["ladder"] == "l1" and json.loads(row["scalars"]) == {"x": 1.0}


# --- full disk, read-only folder, a kill in the middle of a write --------------------------


def test_full_disk_stops_the_sweep_and_loses_nothing(tmp_path, monkeypatch, capsys):
    import ngf.results

    spec = write_spec(tmp_path, SPEC_1D.format(num=2))
    out = tmp_path / "out"
    real, calls = ngf.results.write_profile_csv, []

    def full_disk(path, profile):  # the second case's files hit a full disk
        calls.append(path)
        if len(calls) == 2:
            real(path, profile)  # part of it reaches the disk first
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real(path, profile)

    monkeypatch.setattr(ngf.results, "write_profile_csv", full_disk)
    assert sweep(spec, out) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and "run the same command again" in err and "Traceback" not in err
    assert done_counts(out) == {"done": 1, "pending": 3, "failed": 0}  # the case in flight: pending
    assert {r["status"] for r in rows(out)} <= {"done", "pending"}
    assert len(list(out.rglob("result.json"))) == 1 and not list(out.rglob(".ngf-tmp*"))
    monkeypatch.setattr(ngf.results, "write_profile_csv", real)
    assert sweep(spec, out) == 0 and done_counts(out)["done"] == 4
    assert set(computed(out).values()) == {1}


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder (CI runs as root: the "
                    "fault injector of test_full_disk_stops_the_sweep_and_loses_nothing covers it)")
def test_read_only_folder_stops_the_sweep(finished, capsys):
    spec, out = finished
    victim = rows(out)[0]
    shutil.rmtree(out / victim["result_dir"])
    (out / "cases").chmod(0o555)
    try:
        assert sweep(spec, out) == 2
        assert "Permission denied" in capsys.readouterr().err
    finally:
        (out / "cases").chmod(0o755)
    assert done_counts(out) == {"done": 3, "pending": 1, "failed": 0}


KILLED_WRITE = """
import sys, time
from ngf import results
with results.atomic_path(sys.argv[1]) as tmp:  # a result file reaching the disk in pieces
    with open(tmp, "w") as fh:
        fh.write('{"converged": true, ')
        fh.flush()
        print("writing", flush=True)
        time.sleep(60)
"""


def test_sigkill_mid_write_leaves_no_result(tmp_path):
    target = tmp_path / "case" / "result.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen([sys.executable, "-c", KILLED_WRITE, str(target)], env=env, stdout=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == "writing"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert not target.exists()  # only the hidden temporary, which nothing reads
    assert [p.name.startswith(".ngf-tmp-") for p in target.parent.iterdir()] == [True]


# --- checkpoints ----------------------------------------------------------------------------


def test_checkpoint_round_trip_and_validation(tmp_path):
    log = []
    path, vec = tmp_path / "ck", np.linspace(0, 1, 7)
    h = checkpoint.config_hash({"run": 1})
    assert checkpoint.load(path, h, log=log.append) is None and not log  # none saved: no message
    checkpoint.save(path, {"state": vec}, h, {"speed": 1e-3, "step": 4}, [{"t": 0.0}, {"t": 0.5}])
    ck = checkpoint.load(path, h, {"state": 7}, log=log.append)
    assert np.array_equal(ck.state, vec) and ck.meta == {"speed": 1e-3, "step": 4} and ck.history[1] == {"t": 0.5}
    assert "resuming" in log[-1]
    assert checkpoint.load(path, checkpoint.config_hash({"run": 2}), log=log.append) is None
    assert "another configuration" in log[-1]
    assert checkpoint.load(path, h, {"state": 8}, log=log.append) is None and "8 expected" in log[-1]
    np.save(path / "state.npy", vec * 2)  # a vector newer than its JSON: a save cut short
    assert checkpoint.load(path, h, log=log.append) is None and "checksum" in log[-1]
    (path / "checkpoint.json").write_text("{")
    assert checkpoint.load(path, h, log=log.append) is None and "unreadable" in log[-1]
    assert checkpoint.clear(path) and not path.exists() and not checkpoint.clear(path)
    ck = checkpoint.Checkpointer(path, h, interval=3600, log=log.append)
    assert not ck.save(vec) and ck.save(vec, force=True) and ck.load({"state": 7}) is not None


def test_killed_creep_family_resumes_from_its_checkpoint(tmp_path):
    """A family killed after its second point goes on from the checkpoint of its first (the
    base state): the same sequence of solves, so the recomputed point equals the one written
    before the kill (measured: 4.7e-15 relative; 8e-15 for a drag chain)."""
    from test_creep import SMALL, SMALL_MESH

    from ngf.api import intruder_run
    from ngf.studies.creep import creep_study

    run = intruder_run(L=8.0, force=1.5, wall_speed=1e-5, mesh_settings=SMALL_MESH, **SMALL)
    point = tmp_path / "F=2,W=1e-05" / "result.json"

    class Killed(Exception):
        pass

    def kill_at_second(res, path):
        if res["config"]["force"] == 2.0:
            raise Killed

    with pytest.raises(Killed):
        creep_study(run, tmp_path, forces=[2.0], log=lambda m: None, on_saved=kill_at_second)
    before = json.loads(point.read_text())
    meta = json.loads((tmp_path / "checkpoint" / "checkpoint.json").read_text())["meta"]
    assert meta["position"] == 0 and "base" in meta
    log = []
    summary = creep_study(run, tmp_path, forces=[2.0], log=log.append)
    assert any("resuming" in m for m in log)
    after = json.loads(point.read_text())
    assert after["intruder_speed"] == pytest.approx(before["intruder_speed"], rel=1e-10, abs=0)
    assert after["newton_iterations"] == before["newton_iterations"]  # the work record is resumed too
    assert summary["force_ladder"]["force_over_PaD"] == pytest.approx([1.5, 2.0])
    assert not (tmp_path / "checkpoint").exists()  # a finished study keeps none
