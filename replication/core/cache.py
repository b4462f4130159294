"""One cache for every content-hashed intermediate result (robot measurements, trained runs).

:func:`cached_json` is the only way the package caches: the key is a hash of the kind, every part
the value depends on and the source of the code that computes it; each entry stores its key parts,
a schema version and a checksum of its value, and a corrupt or mismatched entry is reported
(naming the file) and recomputed, never used.  Cache raw measurements only: anything that depends
on a setting that is not in the key (e.g. a success tolerance) is derived after loading.

The code part of the key is the whole package's source (:func:`replication.core.io.code_version_hash`),
except for the simulated robot's measurements (:data:`ROBOT_KINDS`): those are keyed by the code
they run -- ``replication/robot/`` and the few functions it calls elsewhere in the package
(:data:`ROBOT_EXTERNAL_FUNCTIONS`) -- and the PyBullet version (:func:`robot_code_version`), so an
edit to a figure, a chapter or the trainer does not re-run PyBullet.  Every setting a measurement
reads is one of its key parts (its arguments); ``tests/test_cache.py`` traces the measurements and
fails if they run any other package code.
"""
from __future__ import annotations

import collections
import functools
import hashlib
import json
import os
import warnings
from pathlib import Path
from typing import Any, Callable

_ROOT = Path(__file__).resolve().parents[2]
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

#: The cache kinds that hold simulated-robot measurements (keyed by :func:`robot_code_version`).
ROBOT_KINDS = frozenset({"robot-trials", "walk-then-reach-row", "walk-reach-command", "presentations",
                         "reach-margins", "reach-paths"})

#: The functions outside ``replication/robot/`` that the robot's measurements run (the URDF is
#: written atomically), as ``module:function``; their source is part of the robot's code version.
ROBOT_EXTERNAL_FUNCTIONS = ("replication.core.io:atomic_write_text", "replication.core.io:atomic_write_bytes",
                            "replication.core.io:_umask")


def _function_source(root: Path, ref: str) -> str:
    """The source text of the top-level function ``module:function`` in the package at ``root``
    (read from the file, so that a test can hash an edited copy of the package)."""
    import ast

    module, name = ref.split(":")
    path = root.joinpath(*module.split(".")[1:]).with_suffix(".py")
    text = path.read_text()
    for node in ast.parse(text).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == name:
            return ast.get_source_segment(text, node)
    raise ValueError(f"{ref}: no function {name!r} in {path} (update cache.ROBOT_EXTERNAL_FUNCTIONS)")


