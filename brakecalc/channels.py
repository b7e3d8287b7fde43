"""Canonical names of measured and simulated channels, their glossary, and the header map.

Every table brakecalc reads, writes or plots uses the channel names in :data:`CHANNELS`
(``time_s``, ``pedal_force_N``, ...), each in its canonical unit. The dynamic model also writes
its internal states (:data:`MODEL_STATES`: piston travels, booster force, caliper pressures,
seal states), so that a simulation export reads back as a record; :data:`ALL_CHANNELS` is both.
:func:`match_header` maps the headers found in rig exports ("Pedal force [lbf]", "P1", "Decel
(g)") to those names; the rules it uses are the data in :data:`HEADER_ALIASES`, so a new
spelling is one new row there. :data:`PLAUSIBLE` says, per kind of quantity, what values a
record may hold at all; the reader refuses the others.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from brakecalc.errors import UnitError
from brakecalc.units import parse_unit

__all__ = [
    "Channel", "CHANNELS", "MODEL_STATES", "ALL_CHANNELS", "GLOSSARY", "EXAMPLE_HEADERS",
    "HEADER_ALIASES", "match_header", "split_header_unit", "UNIT_SUFFIX_FORMS",
    "accepted_headers_text", "Plausible", "PLAUSIBLE",
]


class Channel(NamedTuple):
    """A canonical channel: name, canonical unit, kind of quantity and description."""

    name: str
    unit: str
    kind: str
    description: str


CHANNELS: dict[str, Channel] = {
    c.name: c
    for c in (
        Channel("time_s", "s", "time", "Time since the start of the record"),
        Channel("pedal_force_N", "N", "force", "Force of the foot (or robot) on the pedal pad"),
        Channel("pedal_travel_mm", "mm", "length", "Travel of the pedal pad along its path"),
        Channel("pushrod_force_N", "N", "force",
                "Force in the rod from the pedal to the booster input (booster input force)"),
        Channel("pressure_primary_bar", "bar", "pressure",
                "Pressure in the primary (push-rod) circuit of the master cylinder"),
        Channel("pressure_secondary_bar", "bar", "pressure",
                "Pressure in the secondary (floating-piston) circuit of the master cylinder"),
        Channel("pressure_front_bar", "bar", "pressure", "Pressure at the front brake callipers"),
        Channel("pressure_rear_bar", "bar", "pressure", "Pressure at the rear brakes"),
        Channel("deceleration_mps2", "m/s²", "acceleration",
                "Vehicle deceleration, positive when braking"),
    )
}
"""Canonical channels in display order."""

MODEL_STATES: dict[str, Channel] = {
    c.name: c
    for c in (
        Channel("primary_piston_travel_mm", "mm", "length",
                "Travel of the master cylinder's primary (push-rod) piston (model state)"),
        Channel("secondary_piston_travel_mm", "mm", "length",
                "Travel of the master cylinder's secondary (floating) piston (model state)"),
        Channel("booster_output_force_N", "N", "force",
                "Booster output force on the master-cylinder push rod (model state)"),
        Channel("booster_assist_pressure_bar", "bar", "pressure",
                "Pressure difference across the booster diaphragm that makes the assist "
                "(model state)"),
        Channel("plunger_stroke_mm", "mm", "length",
                "Stroke of the booster's input rod (valve plunger) relative to its output rod "
                "(model state)"),
        Channel("pressure_primary_front_bar", "bar", "pressure",
                "Pressure at the front calipers of the primary circuit (model state)"),
        Channel("pressure_primary_rear_bar", "bar", "pressure",
                "Pressure at the rear brakes of the primary circuit (model state)"),
        Channel("pressure_secondary_front_bar", "bar", "pressure",
                "Pressure at the front calipers of the secondary circuit (model state)"),
        Channel("pressure_secondary_rear_bar", "bar", "pressure",
                "Pressure at the rear brakes of the secondary circuit (model state)"),
        Channel("primary_seal_state", "-", "dimensionless",
                "Primary piston seal: 0 stuck, 1 sliding forward, -1 sliding back (model state)"),
        Channel("secondary_seal_state", "-", "dimensionless",
                "Secondary piston seal: 0 stuck, 1 sliding forward, -1 sliding back "
                "(model state)"),
    )
}
"""Internal states of the dynamic model, in the order ``brakecalc simulate`` writes them after
the canonical channels. A record may hold them (a simulation export read back); they are read
under these names only, and no comparison uses them."""

ALL_CHANNELS: dict[str, Channel] = {**CHANNELS, **MODEL_STATES}
"""Every channel a brakecalc table may hold: the canonical channels, then the model states."""

GLOSSARY: dict[str, str] = {
    name: f"{c.description} [{c.unit}]" for name, c in ALL_CHANNELS.items()
}
"""Channel name -> one-line description with unit, for documentation and the app."""


class Plausible(NamedTuple):
    """The values a channel of one kind can hold at all, in its canonical unit, and why; and,
    optionally, a bound below which a value is physically impossible but a sensor's offset or
    noise does read there (a pressure a little below -1 bar gauge at rest)."""

    low: float
    high: float
    why: str
    flag_below: float | None = None
    flag_why: str = ""


PLAUSIBLE: dict[str, Plausible] = {
    "time": Plausible(-1e10, 1e10, "a clock more than 300 years from its zero"),
    "force": Plausible(-1e3, 1e5, "a pedal, push-rod or booster force of a car stays far "
                                  "inside -1 … 100 kN (the largest drive is 2.5 kN)"),
    "length": Plausible(-1e3, 1e3, "a pedal travel or piston stroke is far less than 1 m"),
    "pressure": Plausible(-10.0, 1e3, "brake hydraulics stay far inside -10 … 1000 bar gauge",
                          flag_below=-1.0,
                          flag_why="a gauge pressure below -1 bar is a negative absolute "
                                   "pressure: a sensor offset or noise"),
    "acceleration": Plausible(-200.0, 200.0, "a braking car stays far inside ±20 g"),
    "dimensionless": Plausible(-1.0, 1.0, "a seal state is -1, 0 or 1"),
}
"""Kind of quantity -> the plausible range of a recorded value (canonical unit). A value
outside is a sensor fault, a wrong unit or a typing error, never a measurement: the rig-data
reader refuses it with the cell named, so that no comparison or noise estimate is built on
it. A value below ``flag_below`` is read, and noted with its cells."""


EXAMPLE_HEADERS: dict[str, tuple[str, ...]] = {
    "time_s": ("Time [ms]", "t (s)"),
    "pedal_force_N": ("Pedal force [lbf]", "F_pedal"),
    "pedal_travel_mm": ("Pedal travel mm", "Travel (in)"),
    "pushrod_force_N": ("Pushrod force", "Input force"),
    "pressure_primary_bar": ("P1", "Pressure P1 [psi]", "MC pressure 1", "Line pressure"),
    "pressure_secondary_bar": ("P2", "Secondary pressure", "Pressure circuit 2"),
    "pressure_front_bar": ("Front pressure", "p_front"),
    "pressure_rear_bar": ("Rear pressure", "p_rear"),
    "deceleration_mps2": ("Decel (g)", "Deceleration [m/s^2]"),
}
"""A few headers recognised for each channel, for messages and the template's instructions."""

