"""Number formats of the book's pages and tables (the one value formatter of every table cell is
:func:`replication.core.formatting.value_text`; :func:`value_text` here is its infant-analysis form)."""
from __future__ import annotations

import math

from ...core import formatting


def number(x) -> str:
    """A table's float: at most three decimals, trailing zeros dropped (no "90.500"); below 0.01,
    two significant digits (a small value never shows as 0)."""
    if not math.isfinite(x):
        return "—" if math.isnan(x) else str(x)
    if x != 0 and abs(x) < 0.01:
        return f"{x:.2g}"
    text = f"{x:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def at_most(value: float, unit: str, decimals: int = 3) -> str:
    """A largest difference in words chosen by its value: "at most 0.012 mm", or "less than
    0.001 mm" when it rounds to zero at ``decimals`` (never "at most 0.000 mm")."""
    v = abs(float(value))
    if round(v, decimals) == 0:
        return f"less than {10.0 ** -decimals:.{decimals}f} {unit}"
    return f"at most {v:.{decimals}f} {unit}"


def p_text(p) -> str:
    """A p-value as a reader wants it: "< 0.001" below a thousandth, else two significant digits."""
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "—"
    return "< 0.001" if p < 0.001 else f"{p:.2g}"


def g_list(values, sep: str = ", ", empty: str = "none") -> str:
    """Numbers as the prose lists them (shortest form, ``:g``): "13, 15, 21"; ``empty`` if none."""
    return sep.join(f"{x:g}" for x in values) or empty


def value_text(v, pct: bool = False) -> str:
    """An estimate, interval or p-value of the infant analyses as a table cell
    (:func:`replication.core.formatting.value_text`): numbers to one decimal (p-values, ``pct``, by
    :func:`p_text`), dicts as "key: value; ...", intervals bracketed "[low, high]", a missing
    value "—"."""
    return formatting.value_text(v, p_text if pct else ".1f", interval=", ", brackets=("[", "]"),
                                 missing_end="—")
