"""The rules of an infant trials file that its Table Schema cannot say, one function each.

:func:`replication.infants.data.parse_csv` applies them: the file's layout (the leading comment
block, a comma-separated header with unique names and every required column) and the rules across
columns and rows (Study 2's age group, each study's design distances, contact implies a reach, a
reason for each exclusion, printable infant ids, groups constant per infant), then the split into
the analysed coder's rows and a second coder's (inter-rater reliability).  Every error names the
file, the row and the column (:class:`~replication.infants.checks.InfantDataError`).
"""
from __future__ import annotations

import csv
import io
from typing import NamedTuple

import numpy as np

from .checks import InfantDataError, cohen_kappa


#: The coded behaviours of a trial (0/1 columns), in the order reliability reports them.
BEHAVIOURS = ("reached", "contact", "leaned")


class Trial(NamedTuple):
    """One validated data row, before the analysed/second coder split."""

    values: dict  # the row's values as the Table Schema typed them
    behaviours: dict  # reached, contact, leaned as 0/1
    optional: dict  # communicated (-1 absent), age_days, walking_experience_weeks (NaN absent)
    excluded: int
    coder: str
    key: tuple  # (study, infant_id, distance_cm, trial_index, coder_id)
    distance_cm: float
    study: int


def leading_comments(lines: list[str]) -> list[str]:
    """The text of the file's leading '#' comment block (a later '#' is data)."""
    comments = []
    for ln in lines:
        if not ln.startswith("#"):
            break
        comments.append(ln[1:].strip())
    return comments


def read_header(lines: list[str], n_lead: int, path: str, required: list[str]) -> list[str]:
    try:
        header = next(csv.reader(io.StringIO("\n".join(lines[n_lead:n_lead + 1]))))
    except StopIteration:
        raise InfantDataError(f"{path}: the file has no header row; expected columns {required}") from None
    return [h.strip() for h in header]


def header_of(lines: list[str], path: str, required: list[str]) -> tuple[list[str], list[str], int]:
    """The leading comments, the header (checked: comma-separated, unique names, every required
    column) and its row number."""
    comments = leading_comments(lines)
    header = read_header(lines, len(comments), path, required)
    hrow = len(comments) + 1
    check_separator(header, f"{path}, row {hrow}")
    check_unique_names(header, f"{path}, row {hrow}")
    check_required(header, f"{path}, row {hrow}", required)
    return comments, header, hrow


def check_separator(header: list[str], where: str) -> None:
    if len(header) == 1 and (";" in header[0] or "\t" in header[0]):
        sep = "semicolons" if ";" in header[0] else "tabs"
        raise InfantDataError(f"{where}: the header is separated by {sep}; the schema needs "
                              "commas (save as 'CSV (comma delimited)')")


def check_unique_names(header: list[str], where: str) -> None:
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise InfantDataError(f"{where}: duplicate column name(s) {dup}")


def check_required(header: list[str], where: str, required: list[str]) -> None:
    missing = [n for n in required if n not in header]
    if missing:
        raise InfantDataError(f"{where} (the header): missing column(s) {missing}; the schema needs {required} "
                              f"(data/infants/trials.schema.json)")


def check_age_group(where: str, study: int, v: dict) -> None:
    if study == 2 and v["age_group"] != "12m":
        raise InfantDataError(f"{where}, column 'age_group': Study 2 infants are 12-month-olds, got "
                              f"{v['age_group']!r}")


def check_design_distance(where: str, study: int, dist: float, design: dict) -> None:
    if dist not in design[study]:
        raise InfantDataError(f"{where}, column 'distance_cm': distance {dist:g} cm is not in Study "
                              f"{study}'s design {sorted(design[study])} cm")


def check_contact_implies_reach(where: str, b: dict) -> None:
    if b["contact"] and not b["reached"]:
        raise InfantDataError(f"{where}, column 'contact': contact = 1 with reached = 0 (contact "
                              "implies a reach)")


def check_exclusion_reason(where: str, excluded: int, v: dict) -> None:
    if excluded and not v.get("exclusion_reason"):
        raise InfantDataError(f"{where}, column 'exclusion_reason': an excluded row needs a reason")


def check_infant_id(where: str, iid: str) -> None:
    if iid != iid.strip() or not iid.isprintable() or iid.startswith("#"):
        raise InfantDataError(f"{where}, column 'infant_id': {iid!r} holds invisible characters, edge "
                              "spaces or a leading '#' (a stray comment line?); fix or remove the row")


