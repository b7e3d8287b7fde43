"""Tests of brakecalc.units against hand-written conversion factors."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from brakecalc import units
from brakecalc.errors import UnitError
from brakecalc.units import allowed_units, convert, parse_unit, same_dimension, unit_kind

# factors written out by hand from the definitions (NIST SP 811)
PSI_PA = 6894.757293168  # 1 lbf/in² = 4.4482216152605 N / 0.00064516 m²
LBF_N = 4.4482216152605
G0 = 9.80665


@pytest.mark.parametrize(
    "text, canonical",
    [
        ("bar", "bar"), ("psi", "psi"), ("kPa", "kPa"), ("MPa", "MPa"), ("Pa", "Pa"),
        ("N/m²", "Pa"), ("N/m^2", "Pa"), ("mm", "mm"), ("in", "in"), ("inch", "in"),
        ("m", "m"), ("cm", "cm"), ("N", "N"), ("lbf", "lbf"), ("kgf", "kgf"), ("daN", "daN"),
        ("m/s²", "m/s²"), ("m/s^2", "m/s²"), ("m/s2", "m/s²"), ("g", "g"), ("s", "s"),
        ("ms", "ms"), ("mm/s", "mm/s"), ("N/m", "N/m"), ("N/mm", "N/mm"), ("N·s/m", "N·s/m"),
        ("N s/m", "N·s/m"), ("Ns/m", "N·s/m"), ("cm³", "cm³"), ("cm^3", "cm³"), ("cc", "cm³"),
        ("mm³", "mm³"), ("m³", "m³"), ("m³/Pa", "m³/Pa"), ("cm³/bar", "cm³/bar"),
        ("mm³/bar", "mm³/bar"), ("m/Pa", "m/Pa"), ("µm/bar", "µm/bar"), ("1/Pa", "1/Pa"),
        ("GPa", "GPa"), ("kg", "kg"), ("degC", "degC"), ("°C", "degC"), ("%", "%"),
        ("-", "-"), ("", "-"), ("deg", "deg"),
        (" [psi] ", "psi"), ("(bar)", "bar"), ("PSI", "psi"), ("Bar", "bar"), ("kpa", "kPa"),
    ],
)
def test_parse_unit_spellings(text, canonical):
    assert parse_unit(text) == canonical


def test_every_table_row_converts_with_pint():
    for spec in units.UNIT_TABLE:
        first = allowed_units(spec.kind)[0]
        value = convert(1.0, spec.name, first)
        assert np.isfinite(value), spec


@pytest.mark.parametrize(
    "value, src, dst, expected",
    [
        (1.0, "psi", "Pa", PSI_PA),
        (1000.0, "psi", "bar", 1000 * PSI_PA / 1e5),
        (1.0, "N/m^2", "bar", 1e-5),
        (2.0, "MPa", "bar", 20.0),
        (1.0, "in", "mm", 25.4),
        (1.0, "lbf", "N", LBF_N),
        (1.0, "kgf", "N", G0),
        (3.0, "daN", "N", 30.0),
        (0.8, "g", "m/s^2", 0.8 * G0),
        (250.0, "ms", "s", 0.25),
        (1.0, "cm³/bar", "m³/Pa", 1e-6 / 1e5),
        (2.0, "mm³/bar", "cm³", None),  # different kinds: raises, tested below
        (1.0, "µm/bar", "m/Pa", 1e-11),
        (1.0, "N·s/m", "Ns/m", 1.0),
        (5.0, "N/mm", "N/m", 5000.0),
        (100.0, "degC", "K", 373.15),
        (50.0, "%", "-", 0.5),
        (180.0, "deg", "rad", np.pi),
        (2.0, "cc", "mm³", 2000.0),
        (1.0, "GPa", "Pa", 1e9),
    ],
)
def test_convert_against_hand_factors(value, src, dst, expected):
    if expected is None:
        with pytest.raises(UnitError):
            convert(value, src, dst)
    else:
        assert_allclose(convert(value, src, dst), expected, rtol=1e-12)


def test_g_is_gram_only_when_a_mass_is_expected():
    assert convert(1.0, "g", "m/s²") == pytest.approx(G0, rel=1e-15)
    assert convert(500.0, "g", "kg") == pytest.approx(0.5)
    assert parse_unit("g", kind="acceleration") == "g"
    assert parse_unit("g", kind="mass") == "gram"


def test_convert_arrays_vectorised():
    p_psi = np.linspace(0, 1500, 100_001)
    p_bar = convert(p_psi, "psi", "bar")
    assert isinstance(p_bar, np.ndarray) and p_bar.shape == p_psi.shape
    assert_allclose(p_bar, p_psi * PSI_PA / 1e5, rtol=1e-12)
    assert isinstance(convert(2.0, "bar", "psi"), float)


def test_identical_units_return_input_untouched(monkeypatch):
    def no_pint():
        raise AssertionError("pint must not be touched")

    monkeypatch.setattr(units, "_registry", no_pint)
    monkeypatch.setattr(units, "_factor", lambda a, b: no_pint())
    arr = np.array([1.0, 2.0])
    assert convert(arr, "bar", "bar") is arr
    assert convert(arr, "N/m^2", "Pa") is arr
    with pytest.raises(UnitError):
        convert(arr, "furlong", "furlong")


def test_unknown_unit_message_lists_allowed():
    with pytest.raises(UnitError) as info:
        convert(1.0, "furlong", "bar")
    assert str(info.value) == (
        "unit 'furlong' is not known; allowed for pressure: bar, psi, kPa, MPa, Pa, GPa")


def test_unknown_target_unit_lists_all_kinds():
    with pytest.raises(UnitError, match=r"unit 'parsec' is not known; allowed units: pressure: bar"):
        convert(1.0, "bar", "parsec")


def test_dimension_mismatch_message():
    with pytest.raises(UnitError, match=r"^'mm' is a length, expected a pressure like bar"):
        convert(1.0, "mm", "bar")
    with pytest.raises(UnitError, match=r"'N' is a force, expected an acceleration like m/s²"):
        parse_unit("N", kind="acceleration")


def test_angle_and_dimensionless_are_different_kinds():
    # pint treats degrees as dimensionless; brakecalc does not mix them up
    with pytest.raises(UnitError):
        convert(1.0, "deg", "%")


def test_same_dimension_and_kind():
    assert same_dimension("psi", "kPa")
    assert same_dimension("g", "m/s2")
    assert not same_dimension("N/m", "N/mm²")
    assert unit_kind("N/mm²") == "pressure"
    assert unit_kind("cm3/bar") == "volume compliance"
    with pytest.raises(UnitError):
        allowed_units("colour")


def test_parameter_units_of_params_module_convert_to_their_si_factor():
    """brakecalc.params keeps its own SI factors for speed; they must agree with pint."""
    params = pytest.importorskip("brakecalc.params")
    for unit, factor in params.SI_FACTOR.items():
        assert_allclose(convert(1.0, unit, params.SI_UNIT[unit]), factor, rtol=1e-12, err_msg=unit)
