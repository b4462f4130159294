"""One value formatter for every table cell and output line that shows a computed value.

:func:`value_text` writes a number, ``None``, an interval ``[low, high]`` or a dict of such values
the same way wherever it is called: the book's tables (the scorecard's, and the infant claims' in
its bracketed form, :func:`replication.publish.report.format.value_text`) and the command line
(``python -m replication infants analyse``).
"""
from __future__ import annotations

from numbers import Integral, Real
from typing import Callable


def significant(x: float) -> str:
    """A float with four significant digits, thousands separated (no exponent from 1000 up)."""
    return f"{x:,.4g}" if abs(x) < 1000 else f"{x:,.0f}"


def value_text(value, number: str | Callable[[float], str] | None = None, *, none: str = "—",
               pair: str = ": ", sep: str = "; ", interval: str = "–", brackets: tuple[str, str] = ("", ""),
               missing_end: str = "") -> str:
    """``value`` as text.

    * ``None`` (and a list or tuple of only ``None``): ``none``;
    * a number: ``number``, a format spec (``".1f"``) or a function (e.g. :func:`replication.publish.book.p_text`);
      by default a float by :func:`significant` and an integer as written;
    * a list or tuple (an interval): its items joined by ``interval`` inside ``brackets``, a missing
      end written ``missing_end`` (empty by default);
    * a dict (e.g. one value per group): ``key{pair}value`` items joined by ``sep``;
    * a boolean: yes/no; anything else: ``str(value)``.
    """
    opts = dict(pair=pair, sep=sep, interval=interval, brackets=brackets, missing_end=missing_end)

    def inner(v, missing):
        return _one(v, number, missing, opts)

    if value is None:
        return none
    if isinstance(value, dict):
        return sep.join(f"{k}{pair}{inner(x, none)}" for k, x in value.items())
    if isinstance(value, (list, tuple)):
        if all(x is None for x in value):
            return none
        return brackets[0] + interval.join(inner(x, missing_end) for x in value) + brackets[1]
    return _one(value, number, none, opts)


def _one(v, number, none, opts) -> str:
    if v is None or isinstance(v, (dict, list, tuple)):
        return value_text(v, number, none=none, **opts)
    if type(v).__name__ in ("bool", "bool_"):
        return "yes" if v else "no"
    if isinstance(v, Real):
        if callable(number):
            return number(v)
        if number is not None:
            return format(v, number)
        return str(v) if isinstance(v, Integral) else significant(float(v))
    return str(v)
