"""The paper's-route study of ``ngf reproduce --full``: its cases and its report section."""

import pytest

from ngf.studies.paper_route import (CREEP_RATIO, ROUTE_CASES, ROUTE_SPEED, creep_unit_for, granular_run,
                                     route_report, route_run)
from ngf.studies.reproduce import _steady_route_force


def test_each_time_stepped_case_changes_one_factor_from_the_uniform_filled_drag():
    base = route_run("uniform")
    assert base.intruder.speed == ROUTE_SPEED and base.intruder.wall_speed == 0.0
    assert base.intruder.intruder_fluidity == "filled" and base.stepping.initial_state == "uniform"
    assert base.intruder.mesh_preset == "coarse" and base.intruder.geometry.distance == 24.0
    changed = {name: {k for k, v in route_run(name).model_dump().items() if v != base.model_dump()[k]}
               for name in ROUTE_CASES}
    assert changed == {"uniform": set(), "compressed": {"stepping"}, "material": {"intruder"}}
    assert route_run("compressed").stepping.initial_state == "compressed"
    assert route_run("material").intruder.intruder_fluidity == "material"


def test_granular_chains_differ_from_the_coarse_rigid_drag_only_in_the_disc_and_the_intruder_size():
    from ngf.api import intruder_run

    rigid = intruder_run(L=24.0, speed=1e-2, mesh="coarse").model_dump()
    coarse, fine = (granular_run(s, speed=1e-2).model_dump() for s in ("coarse", "017"))
    assert coarse["intruder_fluidity"] == "material" and coarse["mesh"] == rigid["mesh"]
    assert fine["mesh"] == {**rigid["mesh"], "intruder_size": 0.17}
    assert {k for k in rigid if rigid[k] != coarse[k]} <= {"intruder_fluidity", "mesh_preset"}


def test_the_creep_family_uses_the_granular_disc_and_its_own_critical_force():
    unit = creep_unit_for(2.9856)
    assert unit.run.intruder_fluidity == "material" and unit.run.mesh.intruder_size == 0.17
    assert unit.run.force == pytest.approx(CREEP_RATIO * 2.9856) and unit.run.wall_speed == 1e-5
    assert unit.options["forces"] == [pytest.approx(0.95 * 2.9856)]
    assert unit.options["wall_speeds"] == [1e-6, 1e-4] and unit.options["critical_force"] == 2.9856


def _chain(fc, elements=100, seconds=10.0):
    return {"critical_force_over_PaD": fc, "elements": elements, "seconds": seconds,
            "speed": [1e-2, 1e-7], "force_over_PaD": [4.0, fc]}


def test_report_section_puts_each_number_beside_the_rigid_disc_and_the_paper():
    route = {"granular": {"coarse": _chain(3.0119), "017": _chain(2.9856)},
             "creep": {"creep_slope": 1.7e-3, "fluidity_ratio_095_075": 10.45,
                       "wall_speed_ladder": {"wall_speed": [1e-6, 1e-5, 1e-4]}},
             "transient": {"uniform": {"force_over_PaD": 2.4551, "travel_over_d": 0.1, "steps": 46,
                                       "factorizations": 82, "seconds": 849.0, "start": {}}}}
    text = "\n".join(route_report(route, _chain(2.4138), 2.4557, 1.3e-3, 2.22e-3, mode="full"))
    assert "| granular | 0.17 d | 100 | 2.9856 | +23.7% | +2.6% | yes |" in text
    assert "| granular | 0.23 d | 100 | 3.0119 | +24.8% | +3.5% | **no** |" in text
    assert "| rigid (ngf's default) | 0.23 d | 100 | 2.4138 | - | -17.1% | **no** |" in text
    assert "| 1.700e-03 | 2.220e-03 | 1.3e-03 | **no** |" in text  # +31 % is outside 15 %
    assert "| uniform |" in text and "-0.02%" in text and "-15.6%" in text  # 2.4551 against 2.4557 and 2.91
    close = {**route, "creep": {**route["creep"], "creep_slope": 1.4e-3}}
    assert "| 1.400e-03 | - | 1.3e-03 | yes |" in "\n".join(route_report(close, None, None, 1.3e-3, None))
    quick = "\n".join(route_report(None, None, None, 1.3e-3, None))
    assert "Not run in quick mode" in quick and "docs/results/transient/route.md" in quick
    older = "\n".join(route_report(None, None, None, 1.3e-3, None, mode="full"))
    assert "Not part of this run" in older and "route.md" in older


def test_steady_reference_is_the_coarse_chains_force_at_the_routes_speed():
    summary = {"fig_2": {"cases": {"L24-coarse": {"speed": [1e-5, 1e-6, 1e-7], "force_over_PaD": [2.6, 2.4557, 2.41]}}}}
    assert _steady_route_force(summary) == pytest.approx(2.4557)
    assert _steady_route_force({"fig_2": {}}) is None
