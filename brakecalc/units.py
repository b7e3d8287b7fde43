"""Units: the one place where brakecalc parses unit spellings and converts values.

Workbook headers and parameter sheets spell units in many ways ("N/m^2", "cm³/bar",
"Decel (g)"). :func:`parse_unit` maps every accepted spelling to one canonical spelling,
:func:`convert` converts numbers between them with pint, and :data:`UNIT_TABLE` is the data
behind both: to accept a new spelling, add it to a row of that table.

Only the units in the table are accepted, even where pint knows more (pint knows furlongs;
a brake rig does not). This keeps error messages short and lists of allowed units exact.

"g" is ambiguous: pint reads it as gram. brakecalc reads "g" as standard gravity
(9.80665 m/s², the usual unit of vehicle deceleration) unless a mass is expected.

Numbers typed as text are read by :func:`number_from_text`: a decimal point or a decimal comma,
never a thousands separator ("1,500" could be either, so it is refused).
"""

from __future__ import annotations

import functools
import re
from typing import NamedTuple

import numpy as np

from brakecalc.errors import UnitError

__all__ = [
    "UNIT_TABLE",
    "KINDS",
    "parse_unit",
    "unit_kind",
    "allowed_units",
    "convert",
    "same_dimension",
    "number_from_text",
]


class UnitSpec(NamedTuple):
    """One accepted unit: its physical kind, canonical spelling, pint expression, aliases."""

    kind: str
    name: str
    pint: str
    aliases: tuple[str, ...]


