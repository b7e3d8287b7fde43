"""Tests of brakecalc.effects: the catalogue as data, neutral values, fit starts, switching."""

import math

import pytest

from brakecalc import effects
from brakecalc.effects import (
    CATALOGUE,
    REGIONS,
    active,
    catalogue_table,
    parse_effect_ids,
    resolve,
    with_effects,
    without,
)
from brakecalc.errors import ParameterError
from brakecalc.params import EFFECT_IDS, SI_FACTOR, default, field_specs

SPECS = field_specs()
ALL_PARAMETERS = [(e.id, p) for e in CATALOGUE.values() for p in e.parameters]
PARAM_IDS = [f"{eid}:{p.path}" for eid, p in ALL_PARAMETERS]


def _si_value(si, path):
    group, name = path.split(".")
    return getattr(getattr(si, group), name)


def test_catalogue_ids_match_params_effect_ids():
    assert tuple(CATALOGUE) == EFFECT_IDS
    assert all(CATALOGUE[i].id == i for i in CATALOGUE)
    # and the parameter set has one on/off flag per effect, on by default except pedal
    # friction and damping, which the thesis did not measure
    assert {p.split(".")[1] for p in SPECS if p.startswith("effects.")} == set(EFFECT_IDS)
    assert active(default()) == tuple(i for i in EFFECT_IDS
                                      if i not in ("pedal_friction", "pedal_damping"))


@pytest.mark.parametrize("effect_id, par", ALL_PARAMETERS, ids=PARAM_IDS)
def test_effect_parameter_exists_and_is_numeric(effect_id, par):
    assert par.path in SPECS, f"{effect_id} owns unknown parameter {par.path}"
    spec = SPECS[par.path]
    assert spec.kind in ("float", "int", "optional_float")
    assert par.unit == spec.unit


def test_no_parameter_belongs_to_two_effects():
    paths = [p.path for _, p in ALL_PARAMETERS]
    assert len(paths) == len(set(paths))


@pytest.mark.parametrize("effect_id", EFFECT_IDS)
def test_effect_description_regions_and_fit(effect_id):
    e = CATALOGUE[effect_id]
    assert e.title.strip() and e.description.strip()
    assert e.regions and set(e.regions) <= set(REGIONS)
    assert e.fit and set(e.fit) <= {p.path for p in e.parameters}


@pytest.mark.parametrize("effect_id, par", ALL_PARAMETERS, ids=PARAM_IDS)
def test_fit_start_is_not_neutral_and_within_fit_bounds(effect_id, par):
    # threshold-type terms have zero gradient at their neutral value: a fit must not start there
    assert par.fit_start != par.neutral
    assert par.fit_low < par.fit_high
    assert par.fit_low <= par.fit_start <= par.fit_high


@pytest.mark.parametrize("effect_id, par", ALL_PARAMETERS, ids=PARAM_IDS)
def test_fit_bounds_and_start_lie_in_the_parameter_range(effect_id, par):
    # a fit that steps outside the field's range would make with_values() refuse its own guess
    spec = SPECS[par.path]
    assert spec.ge <= par.fit_low and par.fit_high <= spec.le, (
        f"{par.path}: fit bounds {par.fit_low} … {par.fit_high} outside the allowed {spec.allowed}")
    default().with_values({par.path: par.fit_start})  # the start value validates


@pytest.mark.parametrize("effect_id, par", ALL_PARAMETERS, ids=PARAM_IDS)
def test_neutral_value_is_allowed_or_rigid(effect_id, par):
    if par.neutral is None:
        return
    if math.isinf(par.neutral):
        assert par.neutral > 0  # infinite stiffness: a rigid pipe
        return
    spec = SPECS[par.path]
    assert spec.ge <= par.neutral <= spec.le


def test_all_effects_on_resolve_equals_to_si():
    p = with_effects(default(), EFFECT_IDS)
    si, plain = resolve(p), p.to_si()
    for path in SPECS:
        assert _si_value(si, path) == _si_value(plain, path), path


