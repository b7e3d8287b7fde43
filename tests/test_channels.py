"""Tests of brakecalc.channels: canonical names and the header alias map."""

import pytest

from brakecalc.channels import CHANNELS, GLOSSARY, HEADER_ALIASES, match_header, split_header_unit
from brakecalc.units import parse_unit


@pytest.mark.parametrize(
    "header, channel, unit",
    [
        ("Pedal Force (N)", "pedal_force_N", "N"),
        ("Pedal force [lbf]", "pedal_force_N", "lbf"),
        ("F_pedal", "pedal_force_N", None),
        ("P1", "pressure_primary_bar", None),
        ("P2", "pressure_secondary_bar", None),
        ("Line pressure [psi]", "pressure_primary_bar", "psi"),
        ("Pressure (bar)", "pressure_primary_bar", "bar"),
        ("Travel (in)", "pedal_travel_mm", "in"),
        ("Pedal travel mm", "pedal_travel_mm", "mm"),
        ("Decel (g)", "deceleration_mps2", "g"),
        ("Deceleration [m/s^2]", "deceleration_mps2", "m/s^2"),
        ("Time [ms]", "time_s", "ms"),
        ("t (s)", "time_s", "s"),
        ("Front pressure", "pressure_front_bar", None),
        ("Rear pressure", "pressure_rear_bar", None),
        ("Pushrod force", "pushrod_force_N", None),
        ("Input force", "pushrod_force_N", None),
        ("  time_s ", "time_s", "s"),
        ("pressure_primary_psi", "pressure_primary_bar", "psi"),
        ("time_ms", "time_s", "ms"),
        ("Secondary pressure [MPa]", "pressure_secondary_bar", "MPa"),
        ("Pressure [furlong]", "pressure_primary_bar", "furlong"),  # unit checked by the reader
        ("p/bar", "pressure_primary_bar", "bar"),
        ("t / ms", "time_s", "ms"),
        ("Druck in bar", "pressure_primary_bar", "bar"),
        ("Pressure in psi", "pressure_primary_bar", "psi"),
        ("Pedal-travel-mm", "pedal_travel_mm", "mm"),
        ("P1 / furlong", None, None),  # unbracketed: a unit only if it is one
        # the circuit named next to a pressure word, in either order, among words that do not
        # change which pressure it is
        ("Pressure P1", "pressure_primary_bar", None),
        ("Pressure P1 [psi]", "pressure_primary_bar", "psi"),
        ("Pressure P1 [furlongs]", "pressure_primary_bar", "furlongs"),  # refused by the reader
        ("P1 pressure (bar)", "pressure_primary_bar", "bar"),
        ("Pressure primary", "pressure_primary_bar", None),
        ("Primary circuit pressure", "pressure_primary_bar", None),
        ("MC pressure 1", "pressure_primary_bar", None),
        ("MC1 pressure", "pressure_primary_bar", None),
        ("Pressure circuit 1", "pressure_primary_bar", None),
        ("Pressure, primary (bar)", "pressure_primary_bar", "bar"),
        ("MC pressure", "pressure_primary_bar", None),
        ("Pressure P2", "pressure_secondary_bar", None),
        ("MC pressure 2", "pressure_secondary_bar", None),
        ("Pressure circuit 2 [kPa]", "pressure_secondary_bar", "kPa"),
        ("Pressure secondary circuit", "pressure_secondary_bar", None),
        ("Caliper pressure front", "pressure_front_bar", None),
        ("Druck vorne", "pressure_front_bar", None),
        ("Pressure RR", "pressure_rear_bar", None),
        ("Rear drum pressure", "pressure_rear_bar", None),
        ("pressure_primary_bar [xyz]", "pressure_primary_bar", "xyz"),  # refused by the reader
        ("Pressure comment", None, None),
        ("Caliper temperature", None, None),
        ("Caliper pressure", None, None),  # which axle?
        ("Comment", None, None),
        ("Fluid temperature (°C)", None, "°C"),
        ("Pedal force comment", None, None),
        ("", None, None),
        (None, None, None),
    ],
)
def test_match_header(header, channel, unit):
    assert match_header(header) == (channel, unit)


def test_canonical_names_carry_their_unit():
    for name, chan in CHANNELS.items():
        assert match_header(name) == (name, chan.unit)
        assert parse_unit(chan.unit, chan.kind) == chan.unit
    assert list(CHANNELS) == [
        "time_s", "pedal_force_N", "pedal_travel_mm", "pushrod_force_N", "pressure_primary_bar",
        "pressure_secondary_bar", "pressure_front_bar", "pressure_rear_bar", "deceleration_mps2"]


def test_every_alias_row_names_a_channel_and_glossary_complete():
    from brakecalc.channels import ALL_CHANNELS

    assert {channel for _, channel in HEADER_ALIASES} == set(CHANNELS)
    assert set(GLOSSARY) == set(ALL_CHANNELS)
    assert GLOSSARY["pressure_front_bar"].endswith("[bar]")
    assert GLOSSARY["primary_seal_state"].endswith("(model state) [-]")


def test_every_channel_the_dynamic_model_writes_is_known_in_its_order():
    from brakecalc.channels import ALL_CHANNELS, MODEL_STATES
    from brakecalc.dynamic.solver import COLUMNS

    assert tuple(ALL_CHANNELS) == COLUMNS
    assert not set(MODEL_STATES) & set(CHANNELS)
    for name, chan in MODEL_STATES.items():
        assert match_header(name) == (name, chan.unit)  # read under its own name
        assert match_header(f"{name} [{chan.unit}]") == (name, chan.unit)
        assert parse_unit(chan.unit, chan.kind) == chan.unit


def test_every_kind_of_channel_has_a_plausible_range_holding_zero():
    from brakecalc.channels import ALL_CHANNELS, PLAUSIBLE

    assert {c.kind for c in ALL_CHANNELS.values()} <= set(PLAUSIBLE)
    for kind, (low, high, why, flag_below, _) in PLAUSIBLE.items():
        assert low <= 0.0 < high and why, kind
        assert flag_below is None or low < flag_below <= 0.0, kind
    assert PLAUSIBLE["pressure"].flag_below == -1.0  # bar gauge: -1 bar is vacuum


def test_trailing_word_must_be_a_unit_of_that_channel():
    assert match_header("Pedal travel bar") == (None, None)
    assert match_header("Pressure front") == ("pressure_front_bar", None)


def test_split_header_unit():
    assert split_header_unit("Decel (g)") == ("Decel", "g")
    assert split_header_unit("P [N/m^2]") == ("P", "N/m^2")
    assert split_header_unit("Pedal") == ("Pedal", None)


def test_example_headers_match_their_channel():
    from brakecalc.channels import EXAMPLE_HEADERS

    assert set(EXAMPLE_HEADERS) == set(CHANNELS)
    for channel, headers in EXAMPLE_HEADERS.items():
        for header in headers:
            assert match_header(header)[0] == channel, header
