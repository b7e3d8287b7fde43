"""The booster's reaction disc: how far its rubber bulges towards the plunger under the output
force, and the output force at which it meets the plunger (the jump-in).

The output rod presses the rubber disc against the valve body; the rubber extrudes into the
plunger's bore (its *bulge*). While the bulge is smaller than the air gap between plunger and
disc, nothing pushes back on the plunger and the output jumps (thesis section 3.2.3, Fig 3.14);
once it has crossed the gap the disc returns the output over the boost ratio to the plunger.
A flat plunger meets the rubber all at once; a rounded one first with its centre, fully after
the bulge has grown by its rounding height, so its jump-in is gradual (section 6.8.1).

The bulge laws are data (:data:`BULGE_LAWS`): the thesis's ABAQUS results for the flat and the
rounded plunger (Figs 6.18, 6.19), a power law b = b_ref (F / 4000 N)^n that a user's own
force-deformation table is fitted to (:func:`fit_power_law`; ``brakecalc disc-law TABLE``), and
the linear rubber spring of the thesis's first AMESim model
(Table 5.3: 2000 N/m as printed, a unit-garbled value; the line through the FEA law's
4000 N point is used). Both models take the jump-in from :func:`jump_in_band`.

Example
-------
>>> start, full = jump_in_band(0.5, "fea", "flat")  # the default gap: ≈ 570 N of output
>>> round(start), round(full)
(567, 567)
"""

from __future__ import annotations

import numpy as np

__all__ = ["BULGE_LAWS", "CONTACT_BAND_SHARE", "F_REF", "band_of_jump_in", "bulge",
           "fit_power_law", "force_at_bulge", "jump_in_band", "jump_in_of", "power_law"]

#: Share of the jump-in force over which even a flat plunger's contact with the rubber grows
#: (the rubber first meets the bore's edge) [-]: it also keeps the lap point unique for the
#: dynamic model's valve logic
CONTACT_BAND_SHARE = 0.1

#: Output force [N] → rubber bulge at the plunger [mm]. The FEA curves keep the end points the
#: text gives (2.4 mm flat, 2.7 mm rounded at 4000 N, section 6.7) and the shape it describes
#: ("deformed rapidly in the initial stage" for the rounded end; a confined rubber stiffening
#: under the flat one); the figures' data points are not in the text, so the shapes are
#: reconstructed: b = 2.4 (F/4000)^0.8 and 2.7 (F/4000)^0.5 mm.
BULGE_LAWS: dict[tuple[str, str], tuple[tuple[float, ...], tuple[float, ...]]] = {
    ("fea", "flat"): ((0.0, 250.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 4000.0),
                      (0.0, 0.261, 0.455, 0.792, 1.095, 1.378, 1.648, 1.907, 2.400)),
    ("fea", "rounded"): ((0.0, 250.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 4000.0),
                         (0.0, 0.675, 0.955, 1.350, 1.653, 1.909, 2.135, 2.338, 2.700)),
}


#: Output force of the power law's reference point [N] (the FEA's last load, thesis 6.7)
F_REF = 4000.0
#: Knots of the power law's table [N]: fine near zero, where it is steepest
_POWER_KNOTS = F_REF * np.concatenate(([0.0], np.geomspace(1e-4, 1.0, 60)))


def power_law(F_out, b_ref: float, n: float):
    """The power law b = b_ref (F / F_REF)^n [mm] at output force F_out [N]; ``b_ref`` [mm]
    the bulge at :data:`F_REF`, ``n`` [-] its exponent (1: a linear rubber).

    Examples
    --------
    >>> round(float(power_law(1000.0, 2.4, 0.8)), 3)  # the flat FEA table's 1000 N point
    0.792
    """
    return b_ref * (np.maximum(np.asarray(F_out, float), 0.0) / F_REF) ** n


def fit_power_law(F_out, b_mm) -> tuple[float, float, float]:
    """Fit :func:`power_law` to a force-deformation table (least squares in log-log, points
    with F > 0 and b > 0): ``(b_ref [mm], n [-], largest deviation [mm])``.

    Examples
    --------
    >>> F, b = BULGE_LAWS[("fea", "rounded")]
    >>> [round(x, 3) for x in fit_power_law(F, b)]  # the table's points have 3 decimals
    [2.7, 0.5, 0.001]
    """
    F, b = np.asarray(F_out, float), np.asarray(b_mm, float)
    use = (F > 0) & (b > 0)
    if use.sum() < 2:
        raise ValueError("a force-deformation table needs at least two points with force and "
                         "deformation above zero")
    n, log_k = np.polyfit(np.log(F[use] / F_REF), np.log(b[use]), 1)
    b_ref = float(np.exp(log_k))
    deviation = float(np.max(np.abs(power_law(F, b_ref, n) - b)))
    return b_ref, float(n), deviation


