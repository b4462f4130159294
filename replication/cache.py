"""One cache for every content-hashed intermediate result (robot measurements, trained runs).

:func:`cached_json` is the only way the package caches: the key is a hash of the kind, every part
the value depends on and the package's source; each entry stores its key parts, a schema version
and a checksum of its value, and a corrupt or mismatched entry is reported (naming the file) and
recomputed, never used.  Cache raw measurements only: anything that depends on a setting that is
not in the key (e.g. a success tolerance) is derived after loading.
"""
from __future__ import annotations

import hashlib
import json
import os
import warnings
from pathlib import Path
from typing import Any, Callable

_ROOT = Path(__file__).resolve().parent.parent
ENTRY_SCHEMA = "replication-cache/1"


class CacheWarning(UserWarning):
    """A cache entry was unreadable or did not match its key; it was recomputed."""


def default_cache_dir() -> Path:
    """``$REPLICATION_CACHE`` or ``.cache/`` at the repository root."""
    return Path(os.environ.get("REPLICATION_CACHE", _ROOT / ".cache"))


def cache_path(cache_dir, kind: str, key: str, suffix: str = ".json") -> Path:
    return Path(cache_dir) / kind / f"{key}{suffix}"


def _checksum(value) -> str:
    blob = json.dumps(value, sort_keys=True, allow_nan=False).encode()
    return hashlib.sha256(blob).hexdigest()


def _normalise(parts):
    return json.loads(json.dumps(parts, sort_keys=True, default=str))


_MISSING = object()


def _entry_path(kind: str, key_parts, cache_dir):
    from .io import code_version_hash, content_hash

    parts = _normalise([key_parts, code_version_hash()])
    return cache_path(cache_dir or default_cache_dir(), kind, content_hash(kind, parts)), parts


#: Checks of a kind's cached value beyond its checksum (a checksum can be recomputed by whoever
#: edits the entry): ``kind -> "module:function"``, the function raising ``ValueError``.
VALIDATORS = {"results": "replication.results:validate"}


_VALIDATED: set = set()  # (kind, checksum) of values already validated in this process


def _validate(kind: str, value, checksum: str) -> None:
    import importlib

    spec = VALIDATORS.get(kind)
    if spec and (kind, checksum) not in _VALIDATED:
        mod, fn = spec.split(":")
        getattr(importlib.import_module(mod), fn)(value, f"cache entry ({kind})")
        _VALIDATED.add((kind, checksum))


def _lookup(path: Path, kind: str, parts):
    """The cached value at ``path``, or ``_MISSING`` (a bad entry is reported, then missing).

    Nothing read back is trusted: an entry that is not a regular file (a folder, a FIFO that
    would hang) is recomputed; the JSON is parsed strictly (no duplicate keys, no NaN, bounded
    nesting), and a kind with a validator (:data:`VALIDATORS`) has its value checked."""
    if not (path.exists() or path.is_symlink()):
        return _MISSING
    problem = None
    try:
        if not path.is_file() or path.is_symlink():
            raise OSError("not a regular file")
        from .strictjson import strict_json_loads

        entry = strict_json_loads(path.read_text(encoding="utf-8"), max_depth=64)
        if not isinstance(entry, dict) or entry.get("schema") != ENTRY_SCHEMA:
            problem = "not a cache entry of this version"
        elif entry.get("kind") != kind or entry.get("key_parts") != parts:
            problem = "its key parts do not match"
        elif entry.get("sha256") != _checksum(entry.get("value")):
            problem = "its checksum does not match (edited or corrupt)"
        else:
            _validate(kind, entry["value"], entry["sha256"])
            return entry["value"]
    except (OSError, ValueError) as exc:
        problem = f"unreadable ({type(exc).__name__}: {exc})"
    warnings.warn(f"cache entry {path} is {problem}; recomputing it", CacheWarning, stacklevel=3)
    return _MISSING


def _store(path: Path, kind: str, parts, value):
    from .io import atomic_write_json

    value = json.loads(json.dumps(value, allow_nan=False))
    entry = {"schema": ENTRY_SCHEMA, "kind": kind, "key_parts": parts, "sha256": _checksum(value), "value": value}
    try:
        if (path.exists() or path.is_symlink()) and (not path.is_file() or path.is_symlink()):
            raise OSError("a folder or other non-regular file is in the way")
        atomic_write_json(path, entry)
    except OSError as exc:  # e.g. an immutable entry, a folder in the way, a full disk: use it uncached
        warnings.warn(f"cache entry {path} could not be stored ({exc}); the value is used uncached",
                      CacheWarning, stacklevel=3)
    return value


def cached_json(kind: str, key_parts, compute: Callable[[], Any], cache_dir=None) -> Any:
    """``compute()``'s JSON-serialisable value, cached under a hash of ``key_parts``.

    The returned value is always the JSON round-trip of what was computed, so a cache hit and a
    fresh computation give identical objects.
    """
    path, parts = _entry_path(kind, key_parts, cache_dir)
    value = _lookup(path, kind, parts)
    return _store(path, kind, parts, compute()) if value is _MISSING else value


def cached_json_many(kind: str, key_parts_list, compute_many: Callable[[list], list], cache_dir=None) -> list:
    """:func:`cached_json` for many entries at once: ``compute_many(indices)`` computes, in one
    call (e.g. one batched training), the values of the entries that are not cached, in order.

    Every entry is keyed, checked and written exactly as :func:`cached_json` does it, so a value
    computed here is a cache hit for :func:`cached_json` and the other way round.
    """
    slots = [_entry_path(kind, k, cache_dir) for k in key_parts_list]
    out = [_lookup(path, kind, parts) for path, parts in slots]
    missing = [i for i, v in enumerate(out) if v is _MISSING]
    if missing:
        values = list(compute_many(missing))
        if len(values) != len(missing):
            raise ValueError(f"compute_many returned {len(values)} values for {len(missing)} entries")
        for i, v in zip(missing, values):
            out[i] = _store(slots[i][0], kind, slots[i][1], v)
    return out