# Building blocks of the pressure rows below. A pressure header is a pressure word, a word
# saying which pressure (its designator) and, around them, words that do not change which
# pressure it is: "Pressure P1", "P1 pressure", "MC pressure 1", "Pressure circuit 1",
# "Primary line pressure", "Front caliper pressure", "Druck vorne".
_PRESSURE_WORD = r"(?:pressure|press|pres|p|druck)"
_AROUND = r"(?:mc|tmc|master cylinder|master cyl|line|brake|hydraulic|system|circuit|kreis|outlet|output)"
_AT_WHEELS = r"(?:mc|tmc|line|brake|hydraulic|system|circuit|kreis|caliper|calliper|axle|wheel|drum)"
_CIRCUIT = r"(?:(?:mc|tmc|c|k|circuit|kreis) ?)?"


def _pressure_alias(designator, around=_AROUND):
    """Pattern of a pressure header: a pressure word and the designator, in either order."""
    before, after = rf"(?:{around} )*", rf"(?: {around})*"
    return (rf"{before}(?:{_PRESSURE_WORD} ?)+{before}(?:{designator}){after}"
            rf"|{before}(?:{_PRESSURE_WORD} ?)?(?:{designator}) {before}{_PRESSURE_WORD}{after}")


# (regular expression on the normalised header name, channel). Normalised means lower case,
# with "_", "-", ".", ":", "," and repeated spaces turned into one space. First match wins.
HEADER_ALIASES: tuple[tuple[str, str], ...] = (
    (r"t|time|zeit|time stamp|timestamp|elapsed time", "time_s"),
    (r"(pedal|foot) (force|load)|f ?pedal|f ?p|pedal ?force|force pedal|pedalkraft", "pedal_force_N"),
    (r"(pedal )?(travel|stroke|displacement)|pedal position|s ?pedal|pedal ?travel|pedalweg",
     "pedal_travel_mm"),
    (r"push ?rod force|input (rod )?force|booster input force|f ?(pushrod|input|in)",
     "pushrod_force_N"),
    # a lone line pressure ("Pressure", "Line pressure", "MC pressure") is the primary's
    (_pressure_alias(rf"{_CIRCUIT}1|pri|prim|primary|push ?rod") + rf"|(?:{_AROUND} )*"
     rf"{_PRESSURE_WORD}(?: {_AROUND})*", "pressure_primary_bar"),
    (_pressure_alias(rf"{_CIRCUIT}2|sec|secondary|floating(?: piston)?"), "pressure_secondary_bar"),
    (_pressure_alias(r"f|front|fa|fl|fr|vorne|vorn|va", _AT_WHEELS), "pressure_front_bar"),
    (_pressure_alias(r"r|rear|ra|rl|rr|hinten|ha", _AT_WHEELS), "pressure_rear_bar"),
    (r"decel|deceleration|vehicle deceleration|(longitudinal )?deceleration|a ?decel", "deceleration_mps2"),
)
"""Header-name patterns per channel. Units are taken off the header before matching."""

