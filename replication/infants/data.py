"""Claims, schema, loaders and the data-source setting for the infant studies.

No trial-level infant data are published.  The book runs on *reconstructed* data
(:mod:`replication.infants.reconstruct`), labelled so in every file name, header, table and
caption, unless the user points it at real data in the same schema: set the environment variable
``REPLICATION_INFANT_DATA`` to a CSV file, or to a folder holding ``study1.csv`` and
``study2.csv``, and every infant chapter reruns on it.
"""
from __future__ import annotations

import csv
import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .checks import InfantDataError, choose_coder, cohen_kappa, file_signature, schema_rows  # noqa: F401 (re-exported)

DATA_DIR = Path(__file__).resolve().parent.parent.parent / "data" / "infants"
RECONSTRUCTED_LABEL = "Reconstructed — not the authors' data"
ENV_VAR = "REPLICATION_INFANT_DATA"
MAX_FILE_BYTES = 1_000_000_000  # the loader holds the file's text and its columns in memory


def is_reconstructed(provenance: str) -> bool:
    """Whether a provenance (a data file's header comment) marks the reconstructed, not the
    authors', data -- the one check every table, caption and rule uses."""
    return provenance.startswith("Reconstructed")


def provenance_label(provenance: str) -> str:
    """The label every table and caption carries: the reconstruction notice, or the user's file."""
    return RECONSTRUCTED_LABEL if is_reconstructed(provenance) else provenance


def claims_document() -> dict:
    """``data/infants/claims.json``: claims, the pre-registration of each effect claim, alpha."""
    return json.loads((DATA_DIR / "claims.json").read_text())


def unreachable_beyond_cm() -> float:
    """The infants' reach border (cm): beyond it a seated infant cannot touch the ball even leaning
    (OPEN, ours: ``claims.json``'s ``unreachable_beyond_cm``) -- the one source of the claims' far
    distances, the reconstruction's boundary and the border the figures draw and scale by."""
    return float(claims_document()["unreachable_beyond_cm"])


def claims() -> list[dict]:
    return claims_document()["claims"]


def table_schema() -> dict:
    """``data/infants/trials.schema.json``: the Frictionless Table Schema of the trial files -- the
    one source of the column rules (names, types, allowed values, requirements, primary key)."""
    return json.loads((DATA_DIR / "trials.schema.json").read_text())


def package_descriptor() -> dict:
    """``data/infants/datapackage.json``: the Data Package (resources, licence, provenance, and the
    rules across rows that a Table Schema cannot state: ``x-design-distances-cm``, ...)."""
    return json.loads((DATA_DIR / "datapackage.json").read_text())


def design_distances_cm() -> dict[int, set[float]]:
    """Each study's design distances (cm), from the Data Package."""
    return {int(k): set(map(float, v)) for k, v in package_descriptor()["x-design-distances-cm"].items()}


@dataclass
class InfantData:
    """Trial-level rows as column arrays (primary coder, exclusions removed), with provenance.

    ``notes`` says what the loader did that a reader must know (rows excluded, extra columns
    kept, the analysed coder, second-coder rows set aside); ``reliability`` holds Cohen's kappa
    per coded behaviour when a second coder's rows are present.
    """

    columns: dict[str, np.ndarray]
    provenance: str
    path: Path | None
    notes: list = field(default_factory=list)
    reliability: dict | None = None
    coder: str | None = None  # the analysed coder_id
    coders: list = field(default_factory=list)  # every coder_id in the file, in order
    n_excluded: int = 0  # rows left out by the 'excluded' column

    def __len__(self) -> int:
        return len(self.columns["infant_id"])

    def __getitem__(self, key):
        return self.columns[key]

    def to_frame(self):
        import pandas as pd

        return pd.DataFrame(self.columns)

    def where(self, mask) -> "InfantData":
        return InfantData({k: v[mask] for k, v in self.columns.items()}, self.provenance, self.path,
                          list(self.notes), self.reliability, self.coder, list(self.coders), self.n_excluded)

    @property
    def is_reconstructed(self) -> bool:
        return is_reconstructed(self.provenance)


#: The coded behaviours of a trial (0/1 columns), in the order reliability reports them.
BEHAVIOURS = ("reached", "contact", "leaned")


