"""The report's committed findings of the paper's route are the committed raw outputs' numbers."""

import json
from pathlib import Path

import pytest

from ngf.studies import route_findings as rf
from ngf.studies.paper_route import route_report

ROOT = Path(__file__).resolve().parents[1]


def _read(source: str, key: str) -> float:
    path = ROOT / source
    text = path.read_text()
    data = json.loads(text.strip().splitlines()[-1]) if path.suffix == ".jsonl" else json.loads(text)
    for part in key.split("."):
        data = data[part]
    return float(data)


@pytest.mark.parametrize("finding", rf.FORCE_FINDINGS + rf.CREEP_FINDINGS, ids=lambda f: f"{f.source}:{f.key}")
def test_each_finding_is_its_raw_output_s_number(finding):
    assert finding.value == pytest.approx(finding.scale * _read(finding.source, finding.key), rel=1e-4)


def test_the_report_states_the_verdict_in_both_modes():
    quick = "\n".join(route_report(None, None, None, rf.PAPER_CREEP_SLOPE, None, mode="quick"))
    assert "What the committed study found" in quick and rf.verdict(2.91, 1.3e-3, 6.0) in quick
    assert "| 2.9276 | +0.6% | yes |" in quick and "| 2.4298 | -16.5% | **no** |" in quick
    # the tolerance's edge: 3 % of 2.91
    assert rf.within(2.91 * 1.0299, rf.PAPER_CRITICAL_FORCE, rf.PAPER_FORCE_TOLERANCE) == "yes"
    assert rf.within(2.91 * 1.0301, rf.PAPER_CRITICAL_FORCE, rf.PAPER_FORCE_TOLERANCE) == "**no**"


def test_the_fluidity_ratio_quoted_is_the_raw_output_s():
    source, value = rf.FLUIDITY_RATIO_005
    g = json.loads((ROOT / source).read_text())["force_ladder"]["fluidity_at_intruder"]
    assert value == pytest.approx(g[1] / g[0], abs=0.005)


def test_the_verdict_follows_the_paper_s_values():
    """Rendered against other paper values, the verdict's comparisons move with them."""
    text = rf.verdict(3.0, 1.5e-3, 7.0)
    assert "from the paper's 3 at the paper's coarse mesh size" in text and "+0.4%" in text  # 3.0119 / 3 - 1
    assert "1.5e-3" in text and "about 7" in text and "2.91" not in text