def check_constant_groups(where: str, r: int, study: int, v: dict, seen: dict) -> None:
    """An infant's age and walking group are the same on every row (``seen``: first row's groups)."""
    ident = (study, v["infant_id"])
    a = (v["age_group"], v["walking_group"])
    if ident in seen and seen[ident][0] != a:
        raise InfantDataError(f"{where}, columns 'age_group'/'walking_group': infant {ident[1]} of "
                              f"Study {study} is {a} here but {seen[ident][0]} at row {seen[ident][1]}; "
                              "an infant's groups must be constant")
    seen.setdefault(ident, (a, r))


def optional_values(v: dict) -> dict:
    """The optional columns as numbers, absent ones marked (-1 for communicated, NaN otherwise)."""
    return {"communicated": -1 if v.get("communicated") is None else int(v["communicated"]),
            "age_days": np.nan if v.get("age_days") is None else int(v["age_days"]),
            "walking_experience_weeks": np.nan if v.get("walking_experience_weeks") is None
            else float(v["walking_experience_weeks"])}


def trial(r: int, v: dict, path: str, design: dict, absent: dict, seen: dict) -> Trial:
    """One data row checked by every rule across columns and rows (errors name file, row, column)."""
    where = f"{path}, row {r}"
    study, dist = v["study"], float(v["distance_cm"])
    check_age_group(where, study, v)
    check_design_distance(where, study, dist, design)
    b = {col: int(v[col]) for col in BEHAVIOURS}
    check_contact_implies_reach(where, b)
    opt = optional_values(v)
    excluded = int(v["excluded"]) if v.get("excluded") is not None else int(absent["excluded"])
    check_exclusion_reason(where, excluded, v)
    check_infant_id(where, v["infant_id"])
    row_coder = v.get("coder_id") or absent["coder_id"]
    key = (study, v["infant_id"], dist, int(v["trial_index"]), row_coder)
    check_constant_groups(where, r, study, v, seen)
    return Trial(v, b, opt, excluded, row_coder, key, dist, study)


def analysed_columns(trials: list[Trial], analysed: str, names: list[str], extra: list[str]):
    """The analysed coder's rows, exclusions left out, as columns; the other coders' rows as
    ``(key without coder, behaviours)``; and the number of excluded rows."""
    cols = {n: [] for n in names + extra}
    second, n_excluded = [], 0
    for t in trials:
        if t.coder != analysed:
            second.append((t.key[:4], t.behaviours))
            continue
        if t.excluded:
            n_excluded += 1
            continue
        v = t.values
        for col in BEHAVIOURS:
            cols[col].append(t.behaviours[col])
        for col, val in t.optional.items():
            cols[col].append(val)
        cols["excluded"].append(0)
        cols["exclusion_reason"].append("")
        cols["coder_id"].append(t.coder)
        cols["infant_id"].append(v["infant_id"])
        cols["study"].append(t.study)
        cols["age_group"].append(v["age_group"])
        cols["walking_group"].append(v["walking_group"])
        cols["distance_cm"].append(t.distance_cm)
        cols["trial_index"].append(int(v["trial_index"]))
        for col in extra:
            cols[col].append("" if v[col] is None else v[col])
    return cols, second, n_excluded


def reliability(cols: dict, second: list) -> dict:
    """Cohen's kappa per behaviour over the trials both the analysed and a second coder coded."""
    primary = {(st, i, d, t): (rr, cc, ll) for st, i, d, t, rr, cc, ll in zip(
        cols["study"], cols["infant_id"], cols["distance_cm"], cols["trial_index"],
        cols["reached"], cols["contact"], cols["leaned"])}
    pairs = [(primary[k], tuple(b2[c] for c in BEHAVIOURS)) for k, b2 in second if k in primary]
    reliability = {"n_double_coded": len(pairs)}
    for j, col in enumerate(BEHAVIOURS):
        reliability[f"kappa_{col}"] = cohen_kappa([p[0][j] for p in pairs], [p[1][j] for p in pairs])
    return reliability


def loader_notes(coders: list, coder: str | None, analysed: str, n_excluded: int, extra: list, second: list) -> list[str]:
    """What the loader did that a reader must know (:attr:`InfantData.notes`)."""
    notes = []
    if len(coders) > 1 or coder is not None:
        notes.append(f"analysed coder: {analysed!r} (of {coders}; choose with --coder)")
    if n_excluded:
        notes.append(f"{n_excluded} excluded row(s) left out (column 'excluded')")
    if extra:
        notes.append(f"extra column(s) kept, not analysed: {extra}")
    if second:
        notes.append(f"{len(second)} second-coder row(s) used for inter-rater reliability only")
    return notes
