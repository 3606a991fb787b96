"""The ``ngf`` command: bad input (exit 2, one line naming the field), 1D runs and their files,
the --out/--overwrite rule, and a 2D run that cannot converge (exit 1, no result)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import ngf
from ngf import cli
from ngf.axisym import solve_axisymmetric


def run(argv) -> int:
    """``cli.main`` with argparse's SystemExit turned into its exit status."""
    try:
        return cli.main(argv)
    except SystemExit as exc:
        return exc.code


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
    (["--mesh", "nonsense"], ["mesh", "nonsense", "coarse"]),
    (["--max-iterations", "0"], ["max_iterations"]),
    (["--tolerance", "0"], ["tolerance"]),
    (["--wall-size", "0"], ["wall_size"]),
]


@pytest.mark.parametrize("args, words", BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
@pytest.mark.parametrize("dim", [None, "1"])
def test_bad_input_exits_2_naming_the_field(tmp_path, capsys, args, words, dim):
    out = tmp_path / "out"
    extra = [] if dim is None or "--dim" in args else ["--dim", dim]
    assert run(["annular", *args, *extra, "--out", str(out), "--quiet"]) == 2
    captured = capsys.readouterr()
    err = captured.err
    assert "Traceback" not in err + captured.out
    for word in words:
        assert word in err, (word, err)
    # our own messages are one line; argparse adds its usage text before its one-line error
    last = err.strip().splitlines()[-1]
    assert "error:" in last
    assert not out.exists()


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