class _Trial(NamedTuple):
    """One validated data row, before the analysed/second coder split."""

    values: dict  # the row's values as the Table Schema typed them
    behaviours: dict  # reached, contact, leaned as 0/1
    optional: dict  # communicated (-1 absent), age_days, walking_experience_weeks (NaN absent)
    excluded: int
    coder: str
    key: tuple  # (study, infant_id, distance_cm, trial_index, coder_id)
    distance_cm: float
    study: int


def _leading_comments(lines: list[str]) -> list[str]:
    """The text of the file's leading '#' comment block (a later '#' is data)."""
    comments = []
    for ln in lines:
        if not ln.startswith("#"):
            break
        comments.append(ln[1:].strip())
    return comments


def _read_header(lines: list[str], n_lead: int, path: str, required: list[str]) -> list[str]:
    try:
        header = next(csv.reader(io.StringIO("\n".join(lines[n_lead:n_lead + 1]))))
    except StopIteration:
        raise InfantDataError(f"{path}: the file has no header row; expected columns {required}") from None
    return [h.strip() for h in header]


def _header(lines: list[str], path: str, required: list[str]) -> tuple[list[str], list[str], int]:
    """The leading comments, the header (checked: comma-separated, unique names, every required
    column) and its row number."""
    comments = _leading_comments(lines)
    header = _read_header(lines, len(comments), path, required)
    hrow = len(comments) + 1
    _check_separator(header, f"{path}, row {hrow}")
    _check_unique_names(header, f"{path}, row {hrow}")
    _check_required(header, f"{path}, row {hrow}", required)
    return comments, header, hrow


def _check_separator(header: list[str], where: str) -> None:
    if len(header) == 1 and (";" in header[0] or "\t" in header[0]):
        sep = "semicolons" if ";" in header[0] else "tabs"
        raise InfantDataError(f"{where}: the header is separated by {sep}; the schema needs "
                              "commas (save as 'CSV (comma delimited)')")


def _check_unique_names(header: list[str], where: str) -> None:
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise InfantDataError(f"{where}: duplicate column name(s) {dup}")


def _check_required(header: list[str], where: str, required: list[str]) -> None:
    missing = [n for n in required if n not in header]
    if missing:
        raise InfantDataError(f"{where} (the header): missing column(s) {missing}; the schema needs {required} "
                              f"(data/infants/trials.schema.json)")


def _check_age_group(where: str, study: int, v: dict) -> None:
    if study == 2 and v["age_group"] != "12m":
        raise InfantDataError(f"{where}, column 'age_group': Study 2 infants are 12-month-olds, got "
                              f"{v['age_group']!r}")


def _check_design_distance(where: str, study: int, dist: float, design: dict) -> None:
    if dist not in design[study]:
        raise InfantDataError(f"{where}, column 'distance_cm': distance {dist:g} cm is not in Study "
                              f"{study}'s design {sorted(design[study])} cm")


def _check_contact_implies_reach(where: str, b: dict) -> None:
    if b["contact"] and not b["reached"]:
        raise InfantDataError(f"{where}, column 'contact': contact = 1 with reached = 0 (contact "
                              "implies a reach)")


def _check_exclusion_reason(where: str, excluded: int, v: dict) -> None:
    if excluded and not v.get("exclusion_reason"):
        raise InfantDataError(f"{where}, column 'exclusion_reason': an excluded row needs a reason")


def _check_infant_id(where: str, iid: str) -> None:
    if iid != iid.strip() or not iid.isprintable() or iid.startswith("#"):
        raise InfantDataError(f"{where}, column 'infant_id': {iid!r} holds invisible characters, edge "
                              "spaces or a leading '#' (a stray comment line?); fix or remove the row")


def _check_constant_groups(where: str, r: int, study: int, v: dict, seen: dict) -> None:
    """An infant's age and walking group are the same on every row (``seen``: first row's groups)."""
    ident = (study, v["infant_id"])
    a = (v["age_group"], v["walking_group"])
    if ident in seen and seen[ident][0] != a:
        raise InfantDataError(f"{where}, columns 'age_group'/'walking_group': infant {ident[1]} of "
                              f"Study {study} is {a} here but {seen[ident][0]} at row {seen[ident][1]}; "
                              "an infant's groups must be constant")
    seen.setdefault(ident, (a, r))


