"""The paper's-route study of ``ngf reproduce --full``: its cases and its report section."""

import pytest

from ngf.studies.paper_route import ROUTE_CASES, ROUTE_SPEED, route_report, route_run
from ngf.studies.reproduce import _steady_route_force


def test_each_case_changes_one_factor_from_the_uniform_filled_drag():
    base = route_run("uniform")
    assert base.intruder.speed == ROUTE_SPEED and base.intruder.wall_speed == 0.0
    assert base.intruder.intruder_fluidity == "filled" and base.stepping.initial_state == "uniform"
    assert base.intruder.mesh_preset == "coarse" and base.intruder.geometry.distance == 24.0
    changed = {name: {k for k, v in route_run(name).model_dump().items() if v != base.model_dump()[k]}
               for name in ROUTE_CASES}
    assert changed == {"uniform": set(), "compressed": {"stepping"}, "material": {"intruder"}}
    assert route_run("compressed").stepping.initial_state == "compressed"
    assert route_run("material").intruder.intruder_fluidity == "material"


def test_report_section_puts_each_force_beside_the_steady_one_and_the_paper():
    route = {"uniform": {"force_over_PaD": 2.4551, "travel_over_d": 0.1, "steps": 46, "factorizations": 82,
                         "seconds": 849.0, "start": {}}}
    text = "\n".join(route_report(route, 2.4557, 2.91))
    assert "| uniform |" in text and "2.4551" in text
    assert "-0.02%" in text  # 2.4551/2.4557 - 1
    assert "-15.6%" in text  # against 2.91
    quick = "\n".join(route_report(None, None, 2.91))
    assert "Not run in quick mode" in quick and "docs/results/transient/route.md" in quick
    older = "\n".join(route_report(None, None, 2.91, mode="full"))
    assert "Not part of this run" in older and "route.md" in older


def test_steady_reference_is_the_coarse_chains_force_at_the_routes_speed():
    summary = {"fig_2": {"cases": {"L24-coarse": {"speed": [1e-5, 1e-6, 1e-7], "force_over_PaD": [2.6, 2.4557, 2.41]}}}}
    assert _steady_route_force(summary) == pytest.approx(2.4557)
    assert _steady_route_force({"fig_2": {}}) is None
