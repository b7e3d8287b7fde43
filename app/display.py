"""How the pages show numbers: inputs without float noise, features rounded to what they mean.

Pages import this module from app/, the folder of the router script, which Streamlit puts on
``sys.path`` (the AppTest tests put it there too).
"""

from __future__ import annotations

import math

#: What a page shows for a figure that has no value (a feature the record does not reach)
MISSING = "—"


def tidy(value: float, digits: int = 6) -> float:
    """``value`` rounded to ``digits`` significant digits, for an input box's default: 6.4 × 0.8
    is 5.12, not 5.120000000000001.

    Examples
    --------
    >>> tidy(6.4 * 0.8)
    5.12
    >>> tidy(0.0), tidy(-1234567.891)
    (0.0, -1234570.0)
    """
    if value == 0 or not math.isfinite(value):
        return float(value)
    return float(f"{value:.{digits}g}")


def decimals_for(value: float, significant: int = 3) -> int:
    """Decimal places that show ``value`` to about ``significant`` digits, 0 to 4 of them.

    Examples
    --------
    >>> decimals_for(245.12), decimals_for(32.3), decimals_for(0.4678), decimals_for(0.0)
    (0, 1, 3, 0)
    """
    if value == 0 or not math.isfinite(value):
        return 0
    return int(min(max(significant - 1 - math.floor(math.log10(abs(value))), 0), 4))


def number(value, digits: int | None = None, missing: str = MISSING) -> str:
    """``value`` as text: ``digits`` decimals, or by default about three significant digits;
    ``missing`` for None or NaN.

    Examples
    --------
    >>> number(32.32370165570977), number(0.46782187708833195), number(None)
    ('32.3', '0.468', '—')
    >>> number(1234.6), number(2.0, 2)
    ('1235', '2.00')
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return missing
    value = float(value)
    return f"{value:.{decimals_for(value) if digits is None else digits}f}"
