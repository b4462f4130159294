"""A linear-time reading of a trials file whose every cell is in canonical form (issue 26).

``frictionless`` checks a row in about a millisecond: a lab's million-row file would take a
quarter of an hour before any analysis.  :func:`canonical_rows` reads a file whose cells are all
plain -- integers and decimals without signs, spaces or exponents, texts without quotes, edge
spaces or invisible characters -- and checks the Table Schema's rules (types, required cells,
enums, minimums, the primary key) column by column on each column's distinct values.  It
returns the rows exactly as the ``frictionless`` reading would (row numbers and typed values), or
``None`` whenever anything is not canonical or breaks a rule: the caller then runs
``frictionless``, whose first error names file, row and column.  So a file is accepted only if
``frictionless`` accepts it, and its errors are reported by ``frictionless`` alone.
"""
from __future__ import annotations

import re

_INT = re.compile(r"0|[1-9][0-9]{0,17}")
_NUM = re.compile(r"(0|[1-9][0-9]{0,17})(\.[0-9]{1,15})?")


def _typed(value: str, f: dict):
    """The typed cell, or ``_BAD`` if not canonical or against a constraint."""
    c = f.get("constraints", {})
    t = f.get("type", "string")
    if value == "":
        return _BAD if c.get("required") else None
    if t == "integer":
        if not _INT.fullmatch(value):
            return _BAD
        v = int(value)
    elif t == "number":
        if not _NUM.fullmatch(value):
            return _BAD
        v = float(value)
    elif t == "string":
        if value != value.strip() or not value.isprintable():
            return _BAD
        v = value
    else:
        return _BAD
    if "enum" in c and v not in c["enum"]:
        return _BAD
    if "minimum" in c and v < c["minimum"]:
        return _BAD
    if "maximum" in c and v > c["maximum"]:
        return _BAD
    return v


_BAD = object()


def canonical_rows(text: str, header: list[str], header_row: int, fields: list[dict], key: list[str]):
    """``[(row number, {column: typed value}), ...]`` as ``frictionless`` reads them, or ``None``."""
    if '"' in text or "\r" in text:
        return None
    lines = text.split("\n")
    raw_header = lines[header_row - 1].split(",")
    if [h for h in raw_header] != header:
        return None
    width = len(header)
    numbers, rows = [], []
    for i in range(header_row, len(lines)):
        ln = lines[i]
        if ln == "":
            continue  # a blank row: no trial (frictionless skips it too)
        cells = ln.split(",")
        if len(cells) != width:
            return None
        numbers.append(i + 1)
        rows.append(cells)
    if not rows:
        return None
    columns = list(zip(*rows))
    typed_cols = []
    for f, col in zip(fields, columns):
        table = {}
        for v in set(col):
            t = _typed(v, f)
            if t is _BAD:
                return None
            table[v] = t
        typed_cols.append([table[v] for v in col] if len(table) > 1 else [table[col[0]]] * len(col))
    names = [f["name"] for f in fields]
    if key:
        idx = [names.index(k) for k in key]
        keys = list(zip(*(typed_cols[j] for j in idx)))
        if any(None in k for k in keys) or len(set(keys)) != len(keys):
            return None
    return [(r, dict(zip(names, vals))) for r, vals in zip(numbers, zip(*typed_cols))]
