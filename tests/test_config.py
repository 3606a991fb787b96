"""Property-based tests of the configuration parser (:mod:`ngf.config`): it accepts exactly
the documented ranges, names every rejected field, never raises anything but InputError, and
reads back what a run's own ``config`` holds."""

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ngf.api import annular_run, intruder_run
from ngf.config import INTRUDER_MESH_PRESETS, MIN_ELEMENTS_AROUND_INTRUDER, load_run, run_from_dict
from ngf.errors import InputError

# the documented open/closed ranges of the material (model.Material's descriptions)
MATERIAL_RANGES = {"mu_s": (0, 1, False), "b": (0, 100, False), "A": (0, 100, False),
                   "d": (0, 1, True), "rho_s": (0, 1e5, True), "P_a": (0, 1e9, True)}
anything = st.floats(allow_nan=True, allow_infinity=True) | st.floats(min_value=-2, max_value=2)


def in_range(value, lo, hi, closed_hi):
    return math.isfinite(value) and lo < value and (value <= hi if closed_hi else value < hi)


def rejected_fields(exc: InputError) -> set[str]:
    return {field for field, _, _ in exc.problems}


@settings(max_examples=150, deadline=None)
@given(values=st.fixed_dictionaries({k: anything for k in MATERIAL_RANGES}))
def test_material_accepted_iff_every_value_in_its_range(values):
    bad = {f"material.{k}" for k, v in values.items() if not in_range(v, *MATERIAL_RANGES[k])}
    try:
        run = run_from_dict({"dim": 1, "material": values})
    except InputError as exc:
        assert rejected_fields(exc) == bad
        assert len(exc.lines) == len(bad) and all(" is not allowed: " in line for line in exc.lines)
    else:
        assert not bad and run.material.model_dump() == values


positive = st.floats(min_value=0.01, max_value=400)


@settings(max_examples=150, deadline=None)
@given(r_i=positive, r_o=positive, L=positive, D=st.floats(min_value=0.05, max_value=50))
def test_intruder_geometry_accepted_iff_the_disc_sits_clear_of_both_walls(r_i, r_o, L, D):
    fits = r_o >= r_i + 4 and L - D / 2 >= 2 and r_o - (r_i + L + D / 2) >= 2
    size = INTRUDER_MESH_PRESETS["default"].intruder_size  # a run without a mesh gets the default preset
    resolved = size <= math.pi * D / MIN_ELEMENTS_AROUND_INTRUDER
    data = {"speed": 1e-3, "geometry": {"inner_radius": r_i, "outer_radius": r_o, "distance": L, "diameter": D}}
    try:
        run = run_from_dict(data)
    except InputError as exc:
        assert not (fits and resolved)
        field = exc.field
        assert field in {"geometry.outer_radius", "geometry.distance", "mesh.intruder_size"}
        assert field == "mesh.intruder_size" or not fits
    else:
        assert fits and resolved and run.geometry.distance == L


toml_scalar = st.none() | st.booleans() | st.integers(-10, 10) | anything | st.text(max_size=6)
junk = st.recursive(toml_scalar, lambda inner: st.dictionaries(st.sampled_from(
    ["speed", "force", "wall_speed", "dim", "kind", "material", "geometry", "mesh", "mesh_preset", "solver",
     "regularization", "sweep", "A", "mu_s", "values", "parameter", "distance", "x"]), inner, max_size=4), max_leaves=8)


@settings(max_examples=200, deadline=None)
@given(data=st.dictionaries(st.sampled_from(["speed", "force", "wall_speed", "dim", "kind", "material",
                                             "geometry", "mesh", "mesh_preset", "solver", "sweep"]), junk, max_size=5))
def test_any_table_is_a_run_or_an_input_error(data):
    """Whatever the tables hold, the parser answers with a run or with named problems."""
    try:
        run_from_dict(data)
    except InputError as exc:
        assert exc.lines and all(" is not allowed: " in line for line in exc.lines)
        assert all(field for field, _, _ in exc.problems)


def _toml(cfg: dict) -> str:
    lines = [f"{k} = {json.dumps(v)}" for k, v in cfg.items() if not isinstance(v, dict)]
    for name, table in ((k, v) for k, v in cfg.items() if isinstance(v, dict)):
        lines += [f"[{name}]", *(f"{k} = {json.dumps(v)}" for k, v in table.items())]
    return "\n".join(lines) + "\n"


@settings(max_examples=40, deadline=None)
@given(wall_speed=st.floats(min_value=1e-8, max_value=1), A=st.floats(min_value=0.01, max_value=99),
       dim=st.sampled_from([1, 2]), mesh=st.sampled_from(["coarse", "default", "fine"]))
def test_a_runs_config_reads_back_as_the_same_run(tmp_path_factory, wall_speed, A, dim, mesh):
    run = annular_run(wall_speed=wall_speed, A=A, dim=dim, mesh=mesh)
    path = tmp_path_factory.mktemp("cfg") / "run.toml"
    path.write_text(_toml(run.model_dump(exclude_none=True)))
    assert load_run(path) == run


@pytest.mark.parametrize("wall_speed, force, speed", [(0.0, None, 1e-3), (1e-5, 2.0, None)])
def test_intruder_file_defaults_match_the_api(tmp_path, wall_speed, force, speed):
    """A file without a regularization table gets the same floors as the CLI and the API."""
    path = tmp_path / "run.toml"
    path.write_text(_toml({"wall_speed": wall_speed, **({"force": force} if force else {"speed": speed}),
                           "mesh_preset": "coarse"}))
    assert load_run(path) == intruder_run(speed=speed, force=force, wall_speed=wall_speed, mesh="coarse")


@pytest.mark.parametrize("mu_s, cap, accepted", [(0.3, 0.35, True), (0.5, 0.45, False), (0.5, 0.55, True),
                                                 (0.5, None, True), (0.7, None, False)])
def test_stress_ratio_cap_is_bounded_by_the_runs_own_mu_s(mu_s, cap, accepted):
    """The cap must exceed the run's ``mu_s``, not the default 0.3819: 0.35 is a valid cap for
    ``mu_s = 0.3`` (refused before the fix), 0.45 is not for ``mu_s = 0.5`` (accepted by the
    old bound until the cross-field check); the default cap 0.6 serves ``mu_s`` up to 0.6."""
    reg = {} if cap is None else {"stress_ratio_cap": cap}
    data = {"dim": 2, "material": {"mu_s": mu_s}, "regularization": reg}
    if accepted:
        assert run_from_dict(data).regularization.stress_ratio_cap == (0.6 if cap is None else cap)
        return
    with pytest.raises(InputError) as exc:
        run_from_dict(data)
    assert exc.value.field == "regularization.stress_ratio_cap"
    assert f"material.mu_s = {mu_s:g}" in exc.value.lines[0]


def test_the_schema_states_the_cap_against_mu_s_not_a_number():
    from ngf.config import Regularization

    described = Regularization.model_json_schema()["properties"]["stress_ratio_cap"]
    assert "material.mu_s" in described["description"] and "0.3819" not in described["description"]
    assert described["exclusiveMinimum"] == 0
