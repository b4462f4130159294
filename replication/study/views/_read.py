"""How a view's field is read from the results file's dictionary: the field declarations
(numbers over seeds or distances, plain values, raw blocks, summaries) and the one reader that
builds a frozen dataclass from them, key for key (:func:`_build`), and writes it back (:func:`_dump`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from ...core.io import nan_to_none


class ViewError(ValueError):
    """A results dictionary the view cannot read (the message names the key and the fix)."""


class NoSuchField(ViewError, AttributeError):
    """A name a view does not have: a mistyped key (the message lists the view's fields)."""


class _Fields:
    """Base of every view: a name it does not have raises :class:`NoSuchField`, naming its fields
    (an ``AttributeError`` too, so ``getattr(view, name, default)`` still works)."""

    __slots__ = ()

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        fields = ", ".join(f.name for f in dataclasses.fields(self))
        raise NoSuchField(f"{type(self).__name__} has no field {name!r} (a mistyped key?): its fields are {fields}")


# --- how a field is read -----------------------------------------------------------------------
def _numbers(optional: bool = False, nullable: bool = False):
    """A number or a (nested) list of numbers: a read-only numpy array (null -> NaN; ints stay
    ints, booleans booleans); ``nullable``: a null in place of the whole array stays None."""
    return field(metadata={"kind": "numbers", "optional": optional, "nullable": nullable})


def _value(optional: bool = False):
    """A JSON scalar or list of strings, kept as read (lists as tuples)."""
    return field(metadata={"kind": "value", "optional": optional})


def _raw(optional: bool = False):
    """A JSON object the schema leaves open, kept as read (read only by convention)."""
    return field(metadata={"kind": "raw", "optional": optional})


def _summary(over_distance: bool = False):
    return field(metadata={"kind": "summary", "over_distance": over_distance})


def _block(cls):
    return field(metadata={"kind": "block", "cls": cls})


def _blocks(cls, optional: bool = False):
    """A list of objects, each read as ``cls`` (a tuple of views)."""
    return field(metadata={"kind": "blocks", "cls": cls, "optional": optional})


def _block_map(cls):
    """An object whose values are objects read as ``cls``, its keys kept (claim ids, verdicts)."""
    return field(metadata={"kind": "block_map", "cls": cls})


def _array(v) -> np.ndarray:
    if isinstance(v, np.ndarray):
        a = v.copy()
    else:
        flat = _flatten(v) if isinstance(v, list) else [v]
        if flat and all(isinstance(x, bool) for x in flat):
            a = np.asarray(v, bool)
        elif flat and all(isinstance(x, int) and not isinstance(x, bool) for x in flat):
            a = np.asarray(v, int)
        else:
            a = np.asarray(v, float)  # None -> NaN
    a.flags.writeable = False
    return a


def _flatten(v) -> list:
    out = []
    for x in v:
        out += _flatten(x) if isinstance(x, list) else [x]
    return out


def plain(a):
    """An array (or scalar) of the view as the file writes it: Python numbers, NaN as None."""
    if isinstance(a, np.ndarray):
        return nan_to_none(a.tolist())
    if isinstance(a, np.generic):
        return nan_to_none(a.item())
    return nan_to_none(a)


def _build(cls, d, where: str, partial: bool, distances):
    if not isinstance(d, Mapping):
        raise ViewError(f"key {where or '(top level)'}: expected an object, got {type(d).__name__}")
    names = {f.name for f in dataclasses.fields(cls) if "kind" in f.metadata}
    unknown = sorted(set(d) - names)
    if unknown:
        raise ViewError(f"key {where + '.' if where else ''}{unknown[0]}: not read by replication.study.views."
                        f"{cls.__name__}; add the field there (the schema has grown)")
    kw = {}
    for f in dataclasses.fields(cls):
        if "kind" not in f.metadata:
            continue
        path = f"{where}.{f.name}" if where else f.name
        if f.name not in d:
            if partial or f.metadata.get("optional"):
                kw[f.name] = None
                continue
            raise ViewError(f"key {path}: missing (a results file of this schema has it; load the file "
                            "with replication.study.results.load_results, which validates it)")
        v, kind = d[f.name], f.metadata["kind"]
        if kind == "numbers":
            kw[f.name] = None if v is None and f.metadata["nullable"] else _array(v)
        elif kind == "value":
            kw[f.name] = tuple(v) if isinstance(v, list) else v
        elif kind == "raw":
            kw[f.name] = v
        elif kind == "summary":
            kw[f.name] = Summary.from_dict(v, path, partial, distances if f.metadata["over_distance"] else None)
        elif kind == "blocks":
            if not isinstance(v, list):
                raise ViewError(f"key {path}: expected a list, got {type(v).__name__}")
            kw[f.name] = tuple(_build(f.metadata["cls"], x, f"{path}[{i}]", partial, distances) for i, x in enumerate(v))
        elif kind == "block_map":
            if not isinstance(v, Mapping):
                raise ViewError(f"key {path}: expected an object, got {type(v).__name__}")
            kw[f.name] = MappingProxyType({k: _build(f.metadata["cls"], x, f"{path}.{k}", partial, distances)
                                           for k, x in v.items()})
        else:
            kw[f.name] = _build(f.metadata["cls"], v, path, partial, distances)
    return cls(**kw)


def _dump(obj) -> dict:
    out = {}
    for f in dataclasses.fields(obj):
        if "kind" not in f.metadata:
            continue
        v = getattr(obj, f.name)
        if v is None and f.metadata.get("optional"):
            continue
        kind = f.metadata["kind"]
        if kind == "numbers":
            out[f.name] = plain(v)
        elif kind == "value":
            out[f.name] = list(v) if isinstance(v, tuple) else v
        elif kind == "raw":
            out[f.name] = v
        elif kind == "blocks":
            out[f.name] = [_dump(x) for x in v]
        elif kind == "block_map":
            out[f.name] = {k: _dump(x) for k, x in v.items()}
        else:
            out[f.name] = None if v is None else _dump(v)
    return out


def key_paths(cls, prefix: str = "") -> dict[str, bool]:
    """Every key the view reads, dotted, with whether the file must have it (summaries: their four
    keys) -- compared with the schema's keys by a test."""
    out = {}
    for f in dataclasses.fields(cls):
        if "kind" not in f.metadata:
            continue
        path = f"{prefix}{f.name}"
        out[path] = not f.metadata.get("optional")
        if f.metadata["kind"] == "summary":
            out.update({f"{path}.{k}": True for k in Summary.KEYS})
        elif f.metadata["kind"] == "block":
            out.update(key_paths(f.metadata["cls"], path + "."))
        elif f.metadata["kind"] in ("blocks", "block_map"):
            out.update(key_paths(f.metadata["cls"], path + ("[]." if f.metadata["kind"] == "blocks" else ".*.")))
    return out


# --- the summaries ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Summary(_Fields):
    """Per-seed values with their mean and 95 % interval (the schema's ``summary`` and
    ``percent_summary``).  Over distances, the last axis follows ``distances_cm``; :meth:`at`
    takes one distance."""

    per_seed: np.ndarray | None = _numbers()
    """the value of each seed (first axis: ``meta.seeds``)"""
    mean: np.ndarray | None = _numbers()
    """the mean over seeds (for a percentage of trials: the pooled % over seeds x trials)"""
    ci95_low: np.ndarray | None = _numbers()
    """lower end of the 95 % interval (t over seeds; for a percentage, the clustered Wilson interval)"""
    ci95_high: np.ndarray | None = _numbers()
    """upper end of that interval"""
    distances_cm: tuple | None = field(default=None, repr=False, compare=False)
    """the test distances along the last axis (None: not a per-distance summary)"""

    KEYS = ("per_seed", "mean", "ci95_low", "ci95_high")

    @classmethod
    def from_dict(cls, d, where: str = "", partial: bool = False, distances=None) -> "Summary":
        s = _build(cls, d, where, partial, None)
        return dataclasses.replace(s, distances_cm=distances) if distances is not None else s

    @property
    def ci(self) -> tuple:
        """The 95 % interval as (low, high)."""
        return self.ci95_low, self.ci95_high

    def at(self, distance_cm: float) -> "Summary":
        """This summary at one test distance (cm): the same four fields, the distance axis taken."""
        if self.distances_cm is None:
            raise ViewError("this summary is not per distance: .at(distance) needs one over distances_cm")
        j = _index(self.distances_cm, distance_cm)
        return Summary(*(None if a is None else _ro(a[..., j]) for a in (self.per_seed, self.mean,
                                                                        self.ci95_low, self.ci95_high)))

    def to_dict(self) -> dict:
        return _dump(self)


def _ro(a):
    a = np.array(a)
    a.flags.writeable = False
    return a


def _index(distances, distance_cm: float) -> int:
    for j, d in enumerate(distances):
        if abs(float(d) - float(distance_cm)) <= 1e-6:
            return j
    raise ViewError(f"no test distance {distance_cm:g} cm: the run tested "
                    f"{', '.join(f'{float(d):g}' for d in distances)} cm")
