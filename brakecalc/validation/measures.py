"""What a validation row reads from a record or a parameter set: the measure grammar.

A measure is a short text (the ``measure`` column of the suite), parsed once by
:func:`parse_measure` into a :class:`Measure` whose :meth:`Measure.evaluate` reads it::

    measure   = [prefix ":"] quantity ["(" argument ")"] ["@" condition] [";" branch]
    prefix    = "peak" | "ratio" | "diff" | "increase" | "parameter"
    condition = channel "=" number          (increase: channel "=" low ".." high)
    branch    = "apply" (default) | "release"

* ``pressure_primary_bar@pedal_force_N=150`` — a channel where another reaches a level
  (:func:`value_at`); ``;release`` reads the release branch instead of the apply branch.
* ``peak:pressure_front_bar``, ``ratio:pressure_rear_bar/pressure_front_bar@pedal_force_N=32``,
  ``diff:pressure_secondary_bar-pressure_primary_bar@pushrod_force_N=600``,
  ``increase:pedal_travel_mm@pressure_primary_bar=5..140``.
* features of a pedal apply, one function each (:data:`FEATURES`): ``threshold_pedal_force_N``,
  ``jump_in_pressure_bar(pressure_front_bar)``, ``non_reaction_stroke_mm``, ...
* component quantities read from the parameter set alone (:data:`COMPONENT_MEASURES`):
  ``parameter:master_cylinder.damping``, ``pad_stiffness_N_per_m(front)``,
  ``mc_seal_volume_mm3@pressure_bar=50``, ...

A record is a :class:`Record`: the canonical channels of one simulated (or measured) run and
the channel its drive controlled. The pedal-feel features are those of :mod:`brakecalc.features`
(one definition each), read on the record's apply and release branches
(:func:`brakecalc.signals.split_branches`) from the channels a row names.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pandas as pd

from brakecalc import features, reaction_disc, static
from brakecalc.effects import resolve
from brakecalc.errors import ParameterError
from brakecalc.params import BrakeSystem, field_specs
from brakecalc.signals import split_branches

#: A condition that stays at its level this long is a hold: the value is read at its end [s]
HOLD_MIN_S = 0.1

PREFIXES = ("peak", "ratio", "diff", "increase", "parameter")
BRANCHES = ("apply", "release")
AXLES = ("front", "rear")
PRESSURES = ("pressure_primary_bar", "pressure_secondary_bar", "pressure_front_bar",
             "pressure_rear_bar")
#: channel name endings and their units (the canonical names carry their unit)
UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_mm_per_s", "mm/s"), ("_N_per_m", "N/m"), ("_mm3", "mm³"), ("_mps2", "m/s²"),
    ("_bar", "bar"), ("_mm", "mm"), ("_N", "N"), ("_s", "s"),
)
#: channels derived from the record's columns
DERIVED = {"pedal_speed_mm_per_s"}


class MeasureError(ParameterError):
    """A measure text that does not follow the grammar."""


# ---------------------------------------------------------------------------- the record


@dataclass
class Record:
    """One run in canonical channels, in time order, and the channel its drive set.

    Parameters
    ----------
    frame : DataFrame
        Columns ``time_s``, ``pedal_force_N``, ``pedal_travel_mm``, pressures, ...
    input_channel : str
        ``pedal_force_N`` (force control, dead weights) or ``pedal_travel_mm`` (the robot)
    """

    frame: pd.DataFrame
    input_channel: str
    _cache: dict = field(default_factory=dict, repr=False)

    def channel(self, name: str) -> np.ndarray:
        """A column (or a derived channel such as ``pedal_speed_mm_per_s``) as floats."""
        if name not in self._cache:
            if name == "pedal_speed_mm_per_s":
                t = self.channel("time_s")
                s = self.channel("pedal_travel_mm")
                values = np.gradient(s, t) if len(t) > 1 else np.zeros_like(s)
            elif name in self.frame.columns:
                values = self.frame[name].to_numpy(dtype=float)
            else:
                raise MeasureError(f"the record has no channel {name!r}; it has "
                                   f"{', '.join(map(str, self.frame.columns))}")
            self._cache[name] = values
        return self._cache[name]

    def branch(self, name: str = "apply") -> slice:
        """Rows of the apply branch (up to the end of the input's hold at its peak) or of the
        release branch (from there on), split by :func:`brakecalc.signals.split_branches`."""
        if "_split" not in self._cache:
            self._cache["_split"] = release_start(self.channel(self.input_channel))
        split = self._cache["_split"]
        return slice(0, split + 1) if name == "apply" else slice(split, None)


def release_start(x: np.ndarray) -> int:
    """Index where the release begins: the last sample before the first ``release`` of
    :func:`brakecalc.signals.split_branches` (the end of the hold at the peak)."""
    released = np.flatnonzero(split_branches(x) == "release")
    return int(released[0]) - 1 if released.size else len(x) - 1


# ---------------------------------------------------------------------------- crossings


def first_crossing(x: np.ndarray, level: float, falling: bool = False) -> float | None:
    """Fractional index where ``x`` first reaches ``level`` (rising, or falling), or None."""
    x = np.asarray(x, float)
    hit = np.nonzero(x <= level if falling else x >= level)[0]
    if len(hit) == 0:
        return None
    i = int(hit[0])
    if i == 0 or x[i] == x[i - 1]:
        return float(i)
    return i - 1 + (level - x[i - 1]) / (x[i] - x[i - 1])


def at_index(y: np.ndarray, k: float) -> float:
    """``y`` at a fractional index (linear between samples)."""
    i = int(math.floor(k))
    if i >= len(y) - 1:
        return float(y[-1])
    return float(y[i] + (k - i) * (y[i + 1] - y[i]))


def value_at(record: Record, channel: str, cond: str, level: float,
             branch: str = "apply") -> float | None:
    """``channel`` where ``cond`` first reaches ``level`` on a branch (falls to it on release).

    Where ``cond`` then stays at the level for at least :data:`HOLD_MIN_S` (a hold of the
    drive, a dead weight), the value at the end of that hold is read: the settled value.
    None if the branch never reaches the level.
    """
    rows = record.branch(branch)
    x, y = record.channel(cond)[rows], record.channel(channel)[rows]
    t = record.channel("time_s")[rows]
    if len(x) == 0 or (branch == "release" and x[0] < level):
        return None  # the release starts below the level: it never falls to it
    k = first_crossing(x, level, falling=(branch == "release"))
    if k is None:
        return None
    tol = max(1e-9, 1e-3 * abs(level), 1e-4 * float(np.ptp(x)))
    i = int(math.ceil(k))
    j = i
    while j + 1 < len(x) and abs(x[j + 1] - level) <= tol:
        j += 1
    if j > i and t[j] - t[i] >= HOLD_MIN_S:
        return float(y[j])
    return at_index(y, k)


# ---------------------------------------------------------------------------- features


def _apply(record: Record, x: str, y: str) -> tuple[np.ndarray, np.ndarray]:
    rows = record.branch("apply")
    return record.channel(x)[rows], record.channel(y)[rows]


def threshold_force(record: Record, force: str = "pedal_force_N",
                    pressure: str = "pressure_primary_bar") -> float | None:
    """:func:`brakecalc.features.threshold_force` on the apply branch, by ``force`` [N]."""
    return features.threshold_force(*_apply(record, force, pressure))


def jump_in_pressure(record: Record, pressure: str = "pressure_primary_bar") -> float | None:
    """:func:`brakecalc.features.jump_in_pressure` of ``pressure`` on the apply branch [bar]."""
    F, p = _apply(record, "pedal_force_N", pressure)
    return features.jump_in_pressure(F, p, features.threshold_force(F, p))


def non_reaction_stroke(record: Record, pressure: str = "pressure_primary_bar") -> float | None:
    """:func:`brakecalc.features.non_reaction_stroke` on the apply branch [mm]."""
    F, p = _apply(record, "pedal_force_N", pressure)
    s = record.channel("pedal_travel_mm")[record.branch("apply")]
    return features.non_reaction_stroke(F, s, features.threshold_force(F, p))


def release_force_drop(record: Record, pressure: str = "pressure_primary_bar") -> float | None:
    """:func:`brakecalc.features.release_force_drop` on the release branch [N]."""
    rows = record.branch("release")
    return features.release_force_drop(record.channel("pedal_force_N")[rows],
                                       record.channel(pressure)[rows])


def _slope(record: Record, pressure: str) -> float | None:
    return features.boost_line(*_apply(record, "pedal_force_N", pressure))[0]


def knee(record: Record, channel: str, pressure: str = "pressure_primary_bar") -> float | None:
    """``channel`` (pressure, pedal or pushrod force) at :func:`brakecalc.features.knee_index`."""
    i = features.knee_index(*_apply(record, "pedal_force_N", pressure))
    return None if i is None else float(record.channel(channel)[record.branch("apply")][i])


def boost_ratio(record: Record, params: BrakeSystem,
                pressure: str = "pressure_primary_bar") -> float | None:
    """:func:`brakecalc.features.boost_ratio` of the boost line's slope [-]."""
    slope = _slope(record, pressure)
    return None if slope is None else features.boost_ratio(slope, params)


def vacuum_valve_reopen_pressure(record: Record,
                                 pressure: str = "pressure_primary_bar") -> float | None:
    """:func:`brakecalc.features.vacuum_valve_reopen_pressure` on the release branch [bar]."""
    rows = record.branch("release")
    return features.vacuum_valve_reopen_pressure(record.channel("pedal_force_N")[rows],
                                                 record.channel(pressure)[rows],
                                                 _slope(record, pressure))


def seal_slip_force(record: Record, seal: str = "primary") -> float | None:
    """Pushrod force on the apply branch where the seal of a master-cylinder piston first
    breaks away (its stick/slip state leaves 0 after having been stuck) [N]."""
    rows = record.branch("apply")
    state = record.channel(f"{seal}_seal_state")[rows]
    stuck = np.flatnonzero(state == 0)  # the state a run starts in is not a breakaway
    slip = np.flatnonzero(state[stuck[0]:] != 0) + stuck[0] if len(stuck) else stuck
    return float(record.channel("pushrod_force_N")[rows][slip[0]]) if len(slip) else None


# ---------------------------------------------------------------------------- components


def parameter_value(params: BrakeSystem, path: str) -> float:
    """A parameter in its own unit (``pedal.ratio``: the ratio in use, levers if empty)."""
    if path == "pedal.ratio":
        return float(params.pedal.effective_ratio)
    return float(params.get(path))


def pad_stiffness(params: BrakeSystem, axle: str) -> float:
    """Pad stiffness [N/m] implied by the pad compressibility C on the axle's piston:
    k = A_piston / C (C is the piston travel per pressure)."""
    b = getattr(resolve(params), axle)
    return float(static.piston_area(b.piston_diameter) / b.pad_compressibility)


def pad_deflection(params: BrakeSystem, axle: str, force_N: float) -> float:
    """Pad deflection [mm] under a force [N] on it: F / k (:func:`pad_stiffness`)."""
    return force_N / pad_stiffness(params, axle) * 1e3


def mc_seal_volume(params: BrakeSystem, pressure_bar: float) -> float:
    """Volume taken by one master-cylinder seal's deformation at a pressure [mm³]."""
    mc = resolve(params).master_cylinder
    return float(static.seal_deformation_loss(mc.seal_volume_initial, mc.seal_volume_rate,
                                              pressure_bar * static.BAR)) * 1e9


def caliper_seal_volume(params: BrakeSystem, axle: str, pressure_bar: float) -> float:
    """Volume taken by one caliper seal's deformation at a pressure [mm³]."""
    b = getattr(resolve(params), axle)
    return float(static.seal_deformation_loss(b.seal_volume_initial, b.seal_volume_rate,
                                              pressure_bar * static.BAR)) * 1e9


def pushrod_damping(params: BrakeSystem, config: str) -> float:
    """:func:`brakecalc.dynamic.model.pushrod_damping` of a configuration [N·s/m]."""
    from brakecalc.dynamic.model import pushrod_damping as damping

    return damping(params, config)


def reaction_disc_deformation(params: BrakeSystem, end: str | None, force_N: float) -> float:
    """Rubber bulge towards the plunger [mm] under an output force [N], by the set's
    reaction-disc law, for a plunger end (``flat``/``rounded``; the set's own if None)."""
    b = params.booster
    return float(reaction_disc.bulge(force_N, b.reaction_disc_law, end or b.plunger_end,
                                     b.reaction_disc_bulge_ref, b.reaction_disc_exponent))


# ---------------------------------------------------------------------------- the grammar


@dataclass(frozen=True)
class Feature:
    """A named measure: its unit, what it reads (``record`` or ``params``), the argument it
    takes (a pressure channel, an axle, a parameter group ...), whether a condition is
    required, and the function (None: declared for rows the models cannot express yet)."""

    unit: str
    needs: str
    argument: str | None
    condition: str | None
    function: Callable | None
    description: str


def _pressure_feature(fn, unit, description):
    return Feature(unit, "record", "pressure", None,
                   lambda m, rec, par: fn(rec, m.argument or "pressure_primary_bar"), description)


FEATURES: dict[str, Feature] = {
    "threshold_pedal_force_N": _pressure_feature(
        lambda r, p: threshold_force(r, "pedal_force_N", p), "N",
        features.FEATURES["threshold_force_N"][1]),
    "threshold_pushrod_force_N": _pressure_feature(
        lambda r, p: threshold_force(r, "pushrod_force_N", p), "N",
        features.FEATURES["threshold_force_N"][1].replace("pedal force", "pushrod force")),
    "jump_in_pressure_bar": _pressure_feature(
        jump_in_pressure, "bar", features.FEATURES["jump_in_pressure_bar"][1]),
    "non_reaction_stroke_mm": _pressure_feature(
        non_reaction_stroke, "mm", features.FEATURES["non_reaction_stroke_mm"][1]),
    "release_force_drop_N": _pressure_feature(
        release_force_drop, "N", features.FEATURES["release_force_drop_N"][1]),
    "vacuum_valve_reopen_pressure_bar": _pressure_feature(
        vacuum_valve_reopen_pressure, "bar",
        features.FEATURES["vacuum_valve_reopen_pressure_bar"][1]),
    "knee_pressure_bar": _pressure_feature(
        lambda r, p: knee(r, p, p), "bar", features.FEATURES["knee_pressure_bar"][1]),
    "knee_pedal_force_N": _pressure_feature(
        lambda r, p: knee(r, "pedal_force_N", p), "N", "pedal force at the knee point"),
    "knee_pushrod_force_N": _pressure_feature(
        lambda r, p: knee(r, "pushrod_force_N", p), "N", "pushrod force at the knee point"),
    "boost_ratio": Feature(
        "-", "record+params", "pressure", None,
        lambda m, rec, par: boost_ratio(rec, par, m.argument or "pressure_primary_bar"),
        features.FEATURES["boost_ratio"][1]),
    "seal_slip_pushrod_force_N": Feature(
        "N", "record", "seal", None,
        lambda m, rec, par: seal_slip_force(rec, m.argument or "primary"),
        "pushrod force where the (primary) MC seal first slides"),
}

COMPONENT_MEASURES: dict[str, Feature] = {
    "pad_stiffness_N_per_m": Feature(
        "N/m", "params", "axle", None,
        lambda m, rec, par: pad_stiffness(par, m.argument), "piston area / pad compressibility"),
    "pad_deflection_mm": Feature(
        "mm", "params", "axle", "pad_force_N",
        lambda m, rec, par: pad_deflection(par, m.argument, m.level),
        "pad deflection under a force on the pad"),
    "mc_seal_volume_mm3": Feature(
        "mm³", "params", None, "pressure_bar",
        lambda m, rec, par: mc_seal_volume(par, m.level), "one MC seal's deformation volume"),
    "caliper_seal_volume_mm3": Feature(
        "mm³", "params", "axle", "pressure_bar",
        lambda m, rec, par: caliper_seal_volume(par, m.argument, m.level),
        "one caliper seal's deformation volume"),
    "pushrod_damping_N_s_per_m": Feature(
        "N·s/m", "params", "config", None,
        lambda m, rec, par: pushrod_damping(par, m.argument or "full"),
        "viscous damping at the pushrod of the MC pistons and the caliper lines' restrictions "
        "as one coefficient (brakecalc.dynamic.model.pushrod_damping)"),
    "reaction_disc_deformation_mm": Feature(
        "mm", "params", "plunger", "disc_force_N",
        lambda m, rec, par: reaction_disc_deformation(par, m.argument, m.level),
        "reaction-rubber extrusion into the plunger gap under a force (FEA)"),
    # declared for rows the models cannot express (no function yet)
    "caliper_seal_friction_N": Feature(
        "N", "params", "axle", None, None,
        "the caliper piston seal's friction as its own force (the models take it into the "
        "brake's threshold pressure)"),
    "reaction_disc_stiffness_N_per_m": Feature(
        "N/m", "params", None, None, None,
        "compression stiffness of the free reaction disc (compression machine)"),
    "mc_seal_displacement_mm": Feature(
        "mm", "params", None, "pressure_bar", None,
        "largest node displacement of the MC seal's pressure face (FEA)"),
    "brake_feel_index_weight_percent": Feature(
        "%", "params", "criterion", None, None,
        "weight of one criterion in the Brake Feel Index (Ebert and Kaatz 1994)"),
}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_SYNTAX = re.compile(
    rf"^(?:(?P<prefix>[a-z_]+):)?(?P<body>[A-Za-z0-9_./\-]+?)(?:\((?P<arg>[a-z_]+)\))?"
    rf"(?:@(?P<cond>[A-Za-z0-9_]+)=(?P<lo>{_NUMBER})(?:\.\.(?P<hi>{_NUMBER}))?)?"
    rf"(?:;(?P<branch>[a-z]+))?$")


@dataclass(frozen=True)
class Measure:
    """A parsed measure (see the module docstring); :meth:`evaluate` reads it."""

    text: str
    kind: str  # "channel", "peak", "ratio", "diff", "increase", "parameter", "feature", "component"
    quantity: str  # channel, feature, parameter path; "a/b" or "a-b" for ratio and diff
    unit: str
    argument: str | None = None
    condition: str | None = None
    level: float | None = None
    level_high: float | None = None
    branch: str = "apply"

    @property
    def needs(self) -> str:
        """``record`` (a run), ``params`` (the parameter set alone) or ``record+params``."""
        if self.kind == "parameter":
            return "params"
        if self.kind in ("feature", "component"):
            return _feature(self).needs
        return "record"

    @property
    def implemented(self) -> bool:
        """False for a measure declared for rows the models cannot express yet."""
        return self.kind not in ("feature", "component") or _feature(self).function is not None

    def channels(self) -> tuple[str, ...]:
        """The record channels this measure reads (for checking against a record)."""
        names = {"channel": [self.quantity], "peak": [self.quantity],
                 "ratio": self.quantity.split("/"), "diff": self.quantity.split("-", 1),
                 "increase": [self.quantity]}.get(self.kind, [])
        cond = [self.condition] if self.condition and self.needs == "record" else []
        return tuple(names) + tuple(cond)

    def evaluate(self, record: Record | None = None,
                 params: BrakeSystem | None = None) -> float | None:
        """The measure's value in :attr:`unit`; None where the record does not reach it."""
        if self.kind == "parameter":
            return parameter_value(params, self.quantity)
        if self.kind in ("feature", "component"):
            function = _feature(self).function
            if function is None:
                raise MeasureError(f"measure {self.text!r} has no implementation yet")
            value = function(self, record, params)
            return None if value is None else float(value)
        if self.kind == "peak":
            return float(np.nanmax(record.channel(self.quantity)))
        if self.kind == "increase":
            low = value_at(record, self.quantity, self.condition, self.level, self.branch)
            high = value_at(record, self.quantity, self.condition, self.level_high, self.branch)
            return None if low is None or high is None else high - low
        parts = {"ratio": self.quantity.split("/"), "diff": self.quantity.split("-", 1)}.get(
            self.kind, [self.quantity])
        values = [value_at(record, c, self.condition, self.level, self.branch) for c in parts]
        if any(v is None for v in values):
            return None
        if self.kind == "ratio":
            return values[0] / values[1] if values[1] != 0 else None
        if self.kind == "diff":
            return values[0] - values[1]
        return values[0]


def _feature(m: Measure) -> Feature:
    return (FEATURES if m.kind == "feature" else COMPONENT_MEASURES)[m.quantity]


def channel_unit(name: str) -> str | None:
    """The unit a canonical channel name ends in (``pressure_front_bar`` → ``bar``)."""
    if name in ("primary_seal_state", "secondary_seal_state"):
        return "-"
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return None


def _is_channel(name: str) -> bool:
    return bool(re.fullmatch(r"[a-z][A-Za-z0-9_]*", name)) and channel_unit(name) is not None


def parse_measure(text: str) -> Measure:
    """Parse a measure text; :class:`MeasureError` says what is wrong with it.

    Examples
    --------
    >>> m = parse_measure("pressure_primary_bar@pedal_force_N=150")
    >>> m.kind, m.unit, m.condition, m.level, m.branch
    ('channel', 'bar', 'pedal_force_N', 150.0, 'apply')
    >>> parse_measure("ratio:pressure_rear_bar/pressure_front_bar@pedal_force_N=32").unit
    '-'
    >>> parse_measure("jump_in_pressure_bar(pressure_front_bar)").argument
    'pressure_front_bar'
    """
    text = (text or "").strip()
    match = _SYNTAX.match(text)
    if not match:
        raise MeasureError(
            f"measure {text!r} does not follow the grammar [prefix:]quantity[(argument)]"
            "[@channel=level][;apply|release], e.g. 'pressure_primary_bar@pedal_force_N=150'")
    g = match.groupdict()
    prefix, body, arg, cond, branch = g["prefix"], g["body"], g["arg"], g["cond"], g["branch"]
    lo = float(g["lo"]) if g["lo"] is not None else None
    hi = float(g["hi"]) if g["hi"] is not None else None
    branch = branch or "apply"
    if branch not in BRANCHES:
        raise MeasureError(f"measure {text!r}: branch {branch!r} is not apply or release")
    if prefix is not None and prefix not in PREFIXES:
        raise MeasureError(f"measure {text!r}: unknown prefix {prefix!r}; allowed: "
                           f"{', '.join(PREFIXES)}")
    if hi is not None and prefix != "increase":
        raise MeasureError(f"measure {text!r}: a range low..high is for 'increase:' only")

    def need_condition(kind):
        if cond is None:
            raise MeasureError(f"measure {text!r}: {kind} needs a condition @channel=level")
        if not _is_channel(cond) and cond not in DERIVED:
            raise MeasureError(f"measure {text!r}: condition {cond!r} is not a channel name "
                               "(such names end in their unit, e.g. pedal_force_N)")

    def check_channel(name):
        if not _is_channel(name):
            raise MeasureError(f"measure {text!r}: {name!r} is not a channel name (a channel "
                               "ends in its unit: _bar, _N, _mm, _s, _mps2, _mm_per_s)")

    if prefix == "parameter":
        specs = field_specs()
        if body not in specs:
            raise MeasureError(f"measure {text!r}: unknown parameter {body!r}")
        if cond or arg:
            raise MeasureError(f"measure {text!r}: a parameter takes no argument or condition")
        return Measure(text, "parameter", body, specs[body].unit)
    if prefix in ("ratio", "diff"):
        sep = "/" if prefix == "ratio" else "-"
        parts = body.split(sep)
        if len(parts) != 2:
            raise MeasureError(f"measure {text!r}: {prefix}: needs two channels a{sep}b")
        for part in parts:
            check_channel(part)
        need_condition(prefix)
        units = {channel_unit(p) for p in parts}
        if prefix == "diff" and len(units) != 1:
            raise MeasureError(f"measure {text!r}: diff: needs two channels of one unit")
        unit = "-" if prefix == "ratio" else units.pop()
        return Measure(text, prefix, body, unit, None, cond, lo, None, branch)
    if prefix == "peak":
        check_channel(body)
        if cond:
            raise MeasureError(f"measure {text!r}: peak: takes no condition")
        return Measure(text, "peak", body, channel_unit(body))
    if prefix == "increase":
        check_channel(body)
        need_condition("increase")
        if hi is None:
            raise MeasureError(f"measure {text!r}: increase: needs a range channel=low..high")
        return Measure(text, "increase", body, channel_unit(body), None, cond, lo, hi, branch)
    if body in FEATURES or body in COMPONENT_MEASURES:
        kind = "feature" if body in FEATURES else "component"
        f = FEATURES.get(body) or COMPONENT_MEASURES[body]
        _check_argument(text, f.argument, arg)
        if f.condition is None and cond is not None:
            raise MeasureError(f"measure {text!r}: {body} takes no condition")
        if f.condition is not None and cond != f.condition:
            raise MeasureError(f"measure {text!r}: {body} needs the condition "
                               f"@{f.condition}=value")
        return Measure(text, kind, body, f.unit, arg, cond, lo, None, branch)
    check_channel(body)
    need_condition("a channel value")
    return Measure(text, "channel", body, channel_unit(body), None, cond, lo, None, branch)


def _check_argument(text: str, kind: str | None, arg: str | None) -> None:
    if arg is None:
        if kind in ("axle", "criterion", "plunger"):
            raise MeasureError(f"measure {text!r} needs an argument ({kind})")
        return
    allowed = {"pressure": PRESSURES, "axle": AXLES, "seal": ("primary", "secondary"),
               "plunger": ("flat", "rounded")}.get(kind)
    if kind is None:
        raise MeasureError(f"measure {text!r} takes no argument")
    if allowed is not None and arg not in allowed:
        raise MeasureError(f"measure {text!r}: argument {arg!r} is not one of "
                           f"{', '.join(allowed)}")
