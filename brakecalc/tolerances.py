"""How far a real car's base parameters may be from their design values: tolerances as data.

A calibration (:mod:`brakecalc.calibrate`) fits the base parameters a rig record can show
within these tolerances before any effect is searched. Each entry of :data:`TOLERANCES` is a
relative tolerance (a share of the nominal value: ``0.005`` is ±0.5 %), the source or reason
of that number, and whether a calibration fits the parameter unless told otherwise
(``default_free``). A parameter file may carry its own tolerances (the ``tolerance`` column of
the parameter workbook, the ``tolerance`` key in JSON: :func:`brakecalc.fileio.params_io.
read_tolerances`); :func:`tolerances_for` merges them with these defaults.

Usage::

    from brakecalc.tolerances import tolerances_for, free_paths
    table = tolerances_for({"booster.boost_ratio": 0.05})   # the file's tolerances win
    free = free_paths(table, "master_cylinder.bore,booster.boost_ratio")  # --free
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from brakecalc.errors import ParameterError

__all__ = ["Tolerance", "TOLERANCES", "tolerances_for", "free_paths", "SENSOR_GAIN_TOLERANCE"]


@dataclass(frozen=True)
class Tolerance:
    """The tolerance of one base parameter: a share of its nominal value."""

    path: str
    share: float  # half-width of the band, a share of the nominal value [-]
    source: str
    default_free: bool = True

    def band(self, nominal: float) -> tuple[float, float]:
        """The values within tolerance, ``nominal (1 ± share)`` [unit of the parameter]."""
        a, b = nominal * (1 - self.share), nominal * (1 + self.share)
        return min(a, b), max(a, b)


_MACHINED = "machined diameter: fit tolerance plus wear, engineering estimate"
_LEVER = "pressed-steel pedal box, pivot and clevis positions: engineering estimate"
_SPRING = "coil-spring preload, typical supplier tolerance (EN 15800 grade 2-3 force spread)"
_COMPLIANCE = "elastomer and hose volume expansion varies from part to part: engineering estimate"

#: The default tolerances, by parameter path
TOLERANCES: dict[str, Tolerance] = {t.path: t for t in (
    Tolerance("master_cylinder.bore", 0.005, _MACHINED),
    Tolerance("front.piston_diameter", 0.005, _MACHINED, default_free=False),
    Tolerance("rear.piston_diameter", 0.005, _MACHINED, default_free=False),
    Tolerance("pedal.lever_pedal", 0.01, _LEVER),
    Tolerance("pedal.lever_pushrod", 0.01, _LEVER, default_free=False),
    Tolerance("booster.boost_ratio", 0.10, "vacuum booster assist ratio: reaction-disc "
              "hardness and plunger fit, supplier data sheets quote about ±10 %"),
    Tolerance("booster.threshold_force", 0.15, "booster input threshold: valve-spring and "
              "seal friction spread, engineering estimate"),
    Tolerance("fluid.bulk_modulus", 0.25, "DOT 4 fluid: bulk modulus falls with temperature "
              "and dissolved air, 1.2-2.0 GPa in practice"),
    Tolerance("master_cylinder.primary_spring_preload", 0.15, _SPRING),
    Tolerance("master_cylinder.secondary_spring_preload", 0.15, _SPRING, default_free=False),
    Tolerance("booster.return_spring_preload", 0.15, _SPRING, default_free=False),
    Tolerance("front.caliper_compliance", 0.25, _COMPLIANCE),
    Tolerance("rear.caliper_compliance", 0.25, _COMPLIANCE, default_free=False),
    Tolerance("lines.hose_expansion", 0.25, _COMPLIANCE, default_free=False),
    Tolerance("front.pad_friction", 0.15, "pad friction coefficient: batch and bedding-in "
              "spread (only a deceleration channel shows it)", default_free=False),
    Tolerance("rear.pad_friction", 0.15, "pad friction coefficient: batch and bedding-in "
              "spread (only a deceleration channel shows it)", default_free=False),
)}

#: Tolerance of a sensor's gain, a share of 1 [-]
SENSOR_GAIN_TOLERANCE = 0.05


def _checked_share(path: str, share, where: str) -> float:
    try:
        value = float(share)
    except (TypeError, ValueError):
        raise ParameterError(f"the tolerance of {path} ({where}) must be a number such as 0.05 "
                             f"(±5 %), not {share!r}") from None
    if not math.isfinite(value) or not 0.0 < value < 1.0:
        raise ParameterError(f"the tolerance of {path} ({where}) is a share of its nominal "
                             f"value between 0 and 1 (0.05 is ±5 %), not {share!r}")
    return value


def tolerances_for(overrides: dict | None = None, where: str = "the parameter file"
                   ) -> dict[str, Tolerance]:
    """The tolerance table: the defaults with ``overrides`` (path → share) applied.

    A path the defaults do not list gets the share it is given, fitted by default.

    Raises
    ------
    ParameterError
        An unknown parameter path, a non-numeric parameter, or a share not in (0, 1).
    """
    from brakecalc.params import field_specs, unknown_parameter_message

    table = dict(TOLERANCES)
    specs = field_specs()
    for path, share in (overrides or {}).items():
        if path not in specs:
            raise ParameterError(unknown_parameter_message(path))
        if specs[path].kind != "float":
            raise ParameterError(f"{path} is not a number a calibration can fit "
                                 f"({specs[path].kind}); a tolerance belongs to numeric "
                                 "parameters only")
        value = _checked_share(path, share, where)
        old = table.get(path)
        table[path] = Tolerance(path, value, f"{where}" if old is None
                                else f"{where} (default {old.share:g}: {old.source})",
                                old.default_free if old is not None else True)
    return table


def free_paths(table: dict[str, Tolerance], free: str | list[str] | None = None) -> list[str]:
    """The parameters a calibration fits: ``free`` (a comma-separated text or a list of
    paths, each with a tolerance in ``table``), else every ``default_free`` entry.

    Raises
    ------
    ParameterError
        A path without a tolerance.
    """
    if free is None:
        return [p for p, t in table.items() if t.default_free]
    items = free.split(",") if isinstance(free, str) else list(free)
    out = []
    for item in items:
        path = str(item).strip()
        if not path:
            continue
        if path not in table:
            raise ParameterError(
                f"--free {path}: no tolerance is known for it; parameters with a tolerance: "
                f"{', '.join(table)} (give others a tolerance in the parameter file's "
                "'tolerance' column)")
        if path not in out:
            out.append(path)
    return out
