"""The sensitivity table typed (:func:`replication.study.sensitivity.sensitivity`): one row per
rerun with one open choice changed, and the table of them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from ._read import _Fields, _build, _raw, _value


# --- the sensitivity table ------------------------------------------------------------------------
@dataclass(frozen=True)
class SensitivityRow(_Fields):
    """One rerun of the pipeline with one open choice changed (:func:`replication.study.sensitivity.sensitivity`)."""

    choice: str = _value()
    """the open choice (a config field, or a joint sweep's name); ``defaults`` for the base row"""
    value: Any = _value()
    """its value in this row, as text (``-`` for the defaults)"""
    overrides: Mapping = _raw()
    """the dotted config fields this rerun sets, with their values"""
    verdicts: Mapping = _raw()
    """claim id -> verdict (the scorecard's rules)"""
    exp1_border_true_cm: float | None = _value()
    """the Exp. 1 border, true distance, mean over seeds (cm; None: no border)"""
    exp2_reach_percent: Mapping = _raw()
    """distance label ("13") -> Exp. 2 (walking blocked) % reach attempts"""
    walking_enabled_success_percent: tuple = _value()
    """per distance: walking-enabled success (< tolerance), %"""
    walking_enabled_success_le_percent: tuple = _value()
    """per distance: walking-enabled success (<= tolerance), %"""
    walking_enabled_error_cm: tuple = _value()
    """per distance: mean walking-enabled hand error (cm)"""
    steps_correct_percent: tuple = _value()
    """per distance: % trials with the steps the distance needs"""
    exp1_reach_percent: tuple = _value()
    """per distance: Exp. 1 % reach attempts"""

    @property
    def is_defaults(self) -> bool:
        """the base row: every choice at its default"""
        return self.choice == "defaults"

    @property
    def distances_cm(self) -> list[float]:
        """the test distances, from the row's Exp. 2 labels"""
        return [float(k) for k in self.exp2_reach_percent]


@dataclass(frozen=True)
class SensitivityTable(_Fields):
    """The sensitivity runs: the defaults' row first, then one row per changed choice."""

    claims: tuple = _value()
    """the claim ids the table judges"""
    claim_labels: Mapping = _raw()
    """claim id -> short label"""
    rows: tuple = field(default=(), metadata={"kind": "rows"})
    """the rows (:class:`SensitivityRow`), the defaults' first"""

    @classmethod
    def from_dict(cls, d: Mapping) -> "SensitivityTable":
        rows = tuple(as_row(r) for r in d["rows"])
        return cls(claims=tuple(d.get("claims", ())), claim_labels=d.get("claim_labels"), rows=rows)

    @property
    def defaults(self) -> SensitivityRow:
        """the base row"""
        return self.rows[0]

    @property
    def changes(self) -> tuple:
        """every row but the defaults'"""
        return self.rows[1:]

    def moved(self, row: SensitivityRow, claims=None) -> list[str]:
        """The claims (of ``claims``, default every claim) whose verdict in ``row`` differs from the defaults'."""
        base = self.defaults.verdicts
        return [c for c in (self.claims if claims is None else claims) if row.verdicts[c] != base[c]]


def as_row(row) -> SensitivityRow:
    """A :class:`SensitivityRow` from a table row's dictionary (or the view itself)."""
    return row if isinstance(row, SensitivityRow) else _build(SensitivityRow, row, "rows[]", True, None)


def as_table(table) -> SensitivityTable:
    """A :class:`SensitivityTable` from the table's dictionary (or the view itself)."""
    return table if isinstance(table, SensitivityTable) else SensitivityTable.from_dict(table)