def _law(law: str, end: str, b_ref: float = 2.4, n: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    if law == "linear":  # a straight line through the flat end's 4000 N point
        F, b = BULGE_LAWS[("fea", "flat")]
        return np.array([0.0, F[-1]]), np.array([0.0, b[-1]])
    if law == "power":
        return _POWER_KNOTS, power_law(_POWER_KNOTS, b_ref, n)
    try:
        F, b = BULGE_LAWS[(law, end)]
    except KeyError:
        raise ValueError(f"no reaction-disc law {law!r} for a {end!r} plunger; known: "
                         f"{', '.join(sorted({k[0] for k in BULGE_LAWS} | {'linear'}))}") from None
    return np.asarray(F), np.asarray(b)


def bulge(F_out, law: str = "fea", end: str = "flat", b_ref: float = 2.4, n: float = 0.8):
    """Rubber bulge towards the plunger [mm] under the output force [N] (linear between the
    law's points and beyond its last one).

    Examples
    --------
    >>> float(bulge(4000.0)), float(bulge(2000.0, "linear"))
    (2.4, 1.2)
    """
    F, b = _law(law, end, b_ref, n)
    F_out = np.asarray(F_out, float)
    slope = (b[-1] - b[-2]) / (F[-1] - F[-2])
    return np.where(F_out <= F[-1], np.interp(F_out, F, b), b[-1] + slope * (F_out - F[-1]))


def force_at_bulge(b_mm, law: str = "fea", end: str = "flat", b_ref: float = 2.4,
                   n: float = 0.8):
    """Output force [N] at which the rubber has bulged ``b_mm`` [mm]: :func:`bulge` inverted.

    Examples
    --------
    >>> round(float(force_at_bulge(0.455)))
    500
    """
    F, b = _law(law, end, b_ref, n)
    b_mm = np.asarray(b_mm, float)
    slope = (F[-1] - F[-2]) / (b[-1] - b[-2])
    return np.where(b_mm <= b[-1], np.interp(b_mm, b, F), F[-1] + slope * (b_mm - b[-1]))


def jump_in_band(gap_mm: float, law: str = "fea", end: str = "flat",
                 rounding_mm: float = 0.0, b_ref: float = 2.4,
                 n: float = 0.8) -> tuple[float, float]:
    """Output forces [N] at which the rubber first touches the plunger, and at which it bears
    on all of it: equal for a flat plunger; for a rounded one the bulge must grow by the
    rounding height ``rounding_mm`` [mm] more. ``gap_mm`` [mm] is the air gap at lap.

    Examples
    --------
    >>> [round(f) for f in jump_in_band(0.45, "fea", "rounded", 0.9)]  # a gradual jump-in
    [167, 1000]
    """
    start = float(force_at_bulge(gap_mm, law, end, b_ref, n))
    full = float(force_at_bulge(gap_mm + (rounding_mm if end == "rounded" else 0.0), law, end,
                                b_ref, n))
    return start, full


def jump_in_of(booster) -> tuple[float, float]:
    """:func:`jump_in_band` of a booster's SI parameters (``si.booster``, lengths in m): the
    output forces [N] at which the rubber first and fully bears on the plunger."""
    return jump_in_band(booster.reaction_disc_gap * 1e3, booster.reaction_disc_law,
                        booster.plunger_end, booster.plunger_rounding * 1e3,
                        booster.reaction_disc_bulge_ref * 1e3, booster.reaction_disc_exponent)


def band_of_jump_in(start: float, full: float, B: float, F_th: float) -> float:
    """Output-force band [N] over which the rubber's contact with the plunger grows, below the
    jump-in force ``full`` [N]: a rounded plunger's ``full - start`` [N], at least
    :data:`CONTACT_BAND_SHARE` of the jump-in, and wide enough that the lap force rises slower
    than the input (``2 (full / B - F_th)``, boost ratio ``B`` [-], threshold ``F_th`` [N]) so
    that the booster's characteristic is monotone. Arrays of designs give an array, element
    by element (a design study's batch).

    Examples
    --------
    >>> round(band_of_jump_in(494.0, 494.0, 6.4, 70.0), 6)
    49.4
    >>> band_of_jump_in(494.0, np.array([494.0, 0.0]), np.array([6.4, 6.4]), 70.0).round(6)
    array([49.4,  0. ])
    """
    band = np.maximum(np.maximum(full - start, CONTACT_BAND_SHARE * full),
                      2.0 * (full / B - F_th))
    band = np.where(np.asarray(full) <= 0.0, 0.0, band)
    return float(band) if band.ndim == 0 else band