# kind, canonical spelling, pint expression, other accepted spellings.
# Within a kind the first row is the unit shown in "expected a pressure like bar".
_ROWS = [
    ("pressure", "bar", "bar", ("Bar", "BAR")),
    ("pressure", "psi", "psi", ("PSI", "Psi", "lbf/in²", "lbf/in^2")),
    ("pressure", "kPa", "kilopascal", ("kpa", "KPa")),
    ("pressure", "MPa", "megapascal", ("mpa", "N/mm²", "N/mm^2", "N/mm2")),
    ("pressure", "Pa", "pascal", ("pa", "N/m²", "N/m^2", "N/m2")),
    ("pressure", "GPa", "gigapascal", ("gpa",)),
    ("length", "mm", "millimeter", ("MM", "millimetre", "millimeter")),
    ("length", "cm", "centimeter", ("CM",)),
    ("length", "m", "meter", ("metre", "meter")),
    ("length", "in", "inch", ("inch", "inches", "IN", '"')),
    ("length", "µm", "micrometer", ("um", "μm")),
    ("area", "mm²", "millimeter**2", ("mm^2", "mm2")),
    ("area", "cm²", "centimeter**2", ("cm^2", "cm2")),
    ("area", "m²", "meter**2", ("m^2", "m2")),
    ("area", "in²", "inch**2", ("in^2", "in2", "sq in")),
    ("volume", "cm³", "centimeter**3", ("cm^3", "cm3", "cc", "ccm", "ml", "mL")),
    ("volume", "mm³", "millimeter**3", ("mm^3", "mm3")),
    ("volume", "m³", "meter**3", ("m^3", "m3")),
    ("force", "N", "newton", ("n",)),
    ("force", "daN", "decanewton", ("dan", "DaN")),
    ("force", "kN", "kilonewton", ("kn", "KN")),
    ("force", "kgf", "kilogram_force", ("kp", "KGF")),
    ("force", "lbf", "pound_force", ("LBF", "lb", "lbs")),
    ("acceleration", "m/s²", "meter/second**2", ("m/s^2", "m/s2", "m/s/s", "mps2")),
    ("acceleration", "g", "standard_gravity", ("G", "g0", "gn")),
    ("time", "s", "second", ("S", "sec", "secs")),
    ("time", "ms", "millisecond", ("MS", "msec")),
    ("velocity", "mm/s", "millimeter/second", ()),
    ("velocity", "m/s", "meter/second", ()),
    ("velocity", "km/h", "kilometer/hour", ("kph", "kmh", "km/hr")),
    ("stiffness", "N/m", "newton/meter", ()),
    ("stiffness", "N/mm", "newton/millimeter", ()),
    ("damping", "N·s/m", "newton*second/meter", ("N s/m", "Ns/m", "N*s/m", "N.s/m")),
    ("torque", "N·m", "newton*meter", ("Nm", "N m", "N*m", "N.m")),
    ("energy", "J", "joule", ("joule",)),
    ("volume compliance", "m³/Pa", "meter**3/pascal", ("m^3/Pa", "m3/Pa")),
    ("volume compliance", "cm³/bar", "centimeter**3/bar", ("cm^3/bar", "cm3/bar", "cc/bar")),
    ("volume compliance", "mm³/bar", "millimeter**3/bar", ("mm^3/bar", "mm3/bar")),
    ("line compliance", "m³/(Pa·m)", "meter**3/(pascal*meter)",
     ("m^3/(Pa*m)", "m^3/(Pa·m)", "m3/(Pa*m)", "m³/(Pa m)", "m³/Pa/m", "m^3/Pa/m")),
    ("hydraulic resistance", "bar·s/cm³", "bar*second/centimeter**3",
     ("bar s/cm3", "bar*s/cm^3", "bar.s/cm3")),
    ("hydraulic resistance", "Pa·s/m³", "pascal*second/meter**3", ("Pa s/m3", "Pa*s/m^3")),
    ("line compliance", "mm³/(bar·m)", "millimeter**3/(bar*meter)",
     ("mm^3/(bar*m)", "mm^3/(bar·m)", "mm3/(bar*m)", "mm³/(bar m)", "mm³/bar/m", "mm^3/bar/m")),
    ("line compliance", "cm³/(bar·m)", "centimeter**3/(bar*meter)",
     ("cm^3/(bar*m)", "cm^3/(bar·m)", "cm3/(bar*m)", "cm³/(bar m)", "cm³/bar/m", "cc/bar/m")),
    ("length compliance", "m/Pa", "meter/pascal", ()),
    ("length compliance", "µm/bar", "micrometer/bar", ("um/bar", "μm/bar")),
    ("length compliance", "mm/bar", "millimeter/bar", ()),
    ("friction growth", "N/Pa", "newton/pascal", ()),
    ("friction growth", "N/bar", "newton/bar", ()),
    ("compressibility", "1/Pa", "1/pascal", ("Pa^-1", "1/pa")),
    ("compressibility", "1/bar", "1/bar", ("bar^-1",)),
    ("mass", "kg", "kilogram", ("KG", "Kg")),
    ("mass", "gram", "gram", ("grams",)),
    ("temperature", "degC", "degree_Celsius", ("°C", "C", "deg C", "degc", "℃")),
    ("temperature", "K", "kelvin", ("kelvin",)),
    ("dimensionless", "-", "dimensionless", ("", "1", "—", "–")),
    ("dimensionless", "%", "percent", ("percent", "pct")),
    ("angle", "deg", "degree", ("°", "degree", "degrees")),
    ("angle", "rad", "radian", ("radian", "radians")),
]

UNIT_TABLE: tuple[UnitSpec, ...] = tuple(UnitSpec(*row) for row in _ROWS)
"""Every unit brakecalc accepts, as rows of (kind, canonical name, pint expression, aliases)."""

KINDS: tuple[str, ...] = tuple(dict.fromkeys(spec.kind for spec in UNIT_TABLE))
"""Physical kinds of unit, in table order ("pressure", "length", ...)."""

_BY_NAME = {spec.name: spec for spec in UNIT_TABLE}


def _build_lookup():
    """Map each spelling to the specs it may mean (more than one only for 'g')."""
    lookup: dict[str, list[UnitSpec]] = {}
    for spec in UNIT_TABLE:
        for spelling in (spec.name, *spec.aliases):
            specs = lookup.setdefault(spelling, [])
            if spec not in specs:
                specs.append(spec)
    # "g" is standard gravity first, gram when a mass is expected.
    lookup["g"].append(_BY_NAME["gram"])
    return lookup


_LOOKUP = _build_lookup()


