"""The split-bottom section of ``ngf reproduce`` (issue 18), on a reduced plan: the cell
R = 30 d, R_s = 24 d on the coarse mesh at H/R_s = 0.2 and 0.4, the incline at 22 and 30 deg
on 16 points a piece (about 20 s).

Measured (2026-12-16, this plan): H/R_s = 0.2: R_c = 23.43 d, W = 2.52 d; 0.4: R_c = 21.65 d,
W = 3.90 d ((R_s - R_c)/R_s = 0.098 against the law's 0.101; W ~ H^0.63); H_stop from the
flowing branch equals the closed form to 5e-7 relative.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ngf import cli
from ngf.errors import InputError
from ngf.studies import reproduce
from ngf.studies.split_bottom import FIGURES, Plan, split_bottom_report, split_bottom_section

PLAN = Plan(30.0, 24.0, "coarse", (0.2, 0.4), (22.0, 30.0), 16)


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce-sb")
    return out, split_bottom_section(out, full=False, log=lambda m: None, plan=PLAN)


def test_the_centre_moves_inward_and_the_width_grows_with_H(section):
    _, s = section
    low, high = s["heights"]
    assert low["converged"] and high["converged"]
    assert PLAN.split_radius > low["R_c_over_d"] > high["R_c_over_d"] + 1.0  # inward, by more than a grain
    assert high["W_over_d"] > 1.3 * low["W_over_d"]
    assert 0.4 < s["width_exponent"] < 0.9  # measured 0.63; the experiments' 2/3
    assert 0.5 < high["shift_over_law"] < 2.0  # within a factor of two of (H/R_s)^(5/2) at 0.4 (measured 0.97)


def test_the_bulk_centre_runs_from_the_split_inward_to_the_surface(section):
    _, s = section
    bulk = s["bulk"]
    centres = bulk["center_over_d"]
    assert bulk["H_over_Rs"] == 0.4 and len(centres) == 10
    assert abs(centres[0] - PLAN.split_radius) < 1.0  # near the bottom: at the split
    assert centres[0] > centres[len(centres) // 2] > centres[-1]  # inward going up
    assert centres[-1] == pytest.approx(s["heights"][1]["R_c_over_d"], abs=1e-9)  # z = H: the surface fit


def test_H_stop_of_the_flowing_branch_is_the_closed_form(section):
    _, s = section
    for stop in s["stopping_heights"]:
        assert stop["converged"] and abs(stop["relative_difference"]) < 1e-5  # measured 5e-7


def test_figures_csvs_and_the_report_rows(section):
    out, s = section
    for name in FIGURES:
        assert (out / f"{name}.png").exists() and (out / f"{name}.csv").exists()
    text = "\n".join(split_bottom_report(s))
    high = s["heights"][1]
    assert f"| 0.4 | {high['H_over_d']:g} | {high['R_c_over_d']:.3f} |" in text
    assert "experiments: 2/3" in text and "(split_bottom_bulk.png)" in text and "| 30 |" in text
    assert json.loads(json.dumps(s)) == s  # plain data for summary.json


def test_a_second_run_reuses_the_cases_on_disk(section, monkeypatch):
    out, s = section

    def no_solve(*a, **k):
        raise AssertionError("solved again")

    monkeypatch.setattr("ngf.api.run_split_bottom", no_solve)
    monkeypatch.setattr("ngf.api.run_stopping_height", no_solve)
    again = split_bottom_section(out, full=False, log=lambda m: None, plan=PLAN)
    assert again["heights"] == s["heights"] and again["stopping_heights"] == s["stopping_heights"]


def test_a_failed_height_is_reported_not_replaced_by_a_number(section):
    _, s = section
    failed = {**s, "heights": [{"H_over_Rs": 0.6, "converged": False, "error": "newton stalled", "law_shift": 0.279},
                               *s["heights"]]}
    text = "\n".join(split_bottom_report(failed))
    assert "| 0.6 | **not converged**: newton stalled |" in text


def test_a_report_without_the_section_says_so():
    text = "\n".join(split_bottom_report(None))
    assert "Not in this run" in text and "docs/split-bottom.md" in text


def test_only_split_bottom_needs_a_finished_run_of_the_same_mode(tmp_path, capsys):
    assert cli.main(["reproduce", "--only", "split-bottom", "--out", str(tmp_path), "--quiet"]) == 2
    assert "--out" in capsys.readouterr().err
    (tmp_path / "summary.json").write_text(json.dumps({"mode": "quick"}))
    with pytest.raises(InputError) as err:
        reproduce.add_split_bottom(tmp_path, log=lambda m: None, mode="full")
    assert err.value.field == "--only" and "quick" in str(err.value)


RESULTS = Path(__file__).parents[1] / "docs" / "results"


@pytest.mark.parametrize("mode", ["quick", "full"])
def test_the_committed_reports_render_the_section_from_their_own_raw_output(mode):
    """docs/results/{quick,full}: the section was added by ``ngf reproduce --only split-bottom``;
    its figures and every case's result.json are committed, and the report is its summary rendered."""
    where = RESULTS / mode
    summary = json.loads((where / "summary.json").read_text())
    s = summary["split_bottom"]
    assert reproduce._report(summary) == (where / "report.md").read_text()
    for name in FIGURES:
        assert f"({name}.png)" in (where / "report.md").read_text() and (where / f"{name}.png").exists()
    for row in s["heights"]:
        assert (where / "split-bottom" / f"H{row['H_over_Rs']:g}" / "result.json").exists()
    ok = [r for r in s["heights"] if r["converged"]]
    assert all(a["R_c_over_d"] > b["R_c_over_d"] and a["W_over_d"] < b["W_over_d"] for a, b in zip(ok, ok[1:]))
    assert all(abs(t["relative_difference"]) < 1e-5 for t in s["stopping_heights"])