def robot_code_version(root: Path | None = None) -> str:
    """Hash of the code the robot's measurements run: every file of ``replication/robot/``, the
    source of :data:`ROBOT_EXTERNAL_FUNCTIONS`, and the installed PyBullet's version.  ``root`` is
    the package directory (default: this one)."""
    from importlib import metadata

    if root is None:
        return _robot_code_version_here()
    root = Path(root)
    h = hashlib.sha256()
    for p in sorted((root / "robot").rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    for ref in ROBOT_EXTERNAL_FUNCTIONS:
        h.update(ref.encode())
        h.update(_function_source(root, ref).encode())
    try:
        h.update(("pybullet " + metadata.version("pybullet")).encode())
    except metadata.PackageNotFoundError:
        h.update(b"pybullet not installed")
    return h.hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def _robot_code_version_here() -> str:
    # Once per process, like code_version_hash: one run keys all its measurements on one version.
    return robot_code_version(Path(__file__).resolve().parents[1])


def code_version(kind: str) -> str:
    """The code part of a ``kind`` entry's key: :func:`robot_code_version` for :data:`ROBOT_KINDS`,
    else the whole package's source hash."""
    from .io import code_version_hash

    return "robot " + robot_code_version() if kind in ROBOT_KINDS else code_version_hash()


def _entry_path(kind: str, key_parts, cache_dir):
    from .io import content_hash

    parts = _normalise([key_parts, code_version(kind)])
    return cache_path(cache_dir or default_cache_dir(), kind, content_hash(kind, parts)), parts


#: Kinds whose cached value is checked beyond its checksum (a checksum can be recomputed by
#: whoever edits the entry).  The check is the kind's owner's, registered from its own layer
#: (:func:`register_validator`; ``results``: :func:`replication.study.results.validate`), so
#: this layer names no module above it; reading such a kind with no check registered is an error.
VALIDATED_KINDS = frozenset({"results"})
VALIDATORS: dict[str, Callable[[Any, str], Any]] = {}

_VALIDATED: set = set()  # (kind, checksum) of values already validated in this process


def register_validator(kind: str, check: Callable[[Any, str], Any]) -> None:
    """``check(value, where)`` (raising ``ValueError``) validates every cached ``kind`` value read back."""
    if kind not in VALIDATED_KINDS:
        raise ValueError(f"kind {kind!r} is not in cache.VALIDATED_KINDS: add it there to validate it")
    VALIDATORS[kind] = check


def _validate(kind: str, value, checksum: str) -> None:
    if kind not in VALIDATED_KINDS or (kind, checksum) in _VALIDATED:
        return
    check = VALIDATORS.get(kind)
    if check is None:
        raise RuntimeError(f"a cached {kind!r} entry is read before its check is registered "
                           "(cache.register_validator): import the module that owns the kind first")
    check(value, f"cache entry ({kind})")
    _VALIDATED.add((kind, checksum))


def _lookup(path: Path, kind: str, parts):
    """The cached value at ``path``, or ``_MISSING`` (a bad entry is reported, then missing).

    Nothing read back is trusted: an entry that is not a regular file (a folder, a FIFO that
    would hang) is recomputed; the JSON is parsed strictly (no duplicate keys, no NaN, bounded
    nesting), and a kind of :data:`VALIDATED_KINDS` has its value checked by its registered check."""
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


#: How many times this process computed each robot measurement (``(kind, entry name)``; a value
#: read from the cache does not count): the trace that shows a measurement is made once, however
#: many runs, readings and chapters ask for it (``tests/test_measure_once.py``).
ROBOT_MEASURED: "collections.Counter[tuple[str, str]]" = collections.Counter()


def _store(path: Path, kind: str, parts, value, keep_order: bool = False):
    from .io import atomic_write_json

    if kind in ROBOT_KINDS:
        ROBOT_MEASURED[(kind, path.stem)] += 1

    # The value in the order it is written, so a fresh value iterates as a later hit does.
    value = json.loads(json.dumps(value, allow_nan=False, sort_keys=not keep_order))
    entry = {"schema": ENTRY_SCHEMA, "kind": kind, "key_parts": parts, "sha256": _checksum(value), "value": value}
    try:
        if (path.exists() or path.is_symlink()) and (not path.is_file() or path.is_symlink()):
            raise OSError("a folder or other non-regular file is in the way")
        atomic_write_json(path, entry, sort_keys=not keep_order)
    except OSError as exc:  # e.g. an immutable entry, a folder in the way, a full disk: use it uncached
        warnings.warn(f"cache entry {path} could not be stored ({exc}); the value is used uncached",
                      CacheWarning, stacklevel=3)
    return value


def cached_json(kind: str, key_parts, compute: Callable[[], Any], cache_dir=None, keep_order: bool = False) -> Any:
    """``compute()``'s JSON-serialisable value, cached under a hash of ``key_parts``.

    The returned value is always the JSON round-trip of what was computed, in the order it is
    written, so a cache hit and a fresh computation give identical objects, down to the order
    their dictionaries iterate in.  Entries are written with sorted keys; ``keep_order=True``
    writes (and returns) them in the computed order instead, for values whose key order is shown
    (a table's columns).
    """
    path, parts = _entry_path(kind, key_parts, cache_dir)
    value = _lookup(path, kind, parts)
    return _store(path, kind, parts, compute(), keep_order) if value is _MISSING else value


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


def share_robot_entries(source_dir, target_dir, kinds=ROBOT_KINDS) -> int:
    """Copy the robot measurements cached in ``source_dir`` into ``target_dir`` (e.g. a test
    session's measurements into the book's cache of the same clone), and return how many.
    ``kinds``: which of :data:`ROBOT_KINDS` (default: all).

    Only entries that are sound (schema, kind, checksum) and keyed by *this* checkout's robot code
    version (:func:`code_version`) are copied, never over an existing entry: a copied entry is
    found only under the key it was computed for, so sharing it is the same as computing it."""
    source_dir, target_dir = Path(source_dir), Path(target_dir)
    if not set(kinds) <= ROBOT_KINDS:
        raise ValueError(f"kinds {sorted(set(kinds) - ROBOT_KINDS)} are not robot measurements ({sorted(ROBOT_KINDS)})")
    n = 0
    for kind in sorted(kinds):
        version = code_version(kind)
        for path in sorted((source_dir / kind).glob("*.json")):
            target = target_dir / kind / path.name
            if target.exists():
                continue
            try:
                entry = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
            if not (isinstance(entry, dict) and entry.get("schema") == ENTRY_SCHEMA and entry.get("kind") == kind
                    and isinstance(entry.get("key_parts"), list) and len(entry["key_parts"]) == 2
                    and entry["key_parts"][1] == version and entry.get("sha256") == _checksum(entry.get("value"))):
                continue
            from .io import content_hash

            if content_hash(kind, entry["key_parts"]) != path.stem:
                continue  # not where its key puts it
            from .io import atomic_write_bytes

            atomic_write_bytes(target, path.read_bytes())
            n += 1
    return n
