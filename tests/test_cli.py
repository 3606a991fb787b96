"""The ``ngf`` command: bad input (exit 2, one line naming the field), 1D runs and their files,
the --out/--overwrite rule, ``ngf config``, a 2D run that cannot converge (exit 1, no result)
and one interrupted by Ctrl-C (exit 130, no result)."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import ngf
import ngf.axisym
from bad_input import assert_bad_input, run
from ngf.axisym import solve_axisymmetric
from sigint import default_sigint




BAD_INPUT = [
    # (arguments, words the error message must contain)
    (["--bogus"], ["unrecognized arguments", "--bogus"]),
    (["--A", "0"], ["material.A", "0"]),
    (["--A", "-1"], ["material.A", "-1"]),
    (["--mu-s", "1.5"], ["material.mu_s", "1.5"]),
    (["--mu-s", "0"], ["material.mu_s"]),
    (["--b", "0"], ["material.b"]),
    (["--wall-speed", "-1e-5"], ["wall_speed", "-1e-05"]),
    (["--wall-speed", "0"], ["wall_speed"]),
    (["--wall-speed", "nan"], ["wall_speed", "nan"]),
    (["--wall-speed", "inf"], ["wall_speed"]),
    (["--wall-speed", "2"], ["wall_speed"]),
    (["--outer-radius", "50"], ["outer_radius", "50"]),
    (["--inner-radius", "0"], ["inner_radius"]),
    (["--dim", "3"], ["--dim", "3"]),
    (["--dim", "axisym", "--H", "-1"], ["axisym.height", "-1", "--H"]),
    (["--dim", "axisym", "--H", "0"], ["axisym.height", "0"]),
    (["--dim", "axisym", "--gravity", "maybe"], ["--gravity", "maybe"]),
    (["--dim", "2", "--H", "3"], ["--H", "only with --dim axisym"]),
    (["--dim", "axisym", "--top", "free"], ["axisym.top", "free", "gravity"]),
    (["--dim", "axisym", "--top", "open"], ["--top", "open"]),
    (["--mesh", "nonsense"], ["mesh", "nonsense", "coarse"]),
    (["--max-iterations", "0"], ["max_iterations"]),
    (["--tolerance", "0"], ["tolerance"]),
    (["--wall-size", "0"], ["wall_size"]),
]


@pytest.mark.parametrize("args, words", BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
@pytest.mark.parametrize("dim", [None, "1"])
def test_bad_input_exits_2_naming_the_field(tmp_path, capsys, no_solve, args, words, dim):
    out = tmp_path / "out"
    extra = [] if dim is None or "--dim" in args else ["--dim", dim]
    assert_bad_input(capsys, ["annular", *args, *extra, "--out", str(out), "--quiet"], words, out)


# every other command, and run files: each must be refused before any meshing or solve
BAD_RUNS = [
    (["intruder", "--speed", "-1e-3"], ["speed", "-0.001"]),
    (["intruder", "--speed", "0"], ["speed"]),
    (["intruder", "--speed", "nan"], ["speed", "nan"]),
    (["intruder", "--speed", "5"], ["speed"]),
    (["intruder", "--speed", "1e-3", "--wall-speed", "1e-5"], ["wall_speed", "speed control"]),
    (["intruder", "--force", "-2"], ["force", "-2"]),  # the wall at rest (drag against F_c)
    (["intruder", "--force", "-0.5", "--wall-speed", "0"], ["force", "-0.5", "[0, 50]"]),  # 0 is valid: the force-free intruder
    (["intruder", "--force", "nan", "--wall-speed", "0"], ["force", "nan"]),
    (["intruder", "--force", "60", "--wall-speed", "0"], ["force", "60"]),
    (["intruder", "--force", "2", "--wall-speed", "0", "--mu-s", "1.5"], ["material.mu_s", "1.5"]),  # before F_c
    (["intruder", "--force", "-2", "--wall-speed", "1e-5"], ["force", "-2"]),
    (["intruder", "--force", "inf", "--wall-speed", "1e-5"], ["force"]),
    (["intruder", "--force", "2", "--wall-speed", "-1e-5"], ["wall_speed", "-1e-05"]),
    (["intruder", "--force-ratio", "-0.5", "--wall-speed", "1e-5"], ["force_ratio", "-0.5"]),
    (["intruder", "--force-ratio", "inf", "--wall-speed", "1e-5"], ["force_ratio", "inf"]),
    (["intruder", "--force-ratio", "nan", "--wall-speed", "1e-5"], ["force_ratio", "nan"]),
    (["intruder", "--force-ratio", "-0.75", "--wall-speed", "0"], ["force_ratio", "-0.75"]),
    (["intruder", "--force-ratio", "0.75", "--wall-speed", "1e-5", "--L", "1"], ["geometry.distance", "1"]),
    (["intruder", "--speed", "1e-3", "--L", "0.5"], ["geometry.distance", "0.5"]),
    (["intruder", "--speed", "1e-3", "--L", "2"], ["geometry.distance"]),  # touching the inner wall
    (["intruder", "--speed", "1e-3", "--L", "119"], ["geometry.distance", "119"]),  # past the outer wall
    (["intruder", "--speed", "1e-3", "--L", "500"], ["geometry.distance", "500"]),  # outside the annulus
    (["intruder", "--speed", "1e-3", "--D", "0"], ["geometry.diameter", "0"]),
    (["intruder", "--speed", "1e-3", "--D", "-2"], ["geometry.diameter", "-2"]),
    (["intruder", "--speed", "1e-3", "--D", "60"], ["geometry.distance"]),
    (["intruder", "--speed", "1e-3", "--intruder-size", "0.5"], ["mesh.intruder_size", "0.5", "16 elements"]),
    (["intruder", "--speed", "1e-3", "--D", "0.5"], ["mesh.intruder_size", "16 elements"]),
    (["intruder", "--speed", "1e-3", "--intruder-size", "0"], ["mesh.intruder_size"]),
    (["intruder", "--speed", "1e-3", "--mesh", "huge"], ["mesh", "huge", "coarse"]),
    (["intruder", "--speed", "1e-3", "--fluidity-floor", "-1"], ["regularization.fluidity_floor"]),
    (["intruder", "--speed", "1e-3", "--smoothing", "1"], ["regularization.smoothing"]),
    (["intruder", "--speed", "1e-3", "--max-iterations", "0"], ["solver.max_iterations"]),
    (["intruder", "--speed", "1e-3", "--intruder-fluidity", "wet"], ["--intruder-fluidity", "wet"]),
    (["drag-curve", "--speeds", "1e-3", "-1e-4"], ["speed", "-0.0001"]),
    (["drag-curve", "--speeds", "1e-3", "nan"], ["speed", "nan"]),
    (["drag-curve", "--L", "-3"], ["geometry.distance", "-3"]),
    (["creep-curve", "--forces", "1.0", "-2", "--wall-speed", "1e-5"], ["force", "-2"]),
    (["creep-curve", "--forces", "1.0", "2.0"], ["wall_speed"]),  # at rest: no creep
    (["creep-curve", "--force-ratios", "0.75", "inf", "--wall-speed", "1e-5"], ["force_ratio", "inf"]),
    (["creep-curve", "--wall-speeds", "1e-5", "2", "--force", "2"], ["wall_speed", "2"]),
    (["creep-curve", "--wall-speeds", "1e-5", "-1e-4", "--force-ratio", "0.75"], ["wall_speed", "-0.0001"]),
    (["creep-curve", "--wall-speeds", "1e-5", "--force-ratio", "0.75", "--critical-force", "-1"],
     ["critical_force", "-1"]),
    # the material and cell knobs of every command that solves: the field and its range
    (["intruder", "--speed", "1e-3", "--A", "0"], ["material.A", "0", "(0, 100)"]),
    (["intruder", "--force", "1.8", "--wall-speed", "1e-5", "--mu-s", "1.5"], ["material.mu_s", "1.5", "(0, 1)"]),
    (["intruder", "--speed", "1e-3", "--b", "0"], ["material.b", "(0, 100)"]),
    (["intruder", "--speed", "1e-3", "--inner-radius", "0"], ["geometry.inner_radius", "> 0"]),
    (["intruder", "--speed", "1e-3", "--outer-radius", "50"], ["geometry.outer_radius", "50", ">= inner_radius + 4"]),
    (["intruder", "--speed", "1e-3", "--inner-radius", "10", "--outer-radius", "30"], ["geometry.distance", "24"]),
    (["intruder", "--force-ratio", "0.75", "--wall-speed", "1e-5", "--A", "-1"], ["material.A", "-1"]),  # before F_c
    (["drag-curve", "--A", "100"], ["material.A", "100", "(0, 100)"]),
    (["drag-curve", "--outer-radius", "40"], ["geometry.outer_radius", "40"]),
    (["creep-curve", "--forces", "1.0", "2.0", "--wall-speed", "1e-5", "--mu-s", "0"], ["material.mu_s", "(0, 1)"]),
    (["creep-curve", "--force-ratios", "0.75", "--wall-speed", "1e-5", "--b", "200"], ["material.b", "200"]),
    (["creep-curve", "--wall-speeds", "1e-5", "--force-ratio", "0.75", "--inner-radius", "-5"],
     ["geometry.inner_radius", "-5"]),
    (["transient", "intruder", "--speed", "1e-3", "--A", "0"], ["material.A", "(0, 100)"]),
    (["transient", "intruder", "--force", "2", "--wall-speed", "0"], ["intruder.wall_speed", "creep protocol"]),
    (["creep-curve", "--wall-speeds", "0", "1e-5", "--force", "2"], ["wall_speed", "creep curve"]),
    # the envelope's resolution limit (ngf.limits): the background fluidity at the intruder
    # (1D solution) below 100 g_min; refused before meshing, the allowed distance named
    (["intruder", "--L", "80", "--force", "1.8", "--wall-speed", "1e-5"],
     ["geometry.distance", "80", "<= 4", "fluidity floor", "3.5e-10"]),
    (["intruder", "--A", "0.48", "--force", "1.8", "--wall-speed", "1e-5"],
     ["geometry.distance", "A = 0.48", "7.6e-08", "fluidity_floor below 7.6e-10"]),
    (["intruder", "--force-ratio", "0.75", "--L", "60", "--wall-speed", "1e-5"], ["geometry.distance", "60"]),  # before F_c
    (["creep-curve", "--forces", "1.0", "2.0", "--wall-speed", "1e-5", "--L", "50"], ["geometry.distance", "50"]),
    # the steady drag's speed limit (ngf.limits.DRAG_SPEED_LIMIT): the wake unloads
    (["intruder", "--speed", "0.1"], ["speed", "0.1", "<= 0.01", "wake"]),
    (["drag-curve", "--speeds", "0.1", "1e-2"], ["speed", "0.1", "<= 0.01"]),
    (["transient", "intruder", "--speed", "1e-3", "--outer-radius", "50"], ["geometry.outer_radius", "50"]),
    (["transient", "annular", "--mu-s", "1"], ["material.mu_s", "(0, 1)"]),
    (["run", "no-such-file.toml"], ["config file", "no-such-file.toml"]),
    (["run", "examples/quick-sweep.toml"], ["sweep", "run file"]),
    (["calibrate", "no-such-profile.csv"], ["profile", "no-such-profile.csv"]),
    (["calibrate", "examples/synthetic-profile.csv", "--mu-s", "-0.3"], ["material.mu_s", "-0.3"]),
    (["calibrate", "examples/synthetic-profile.csv", "--wall-speed", "0"], ["wall_speed"]),
    (["config", "check"], ["FILE"]),
    (["config", "check", "no-such-file.toml"], ["config file", "no-such-file.toml"]),
    (["config", "frobnicate"], ["frobnicate"]),
]

# run files for ``ngf config check`` (the tables of result.json's config)
BAD_FILES = [
    ("wall_speed = -1e-5\n", ["wall_speed", "-1e-05"]),
    ("wall_speed = \n", ["valid TOML", "line 1"]),
    ("kind = 'tank'\n", ["kind", "tank"]),
    ("[material]\nA = 0\n", ["material.A", "0"]),
    ("[material]\nmu_s = 1.2\n", ["material.mu_s", "1.2"]),
    ("[material]\nb = -1\n", ["material.b", "-1"]),
    ("[material]\nd = 0\n", ["material.d", "0"]),
    ("[material]\nrho_s = -2450\n", ["material.rho_s", "-2450"]),
    ("[material]\nP_a = 0\n", ["material.P_a", "0"]),
    ("[material]\nP_a = inf\n", ["material.P_a", "inf"]),
    ("[material]\nmu_S = 0.4\n", ["material.mu_S", "unknown field", "mu_s"]),
    ("[material]\nmu_s = 0.7\n", ["regularization.stress_ratio_cap", "material.mu_s"]),
    ("[geometry]\ninner_radius = 60\nouter_radius = 60\n", ["geometry.outer_radius", "60"]),
    ("[geometry]\ninner_radius = 60\nouter_radius = 30\n", ["geometry.outer_radius", "30"]),
    ("[mesh]\nwall_size = 'fine'\n", ["mesh.wall_size", "fine"]),
    ("mesh_preset = 'medium'\n", ["mesh_preset", "medium"]),
    ("[solver]\nlinear_solver = 'gauss'\n", ["solver.linear_solver", "gauss"]),
    ("speed = 1e-3\n[geometry]\ndistance = 0.9\n", ["geometry.distance", "0.9"]),
    ("speed = 1e-3\n[geometry]\ndiameter = 0\n", ["geometry.diameter", "0"]),
    ("speed = 1e-3\n[mesh]\nintruder_size = 0.9\n", ["mesh.intruder_size", "0.9"]),
    ("speed = 1e-3\nforce = 2.0\n", ["speed", "exactly one"]),
    ("[sweep]\nkind = 'intruder'\n[base]\nspeed = 1e-3\n[axes]\nspeed = [1e-2, -1e-3]\n", ["speed", "-0.001"]),
    ("[sweep]\nkind = 'intruder'\n[base]\nspeed = 1e-3\n[axes]\nspeed = []\n", ["axes.speed"]),
    ("[sweep]\nkind = 'granite'\n", ["sweep.kind", "granite"]),
    ("[sweep]\nkind = 'intruder'\nladder = 'force'\n[base]\nspeed = 1e-3\n", ["sweep.ladder", "force"]),
]


@pytest.fixture
def no_solve(monkeypatch):
    """Any solve (or a critical-force drag chain) reached is a failure: bad input must be
    refused before meshing."""
    def reached(*a, **k):
        raise AssertionError("a solve was reached")

    from ngf.studies import creep, drag

    for module, name in ((ngf.api, "run_annular"), (ngf.api, "run_intruder"), (ngf.api, "critical_force"),
                         (ngf.axisym, "calibrate_amplitude"), (drag, "drag_study"), (creep, "creep_study")):
        monkeypatch.setattr(module, name, reached)


@pytest.mark.parametrize("args, words", BAD_RUNS, ids=[" ".join(a) for a, _ in BAD_RUNS])
def test_bad_run_exits_2_before_meshing(tmp_path, capsys, monkeypatch, no_solve, args, words):
    monkeypatch.chdir(Path(__file__).parents[1])  # examples/ is relative to the repository
    out = tmp_path / "out"
    extra = [] if args[0] == "config" else ["--out", str(out), "--quiet"]
    assert_bad_input(capsys, [*args, *extra], words, out)


# ``ngf config check`` and ``ngf run`` refuse the same run files with the same message (a sweep
# spec is no run file for ``ngf run``: BAD_RUNS)
FILE_CHECKS = [(["config", "check"], t, w) for t, w in BAD_FILES] + [
    (["run"], t, w) for t, w in BAD_FILES if "[sweep]" not in t]


@pytest.mark.parametrize("command, text, words", FILE_CHECKS,
                         ids=[f"{' '.join(c)}: {t.replace(chr(10), '; ')}" for c, t, _ in FILE_CHECKS])
def test_bad_run_file_exits_2(tmp_path, capsys, no_solve, command, text, words):
    path = tmp_path / "run.toml"
    path.write_text(text)
    out = tmp_path / "out"
    extra = ["--out", str(out), "--quiet"] if command == ["run"] else []
    assert_bad_input(capsys, [*command, str(path), *extra], words, out)


def test_every_problem_of_a_file_is_one_line(tmp_path, capsys):
    path = tmp_path / "run.toml"
    path.write_text("wall_speed = 0\n[material]\nA = -1\nb = 0\n")
    assert run(["config", "check", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("ngf: error: ") for line in lines)
    assert {"wall_speed", "material.A", "material.b"} == {line.split()[2] for line in lines}


def test_config_check_accepts_a_result_config(tmp_path, capsys):
    """A run's own ``config`` (from result.json) written as TOML is a valid run file."""
    from ngf.api import intruder_run

    cfg = intruder_run(L=18, speed=1e-3, mesh="coarse").model_dump(exclude_none=True)
    lines = [f"{k} = {json.dumps(v)}" for k, v in cfg.items() if not isinstance(v, dict)]
    for name, table in ((k, v) for k, v in cfg.items() if isinstance(v, dict)):
        lines += [f"[{name}]", *(f"{k} = {json.dumps(v)}" for k, v in table.items())]
    path = tmp_path / "run.toml"
    path.write_text("\n".join(lines) + "\n")
    assert run(["config", "check", str(path)]) == 0
    assert "valid intruder run" in capsys.readouterr().out
    from ngf.config import load_run

    assert load_run(path) == intruder_run(L=18, speed=1e-3, mesh="coarse")


