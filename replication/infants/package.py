"""The infant data as a Frictionless Data Package (``data/infants/datapackage.json``).

The package describes both trial files (each with the Table Schema ``trials.schema.json``, its
dialect, sha256 and generating parameters), the claims and the data dictionary, under a licence
and with provenance: "Reconstructed — not the authors' data" is in every resource title.  The
descriptor is hand-edited except for what the reconstruction determines (hash, header row,
generating parameters), which :func:`update_descriptor` rewrites whenever the files are
regenerated.  :func:`validate` runs the ``frictionless`` library's own validation in-process:
the same check as ``frictionless validate data/infants/datapackage.json``.
"""
from __future__ import annotations

import json
from pathlib import Path

from ..core.io import atomic_write_text
from .data import DATA_DIR, package_descriptor

DESCRIPTOR = DATA_DIR / "datapackage.json"


def _header_row(path: Path) -> int:
    """The line number of a trial file's header: after its leading '#' comment block."""
    n = 0
    with open(path, encoding="utf-8-sig") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            n += 1
    return n + 1


def update_descriptor(directory: Path, sums: dict, params: dict) -> Path:
    """Write ``directory/datapackage.json`` from the shipped descriptor with each study resource's
    hash, header row and generating parameters set for the files just written there."""
    directory = Path(directory)
    desc = package_descriptor()
    for res in desc["resources"]:
        if res["name"] in ("study1", "study2"):
            res["hash"] = "sha256:" + sums[res["path"]]
            res["dialect"] = {"headerRows": [_header_row(directory / res["path"])]}
            res["x-generating-parameters"] = json.loads(json.dumps(params))
    out = directory / "datapackage.json"
    atomic_write_text(out, json.dumps(desc, indent=2, ensure_ascii=False) + "\n")
    return out


def validate(descriptor: Path = DESCRIPTOR) -> list[dict]:
    """Every error ``frictionless`` finds in the package: ``{resource, row, field, type, message}``
    (empty when the package is valid)."""
    import frictionless as fl

    remote = [r.get("path") for r in json.loads(Path(descriptor).read_text(encoding="utf-8")).get("resources", [])
              if not isinstance(r.get("path"), str) or "://" in r["path"] or Path(r["path"]).is_absolute()
              or ".." in Path(r["path"]).parts]
    if remote:  # never fetch or read outside the package's folder
        return [{"resource": None, "row": None, "field": None, "type": "resource-path",
                 "message": f"resource path {remote[0]!r} is not a relative path inside the package's folder"}]
    report = fl.Package(str(descriptor)).validate()
    out = []
    for task in report.tasks:
        for e in task.errors:
            out.append({"resource": task.name, "row": getattr(e, "row_number", None),
                        "field": getattr(e, "field_name", None), "type": e.type, "message": e.message})
    out += [{"resource": None, "row": None, "field": None, "type": e.type, "message": e.message}
            for e in report.errors]
    return out