_COMPILED = tuple((re.compile(rf"(?:{pattern})"), channel) for pattern, channel in HEADER_ALIASES)
_BRACKETED_UNIT = re.compile(r"^(?P<name>.*?)\s*[\(\[\{](?P<unit>[^\)\]\}]*)[\)\]\}]\s*$")
_SEPARATORS = re.compile(r"[\s_\-.:,]+")

# Unbracketed ways of writing the unit after the name, tried in order; they count only when
# the name is a channel and the unit one of that channel's units ("Travel in" is inches).
UNIT_SUFFIX_FORMS: tuple[str, ...] = (
    r"(?P<name>[^/]+?)\s*/\s*(?P<unit>.+)",       # "p/bar", "F / N" (DIN 461 style)
    r"(?P<name>.+?)\s+in\s+(?P<unit>\S+)",        # "Pressure in bar"
    r"(?P<name>.+?)[\s_\-]+(?P<unit>[^\s_\-]+)",  # "Pedal travel mm", "time_ms"
)
_SUFFIX_FORMS = tuple(re.compile(form) for form in UNIT_SUFFIX_FORMS)


def _normalise(name):
    return _SEPARATORS.sub(" ", name.strip().lower()).strip()


def split_header_unit(text):
    """Split a header into its name and the unit written in (...) or [...], if any.

    Parameters
    ----------
    text : str
        Header as found in the file [-]

    Returns
    -------
    tuple of (str, str or None)

    Examples
    --------
    >>> split_header_unit("Pedal force [lbf]"), split_header_unit("P1")
    (('Pedal force', 'lbf'), ('P1', None))
    """
    text = str(text).strip()
    match = _BRACKETED_UNIT.match(text)
    if match:
        return match.group("name").strip(), match.group("unit").strip()
    return text, None


