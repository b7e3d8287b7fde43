"""Effects a configuration has no part for are listed as not applicable there, not as "in the
model": ``simulate --config no_booster`` listed the booster's jump-in, knee and hysteresis."""

import json

import numpy as np
import pytest

from brakecalc.cli import main
from brakecalc.dynamic import CONFIGS, force_ramp, simulate
from brakecalc.configs import EFFECT_PARTS, not_applicable
from brakecalc.effects import CATALOGUE, active, without

BOOSTER = ["booster_jump_in", "booster_knee", "booster_hysteresis"]
LINES = ["pad_clearance", "line_compliance"]
EXPECTED = {
    "mc_only": LINES + BOOSTER, "mc_front": BOOSTER, "mc_rear": BOOSTER,
    "mc_front_rear": BOOSTER, "no_booster": BOOSTER,
    # the valve chain stays with the booster failed: its poppet spring shapes the stroke
    "booster_failed": ["booster_jump_in", "booster_knee"],
    "full": [], "circuit_failed": [],
}


def test_parts_are_known_effects():
    assert set(EFFECT_PARTS) <= set(CATALOGUE)


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_the_result_splits_the_effects_by_configuration(params, config):
    result = simulate(params, config, force_ramp(200.0, 400.0, 0.1), rate_hz=100.0)
    assert sorted(result.effects_not_applicable) == sorted(EXPECTED[config])
    # the effects in the model (all but the pedal's friction and damping, out of the default
    # one), split
    assert set(result.effects) | set(result.effects_not_applicable) == set(active(params))
    assert not set(result.effects) & set(result.effects_not_applicable)
    doc = result.to_dict()
    assert doc["effects"] == list(result.effects)
    assert doc["effects_not_applicable"] == list(result.effects_not_applicable)


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_an_effect_listed_as_not_applicable_changes_nothing_there(params, config):
    # the classification is a claim about the model: taking such an effect out must leave the
    # result as it is, to 0.05 (bar, mm, N): with the booster failed the reaction disc still
    # carries the output to the plunger once its rubber has crossed the gap, 0.04 mm of pedal
    # travel, but there is no jump-in
    drive = force_ramp(300.0, 300.0, 0.3)
    base = simulate(params, config, drive, rate_hz=200.0).to_frame()
    for effect in not_applicable(config, CATALOGUE):
        frame = simulate(without(params, [effect]), config, drive, rate_hz=200.0).to_frame()
        for col in ("pressure_primary_bar", "pressure_secondary_bar", "pedal_travel_mm",
                    "pushrod_force_N"):
            assert np.max(np.abs(frame[col] - base[col])) < 0.05, (effect, col)


def test_an_effect_taken_out_is_in_neither_list(params):
    result = simulate(without(params, ["booster_knee"]), "no_booster",
                      force_ramp(100.0, 400.0, 0.1), rate_hz=100.0)
    assert "booster_knee" not in result.effects
    assert "booster_knee" not in result.effects_not_applicable


def test_cli_text_and_json(capsys):
    assert main(["simulate", "--config", "no_booster", "--force-ramp", "200", "--hold", "0.1",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not set(BOOSTER) & set(doc["effects"])
    assert doc["effects_not_applicable"] == BOOSTER
    assert main(["simulate", "--config", "no_booster", "--force-ramp", "200", "--hold", "0.1"]) == 0
    out = capsys.readouterr().out
    in_model = next(line for line in out.splitlines() if "effects in the model" in line)
    assert "booster" not in in_model
    assert "not applicable here        booster_jump_in, booster_knee (no booster assist in" in out
    assert "booster_hysteresis (no booster valve in no_booster)" in out
