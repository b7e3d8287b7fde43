"""Tests of brakecalc.params: defaults, bad parameters, SI conversion, field metadata, presets."""

import math

import pytest

from brakecalc import params
from brakecalc.errors import ParameterError
from brakecalc.params import (
    PRESETS,
    SI_FACTOR,
    SI_UNIT,
    BrakeSystem,
    build,
    default,
    field_specs,
    preset,
)
from brakecalc.units import convert

SPECS = field_specs()
NUMERIC = {p: s for p, s in SPECS.items() if s.kind in ("float", "int", "optional_float")}


def _error(values: dict) -> str:
    with pytest.raises(ParameterError) as info:
        default().with_values(values)
    return str(info.value)


# ------------------------------------------------------------------------------------------
# Defaults
# ------------------------------------------------------------------------------------------

def test_defaults_validate():
    p = default()
    assert isinstance(p, BrakeSystem)
    # re-validating the dumped defaults gives the same set
    assert build(p.model_dump()) == p
    assert BrakeSystem.model_validate(p.model_dump()) == p


def test_defaults_lie_within_their_ranges():
    p = default()
    for path, spec in NUMERIC.items():
        value = p.get(path)
        if value is None:
            assert spec.kind == "optional_float", path
            continue
        assert spec.ge <= value <= spec.le, f"{path} = {value} outside {spec.allowed}"


def test_default_pedal_ratio_from_levers():
    # d_app/d_in = 311.5/119.7 = 2.60234 (thesis 3.3.1), used when pedal.ratio is empty
    p = default()
    assert p.pedal.ratio is None
    assert p.pedal.effective_ratio == pytest.approx(2.60234, rel=1e-5)
    assert p.to_si().pedal.ratio == pytest.approx(2.60234, rel=1e-5)
    assert default().with_values({"pedal.ratio": 3.0}).to_si().pedal.ratio == 3.0


def test_default_loss_coefficients_are_the_corrected_ones():
    """coefficients.md section 1, never the unit-garbled printed values."""
    si = default().to_si()
    assert 1e-13 <= si.lines.hose_expansion <= 4e-13  # printed 4.39e-12
    assert 0.5e-14 <= si.master_cylinder.compliance <= 2e-14  # printed 1.82e-12
    assert 1.1e-11 <= si.front.pad_compressibility <= 2.6e-11
    assert 3.6e-14 <= si.front.caliper_compliance <= 1.5e-13  # 57 mm piston
    assert 1.5e-14 <= si.rear.caliper_compliance <= 6e-14  # 38 mm piston
    assert 1.5e9 <= si.fluid.bulk_modulus <= 2e9  # C_FL ≈ 6.3e-10 1/Pa, not 4.35e-12
    assert 0.1e-3 <= si.front.running_clearance <= 0.3e-3  # not the AMESim 3 mm
    assert 1.5e-3 <= si.master_cylinder.dead_stroke <= 3e-3


def test_with_values_returns_a_validated_copy():
    p = default()
    q = p.with_values({"master_cylinder.bore": 22.22})
    assert q.master_cylinder.bore == 22.22
    assert p.master_cylinder.bore == 20.64  # the original is untouched
    assert q.get("master_cylinder.bore") == 22.22
    assert q.front == p.front


# ------------------------------------------------------------------------------------------
# Bad parameters: message names path, value, unit and allowed range
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("path, value, must_contain", [
    # negative bore: range 10 … 40 mm
    ("master_cylinder.bore", -20.0, ["master_cylinder.bore", "-20", "mm", "10 … 40 mm"]),
    # boost ratio below 1 (dimensionless: no unit to name)
    ("booster.boost_ratio", 0.8, ["booster.boost_ratio", "0.8", "1 … 15"]),
    # a friction coefficient of 3
    ("front.pad_friction", 3.0, ["front.pad_friction", "3", "0.05 … 1"]),
    # a bore in metres instead of mm: the wrong unit shows up as out of range, with the unit
    ("master_cylinder.bore", 0.02064, ["master_cylinder.bore", "0.02064", "mm", "10 … 40 mm"]),
    ("booster.vacuum", 1.5, ["booster.vacuum", "1.5", "bar", "0 … 1.1 bar"]),
    ("lines.hose_expansion", 500.0, ["lines.hose_expansion", "500", "mm³/(bar·m)", "0 … 100"]),
])
def test_out_of_range_message(path, value, must_contain):
    message = _error({path: value})
    for text in must_contain:
        assert text in message, f"{text!r} missing from {message!r}"


