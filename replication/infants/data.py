"""Claims, schema, loaders and the data-source setting for the infant studies.

No trial-level infant data are published.  The book runs on *reconstructed* data
(:mod:`replication.infants.reconstruct`), labelled so in every file name, header, table and
caption, unless the user points it at real data in the same schema: set the environment variable
``REPLICATION_INFANT_DATA`` to a CSV file, or to a folder holding ``study1.csv`` and
``study2.csv``, and every infant chapter reruns on it.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .checks import InfantDataError, choose_coder, cohen_kappa, file_signature, schema_rows  # noqa: F401 (re-exported)
from . import csv_rules as rules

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


#: A short name a reader can follow from table to table, per effect claim (its id is the key in
#: ``claims.json`` and in the results, shown as code where a page documents those files).
CLAIM_LABELS = {
    "s1_12m_more": "Study 1: 12-month-olds reach more",
    "s1_9m_aligned": "Study 1: 9-month-olds' reaches aligned",
    "s1_12m_persistent": "Study 1: 12-month-olds persist",
    "s2_walkers_more": "Study 2: walkers reach more",
    "s2_first_trial": "Study 2: most reach at the first presentation",
    "s2_nonwalkers_adjust": "Study 2: non-walkers adjust, walkers keep reaching",
}

#: The infant groups in words (the data files' values are the keys).
GROUP_LABELS = {"9m": "9-month-olds", "12m": "12-month-olds", "non_walker": "non-walkers",
                "walker_with_help": "walkers with help", "independent_walker": "independent walkers",
                "walkers": "walkers", "infants": "infants", "unknown": "walking not recorded"}


def claim_label(cid: str) -> str:
    """An effect claim's short name (:data:`CLAIM_LABELS`); another claim's id as it is."""
    return CLAIM_LABELS.get(cid, cid)


def group_label(group: str) -> str:
    """An infant group in words (:data:`GROUP_LABELS`); a lab's own group name as written."""
    return GROUP_LABELS.get(str(group), str(group))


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


def parse_csv(text: str, path: str, provenance: str | None = None, coder: str | None = None) -> InfantData:
    """Parse and validate CSV text; errors name the file, row and column.

    The column rules come from the Table Schema (:func:`table_schema`), checked by ``frictionless``;
    this function adds only what a Table Schema cannot say: the file's layout (comment block,
    separator), the rules across rows (design distances per study, Study 2's age group, groups
    constant per infant, contact implies a reach, a reason for each exclusion) and the
    analysed/second coder split.  Each rule is one function of :mod:`replication.infants.csv_rules`.  Rows are numbered as a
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
    header_comments, header, hrow = rules.header_of(lines, path, required)
    extra = [h for h in header if h not in spec]
    design = design_distances_cm()
    absent = {n: spec[n].get("x-default-when-absent") for n in names}
    seen = {}  # (study, infant_id) -> (groups, first row): the groups-constant rule
    trials = [rules.trial(r, v, path, design, absent, seen)
              for r, v in schema_rows("\n".join(lines), header, hrow, ts, path)]
    coders = list(dict.fromkeys(t.coder for t in trials))
    analysed = choose_coder(coders, coder, path, absent["coder_id"])
    cols, second, n_excluded = rules.analysed_columns(trials, analysed, names, extra)
    if not cols["infant_id"]:
        raise InfantDataError(f"{path}: no data rows (after {n_excluded} excluded)")
    if provenance is None:
        provenance = next((h for h in header_comments if is_reconstructed(h)),
                          f"User-supplied data: {path}")
    notes = rules.loader_notes(coders, coder, analysed, n_excluded, extra, second)
    reliability = rules.reliability(cols, second) if second else None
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
