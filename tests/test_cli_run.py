"""Every knob on every command, and ``ngf run FILE.toml``.

The material and cell flags reach the run of every command that solves (the solve itself
replaced by a stop that records the run it was given); ``ngf run`` of a run file gives the
per-kind command's result for the same inputs (annular 1D, and 2D on a reduced annulus,
coarse mesh) or, for an intruder case, hands the solve the same run; a changed ``A``
changes the answer.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

import ngf.api
import ngf.transient_api
from ngf import cli
from ngf.config import load_run
from ngf.studies import creep, drag

EXAMPLES = Path(__file__).parents[1] / "examples"
KNOBS = ["--A", "1.2", "--mu-s", "0.35", "--b", "0.8", "--inner-radius", "40", "--outer-radius", "120"]


class Reached(Exception):
    """Raised by a stand-in solve with the run it was given."""

    def __init__(self, run):
        super().__init__("solve reached")
        self.run = run


@pytest.fixture
def stop_at_solve(monkeypatch):
    def reached(run, *a, **k):
        raise Reached(run)

    for module, name in ((ngf.api, "run_annular"), (ngf.api, "run_intruder"), (ngf.api, "critical_force"),
                         (drag, "drag_study"), (creep, "creep_study"), (ngf.transient_api, "run_transient")):
        monkeypatch.setattr(module, name, reached)


COMMANDS = [
    ["annular", "--dim", "1"],
    ["intruder", "--speed", "1e-3"],
    ["intruder", "--force", "1.8", "--wall-speed", "1e-5"],
    ["drag-curve"],
    ["creep-curve", "--forces", "1.5", "1.8", "--wall-speed", "1e-5"],
    ["creep-curve", "--wall-speeds", "1e-5", "1e-4", "--force-ratio", "0.75", "--critical-force", "2.4"],
    ["transient", "annular"],
    ["transient", "intruder", "--speed", "1e-3"],
]


@pytest.mark.parametrize("command", COMMANDS, ids=[" ".join(c) for c in COMMANDS])
def test_every_command_passes_the_material_and_cell_knobs_to_its_run(tmp_path, stop_at_solve, command):
    with pytest.raises(Reached) as reached:
        cli.main([*command, *KNOBS, "--out", str(tmp_path / "out"), "--quiet"])
    run = reached.value.run
    run = getattr(run, "annular", None) or getattr(run, "intruder", None) or run  # a transient run wraps its case
    assert (run.material.A, run.material.mu_s, run.material.b) == (1.2, 0.35, 0.8)
    assert (run.geometry.inner_radius, run.geometry.outer_radius) == (40.0, 120.0)
    assert run.material.d == ngf.model.Material().d  # knobs not given keep their defaults


def test_the_example_run_file_is_a_valid_creep_run(capsys):
    assert cli.main(["config", "check", str(EXAMPLES / "run-creep.toml")]) == 0
    assert "valid intruder run" in capsys.readouterr().out
    run = load_run(EXAMPLES / "run-creep.toml")
    assert run.force == 1.8 and run.wall_speed == 1e-5 and run.speed is None


def _toml(tables: dict) -> str:
    top = [f"{k} = {json.dumps(v)}" for k, v in tables.items() if not isinstance(v, dict)]
    for name, table in ((k, v) for k, v in tables.items() if isinstance(v, dict)):
        top += [f"[{name}]", *(f"{k} = {json.dumps(v)}" for k, v in table.items())]
    return "\n".join(top) + "\n"


def _result(out: Path) -> dict:
    """result.json without the wall-clock times (all that differs between two runs of one case)."""
    data = json.loads((out / "result.json").read_text())
    return {k: v for k, v in data.items() if k != "timings"}


def _solve(argv) -> dict:
    assert cli.main(argv) == 0
    return _result(Path(argv[argv.index("--out") + 1]))


@pytest.mark.parametrize("dim, cell", [(1, []), (2, ["--outer-radius", "60", "--mesh", "coarse"])], ids=["1d", "2d"])
def test_ngf_run_of_an_annular_file_is_ngf_annular(tmp_path, dim, cell):
    """The same case from a file and from flags: the same result.json (but the times); 2D on
    a reduced annulus (R_i = 40, R_o = 60), coarse mesh."""
    tables = {"dim": dim, "wall_speed": 1e-4, "material": {"A": 1.5, "mu_s": 0.35}, "geometry": {"inner_radius": 40.0}}
    if cell:
        tables.update(mesh_preset="coarse", geometry={"inner_radius": 40.0, "outer_radius": 60.0})
    path = tmp_path / "annular.toml"
    path.write_text(_toml(tables))
    by_file = _solve(["run", str(path), "--out", str(tmp_path / "a"), "--quiet"])
    by_flags = _solve(["annular", "--dim", str(dim), "--wall-speed", "1e-4", "--A", "1.5", "--mu-s", "0.35",
                       "--inner-radius", "40", *cell, "--out", str(tmp_path / "b"), "--quiet"])
    assert by_file == by_flags
    assert by_file["config"]["material"]["mu_s"] == 0.35 and by_file["profile"]["r_over_d"][0] == 40.0


def test_a_changed_A_changes_the_answer(tmp_path):
    """``--A`` reaches the solve: the 1D wall stress ratio moves with it."""
    base = ["annular", "--dim", "1", "--wall-speed", "1e-4", "--quiet"]
    paper = _solve([*base, "--out", str(tmp_path / "a")])
    softer = _solve([*base, "--A", "1.2", "--out", str(tmp_path / "b")])
    assert (paper["config"]["material"]["A"], softer["config"]["material"]["A"]) == (1.8, 1.2)
    assert abs(softer["stress_ratio_wall"] / paper["stress_ratio_wall"] - 1) > 1e-3


def test_ngf_run_of_an_intruder_file_hands_the_solve_the_run_of_ngf_intruder(tmp_path, stop_at_solve):
    """The example creep file, reduced (R_i = 10, R_o = 30, L = 8, A = 1.2), and the same case
    from flags reach ``api.run_intruder`` with the same validated run (an intruder solve on
    even the reduced geometry is minutes: the solve is stopped; the per-kind command and
    ``ngf run`` share everything after it, ``ngf.cli._solve_run``)."""
    tables = tomllib.loads((EXAMPLES / "run-creep.toml").read_text())
    tables["material"]["A"] = 1.2
    tables["geometry"].update(inner_radius=10.0, outer_radius=30.0, distance=8.0)
    path = tmp_path / "creep.toml"
    path.write_text(_toml(tables))
    runs = []
    for argv in (["run", str(path)],
                 ["intruder", "--force", "1.8", "--wall-speed", "1e-5", "--mesh", "coarse", "--L", "8", "--A", "1.2",
                  "--inner-radius", "10", "--outer-radius", "30"]):
        with pytest.raises(Reached) as reached:
            cli.main([*argv, "--out", str(tmp_path / "out"), "--quiet"])
        runs.append(reached.value.run)
    assert runs[0] == runs[1] and runs[0].material.A == 1.2 and runs[0].geometry.distance == 8.0