def test_vacuum_above_atmospheric():
    message = _error({"booster.vacuum": 1.05})
    for text in ("booster.vacuum", "1.05", "bar", "booster.atmospheric_pressure", "below"):
        assert text in message, message
    # within the field range 0 … 1.1 bar, but above the 1 bar atmosphere: the limit is named
    assert "1 bar" in message


@pytest.mark.parametrize("wrong, right", [
    ("master_cylinder.bor", "master_cylinder.bore"),
    ("master_cylinder.boer", "master_cylinder.bore"),
    ("mastercylinder.bore", "master_cylinder.bore"),
    ("bore", "master_cylinder.bore"),
    ("front.piston_diam", "front.piston_diameter"),
    ("booster.boost_ration", "booster.boost_ratio"),
])
def test_unknown_or_misspelt_name_suggests_the_right_one(wrong, right):
    message = _error({wrong: 1.0})
    assert "unknown parameter" in message
    assert repr(wrong) in message
    assert repr(right) in message


def test_unknown_name_in_nested_data_suggests_the_right_one():
    with pytest.raises(ParameterError) as info:
        build({"master_cylinder": {"bor": 20.0}})
    assert "'master_cylinder.bor'" in str(info.value)
    assert "'master_cylinder.bore'" in str(info.value)


def test_unknown_name_without_a_close_match_explains_the_naming():
    message = _error({"flux_capacitor.gigawatts": 1.21})
    assert "'flux_capacitor.gigawatts'" in message
    assert "group.field" in message


@pytest.mark.parametrize("value", ["twenty", "20 mm", ""])
def test_text_in_a_numeric_field(value):
    message = _error({"master_cylinder.bore": value})
    assert "master_cylinder.bore" in message
    assert repr(value) in message
    assert "not a number" in message
    assert "10 … 40 mm" in message


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_are_refused(value):
    message = _error({"master_cylinder.bore": value})
    assert "master_cylinder.bore" in message
    assert str(value) in message  # 'nan', 'inf', '-inf'
    assert "10 … 40 mm" in message


def test_nan_in_an_optional_field_is_refused():
    message = _error({"pedal.ratio": math.nan})
    assert "pedal.ratio" in message and "nan" in message and "1.5 … 10" in message


def test_text_in_a_choice_and_a_flag():
    message = _error({"lines.split": "H"})
    assert "lines.split" in message and "'H'" in message and "diagonal or front_rear" in message
    message = _error({"effects.pad_clearance": "maybe"})
    assert "effects.pad_clearance" in message and "true or false" in message


def test_non_integer_piston_count_says_whole_number():
    # 1.5 lies inside "1 … 8": "not allowed; allowed: 1 … 8" alone would puzzle the user
    message = _error({"front.pistons_per_caliper": 1.5})
    assert "front.pistons_per_caliper" in message and "1.5" in message
    assert "whole number" in message or "integer" in message, message


@pytest.mark.parametrize("seal, stiction", [("primary", 40.0), ("secondary", 10.0)])
def test_coulomb_above_stiction(seal, stiction):
    message = _error({f"master_cylinder.{seal}_coulomb": stiction + 5})
    for text in (f"master_cylinder.{seal}_coulomb", f"{stiction + 5:g} N",
                 f"master_cylinder.{seal}_stiction", f"{stiction:g} N", "must not exceed"):
        assert text in message, message


def test_lever_pedal_shorter_than_lever_pushrod():
    message = _error({"pedal.lever_pedal": 100.0})
    for text in ("pedal.lever_pedal", "100 mm", "pedal.lever_pushrod", "119.7 mm", "longer"):
        assert text in message, message


def test_pipe_wall_too_thick_names_the_allowed_limit():
    message = _error({"lines.pipe_wall": 2.5})
    for text in ("lines.pipe_wall", "2.5 mm", "lines.pipe_outer_diameter", "4.75 mm"):
        assert text in message, message
    # what is allowed: a wall below half the outer diameter, 4.75/2 = 2.375 mm
    assert "2.375" in message, message


def test_several_problems_are_all_listed():
    message = _error({"master_cylinder.bore": -1.0, "front.pad_friction": 3.0})
    assert "2 parameter problems" in message
    assert "master_cylinder.bore" in message and "front.pad_friction" in message


def test_where_prefix_names_the_file():
    with pytest.raises(ParameterError, match=r"^car\.json: master_cylinder\.bore"):
        build({"master_cylinder": {"bore": -1.0}}, where="car.json")