def _optional(v: dict) -> dict:
    """The optional columns as numbers, absent ones marked (-1 for communicated, NaN otherwise)."""
    return {"communicated": -1 if v.get("communicated") is None else int(v["communicated"]),
            "age_days": np.nan if v.get("age_days") is None else int(v["age_days"]),
            "walking_experience_weeks": np.nan if v.get("walking_experience_weeks") is None
            else float(v["walking_experience_weeks"])}


def _trial(r: int, v: dict, path: str, design: dict, absent: dict, seen: dict) -> _Trial:
    """One data row checked by every rule across columns and rows (errors name file, row, column)."""
    where = f"{path}, row {r}"
    study, dist = v["study"], float(v["distance_cm"])
    _check_age_group(where, study, v)
    _check_design_distance(where, study, dist, design)
    b = {col: int(v[col]) for col in BEHAVIOURS}
    _check_contact_implies_reach(where, b)
    opt = _optional(v)
    excluded = int(v["excluded"]) if v.get("excluded") is not None else int(absent["excluded"])
    _check_exclusion_reason(where, excluded, v)
    _check_infant_id(where, v["infant_id"])
    row_coder = v.get("coder_id") or absent["coder_id"]
    key = (study, v["infant_id"], dist, int(v["trial_index"]), row_coder)
    _check_constant_groups(where, r, study, v, seen)
    return _Trial(v, b, opt, excluded, row_coder, key, dist, study)


def _analysed_columns(trials: list[_Trial], analysed: str, names: list[str], extra: list[str]):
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


def _reliability(cols: dict, second: list) -> dict:
    """Cohen's kappa per behaviour over the trials both the analysed and a second coder coded."""
    primary = {(st, i, d, t): (rr, cc, ll) for st, i, d, t, rr, cc, ll in zip(
        cols["study"], cols["infant_id"], cols["distance_cm"], cols["trial_index"],
        cols["reached"], cols["contact"], cols["leaned"])}
    pairs = [(primary[k], tuple(b2[c] for c in BEHAVIOURS)) for k, b2 in second if k in primary]
    reliability = {"n_double_coded": len(pairs)}
    for j, col in enumerate(BEHAVIOURS):
        reliability[f"kappa_{col}"] = cohen_kappa([p[0][j] for p in pairs], [p[1][j] for p in pairs])
    return reliability


def _notes(coders: list, coder: str | None, analysed: str, n_excluded: int, extra: list, second: list) -> list[str]:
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


def parse_csv(text: str, path: str, provenance: str | None = None, coder: str | None = None) -> InfantData:
    """Parse and validate CSV text; errors name the file, row and column.

    The column rules come from the Table Schema (:func:`table_schema`), checked by ``frictionless``;
    this function adds only what a Table Schema cannot say: the file's layout (comment block,
    separator), the rules across rows (design distances per study, Study 2's age group, groups
    constant per infant, contact implies a reach, a reason for each exclusion) and the
    analysed/second coder split.  Each rule is one ``_check_*`` function.  Rows are numbered as a
    spreadsheet shows them (line 1 = row 1).

    ``coder``: the ``coder_id`` whose rows are analysed; the other coders' rows give inter-rater
    reliability only.  Default (:func:`choose_coder`): the schema's value when the column is
    absent ("1") if any row has it, else the only coder in the file; a file with several coders
    and none of them "1" needs ``coder`` (an error names the coders).
    """
    ts = table_schema()
    spec = {f["name"]: f for f in ts["fields"]}
    names = [f["name"] for f in ts["fields"]]
    required = [f["name"] for f in ts["fields"] if f.get("constraints", {}).get("required")]
    if text.startswith("\ufeff"):
        text = text[1:]  # Excel's "CSV UTF-8" byte-order mark
    lines = text.splitlines()
    header_comments, header, hrow = _header(lines, path, required)
    extra = [h for h in header if h not in spec]
    design = design_distances_cm()
    absent = {n: spec[n].get("x-default-when-absent") for n in names}
    seen = {}  # (study, infant_id) -> (groups, first row): the groups-constant rule
    trials = [_trial(r, v, path, design, absent, seen)
              for r, v in schema_rows("\n".join(lines), header, hrow, ts, path)]
    coders = list(dict.fromkeys(t.coder for t in trials))
    analysed = choose_coder(coders, coder, path, absent["coder_id"])
    cols, second, n_excluded = _analysed_columns(trials, analysed, names, extra)
    if not cols["infant_id"]:
        raise InfantDataError(f"{path}: no data rows (after {n_excluded} excluded)")
    if provenance is None:
        provenance = next((h for h in header_comments if is_reconstructed(h)),
                          f"User-supplied data: {path}")
    notes = _notes(coders, coder, analysed, n_excluded, extra, second)
    reliability = _reliability(cols, second) if second else None
    arrays = {k: np.asarray(vv) for k, vv in cols.items()}
    return InfantData(arrays, provenance, Path(path), notes, reliability, analysed, coders, n_excluded)


