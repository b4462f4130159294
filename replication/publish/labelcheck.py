"""Honest labels on a page: a column headed "(%)" holds percentages, and no raw id or config key
reaches a reader outside code.

* :func:`fraction_columns` -- the "(%)" columns of a table whose numbers are all at most 1 (a share
  written as a fraction, 0.917 for 91.7 %), except the columns of :data:`SMALL_PERCENT_COLUMNS`,
  which hold percentages that are small by nature;
* :func:`raw_names` -- the snake_case ids (``walker_with_help``, ``s1_12m_more``) and dotted
  config keys (``protocol.success_tolerance_cm``) in a text, outside backticks (code) and
  outside file names (``study1_reconstructed_not_authors_data.csv``);
* :func:`table_problems` -- both, on a table's caption, column labels and text cells.

The chapters' tables are checked when built (:func:`replication.publish.book.table` fails the build on a
problem), by the tests on the report functions, and on the built HTML by the browser tests.  The
pages whose subject is the names themselves -- the commands, the configuration, the results keys
and the API (:data:`NAME_PAGES`) -- are exempt.
"""
from __future__ import annotations

import math
import re

#: "(%)" columns whose percentages are small by nature (each with its reason).
SMALL_PERCENT_COLUMNS = {
    "MC SE (%)": "a Monte-Carlo standard error of a rejection rate or a coverage: well below 1 % at "
                 "a thousand data sets",
}

#: The pages about names (commands, config fields, results keys, the API): raw names are their subject.
NAME_PAGES = ("reproducing", "configuration", "results-keys", "api", "CHANGELOG")

#: The file suffixes a reader sees in file names (a name with one is a file, not a key).
FILE_SUFFIXES = frozenset({"csv", "json", "md", "py", "png", "toml", "yml", "yaml", "ipynb", "bib", "cff", "txt",
                           "html", "lock", "pdf", "sh", "in"})

_SNAKE = re.compile(r"(?<![\w./\\-])[a-z][a-z0-9]*(?:_[a-z0-9]+)+(?![\w/\\-]|\.[a-z]{2,4}\b)")
_DOTTED = re.compile(r"(?<![\w./\\-])[a-z][a-z0-9_]*\.[a-z][a-z0-9_]*(?:\.[a-z][a-z0-9_]*)*(?![\w/\\-])")


def _config_keys() -> frozenset[str]:
    import dataclasses

    from ..core.config import ReplicationConfig

    cfg = ReplicationConfig()
    return frozenset(f"{s.name}.{f.name}" for s in dataclasses.fields(cfg)
                     for f in dataclasses.fields(getattr(cfg, s.name)))


def _outside_code(text: str) -> str:
    return re.sub(r"`[^`]*`", " ", str(text))


def raw_names(text: str) -> list[str]:
    """The raw ids and config keys a reader would see in ``text`` (outside backticks): snake_case
    words, dotted names whose parts are snake_case, and every dotted config key."""
    plain = _outside_code(text)
    keys = _config_keys()
    found = []
    for m in _DOTTED.finditer(plain):
        name = m.group(0)
        if name.rpartition(".")[2] in FILE_SUFFIXES:
            continue  # a file name, as the reader downloads it
        if name in keys or "_" in name:
            found.append(name)
    for m in _SNAKE.finditer(plain):
        if not any(m.start() >= d.start() and m.end() <= d.end() for d in _DOTTED.finditer(plain)):
            found.append(m.group(0))
    return found


def _number(v) -> float | None:
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, (int, float)) or hasattr(v, "dtype"):
        try:
            x = float(v)
        except (TypeError, ValueError):
            return None
        return x if math.isfinite(x) else None
    m = re.fullmatch(r"\s*(-?\d+(?:\.\d+)?)\s*%?\s*", str(v))
    return float(m.group(1)) if m else None


def fraction_columns(frame) -> list[str]:
    """The columns headed "(%)" whose numbers (cells that are numbers) are all at most 1 in size."""
    bad = []
    for c in frame.columns:
        label = " ".join(map(str, c)) if isinstance(c, tuple) else str(c)
        if "(%)" not in label or label in SMALL_PERCENT_COLUMNS:
            continue
        nums = [x for x in (_number(v) for v in frame[c].tolist()) if x is not None]
        if nums and all(abs(x) <= 1 for x in nums) and any(x != 0 for x in nums):
            bad.append(label)
    return bad


#: Python's spelling of a boolean or a missing value, which a table shows as yes / no / blank.
PYTHON_LITERALS = frozenset({"True", "False", "None", "nan", "NaN"})


def table_problems(frame, caption: str = "", literals: bool = True) -> list[str]:
    """Every label problem of a table: its fraction "(%)" columns, the raw names in its caption,
    column labels and text cells, and (``literals``) cells written as Python literals -- a table
    :func:`replication.publish.book.table` shows reads "True"/"False"/"None" as yes/no/blank itself, so
    only data tables (``book.labelled``, shown as written) need that check."""
    out = [f"column {c!r} is headed (%) but holds fractions (all values <= 1): show percentages"
           for c in fraction_columns(frame)]
    texts = [("caption", caption), *(("column label", str(c)) for c in frame.columns)]
    texts += [("index", str(v)) for v in frame.index if isinstance(v, str)]
    for c in frame.columns:
        texts += [(f"cell of {c!r}", v) for v in frame[c].tolist() if isinstance(v, str)]
    shown = sorted({v for where, v in texts if where.startswith("cell") and str(v).strip() in PYTHON_LITERALS})
    if literals and shown:
        out.append(f"cells show Python literals {shown}: write yes / no, or leave the cell blank")
    found: dict[str, dict[str, str]] = {}  # where -> {name: first text it is in}
    for where, text in texts:
        for name in raw_names(text):
            found.setdefault(where, {}).setdefault(name, str(text)[:80])
    for where, names in found.items():
        out.append(f"{where} shows raw names {sorted(names)}: use the reader's words "
                   f"(e.g. in {next(iter(names.values()))!r})")
    return out
