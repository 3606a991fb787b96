"""The NGF constitutive functions (ngf.model), the Material schema and ngf.units.Scales."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from ngf import model
from ngf.config import validate
from ngf.errors import InputError
from ngf.model import GLASS_BEADS, Material
from ngf.units import Scales

MU_S = GLASS_BEADS.mu_s

# physically meaningful ranges: stress ratios in (0, 5], pressures in [1e-6, 1e3] P_a
mus = st.floats(min_value=1e-3, max_value=5.0, allow_nan=False)
pressures = st.floats(min_value=1e-6, max_value=1e3, allow_nan=False)
rates = st.floats(min_value=0.0, max_value=1e2, allow_nan=False)
reals = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
widths = st.floats(min_value=1e-12, max_value=1.0, allow_nan=False)
materials = st.builds(
    Material,
    mu_s=st.floats(min_value=0.05, max_value=0.95),
    b=st.floats(min_value=0.05, max_value=10.0),
    A=st.floats(min_value=0.05, max_value=10.0),
)

EPS = np.finfo(float).eps
# no per-example deadline: timing on a loaded machine must not fail a property test
NO_DEADLINE = settings(deadline=None)


# --- local fluidity and the source ----------------------------------------------------------


@NO_DEADLINE
@given(mu=mus, p=pressures, mat=materials)
def test_local_fluidity_finite_non_negative_and_zero_below_yield(mu, p, mat):
    g = float(model.local_fluidity(mu, p, mat))
    assert math.isfinite(g)
    assert g >= 0
    if mu <= mat.mu_s:
        assert g == 0
    else:
        assert g > 0
        expected = math.sqrt(p) * (mu - mat.mu_s) / (mu * mat.b)
        assert g == pytest.approx(expected, rel=1e-12)


@NO_DEADLINE
@given(p=pressures, mat=materials, h=st.floats(min_value=1e-14, max_value=1e-4))
def test_local_fluidity_continuous_at_yield(p, mat, h):
    at = float(model.local_fluidity(mat.mu_s, p, mat))
    above = float(model.local_fluidity(mat.mu_s + h, p, mat))
    below = float(model.local_fluidity(mat.mu_s - h, p, mat))
    assert at == 0 and below == 0
    # g_loc(mu_s + h) = sqrt(P) h / ((mu_s + h) b) <= sqrt(P) h / (mu_s b): vanishes with h
    # (plus the rounding of mu_s + h, eps (mu_s + h) in the excess)
    slack = 2 * EPS * (mat.mu_s + h)
    assert 0 <= above <= math.sqrt(p) * (h + slack) / (mat.mu_s * mat.b) * (1 + 1e-12)


@NO_DEADLINE
@given(mu=mus, p=pressures, mat=materials)
def test_fluidity_source_is_excess_times_local_fluidity(mu, p, mat):
    src = float(model.fluidity_source(mu, p, mat))
    expected = abs(mu - mat.mu_s) * float(model.local_fluidity(mu, p, mat))
    assert src >= 0
    assert src == pytest.approx(expected, rel=1e-12, abs=1e-300)


@NO_DEADLINE
@given(rate=rates, p=pressures, mat=materials)
def test_local_law_inverts_local_fluidity(rate, p, mat):
    """mu = mu_s + b I with I = gamma_dot/sqrt(P) has fluidity g_loc = gamma_dot/mu."""
    inertial = model.inertial_number(rate, p)
    assert inertial == pytest.approx(rate / math.sqrt(p), rel=1e-14)
    mu = model.local_stress_ratio(inertial, mat)
    assert mu == pytest.approx(mat.mu_s + mat.b * inertial, rel=1e-14)
    g = float(model.local_fluidity(mu, p, mat))
    # rounding mu = fl(mu_s + b I) loses up to eps*mu of mu - mu_s, hence of g*mu up to
    # sqrt(P) eps mu / b (it matters only for I below ~1e-15)
    rounding = 2 * EPS * mu * math.sqrt(p) / mat.b
    assert g * mu == pytest.approx(inertial * math.sqrt(p), rel=1e-12, abs=rounding)
    assert g * mu == pytest.approx(rate, rel=1e-12, abs=rounding)
    if g > 0:
        assert model.flow_stress_ratio(rate, g) == pytest.approx(mu, rel=1e-12 + 2 * rounding / rate)


@NO_DEADLINE
@given(mu=mus, mat=materials)
def test_cooperativity_length_formula(mu, mat):
    if abs(mu - mat.mu_s) < 1e-12:
        return
    xi = float(model.cooperativity_length(mu, mat))
    assert xi == pytest.approx(mat.A / math.sqrt(abs(mu - mat.mu_s)), rel=1e-14)
    # the two forms of the fluidity equation agree: |mu - mu_s| = A^2 / xi^2
    assert abs(mu - mat.mu_s) == pytest.approx(mat.A**2 / xi**2, rel=1e-12)


@NO_DEADLINE
@given(mu=mus, p=pressures, g=st.floats(min_value=0, max_value=10), lap=st.floats(min_value=-10, max_value=10))
def test_fluidity_residual_is_the_strong_form(mu, p, g, lap):
    res = float(model.fluidity_residual(g, lap, mu, p, GLASS_BEADS))
    g_loc = float(model.local_fluidity(mu, p, GLASS_BEADS))
    expected = GLASS_BEADS.A**2 * lap - abs(mu - MU_S) * (g - g_loc)
    scale = GLASS_BEADS.A**2 * abs(lap) + abs(mu - MU_S) * (g + g_loc)
    assert abs(res - expected) <= 1e-12 * scale + 1e-300


def test_fluidity_residual_vanishes_for_homogeneous_local_flow():
    mu = np.linspace(MU_S + 1e-3, 1.0, 50)
    g = model.local_fluidity(mu, 2.0)
    np.testing.assert_allclose(model.fluidity_residual(g, 0.0, mu, 2.0), 0.0, atol=1e-15)


# --- regularizations ------------------------------------------------------------------------


@NO_DEADLINE
@given(x=reals, w=widths)
def test_smooth_abs_bounds(x, w):
    s = float(model.smooth_abs(x, w))
    assert s >= abs(x)
    assert s - abs(x) <= w * (1 + 4 * EPS) + 4 * EPS * abs(x)


@NO_DEADLINE
@given(x=reals)
def test_smooth_abs_tends_to_abs(x):
    errors = [float(model.smooth_abs(x, w)) - abs(x) for w in (1e-2, 1e-4, 1e-6, 1e-8)]
    assert all(e2 <= e1 for e1, e2 in zip(errors, errors[1:]))
    assert errors[-1] <= 1e-8 + 4 * EPS * abs(x)


@NO_DEADLINE
@given(x=reals, w=widths)
def test_smooth_positive_part_bounds(x, w):
    s = float(model.smooth_positive_part(x, w))
    assert s >= max(x, 0.0) - 4 * EPS * abs(x)
    assert s - max(x, 0.0) <= w / 2 * (1 + 4 * EPS) + 4 * EPS * abs(x)


@NO_DEADLINE
@given(x=reals, f=widths)
def test_floored_is_positive(x, f):
    assert float(model.floored(x, f)) > 0
    assert float(model.floored(x, f)) >= f


@NO_DEADLINE
@given(f=widths, ratio=st.floats(min_value=100.0, max_value=1e6))
def test_floored_is_shifted_identity_far_above_floor(f, ratio):
    x = ratio * f
    # floored(x, f) - (x + f) = (sqrt(x^2 + f^2) - x)/2 ~ f^2/(4x)
    assert abs(float(model.floored(x, f)) - (x + f)) <= f * f / (2 * x) + 8 * EPS * x


@NO_DEADLINE
@given(mu=mus, p=pressures)
def test_smoothed_source_converges_to_source(mu, p):
    exact = float(model.fluidity_source(mu, p))
    errors = []
    for w in (1e-3, 1e-5, 1e-7, 1e-9):
        err = abs(float(model.smoothed_fluidity_source(mu, p, w)) - exact)
        # pos_w(x) - max(x, 0) <= w/2  =>  |pos_w^2 - H x^2| <= (w/2)(2 max(x,0) + w/2)
        bound = (w / 2) * (2 * max(mu - MU_S, 0.0) + w / 2) * math.sqrt(p) / (mu * GLASS_BEADS.b)
        assert err <= bound * (1 + 1e-9) + 1e-13 * (exact + 1e-300)
        errors.append(err)
    assert errors[-1] <= max(errors[0], 1e-300)


def test_functions_work_on_arrays():
    mu = np.array([[0.1, MU_S, 0.4], [0.5, 0.8, 2.0]])
    p = np.full_like(mu, 2.0)
    g_loc = model.local_fluidity(mu, p)
    assert g_loc.shape == mu.shape
    np.testing.assert_array_equal(g_loc[0, :2], 0.0)
    assert np.all(g_loc[0, 2:] > 0) and np.all(g_loc[1] > 0)
    for out in (
        model.fluidity_source(mu, p),
        model.smoothed_fluidity_source(mu, p, 1e-5),
        model.fluidity_residual(g_loc, np.zeros_like(mu), mu, p),
        model.smooth_abs(mu - MU_S, 1e-5),
        model.smooth_positive_part(mu - MU_S, 1e-5),
        model.floored(mu - MU_S, 1e-5),
        model.inertial_number(mu, p),
        model.local_stress_ratio(mu),
        model.flow_stress_ratio(mu, p),
        model.stress_ratio(mu, p),
    ):
        assert np.shape(out) == mu.shape
        assert np.all(np.isfinite(out))
    # element-wise: the array result equals the scalar results
    for i, j in np.ndindex(mu.shape):
        assert g_loc[i, j] == model.local_fluidity(mu[i, j], p[i, j])
    xi = model.cooperativity_length(np.array([0.2, 0.5]))
    assert xi.shape == (2,) and np.all(xi > 0)


def test_equivalent_strain_rate():
    # simple shear v_x = s y: D = [[0, s/2], [s/2, 0]], gamma_dot = |s|
    s = np.array([0.0, 1.0, -3.0])
    D = np.zeros((3, 2, 2))
    D[:, 0, 1] = D[:, 1, 0] = s / 2
    np.testing.assert_allclose(model.equivalent_strain_rate(D), np.abs(s), rtol=1e-15)
    np.testing.assert_allclose(model.equivalent_strain_rate(D, floor=1e-3)[0], 1e-3)


# --- the Material schema --------------------------------------------------------------------


def test_material_defaults_are_glass_beads():
    m = Material()
    assert (m.mu_s, m.b, m.A) == (0.3819, 0.9377, 1.8)


@pytest.mark.parametrize(
    "field, value",
    [
        ("mu_s", 0.0),
        ("mu_s", 1.0),
        ("mu_s", 1.5),
        ("mu_s", -0.1),
        ("mu_s", float("nan")),
        ("A", 0.0),
        ("A", -1.0),
        ("A", float("nan")),
        ("A", float("inf")),
        ("b", 0.0),
        ("b", -1.0),
        ("b", float("nan")),
        ("d", 0.0),
        ("rho_s", -1.0),
        ("rho_s", float("nan")),
        ("d", 2.0),
        ("rho_s", 1e6),
        ("P_a", 0.0),
        ("P_a", -1e3),
        ("P_a", float("inf")),
    ],
)
def test_material_rejects_bad_values(field, value):
    with pytest.raises(ValidationError) as exc:
        Material(**{field: value})
    assert exc.value.errors()[0]["loc"] == (field,)
    with pytest.raises(InputError) as exc2:
        validate(Material, {field: value})
    assert exc2.value.field == field
    assert str(exc2.value).startswith(f"{field} = ")


def test_material_rejects_unknown_fields_and_is_frozen():
    with pytest.raises(ValidationError):
        Material(mu=0.4)
    with pytest.raises(InputError) as exc:
        validate(Material, {"mu": 0.4})
    assert exc.value.field == "mu"
    m = Material()
    with pytest.raises(ValidationError):
        m.A = 2.0


# --- units ----------------------------------------------------------------------------------

positive = st.floats(min_value=1e-6, max_value=1e6)
KINDS = ["length", "stress", "velocity", "fluidity", "time"]


@settings(max_examples=200, deadline=None)
@given(d=positive, rho=positive, pa=positive, value=st.floats(min_value=-1e9, max_value=1e9), kind=st.sampled_from(KINDS))
def test_scales_round_trip(d, rho, pa, value, kind):
    s = Scales(d=d, rho_s=rho, P_a=pa)
    assert s.from_si(s.to_si(value, kind), kind) == pytest.approx(value, rel=1e-13, abs=1e-300)
    assert s.to_si(s.from_si(value, kind), kind) == pytest.approx(value, rel=1e-13, abs=1e-300)


@NO_DEADLINE
@given(d=positive, rho=positive, pa=positive)
def test_scales_units(d, rho, pa):
    s = Scales(d=d, rho_s=rho, P_a=pa)
    assert s.velocity == pytest.approx(math.sqrt(pa / rho), rel=1e-14)
    assert s.time == pytest.approx(d * math.sqrt(rho / pa), rel=1e-14)
    assert s.fluidity == pytest.approx(math.sqrt(pa / rho) / d, rel=1e-14)
    assert s.to_si(1.0, "length") == d
    assert s.to_si(1.0, "stress") == pa
    # fluidity x time is dimensionless
    assert s.to_si(1.0, "fluidity") * s.to_si(1.0, "time") == pytest.approx(1.0, rel=1e-14)


def test_scales_reject_unknown_kind():
    with pytest.raises(ValueError, match="unknown quantity kind"):
        Scales().to_si(1.0, "temperature")