def test_config_check_accepts_the_example_sweeps(capsys):
    from pathlib import Path

    for spec in sorted(Path(__file__).parents[1].glob("examples/*sweep*.toml")):
        assert run(["config", "check", str(spec)]) == 0, spec
        assert "valid" in capsys.readouterr().out


def test_config_schema_states_units_and_ranges(capsys):
    assert run(["config", "schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert set(schema) == {"annular", "intruder", "split_bottom", "incline", "sweep"}
    material = schema["annular"]["$defs"]["Material"]["properties"]
    assert "(0, 1)" in material["mu_s"]["description"] and "[Pa]" in material["P_a"]["description"]
    intruder = schema["intruder"]["$defs"]["IntruderMesh"]["properties"]["intruder_size"]
    assert "[d]" in intruder["description"]


def test_debug_shows_the_traceback(capsys):
    assert run(["--debug", "annular", "--A", "-1", "--dim", "1"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1].startswith("ngf: error: material.A")


def test_version(capsys):
    assert run(["--version"]) == 0
    assert ngf.__version__ in capsys.readouterr().out


def test_no_command_is_an_argparse_error(capsys):
    assert run([]) == 2
    assert "Traceback" not in capsys.readouterr().err


# --- a 1D run and its files -----------------------------------------------------------------

REQUIRED_KEYS = {
    "converged",
    "stress_ratio_wall",
    "profile",
    "newton_iterations",
    "residual_history",
    "dofs",
    "elements",
    "timings",
    "config",
    "ngf_version",
}


def test_annular_1d_writes_result_and_respects_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["annular", "--dim", "1", "--A", "1.5", "--wall-speed", "1e-4", "--out", str(out), "--quiet"]
    assert run(argv) == 0
    captured = capsys.readouterr()
    assert "converged" in captured.out and "Traceback" not in captured.err

    res = json.loads((out / "result.json").read_text())
    assert REQUIRED_KEYS <= set(res)
    assert res["converged"] is True
    assert res["ngf_version"] == ngf.__version__
    assert res["config"]["dim"] == 1
    assert res["config"]["wall_speed"] == 1e-4
    assert res["config"]["material"]["A"] == 1.5
    assert isinstance(res["newton_iterations"], int)
    assert isinstance(res["residual_history"], list)
    assert res["dofs"] > 0 and res["elements"] > 0
    assert res["timings"]["total"] > 0
    # the wall stress ratio is the 1D solution's for these parameters
    sol = solve_axisymmetric(1e-4, ngf.model.Material(A=1.5))
    assert res["stress_ratio_wall"] == pytest.approx(sol.mu_wall, rel=1e-12)

    prof = res["profile"]
    r = np.array(prof["r_over_d"])
    v = np.array(prof["v_over_wall_speed"])
    g = np.array(prof["fluidity"])
    assert r.size >= 200 and v.size == r.size and g.size == r.size
    assert r[0] == pytest.approx(60.0) and r[-1] == pytest.approx(180.0)
    assert np.all(np.diff(r) > 0)
    assert v[0] == pytest.approx(1.0, abs=1e-9) and abs(v[-1]) < 1e-12
    assert np.all(np.diff(v) <= 1e-14)
    assert np.all(g > 0)
    np.testing.assert_allclose(v, sol.velocity_over_wall_speed(r), atol=1e-12)

    # profile.csv: a header naming the columns, then the same numbers (10 digits)
    with open(out / "profile.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    assert {"r_over_d", "v_over_wall_speed", "fluidity"} <= set(header)
    assert body.shape == (r.size, len(header))
    np.testing.assert_allclose(body[:, header.index("v_over_wall_speed")], v, rtol=1e-9, atol=1e-300)
    assert (out / "profile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".ngf-tmp-*"))

    # a second run into the same folder is refused without --overwrite, and changes nothing
    before = (out / "result.json").read_bytes()
    assert run(argv) == 2
    err = capsys.readouterr().err
    assert "--overwrite" in err and "Traceback" not in err
    assert (out / "result.json").read_bytes() == before

    # with --overwrite it runs and replaces the result (here: another wall speed)
    argv_over = [a if a != "1e-4" else "1e-5" for a in argv] + ["--overwrite"]
    assert run(argv_over) == 0
    res2 = json.loads((out / "result.json").read_text())
    assert res2["config"]["wall_speed"] == 1e-5
    assert res2["stress_ratio_wall"] < res["stress_ratio_wall"]


def test_out_naming_a_file_is_bad_input(tmp_path, capsys):
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    assert run(["annular", "--dim", "1", "--out", str(target), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "out" in err and "Traceback" not in err
    assert target.read_text() == "not a folder"


def test_out_that_cannot_be_created_exits_2(tmp_path, capsys):
    """An --out whose folder the system refuses (here under /proc, which even root cannot
    write): exit 2 naming the path, no traceback, whichever check finds it first."""
    if not Path("/proc/self").exists():
        pytest.skip("needs Linux /proc")
    assert run(["annular", "--dim", "1", "--out", "/proc/ngf-out/run", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ngf: error: ") and "/proc/ngf-out" in err and "Traceback" not in err


def test_oserror_while_writing_exits_2(tmp_path, capsys, monkeypatch):
    """A write that fails after the solve (disk full, permissions changed): the OSError is
    reported in one line with exit 2, and nothing is left under the result's name."""
    import errno

    import ngf.results

    def full_disk(path, profile):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(ngf.results, "write_profile_csv", full_disk)  # the second file of Result.write
    out = tmp_path / "run"
    assert run(["annular", "--dim", "1", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ngf: error: [Errno {errno.ENOSPC}] No space left on device: ") and "Traceback" not in err
    assert list(out.iterdir()) == []  # neither result.json nor the temporary folder


# --- a 2D run that cannot converge ----------------------------------------------------------


def test_annular_2d_not_converged_exits_1_without_result(tmp_path, capsys):
    """One Newton iteration cannot reach the tolerance: exit 1, residual history, no files.

    Takes ~10 s (meshing and a few factorizations on the coarse mesh).
    """
    out = tmp_path / "run2d"
    assert run(["annular", "--dim", "2", "--mesh", "coarse", "--max-iterations", "1", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "residual history" in captured.err
    assert "Traceback" not in captured.err + captured.out
    assert not (out / "result.json").exists()
    assert not (out / "profile.csv").exists()
    if out.exists():
        assert not list(out.iterdir())


# --- Ctrl-C ---------------------------------------------------------------------------------


def test_interrupt_exits_130_and_leaves_no_files(tmp_path):
    """SIGINT once the coarse 2D Newton has started: a clean message, exit 130, no result files
    (neither under their names nor as temporaries). ~10 s."""
    out = tmp_path / "run2d"
    src = Path(__file__).parents[1] / "src"
    code = ("import sys; sys.path.insert(0, sys.argv[1]); from ngf.cli import main; "
            "sys.exit(main(['annular', '--dim', '2', '--mesh', 'coarse', '--out', sys.argv[2]]))")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-c", code, str(src), str(out)], stderr=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, env=env, preexec_fn=default_sigint)
    seen = []
    deadline = time.monotonic() + 300
    for line in proc.stderr:  # progress lines: interrupt inside the Newton iteration
        seen.append(line)
        if " it 0:" in line or time.monotonic() > deadline:
            break
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=300)
    err = "".join(seen) + rest
    assert proc.returncode == 130, err
    assert "ngf: interrupted; no partial result written" in err
    assert "Traceback" not in err
    assert not (out / "result.json").exists() and not (out / "profile.csv").exists()
    assert not list(out.glob(".ngf-tmp-*")) if out.exists() else True


@pytest.mark.parametrize("argv, field", [
    (["reproduce", "--workers", "0"], "--workers"),
    (["reproduce", "--workers", "-2"], "--workers"),
])
def test_reproduce_rejects_bad_engine_options(argv, field, tmp_path, capsys):
    assert run(argv + ["--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err and not (tmp_path / "r").exists()