def _match_name(name):
    normalised = _normalise(name)
    for pattern, channel in _COMPILED:
        if pattern.fullmatch(normalised):
            return channel
    return None


def _is_unit_of(word, channel):
    try:
        parse_unit(word, CHANNELS[channel].kind)
    except UnitError:
        return False
    return True


def match_header(text):
    """Canonical channel and unit that a column header stands for.

    The unit is read from (...) or [...] at the end ("Pedal force [lbf]"), else from one of
    :data:`UNIT_SUFFIX_FORMS` ("p/bar", "Pressure in bar", "Pedal travel mm",
    "pressure_primary_psi"); a canonical channel name carries its own unit ("pedal_force_N" is
    in N). A unit in brackets after a name that carries one ("pressure_primary_bar [psi]") is
    returned as the header's unit; the reader refuses the header when the two disagree. A lone
    line pressure ("Pressure (bar)", "Line pressure", "MC pressure") is the primary circuit's.

    Parameters
    ----------
    text : str or None
        Header as found in the file [-]

    Returns
    -------
    channel : str or None
        Canonical channel name, None when the header is not recognised.
    unit : str or None
        Unit as written in the header (not yet checked), None when the header gives none.

    Examples
    --------
    >>> match_header("Pedal force [lbf]")
    ('pedal_force_N', 'lbf')
    >>> match_header("Decel (g)"), match_header("P2"), match_header("t (s)")
    (('deceleration_mps2', 'g'), ('pressure_secondary_bar', None), ('time_s', 's'))
    >>> match_header("pedal_travel_mm"), match_header("Pedal travel in")
    (('pedal_travel_mm', 'mm'), ('pedal_travel_mm', 'in'))
    >>> match_header("p/bar"), match_header("Pressure in psi")
    (('pressure_primary_bar', 'bar'), ('pressure_primary_bar', 'psi'))
    >>> match_header("Pressure P1 [psi]"), match_header("MC pressure 2")
    (('pressure_primary_bar', 'psi'), ('pressure_secondary_bar', None))
    >>> match_header("pressure_primary_bar [xyz]")
    ('pressure_primary_bar', 'xyz')
    >>> match_header("Ambient temperature (°C)")
    (None, '°C')
    >>> match_header("primary_piston_travel_mm"), match_header("primary_seal_state")
    (('primary_piston_travel_mm', 'mm'), ('primary_seal_state', '-'))
    """
    if text is None:
        return None, None
    if str(text).strip() in ALL_CHANNELS:
        return _match_unbracketed(text)
    name, unit = split_header_unit(text)
    channel = _match_name(name)
    if channel is None and unit is not None:
        # a name that carries its own unit, then a bracketed one ("pressure_primary_bar [xyz]"):
        # the header still names the channel; the reader checks the units
        channel = _match_unbracketed(name)[0]
    if channel is not None or unit is not None:
        return channel, unit
    return _match_unbracketed(name)


def _match_unbracketed(text):
    """(channel, unit) of a canonical name or a name with an unbracketed unit, else Nones."""
    text = str(text).strip()
    if text in ALL_CHANNELS:
        return text, ALL_CHANNELS[text].unit
    for form in _SUFFIX_FORMS:
        match = form.fullmatch(text)
        if match:
            channel = _match_name(match.group("name"))
            if channel is not None and _is_unit_of(match.group("unit"), channel):
                return channel, match.group("unit").strip()
    return None, None


def accepted_headers_text(channels=None):
    """Human-readable list of recognised headers, for error messages.

    Parameters
    ----------
    channels : iterable of str, optional
        Channels to list; all when None [-]

    Returns
    -------
    str

    Examples
    --------
    >>> accepted_headers_text(["pressure_rear_bar"])
    "pressure_rear_bar (or e.g. 'Rear pressure', 'p_rear')"
    """
    names = list(CHANNELS) if channels is None else list(channels)
    return "; ".join(
        f"{name} (or e.g. {', '.join(repr(h) for h in EXAMPLE_HEADERS[name])})" for name in names
    )
