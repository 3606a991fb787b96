"""The ``F_c`` cache: keyed on the drag run and on the source of the ngf package, so a code
change (without a version bump) recomputes; ``--no-cache`` bypasses it. The drag chain is
replaced by a cheap fake that counts its calls (no solve)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import ngf.api as api
from ngf.cli import main
from ngf.results import Result


@pytest.fixture
def chain(monkeypatch, tmp_path):
    """A fake drag chain (``F_c`` = 2.0 + 0.1 per call) and an empty cache in ``tmp_path``."""
    calls = []

    def fake_drag_curve(run, speeds, log=None, **kw):
        calls.append(run)
        return [{"force_over_PaD": 2.0 + 0.1 * len(calls)}]

    monkeypatch.setenv("NGF_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(api, "drag_curve", fake_drag_curve)
    return calls


def reduced(**kw):
    return api.intruder_run(L=8.0, speed=1e-7, geometry={"inner_radius": 10.0, "outer_radius": 30.0}, mesh="coarse", **kw)


def test_a_cached_value_is_reused_and_says_what_it_was_computed_from(chain, tmp_path):
    first = api.critical_force(reduced(), log=lambda m: None)
    assert api.critical_force(reduced(), log=lambda m: None) == first == 2.1 and len(chain) == 1
    assert chain[0].speed == 1e-7 and chain[0].wall_speed == 0.0
    (entry,) = (tmp_path / "cache" / "critical-force").glob("*.json")
    stored = json.loads(entry.read_text())
    assert stored["ngf_source_sha256"] == api.source_hash() and stored["run"]["geometry"]["distance"] == 8.0


def test_a_changed_code_hash_recomputes(chain, monkeypatch):
    api.critical_force(reduced(), log=lambda m: None)
    monkeypatch.setattr(api, "source_hash", lambda: "0" * 64)  # as after an edit of any solver file
    assert api.critical_force(reduced(), log=lambda m: None) == pytest.approx(2.2) and len(chain) == 2
    assert api.critical_force(reduced(), log=lambda m: None) == pytest.approx(2.2) and len(chain) == 2


def test_a_changed_configuration_recomputes(chain):
    api.critical_force(reduced(), log=lambda m: None)
    api.critical_force(reduced(material={"A": 1.5}), log=lambda m: None)
    assert len(chain) == 2


def test_no_cache_neither_reads_nor_writes(chain, tmp_path):
    api.critical_force(reduced(), log=lambda m: None)
    assert api.critical_force(reduced(), log=lambda m: None, cache=False) == pytest.approx(2.2)
    assert api.critical_force(reduced(), log=lambda m: None) == pytest.approx(2.1)  # the stored value kept
    assert len(chain) == 2


def test_the_source_hash_changes_with_any_source_file(tmp_path):
    package = tmp_path / "ngf"
    shutil.copytree(Path(api.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__"))
    before = api.source_hash(package)
    assert before == api.source_hash(Path(api.__file__).parent)  # content, not location
    (package / "fem" / "forms.py").write_text((package / "fem" / "forms.py").read_text() + "\n# edited\n")
    assert api.source_hash(package) != before
    (package / "notes.txt").write_text("not code")  # only *.py files count
    (package / "fem" / "forms.py").write_text((Path(api.__file__).parent / "fem" / "forms.py").read_text())
    assert api.source_hash(package) == before


def _fake_creep_result(run, log=None, **options):
    data = {"converged": True, "force_over_PaD": run.force, "intruder_speed": -1e-8, "newton_iterations": 0,
            "dofs": 1, "timings": {"total": 0.0}}
    return Result(data, {"r_over_d": np.array([1.0])}, profile_key="radial_profile")


@pytest.mark.parametrize("extra, chains", [([], 1), (["--no-cache"], 2)])
def test_cli_force_ratio_uses_the_cache_unless_no_cache(chain, monkeypatch, tmp_path, extra, chains):
    """``ngf intruder --force-ratio`` twice: one drag chain with the cache, two with
    ``--no-cache``; the result records the F_c it used."""
    monkeypatch.setattr(api, "run_intruder", _fake_creep_result)
    for i in range(2):
        out = tmp_path / f"o{i}"
        argv = ["intruder", "--L", "8", "--force-ratio", "0.75", "--wall-speed", "1e-5", "--mesh", "coarse",
                "--out", str(out), "--quiet", *extra]
        assert main(argv) == 0
    assert len(chain) == chains
    data = json.loads((out / "result.json").read_text())
    assert data["critical_force_over_PaD"] == pytest.approx(2.0 + 0.1 * chains)
    assert data["force_ratio"] == pytest.approx(0.75)


def test_creep_curve_accepts_no_cache(chain, monkeypatch, tmp_path):
    from ngf.studies import creep

    seen = {}
    monkeypatch.setattr(creep, "creep_study", lambda run, out, critical_force=None, **kw: seen.update(fc=critical_force) or {})
    argv = ["creep-curve", "--L", "8", "--force-ratios", "0.75", "--wall-speed", "1e-5", "--mesh", "coarse",
            "--out", str(tmp_path / "c"), "--quiet"]
    assert main(argv) == 0 and main(argv + ["--no-cache"]) == 0
    assert len(chain) == 2 and seen["fc"] == pytest.approx(2.2)


def test_cli_force_ratio_with_other_knobs_does_not_reuse_a_cached_critical_force(chain, monkeypatch, tmp_path):
    """``F_c`` is keyed on the material and cell flags: ``--force-ratio`` with another ``A``,
    ``mu_s``, ``b`` or radius computes its own, on the run given; a repeat reads the cache."""
    monkeypatch.setattr(api, "run_intruder", _fake_creep_result)
    base = ["intruder", "--L", "8", "--force-ratio", "0.75", "--wall-speed", "1e-5", "--mesh", "coarse", "--quiet"]
    knobs = [[], ["--A", "1.2"], ["--mu-s", "0.35"], ["--b", "0.8"], ["--inner-radius", "50"], ["--outer-radius", "150"],
             ["--A", "1.2"]]
    for i, extra in enumerate(knobs):
        assert main([*base, *extra, "--out", str(tmp_path / f"o{i}")]) == 0
    assert len(chain) == 6  # the repeat of --A 1.2 is read from the cache
    first, a, mu_s, b, inner, outer = chain
    assert (a.material.A, mu_s.material.mu_s, b.material.b) == (1.2, 0.35, 0.8) and first.material.A == 1.8
    assert (inner.geometry.inner_radius, outer.geometry.outer_radius) == (50.0, 150.0)
    data = json.loads((tmp_path / "o6" / "result.json").read_text())
    assert data["critical_force_over_PaD"] == pytest.approx(2.2)  # the --A 1.2 value, not the paper material's


def test_creep_curve_critical_force_sees_the_knobs(chain, monkeypatch, tmp_path):
    from ngf.studies import creep

    monkeypatch.setattr(creep, "creep_study", lambda run, out, **kw: {})
    argv = ["creep-curve", "--L", "8", "--force-ratios", "0.75", "--wall-speed", "1e-5", "--mesh", "coarse",
            "--A", "1.5", "--mu-s", "0.33", "--quiet"]
    assert main([*argv, "--out", str(tmp_path / "c")]) == 0
    assert len(chain) == 1 and (chain[0].material.A, chain[0].material.mu_s) == (1.5, 0.33)
