"""What a passenger car's brake system can physically give, and a note when a result leaves it.

A parameter set whose every value is inside its allowed range can still, in combination, give a
result no car shows: a master cylinder with closed outlets pushed to 1500 bar, a pedal that
travels half a metre. The models compute such results faithfully; :func:`result_notes` says so
in words, so that nobody reads them as a design. :data:`CEILINGS` holds the limits as data,
each with its reason.

Use::

    from brakecalc.plausible import result_notes
    notes = result_notes(frame)          # a curve or a simulation in canonical channels
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

__all__ = ["Ceiling", "CEILINGS", "result_notes"]


class Ceiling(NamedTuple):
    """The largest value of a kind of result a car's brake system gives, and why."""

    what: str  # the quantity in words
    channels: tuple[str, ...]  # the channels that hold it (the largest counts)
    high: float  # [unit]
    unit: str
    why: str


CEILINGS: tuple[Ceiling, ...] = (
    Ceiling("line pressure",
            ("pressure_bar", "pressure_primary_bar", "pressure_secondary_bar",
             "pressure_front_bar", "pressure_rear_bar"), 250.0, "bar",
            "a passenger car's brake hydraulics work below about 200 bar (the thesis car's knee "
            "is at about 100 bar); hoses, calipers and seals are not built for much more"),
    Ceiling("pedal travel", ("pedal_travel_mm",), 200.0, "mm",
            "a brake pedal reaches the floor after about 150-200 mm"),
    Ceiling("deceleration", ("deceleration_mps2",), 15.0, "m/s²",
            "tyres on a road give at most about 1.2-1.5 g"),
)


def result_notes(frame: pd.DataFrame, where: str = "") -> list[str]:
    """A note for each quantity of ``frame`` whose largest value passes its :data:`CEILINGS`.

    Parameters
    ----------
    frame : DataFrame
        A characteristic or a simulation, in canonical channels (``pressure_bar`` as well)
    where : str
        Which result it is, put in front of each note ("booster failed: ")

    Returns
    -------
    list of str
        Empty when every result is plausible.

    Examples
    --------
    >>> result_notes(pd.DataFrame({"pressure_primary_bar": [0.0, 1548.0]}))[0][:60]
    'the line pressure reaches 1548 bar (pressure_primary_bar), p'
    >>> result_notes(pd.DataFrame({"pedal_travel_mm": [0.0, 60.0]}))
    []
    """
    notes = []
    for c in CEILINGS:
        present = [ch for ch in c.channels if ch in frame.columns]
        if not present:
            continue
        peaks = {ch: float(np.nanmax(frame[ch].to_numpy(float), initial=-np.inf))
                 for ch in present}
        channel = max(peaks, key=peaks.get)
        if peaks[channel] > c.high:
            notes.append(f"{where}the {c.what} reaches {peaks[channel]:.4g} {c.unit} "
                         f"({channel}), physically implausible for a car (above {c.high:g} "
                         f"{c.unit}: {c.why}); the parameter set or the drive is outside what a "
                         "car's brake system does, although each value is within its range")
    return notes
