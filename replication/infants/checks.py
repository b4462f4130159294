"""Row-level checks of an infant trials file: the Table Schema (validated with ``frictionless``;
the first error names file, row and column), the analysed coder, and the agreement of two coders.
"""
from __future__ import annotations

import numpy as np


def file_signature(p):
    """What identifies a file or folder's content cheaply: path, size and mtime (of its study files)."""
    from pathlib import Path

    p = Path(p)
    files = [p / f"study{s}.csv" for s in (1, 2)] if p.is_dir() else [p]
    out = [str(p.resolve())]
    for f in files:
        try:
            st = f.stat()
            out.append((f.name, st.st_size, st.st_mtime_ns, st.st_ino))
        except OSError:
            out.append((f.name, None))
    return tuple(out)


class InfantDataError(ValueError):
    """A data file that does not follow the schema (the message names file, row and problem)."""


def describe_error(e, where: str, key: list[str]) -> str:
    """One frictionless error as ``FILE, row R, column 'C': <frictionless title and note>``
    (a duplicate trial names the key's columns)."""
    field_name = getattr(e, "field_name", None)
    if e.type == "primary-key":
        return f"{where}, columns {'/'.join(repr(k) for k in key)} (the trial key): {e.message}"
    if not field_name:
        return f"{where}: {e.message}"
    if e.type in ("missing-cell", "extra-cell"):
        return f"{where}, column '{field_name}': {e.message}"
    note = f": {e.note}" if e.note else ""
    return f"{where}, column '{field_name}': {e.title.lower()} in cell {e.cell!r}{note}"


def schema_rows(text: str, header: list[str], header_row: int, ts: dict, path: str):
    """Validate the table against the Table Schema with ``frictionless`` and return
    ``[(row number, typed values), ...]``; the first error is raised naming file, row and field."""
    spec = {f["name"]: f for f in ts["fields"]}
    fields = [spec.get(h, {"name": h, "type": "string"}) for h in header]  # extra columns: text
    descriptor = {"fields": fields, "missingValues": ts.get("missingValues", [""]),
                  "primaryKey": [k for k in ts["primaryKey"] if k in header]}
    if descriptor["missingValues"] == [""]:  # a canonical file: linear time, same rows (see .fastrows)
        from .fastrows import canonical_rows

        fast = canonical_rows(text, header, header_row, fields, descriptor["primaryKey"])
        if fast is not None:
            return fast
    import frictionless as fl

    resource = fl.Resource(text.encode("utf-8"), format="csv", schema=fl.Schema.from_descriptor(descriptor),
                           dialect=fl.Dialect.from_descriptor({"headerRows": [header_row]}))
    errors, rows = [], []
    with resource:
        for e in resource.header.errors:
            errors.append(f"{path}, row {header_row}: {e.message}")
        for row in resource.row_stream:
            if any(e.type == "blank-row" for e in row.errors):  # a spreadsheet's empty line: no trial
                continue
            # A row's shape first (a missing or extra cell explains the cell errors after it).
            for e in sorted(row.errors, key=lambda e: e.type not in ("missing-cell", "extra-cell")):
                errors.append(describe_error(e, f"{path}, row {row.row_number}", descriptor["primaryKey"]))
            rows.append((row.row_number, row.to_dict()))
    if errors:
        more = f" ({len(errors) - 1} more error(s); `frictionless validate` lists them all)" if len(errors) > 1 else ""
        raise InfantDataError(errors[0] + more)
    return rows


def choose_coder(coders: list, coder: str | None, path: str, default: str) -> str:
    """The coder whose rows are analysed (see :func:`parse_csv`); an error names the file's coders."""
    if coder is not None:
        if coder not in coders:
            raise InfantDataError(f"{path}: --coder {coder!r} coded no row; the file's coders are {coders}")
        return coder
    if default in coders:
        return default
    if len(coders) == 1:
        return coders[0]
    raise InfantDataError(f"{path}: several coders {coders} and none is {default!r} (the default); "
                          "choose the analysed one with --coder ID")


def cohen_kappa(a, b) -> float:
    """Cohen's kappa of two binary codings of the same trials (NaN if undefined)."""
    a, b = np.asarray(a, int), np.asarray(b, int)
    if len(a) == 0:
        return float("nan")
    po = float(np.mean(a == b))
    pe = float(np.mean(a) * np.mean(b) + (1 - np.mean(a)) * (1 - np.mean(b)))
    return float("nan") if pe == 1 else (po - pe) / (1 - pe)