@functools.lru_cache(maxsize=1)
def _registry():
    """The module's pint UnitRegistry, created on first use (importing pint is slow)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _article(kind):
    return "an" if kind[0] in "aeiou" else "a"


def allowed_units(kind):
    """Canonical spellings accepted for one kind of quantity.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`, e.g. "pressure" [-]

    Returns
    -------
    list of str

    Examples
    --------
    >>> allowed_units("pressure")
    ['bar', 'psi', 'kPa', 'MPa', 'Pa', 'GPa']
    """
    if kind not in KINDS:
        raise UnitError(f"unknown kind of quantity {kind!r}; known kinds: {', '.join(KINDS)}")
    return [spec.name for spec in UNIT_TABLE if spec.kind == kind]


def _normalise(text):
    """Strip whitespace and enclosing brackets: ' [psi] ' -> 'psi'."""
    text = str(text).strip()
    while len(text) >= 2 and text[0] + text[-1] in ("()", "[]", "{}"):
        text = text[1:-1].strip()
    return text


def _spec(text, kind=None):
    """The UnitSpec that `text` means, preferring `kind` when the spelling is ambiguous."""
    text = _normalise(text)
    specs = _LOOKUP.get(text) or _LOOKUP.get(text.lower()) or _LOOKUP.get(text.replace(" ", ""))
    if not specs:
        if kind is not None:
            allowed = ", ".join(allowed_units(kind))
            raise UnitError(f"unit {text!r} is not known; allowed for {kind}: {allowed}")
        raise UnitError(
            f"unit {text!r} is not known; allowed units: "
            + "; ".join(f"{k}: {', '.join(allowed_units(k))}" for k in KINDS)
        )
    for spec in specs:
        if spec.kind == kind:
            return spec
    if kind is not None:
        spec = specs[0]
        raise UnitError(
            f"{text!r} is {_article(spec.kind)} {spec.kind}, expected {_article(kind)} {kind} "
            f"like {allowed_units(kind)[0]} (allowed: {', '.join(allowed_units(kind))})"
        )
    return specs[0]


def parse_unit(text, kind=None):
    """Canonical spelling of a unit written in a header or parameter sheet.

    Parameters
    ----------
    text : str
        Unit as written, e.g. "N/m^2", "[psi]", "cm3/bar", "°C" or "" [-]
    kind : str, optional
        Kind of quantity expected ("pressure", "acceleration", ...); decides what an
        ambiguous spelling means ("g" is gram only when a mass is expected) and makes a
        unit of another kind an error [-]

    Returns
    -------
    str
        Canonical spelling from :data:`UNIT_TABLE`.

    Raises
    ------
    UnitError
        Unknown spelling, or a unit of another kind than `kind`.

    Examples
    --------
    >>> parse_unit("N/m^2"), parse_unit("inch"), parse_unit("cc"), parse_unit("m/s2")
    ('Pa', 'in', 'cm³', 'm/s²')
    >>> parse_unit("g"), parse_unit("g", kind="mass")
    ('g', 'gram')
    >>> parse_unit("mm", kind="pressure")
    Traceback (most recent call last):
    ...
    brakecalc.errors.UnitError: 'mm' is a length, expected a pressure like bar (allowed: bar, psi, kPa, MPa, Pa, GPa)
    """
    return _spec(text, kind).name


def unit_kind(text):
    """Kind of quantity a unit measures ("pressure", "length", ...).

    Parameters
    ----------
    text : str
        Any accepted unit spelling [-]

    Returns
    -------
    str

    Examples
    --------
    >>> unit_kind("psi"), unit_kind("N s/m")
    ('pressure', 'damping')
    """
    return _spec(text).kind


def same_dimension(unit1, unit2):
    """Whether two units measure the same kind of quantity (so convert() accepts them).

    Parameters
    ----------
    unit1, unit2 : str
        Accepted unit spellings [-]

    Returns
    -------
    bool

    Examples
    --------
    >>> same_dimension("psi", "bar"), same_dimension("mm", "bar"), same_dimension("g", "m/s²")
    (True, False, True)
    """
    spec2 = _spec(unit2)
    try:
        _spec(unit1, spec2.kind)
    except UnitError:
        return False
    return True


@functools.lru_cache(maxsize=512)
def _factor(pint_from, pint_to):
    """Multiplier from one multiplicative unit to another."""
    ureg = _registry()
    return float(ureg.Quantity(1.0, pint_from).to(pint_to).magnitude)


def convert(value, from_unit, to_unit):
    """Convert a value or array from one unit to another.

    Parameters
    ----------
    value : float or array_like
        Value(s) in `from_unit` [from_unit]
    from_unit : str
        Unit of `value`, any spelling accepted by :func:`parse_unit` [-]
    to_unit : str
        Unit wanted; its kind decides what an ambiguous `from_unit` means [-]

    Returns
    -------
    float or numpy.ndarray
        Value(s) in `to_unit`; `value` itself, untouched, when the units are the same; a
        value too large for a float in `to_unit` is infinite, without a warning: the caller
        refuses it, saying where it came from [to_unit]

    Raises
    ------
    UnitError
        A unit that is unknown or of another kind than `to_unit`.

    Examples
    --------
    >>> round(convert(1000.0, "psi", "bar"), 4)
    68.9476
    >>> convert(0.5, "g", "m/s²")
    4.903325
    >>> convert([25.4, 50.8], "mm", "in")
    array([1., 2.])
    >>> round(convert(20.0, "°C", "K"), 2)
    293.15
    >>> convert(1.0, "furlong", "bar")
    Traceback (most recent call last):
    ...
    brakecalc.errors.UnitError: unit 'furlong' is not known; allowed for pressure: bar, psi, kPa, MPa, Pa, GPa
    """
    if from_unit == to_unit and from_unit in _LOOKUP:
        return value
    spec_to = _spec(to_unit)
    spec_from = _spec(from_unit, spec_to.kind)
    if spec_from == spec_to:
        return value
    if spec_to.kind == "temperature":
        ureg = _registry()
        result = ureg.Quantity(np.asarray(value, dtype=float), spec_from.pint).to(spec_to.pint)
        magnitude = result.magnitude
    else:
        with np.errstate(over="ignore"):
            magnitude = np.asarray(value, dtype=float) * _factor(spec_from.pint, spec_to.pint)
    return float(magnitude) if np.ndim(magnitude) == 0 else magnitude


_DECIMAL_COMMA = re.compile(r"[+-]?\d*,\d+(?:[eE][+-]?\d+)?")
_GROUPED = re.compile(r"[+-]?[1-9]\d{0,2},\d{3}")


def number_from_text(text):
    """The number a person wrote as text: with a decimal point, or with a decimal comma.

    A comma is read as the decimal separator ("20,64" is 20.64), except where it could as well
    be a thousands separator: one to three digits (not starting with 0), a comma and exactly
    three digits ("1,500" is 1.5 in Germany and 1500 in England) is refused, and so is any
    number with more than one separator ("1,500,000", "1.500,5").

    Parameters
    ----------
    text : str
        The cell's or field's text [-]

    Returns
    -------
    float
        May be infinite or NaN ("inf", "nan"): the caller decides whether those are allowed.

    Raises
    ------
    ValueError
        Not a number, or an ambiguous one; the message says which, in words.

    Examples
    --------
    >>> number_from_text(" 20,64 "), number_from_text("0,500"), number_from_text("1.5e3")
    (20.64, 0.5, 1500.0)
    >>> number_from_text("1,500")
    Traceback (most recent call last):
    ...
    ValueError: '1,500' is ambiguous: 1.5 with a decimal comma or 1500 with a thousands separator; write 1.5 or 1500, without thousands separators
    """
    stripped = str(text).strip()
    try:
        return float(stripped)
    except ValueError:
        pass
    if _GROUPED.fullmatch(stripped):
        decimal, grouped = f"{float(stripped.replace(',', '.')):g}", str(int(stripped.replace(",", "")))
        raise ValueError(
            f"{stripped!r} is ambiguous: {decimal} with a decimal comma or {grouped} with a "
            f"thousands separator; write {decimal} or {grouped}, without thousands separators")
    if _DECIMAL_COMMA.fullmatch(stripped):
        return float(stripped.replace(",", "."))
    hint = ("; write numbers without thousands separators, with one decimal point or comma"
            if re.fullmatch(r"[+-]?[\d.,' ]*\d[\d.,' ]*", stripped) else "")
    raise ValueError(f"{stripped!r} is not a number{hint}")