def load_trials(path, coder: str | None = None) -> InfantData:
    path = Path(path)
    if not path.exists():
        raise InfantDataError(f"{path}: no such file; set {ENV_VAR} to an existing CSV or folder")
    if path.is_dir():
        raise InfantDataError(f"{path}: is a folder; give a CSV file (or a folder with study1.csv / "
                              "study2.csv where a folder is accepted)")
    if not path.is_file():  # a FIFO or device: reading it could block for ever
        raise InfantDataError(f"{path}: not a regular file (a FIFO, socket or device); give a CSV file")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise InfantDataError(f"{path}: {size:,} bytes; an infant trials file is at most {MAX_FILE_BYTES:,} "
                              "bytes (about 20 million trials): split it by study")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InfantDataError(f"{path}: not UTF-8 text (byte {exc.start}); save it as 'CSV UTF-8'") from None
    except OSError as exc:
        raise InfantDataError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return parse_csv(text, str(path), coder=coder)


def reconstructed_path(study: int) -> Path:
    return DATA_DIR / f"study{study}_reconstructed_not_authors_data.csv"


def load_study(study: int) -> InfantData:
    """Study 1 or 2: the user's data if ``REPLICATION_INFANT_DATA`` is set, else the reconstruction."""
    user = os.environ.get(ENV_VAR)
    if user:
        sel = load_path(user)[study]  # provenance: the file's own "Reconstructed" header, else user-supplied
        if sel is None:
            raise InfantDataError(f"{user}: no rows with study = {study} (the book's chapters need both "
                                  "studies; `python -m replication infants analyse` takes either)")
        return sel
    p = reconstructed_path(study)
    if not p.exists():
        raise InfantDataError(f"{p} is missing: regenerate it with `python -m replication infants`")
    return load_trials(p)


_LOADED: dict = {}


def load_path(path, coder: str | None = None) -> dict:
    """A lab's file or folder as ``{1: InfantData | None, 2: InfantData | None}``.

    A file may hold either study or both; a folder holds ``study1.csv`` and/or ``study2.csv``.
    A study with no rows is ``None`` (its claims are then untestable, not an error).  The last
    loaded file is kept (keyed by path, size and modification time), so the command line's check
    before any work and the analyses after it read a large file once.
    """
    p = Path(path)
    if p.exists():
        key = (file_signature(p), coder)
        if key not in _LOADED:
            _LOADED.clear()
            _LOADED[key] = _load_path(p, coder)
        hit = _LOADED[key]
        return {s: (None if d is None else d.where(np.ones(len(d), bool))) for s, d in hit.items()}
    return _load_path(p, coder)


def _load_path(p: Path, coder: str | None) -> dict:
    if not p.exists():
        raise InfantDataError(f"{p}: no such file or folder; give a CSV in the schema of "
                              "data/infants/trials.schema.json, or a folder with study1.csv / study2.csv")
    if p.is_dir():
        out = {}
        for s in (1, 2):
            f = p / f"study{s}.csv"
            out[s] = None
            if f.exists():
                d = load_trials(f, coder)
                other = d["study"] != s
                if np.any(other):
                    raise InfantDataError(f"{f}: {int(other.sum())} row(s) have study != {s} (first at "
                                          f"data row {int(np.argmax(other)) + 1}); a per-study file holds one study")
                out[s] = d
        if out[1] is None and out[2] is None:
            raise InfantDataError(f"{p}: the folder has neither study1.csv nor study2.csv")
        return out
    d = load_trials(p, coder)
    out = {}
    for s in (1, 2):
        if not np.any(d["study"] == s):
            out[s] = None
            continue
        out[s] = d.where(d["study"] == s)
    return out
