"""Studies beside the main job: the child fills a cache that the main process then reuses."""

import os
from pathlib import Path

import pytest

from ngf.studies import beside


def _write_marker(where: str, log) -> None:
    """write a marker file"""
    log("child: writing the marker")
    print("progress on stdout", flush=True)
    Path(where, "marker.txt").write_text(str(os.getpid()))


def _fail(where: str, log) -> None:
    """fail"""
    raise RuntimeError("the child failed")


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs a second core")
def test_the_child_runs_in_another_process_and_logs_to_its_file(tmp_path):
    messages = []
    process = beside.start_beside(_write_marker, (str(tmp_path),), tmp_path / "side.log", messages.append)
    beside.wait_beside(process, messages.append)
    assert process.exitcode == 0 and int((tmp_path / "marker.txt").read_text()) != os.getpid()
    assert "child: writing the marker" in (tmp_path / "side.log").read_text()
    assert "progress on stdout" in (tmp_path / "side.log").read_text()
    assert any("second process" in m for m in messages)


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs a second core")
def test_a_failing_child_is_reported_not_raised(tmp_path):
    messages = []
    process = beside.start_beside(_fail, (str(tmp_path),), tmp_path / "side.log", messages.append)
    beside.wait_beside(process, messages.append)
    assert process.exitcode != 0 and "the child failed" in (tmp_path / "side.log").read_text()
    assert any("computed here" in m for m in messages)


def test_no_second_core_no_child(monkeypatch, tmp_path):
    monkeypatch.setattr(beside.os, "cpu_count", lambda: 1)
    assert beside.start_beside(_write_marker, (str(tmp_path),), tmp_path / "side.log") is None
    beside.wait_beside(None)  # nothing to wait for