@pytest.mark.parametrize("effect_id", EFFECT_IDS)
def test_resolve_neutralises_only_the_effect_that_is_off(effect_id):
    p = with_effects(default(), EFFECT_IDS)
    si, plain = resolve(without(p, effect_id)), p.to_si()
    owned = {par.path: par for par in CATALOGUE[effect_id].parameters}
    for path in SPECS:
        if path.startswith("effects."):
            continue
        par = owned.get(path)
        if par is None or par.neutral is None:
            # not this effect's, or switched off where it is computed: value kept
            assert _si_value(si, path) == _si_value(plain, path), path
        else:
            expected = par.neutral * SI_FACTOR[SPECS[path].unit]
            assert _si_value(si, path) == expected, path
    # the neutral value really differs from the default, so the switch does something
    assert any(par.neutral is not None and _si_value(si, path) != _si_value(plain, path)
               for path, par in owned.items()) or effect_id == "booster_knee"


def test_resolve_leaves_the_parameter_set_alone():
    p = without(default(), "pad_clearance")
    resolve(p)
    assert p.front.running_clearance == 0.15  # the parameter keeps its value; only si changes
    assert resolve(p).front.running_clearance == 0.0


def test_max_assist_force_and_the_booster_knee_switch():
    # 0.7 bar · 0.92 · π/4 · 0.255² = 70 000 · 0.0469849 = 3288.9 N
    assert resolve(default()).booster.max_assist_force == pytest.approx(3288.9, rel=1e-4)
    assert math.isinf(resolve(without(default(), "booster_knee")).booster.max_assist_force)
    # the vacuum keeps its value (neutral None): other terms may still use it
    assert resolve(without(default(), "booster_knee")).booster.vacuum == pytest.approx(0.7e5)


def test_pipe_modulus_neutral_makes_the_pipe_rigid():
    si = resolve(without(default(), "line_compliance"))
    assert math.isinf(si.lines.pipe_modulus)
    assert si.lines.hose_expansion == 0.0


def test_without_with_effects_round_trip():
    p = with_effects(default(), EFFECT_IDS)
    ids = ["pad_clearance", "residual_air", "booster_knee"]
    q = without(p, ids)
    assert active(q) == tuple(i for i in EFFECT_IDS if i not in ids)
    assert with_effects(q, ids) == p
    # the comma string form does the same
    assert without(p, "pad_clearance, residual_air,booster_knee") == q
    assert with_effects(q, ",".join(ids)) == p
    # nothing to remove: the same set back
    assert without(p, None) is p and without(p, "") is p


def test_without_all_and_back():
    p = with_effects(default(), EFFECT_IDS)
    q = without(p, EFFECT_IDS)
    assert active(q) == ()
    assert with_effects(q, EFFECT_IDS) == p


@pytest.mark.parametrize("bad", ["pad_clearence", ["pad_clearance", "warp_drive"]])
def test_unknown_effect_id_lists_the_catalogue(bad):
    with pytest.raises(ParameterError) as info:
        without(default(), bad)
    message = str(info.value)
    assert "unknown effect" in message
    wrong = "pad_clearence" if isinstance(bad, str) else "warp_drive"
    assert repr(wrong) in message
    for effect_id in EFFECT_IDS:
        assert effect_id in message


def test_unknown_effect_id_refused_by_with_effects_too():
    with pytest.raises(ParameterError, match="dead_travel"):
        with_effects(default(), "dead_trave")


def test_parse_effect_ids_deduplicates_in_order():
    assert parse_effect_ids("residual_air, pad_clearance,residual_air") == (
        "residual_air", "pad_clearance")
    assert parse_effect_ids(None) == ()


def test_catalogue_table_rows():
    rows = catalogue_table()
    assert [r["id"] for r in rows] == list(EFFECT_IDS)
    for row in rows:
        for par in row["parameters"]:
            assert par["unit"] == SPECS[par["path"]].unit
            assert len(par["fit_bounds"]) == 2
    line = next(r for r in rows if r["id"] == "line_compliance")
    modulus = next(p for p in line["parameters"] if p["path"] == "lines.pipe_modulus")
    assert modulus["neutral"] == "infinite (rigid)"  # text, so that JSON stays valid
    knee = next(r for r in rows if r["id"] == "booster_knee")
    assert isinstance(knee["parameters"][0]["neutral"], str)


def test_catalogue_agrees_with_params_at_import():
    # effects.py refuses to import if its ids and params.EFFECT_IDS disagree
    assert effects.EFFECT_IDS is EFFECT_IDS
