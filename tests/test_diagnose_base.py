"""Tests of the diagnosis refitting the base parameters an effect interacts with.

A record is made with an effect hidden *and* a base parameter it interacts with
(:attr:`brakecalc.effects.Effect.base`) a few per cent off its nominal value; the diagnosis
starts from the nominal car with the effect and its look-alikes removed
(tests/diagnose_cases.py). It must name the effect, bring the base parameter back close to the
value in the record, and score the effect against the model with the base parameter refitted
alone (so that a base parameter that is off does not make an effect look significant).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from diagnose_cases import LOOK_ALIKES, case_drive, hidden_truth, rig, start_params  # noqa: E402

from brakecalc import diagnose as D  # noqa: E402
from brakecalc.effects import CATALOGUE  # noqa: E402
from brakecalc.effects import BASE_PATHS  # noqa: E402
from brakecalc.params import default, field_specs  # noqa: E402

_CACHE: dict = {}


def _hidden_with_base(effect, path, factor, seed=1):
    key = (effect, path, factor, seed)
    if key not in _CACHE:
        off = LOOK_ALIKES[effect]
        truth = hidden_truth((effect,), off=off)
        truth = truth.with_values({path: truth.get(path) * factor})
        result = D.diagnose(rig(truth, seed=seed, drive=case_drive(effect)), start_params(off))
        _CACHE[key] = (result, truth)
    return _CACHE[key]


def test_base_parameters_are_catalogue_data_with_existing_paths():
    specs = field_specs()
    assert BASE_PATHS  # some effect interacts with a base parameter
    for effect in CATALOGUE.values():
        assert len(effect.base) <= 2, effect.id
        own = {p.path for p in effect.parameters}
        for b in effect.base:
            assert b.path in specs and b.path not in own, (effect.id, b.path)
            lo, hi = b.bounds(default().get(b.path))
            assert lo < default().get(b.path) < hi
    assert [b.path for b in CATALOGUE["residual_air"].base] == ["fluid.bulk_modulus"]
    assert not CATALOGUE["dead_travel"].base


# entrained air hidden at 0.4 cm³ and the fluid 10 % softer than the model's 1.6 GPa
AIR_SOFT = ("residual_air", "fluid.bulk_modulus", 0.90)


def test_hidden_effect_with_a_base_parameter_off_is_named_and_the_base_comes_back():
    effect, path, factor = AIR_SOFT
    result, truth = _hidden_with_base(effect, path, factor)
    assert result.steps, result.verdict
    first = result.steps[0]
    assert effect in {first.effect, *first.alternatives}, (first.effect, first.candidates)
    assert effect in result.found, result.verdict
    step = next(s for s in result.steps if s.effect == effect)
    base = step.parameters[path]
    assert base.base is True and base.unit == "GPa"
    assert base.nominal == pytest.approx(1.6)
    # 1.44 GPa in the record, 1.6 GPa in the model
    assert base.value == pytest.approx(truth.get(path), rel=0.03), base
    assert 0 < base.stderr < 0.05 * base.value
    assert not step.parameters[CATALOGUE[effect].fit[0]].base
    assert result.final_parameters[path].value == pytest.approx(truth.get(path), rel=0.03)
    assert result.final_parameters[path].base is True
    assert result.final_params.get(path) == pytest.approx(result.final_parameters[path].value)
    # the effect's own size is not distorted to make up for the softer fluid
    own = step.parameters[CATALOGUE[effect].fit[0]].value
    assert own == pytest.approx(truth.get(CATALOGUE[effect].fit[0]), rel=0.15), own
    assert result.final_error.score < D.NEAR_NOISE
    # nothing else kept
    assert set(result.found) == {effect}, result.verdict
    doc = result.to_dict()
    assert doc["steps"][0]["parameters"][path]["base"] is True


def test_null_case_with_exact_base_adds_nothing():
    group = ("pad_clearance", "residual_air", "seal_deformation")
    params = start_params(group)
    result = D.diagnose(rig(params, seed=11), params)
    assert result.steps == [], result.verdict
    assert result.verdict.startswith("Nothing significant is missing"), result.verdict
    assert result.final_error.score < D.NEAR_NOISE


# the effects fitted with the full simulation refit their base parameters on the surrogate:
# seal friction (55 N) with the primary spring preload 10 % stiffer, a 20 bar jump-in with
# the booster threshold force 10 % higher than the model's 70 N
FULL_SIMULATION_CASES = [("seal_friction", "master_cylinder.primary_spring_preload", 1.10),
                         ("booster_jump_in", "booster.threshold_force", 1.10)]


@pytest.mark.heavy
@pytest.mark.parametrize("effect, path, factor", FULL_SIMULATION_CASES)
def test_full_simulation_effect_refits_its_base_parameter(effect, path, factor):
    result, truth = _hidden_with_base(effect, path, factor)
    assert [b.path for b in CATALOGUE[effect].base] == [path]
    assert result.found == [effect], result.verdict
    step = result.steps[0]
    base = step.parameters[path]
    assert base.base is True and base.unit == "N" and base.nominal == 70.0
    assert base.value == pytest.approx(truth.get(path), rel=0.02), base
    assert 0 < base.stderr < 0.02 * base.value
    own_path = CATALOGUE[effect].fit[0]
    own = step.parameters[own_path]
    assert own.value == pytest.approx(truth.get(own_path), rel=0.05), own
    assert own.stderr > 0
    # judged against the better of the current model and the one with the base parameter
    # refitted alone: what the effect adds (never more than against the current model)
    assert step.delta_bic <= step.candidates[0].delta_bic_vs_current
    assert step.delta_bic > D.SIGNIFICANCE
    # the true model itself scores 1.14 on the seal-friction record (driven by the de-noised
    # travel, the pistons follow its residual speed noise): 1.15 is "as good as the truth"
    assert result.final_error.score < 1.15
    assert f"{path} 70 → {base.value:.3g} N" in result.verdict
