"""The I/O layer: Result files and the drag-curve summary, on synthetic records (no solve)."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from ngf.results import Result, write_profile_csv
from ngf.studies.drag import point_dir, summarize


def test_result_writes_numpy_scalars_and_nan_as_null(tmp_path):
    res = Result({"converged": True, "flag": np.bool_(True), "x": np.float64(2.5)},
                 {"r_over_d": np.array([1.0, 2.0]), "fluidity": np.array([np.nan, 3.0])}, profile_key="radial_profile")
    res.write(tmp_path)
    data = json.loads((tmp_path / "result.json").read_text())
    assert data["flag"] is True and data["x"] == 2.5
    assert data["radial_profile"]["fluidity"] == [None, 3.0]
    assert not list(tmp_path.glob(".ngf-tmp-*"))  # the temporary folder is gone


def test_written_files_have_the_mode_of_a_plain_open(tmp_path):
    import os

    from ngf.results import atomic_write_text

    atomic_write_text(tmp_path / "a.json", "{}")
    (tmp_path / "b.json").write_text("{}")
    assert os.stat(tmp_path / "a.json").st_mode == os.stat(tmp_path / "b.json").st_mode  # not mkstemp's 0600


def test_unconverged_result_is_never_written(tmp_path):
    res = Result({"converged": False}, {"r": np.array([1.0])})
    with pytest.raises(RuntimeError, match="did not converge"):
        res.write(tmp_path / "out")
    assert not (tmp_path / "out" / "result.json").exists()


def _fake_point(out, speed, force):
    d = point_dir(out, speed)
    d.mkdir(parents=True)
    record = {
        "intruder_speed": -speed, "force_over_PaD": force,
        "force_checks": {"multiplier": force, "residual": force, "traction": 0.99 * force},
        "fluidity_at_intruder": speed, "max_stress_ratio": 0.4, "intruder_fluidity": "filled",
        "elements": 100, "dofs": 1000, "timings": {"total": 10.0 * speed ** -0.1},
        "config": {"material": {"mu_s": 0.3819}},
    }
    (d / "result.json").write_text(json.dumps(record))
    x, y = np.meshgrid(np.linspace(-4, 4, 11), np.linspace(-4, 4, 11))
    mu = 0.3 + 0.02 * np.exp(-(x**2 + y**2))
    write_profile_csv(d / "near_field.csv", {"x_over_d": x.ravel(), "y_over_d": y.ravel(), "stress_ratio": mu.ravel()})


def test_drag_summary_reads_results_back(tmp_path):
    speeds = [1e-3, 1e-5, 1e-7]
    forces = [3.2, 2.55, 2.41]
    for v, f in zip(speeds, forces):
        _fake_point(tmp_path, v, f)
    summary = summarize(tmp_path, speeds, 24.0)
    assert summary["critical_force_over_PaD"] == 2.41  # the slowest point
    assert summary["points"] == 3
    rows = np.genfromtxt(tmp_path / "curve.csv", delimiter=",", names=True)
    assert np.allclose(rows["force_over_PaD"], forces)
    assert (tmp_path / "fig2.png").stat().st_size > 10_000


def _curve(forces, speeds=(1e-3, 1e-5, 1e-6, 1e-7), **extra):
    f = list(forces)
    return {"speed": list(speeds), "force_over_PaD": f, "critical_force_over_PaD": f[-1],
            "plateau_spread": abs(f[-2] - f[-1]) / f[-1], **extra}


def test_acceptance_table_measures_each_check():
    from ngf.studies.drag import acceptance

    checks = {"V=1e-07": {"regularization": {"force_over_PaD": 2.9, "x0.5": -0.004, "x2": 0.006}},
              "V=0.0001": {"force_control": {"speed": 1e-4, "start_speed": 3e-4, "relative_error": 2e-3}}}
    cases = {
        "L24-default": _curve([3.3, 2.95, 2.92, 2.91], checks=checks),
        "L18-default": _curve([3.3, 2.95, 2.92, 2.95]),  # 1.4 % off at the slowest speed
        "L24-coarse": _curve([3.3, 2.95, 2.92, 2.90]),
        "L24-fine": _curve([3.3, 2.95, 2.92, 2.91]),
    }
    rows = {r["check"] + r["what"][:20]: r for r in acceptance(cases, "L24-default")}
    by = {r["check"]: r for r in rows.values()}
    assert by["plateau"]["measured"] == pytest.approx(0.01 / 2.91) and by["plateau"]["pass"]
    assert by["L independence"]["measured"] == pytest.approx(0.04 / 2.91) and not by["L independence"]["pass"]
    assert by["mesh"]["measured"] == pytest.approx(0.01 / 2.91) and by["mesh"]["pass"]
    assert by["regularization"]["measured"] == 0.006 and not by["regularization"]["pass"]  # limit 0.5 %
    assert by["force control"]["pass"]
    assert by["F_c vs paper"]["measured"] == pytest.approx(0.0) and by["F_c vs paper"]["pass"]


def test_figure_data_csv_and_html_report(tmp_path):
    from ngf.results import write_curves_csv, write_html

    write_curves_csv(tmp_path / "fig.csv", [("a, b", [1.0, 2.0], [3.0, 4.0]), ("c", [5.0], [6.0])], "x", "y")
    rows = list(csv.DictReader(open(tmp_path / "fig.csv")))
    assert [r["curve"] for r in rows] == ["a, b", "a, b", "c"] and [float(r["y"]) for r in rows] == [3.0, 4.0, 6.0]
    write_html(tmp_path / "r.html", "# T\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![F](fig.png)\n", "T")
    html = (tmp_path / "r.html").read_text()
    assert "<table>" in html and '<img alt="F" src="fig.png"' in html and "<h1>T</h1>" in html


def test_rate_independent_range():
    from ngf.studies.creep_figures import rate_independent_up_to

    assert rate_independent_up_to({"1e-06": 0.035, "1e-05": 0.012, "0.0001": -0.045, "0.001": -0.151}) == 1e-4
    assert rate_independent_up_to({"1e-06": 0.2, "1e-05": 0.0}) is None


def _family(L, w, ratios, speeds, fc=2.0, elements=100, mesh="default"):
    return {"L_over_d": L, "base_wall_speed": w, "critical_force_over_PaD": fc, "elements": elements,
            "mesh_preset": mesh, "force_ladder": {"force_over_PaD": [r * fc for r in ratios], "wall_speed": [w] * len(ratios),
                                                  "intruder_speed": [-v for v in speeds]}}


def test_fig_s3_rate_dependence_compares_each_decade_with_the_base_wall_speed():
    from ngf.studies.creep_figures import rate_dependence

    r = [0.75, 0.95]
    table = rate_dependence([_family(24, 1e-5, r, [2e-8, 3e-7]), _family(24, 1e-4, r, [2e-7, 1.5e-6]),
                             _family(34, 1e-4, r, [1e-7, 1e-6])])  # no 1e-5 family at L/d = 34: left out
    assert list(table) == ["L24"] and list(table["L24"]) == ["0.0001"]
    assert table["L24"]["0.0001"]["0.75"] == pytest.approx(0.0, abs=1e-12)  # rate-independent
    assert table["L24"]["0.0001"]["0.95"] == pytest.approx(-0.5)  # half the linear speed


def test_creep_mesh_study_row_against_the_finest_mesh():
    from ngf.studies.reproduce import _creep_mesh_study

    r = [0.75, 0.95, 1.05]
    families = {"L24-coarse-W1e-05": _family(24, 1e-5, r, [1.1e-8, 1e-7, 1e-5], elements=10, mesh="coarse"),
                "L24-fine-W1e-05": _family(24, 1e-5, r, [1e-8, 1e-7, 1e-5], elements=40, mesh="fine"),
                "L34-default-W1e-05": _family(34, 1e-5, r, [1e-9, 1e-8, 1e-6])}
    rows = _creep_mesh_study({"families": families})
    coarse = next(row for row in rows if row.startswith("| coarse"))
    assert coarse.endswith("| 10.0% |") and "1.10e-08" in coarse
    assert _creep_mesh_study({"families": {"L24-fine-W1e-05": families["L24-fine-W1e-05"]}}) == []


def test_the_full_report_renders_every_figure_from_its_summary():
    """The committed complete run (``docs/results/full``, not re-run in CI) still renders with
    this code: every figure of the paper and the comparison tables."""
    from pathlib import Path

    from ngf.studies.reproduce import _report

    full = Path(__file__).parents[1] / "docs" / "results" / "full"
    report = _report(json.loads((full / "summary.json").read_text()))
    for fig in ("fig_s1", "fig2", "fig_s2a", "fig3", "fig4", "fig5", "fig_s2b", "fig_s2c", "fig_s3"):
        assert f"({fig}.png)" in report and (full / f"{fig}.png").exists()
    assert "| L/d, W | 0.75 |" in report and "| default | 27959 | 2.4298 |" in report


FULL = Path(__file__).parents[1] / "docs" / "results" / "full"


def test_the_committed_full_report_is_its_summary_rendered():
    from ngf.studies.reproduce import _report

    summary = json.loads((FULL / "summary.json").read_text())
    assert _report(summary) == (FULL / "report.md").read_text()


def test_the_papers_numbers_in_the_report_come_from_the_constants(monkeypatch):
    """One source: the report's paper column is rendered from the constants, not literals."""
    from ngf.studies import reproduce

    summary = json.loads((FULL / "summary.json").read_text())
    for name, value in (("PAPER_CREEP_SLOPE", 9.7e-4), ("PAPER_FLUIDITY_RATIO", 7.5), ("PAPER_LINEAR_UP_TO", 3e-4),
                        ("PAPER_CRITICAL_FORCE", 3.07), ("PAPER_RATE_INDEPENDENT_FORCE_RATIO", 0.9)):
        monkeypatch.setattr(reproduce, name, value)
    report = reproduce._report(summary)
    assert "| 9.7e-4 |" in report and "about 7.5" in report and "linear up to ~3e-4" in report
    assert "| 3.07 |" in report and "differs from 3.07" in report
    assert "rate-independent for F/F_c <= 0.9," in report and "F/F_c <= 0.95, converging" not in report
    assert "1.3e-3" not in report and "about 6" not in report and "| 2.91 |" not in report