# ------------------------------------------------------------------------------------------
# SI conversion
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("path, si_value", [
    ("master_cylinder.bore", 0.02064),  # 20.64 mm → 0.02064 m
    ("lines.hose_expansion", 1.5e-13),  # 15 mm³/(bar·m) = 15e-9 m³/(1e5 Pa·m) = 1.5e-13
    ("front.pad_compressibility", 1.8e-11),  # 1.8 µm/bar = 1.8e-6 m / 1e5 Pa = 1.8e-11 m/Pa
    ("master_cylinder.compliance", 1e-14),  # 1 mm³/bar = 1e-9 m³ / 1e5 Pa
    ("booster.reaction_disc_gap", 5e-4),  # 0.5 mm
    ("booster.vacuum_valve_spring_preload", 40.0),  # N is SI
    ("lines.pipe_modulus", 2.07e11),  # 207 GPa
    ("fluid.volume", 6e-5),  # 60 cm³ = 60e-6 m³
    ("master_cylinder.seal_volume_initial", 8.42e-9),  # 8.42 mm³
    ("lines.pipe_length", 7.5),  # m stays m
    ("master_cylinder.damping", 16.0),  # N·s/m is SI
    ("master_cylinder.primary_friction_rate", 1e-5),  # 1 N/bar = 1e-5 N/Pa
    ("vehicle.front_axle_load", 9205.0),  # N
])
def test_to_si_by_hand(path, si_value):
    group, name = path.split(".")
    assert getattr(getattr(default().to_si(), group), name) == pytest.approx(si_value, rel=1e-12)


def test_to_si_passes_non_numeric_fields_through():
    si = default().to_si()
    assert si.lines.split == "diagonal"
    assert si.master_cylinder.type == "centre_valve"
    assert si.effects.pad_clearance is True


@pytest.mark.parametrize("unit", sorted(SI_FACTOR))
def test_si_factor_agrees_with_pint(unit):
    """Every hand-kept SI factor against pint, through brakecalc.units (the one unit parser)."""
    assert unit in SI_UNIT
    assert convert(1.0, unit, SI_UNIT[unit]) == pytest.approx(SI_FACTOR[unit], rel=1e-12)


def test_every_field_unit_has_an_si_factor():
    for path, spec in SPECS.items():
        assert spec.unit in SI_FACTOR, path


# ------------------------------------------------------------------------------------------
# Field metadata
# ------------------------------------------------------------------------------------------

def test_every_field_has_unit_description_source():
    assert len(SPECS) > 80
    for path, spec in SPECS.items():
        assert spec.unit, path
        assert spec.description.strip(), path
        assert spec.source.strip(), path
        assert spec.path == path == f"{spec.group}.{spec.name}"


def test_every_numeric_field_has_a_finite_range():
    for path, spec in NUMERIC.items():
        assert spec.ge is not None and spec.le is not None, path
        assert math.isfinite(spec.ge) and math.isfinite(spec.le), path
        assert spec.ge < spec.le, path
        assert str(f"{spec.ge:g}") in spec.allowed and str(f"{spec.le:g}") in spec.allowed


def test_choices_and_flags_are_described():
    assert SPECS["lines.split"].choices == ("diagonal", "front_rear")
    assert SPECS["master_cylinder.type"].kind == "choice"
    assert {SPECS[f"effects.{i}"].kind for i in params.EFFECT_IDS} == {"bool"}


@pytest.mark.parametrize("path", sorted(NUMERIC))
def test_range_limits_are_enforced(path):
    """One step beyond each end of every numeric range is refused, naming the path."""
    spec = NUMERIC[path]
    step = max(1.0, 0.01 * (spec.le - spec.ge))
    for value in (spec.ge - step, spec.le + step):
        if spec.kind == "int":
            value = int(math.floor(value)) if value < spec.ge else int(math.ceil(value))
        with pytest.raises(ParameterError, match=path.replace(".", r"\.")):
            default().with_values({path: value})


# ------------------------------------------------------------------------------------------
# Presets
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(PRESETS))
def test_presets_load(name):
    p = preset(name)
    assert isinstance(p, BrakeSystem)
    for path, value in PRESETS[name].items():
        assert p.get(path) == value


def test_preset_values():
    assert preset("thesis_car") == default()
    assert preset("thesis_car_boost4").booster.boost_ratio == 4.0


def test_unknown_preset_lists_the_presets():
    with pytest.raises(ParameterError) as info:
        preset("dragster")
    for name in PRESETS:
        assert name in str(info.value)


def test_field_specs_is_built_once_and_handed_out_as_a_copy():
    from brakecalc.params import field_specs

    first = field_specs()
    first.pop("master_cylinder.bore")
    again = field_specs()
    assert "master_cylinder.bore" in again and again is not first
    assert again["master_cylinder.bore"] is field_specs()["master_cylinder.bore"]  # not rebuilt
