"""A fast yes/no check of a JSON document against a JSON Schema, for the keywords the results
schema uses; ``jsonschema`` stays the judge that names a problem.

Every cache hit of a results file is checked against its schema (:mod:`replication.core.cache`), and
``jsonschema`` takes about 0.2 s per file (its per-element descent through the recursive
``numbers`` definition), i.e. seconds per chapter that loads a sweep.  :func:`compile_check` turns
a schema into a plain Python predicate that applies the same rules (JSON Schema 2020-12, with the
installed ``jsonschema``'s own type checker, so "integer" and "number" mean exactly what they mean
there).  :func:`replication.study.results.validate` asks it first: ``True`` means the document is valid;
``False`` hands the document to ``jsonschema``, which reports the first problem as before.

Only keywords whose meaning is reproduced exactly are compiled; a schema with any other keyword
(or a ``$ref`` that is not ``#/$defs/NAME``, or an ``enum`` of non-strings) raises
:class:`Unsupported`, and the caller then uses ``jsonschema`` alone.  ``tests/test_schemacheck.py``
compares the two on valid results and on many corrupted copies.
"""
from __future__ import annotations

import functools
import numbers
from typing import Any, Callable

import numpy as np

#: Keywords that only annotate (they never make a document invalid).
ANNOTATIONS = frozenset({"$schema", "$id", "$defs", "$comment", "title", "description", "examples",
                         "default", "deprecated", "readOnly", "writeOnly"})
#: Keywords compiled exactly.
SUPPORTED = frozenset({"type", "properties", "required", "additionalProperties", "items", "anyOf",
                       "enum", "const", "minimum", "maximum", "$ref"})


class Unsupported(ValueError):
    """The schema uses a keyword (or a form of one) this checker does not reproduce exactly."""


def _type_checker():
    import jsonschema

    return jsonschema.Draft202012Validator.TYPE_CHECKER


def _is_number(x) -> bool:
    return type(x) is float or type(x) is int or (not isinstance(x, bool) and isinstance(x, numbers.Number))


def _is_integer(x) -> bool:
    return (isinstance(x, int) and not isinstance(x, bool)) or (isinstance(x, float) and x.is_integer())


#: The JSON types as plain predicates (fast); :func:`_types` checks them against ``jsonschema``'s.
TYPES = {"array": lambda x: isinstance(x, list), "boolean": lambda x: isinstance(x, bool),
         "integer": _is_integer, "null": lambda x: x is None, "number": _is_number,
         "object": lambda x: isinstance(x, dict), "string": lambda x: isinstance(x, str)}


def _samples() -> list:
    return [None, True, False, 0, 1, -3, 2**70, 0.0, 1.0, -2.0, 1.5, float("nan"), float("inf"), "", "1",
            [], [1], {}, {"a": 1}, (1,), np.float64(1.0), np.float64(1.5), np.int64(2), np.bool_(True),
            np.float32(0.5), complex(1, 0), b"x"]


@functools.lru_cache(maxsize=1)
def _types() -> dict:
    """:data:`TYPES`, after checking that each agrees with the installed ``jsonschema``'s type
    checker on values of every kind (JSON's and numpy's); a disagreement raises :class:`Unsupported`."""
    tc = _type_checker()
    for name, pred in TYPES.items():
        for x in _samples():
            if pred(x) != tc.is_type(x, name):
                raise Unsupported(f"type {name!r} differs from jsonschema's on {x!r}")
    return TYPES


def compile_check(schema: dict) -> Callable[[Any], bool]:
    """A predicate ``check(document) -> bool``: ``True`` exactly when ``document`` is valid under
    ``schema`` (JSON Schema 2020-12).  Raises :class:`Unsupported` for a schema it cannot
    reproduce exactly."""
    if schema.get("$schema", "https://json-schema.org/draft/2020-12/schema") != \
            "https://json-schema.org/draft/2020-12/schema":
        raise Unsupported(f"$schema {schema.get('$schema')!r}: only draft 2020-12 is compiled")
    types = _types()
    defs = schema.get("$defs", {})
    compiled: dict[str, Callable] = {}

    def is_type(name: str) -> Callable[[Any], bool]:
        if not isinstance(name, str) or name not in types:
            raise Unsupported(f"type {name!r}")
        return types[name]

    def ref(target: str) -> Callable[[Any], bool]:
        prefix = "#/$defs/"
        name = target[len(prefix):] if isinstance(target, str) and target.startswith(prefix) else None
        # jsonschema percent-decodes a reference ("a%25" names "a%"): such names are not compiled
        if name is None or "/" in name or "~" in name or "%" in name or name not in defs:
            raise Unsupported(f"$ref {target!r}: only #/$defs/NAME is compiled")
        if name not in compiled:
            compiled[name] = None  # recursion: resolved through the table at check time
            compiled[name] = node(defs[name])
        return lambda x: compiled[name](x)

    def strings(values, key) -> tuple:
        if not all(isinstance(v, str) for v in values):
            raise Unsupported(f"{key} {values!r}: only strings are compiled")
        return tuple(values)

    def node(s, root: bool = False) -> Callable[[Any], bool]:
        if s is True:
            return lambda x: True
        if s is False:
            return lambda x: False
        if not isinstance(s, dict):
            raise Unsupported(f"schema {s!r}")
        unknown = set(s) - SUPPORTED - ANNOTATIONS
        if unknown:
            raise Unsupported(f"keyword(s) {sorted(unknown)}")
        if not root and {"$id", "$schema", "$defs"} & set(s):  # a new base for $ref, or a nested dialect
            raise Unsupported(f"$id, $schema or $defs below the top level ({sorted({'$id', '$schema', '$defs'} & set(s))})")
        checks: list[Callable[[Any], bool]] = []
        if "type" in s:
            preds = [is_type(t) for t in (s["type"] if isinstance(s["type"], list) else [s["type"]])]
            checks.append(preds[0] if len(preds) == 1 else (lambda x: any(p(x) for p in preds)))
        if "enum" in s:
            allowed = strings(s["enum"], "enum")
            checks.append(lambda x: isinstance(x, str) and x in allowed)
        if "const" in s:
            (want,) = strings([s["const"]], "const")
            checks.append(lambda x: isinstance(x, str) and x == want)
        number = is_type("number")
        if "minimum" in s:
            lo = s["minimum"]
            checks.append(lambda x: not number(x) or not x < lo)
        if "maximum" in s:
            hi = s["maximum"]
            checks.append(lambda x: not number(x) or not x > hi)
        obj = is_type("object")
        props = {k: node(v) for k, v in s.get("properties", {}).items()}
        if props:
            checks.append(lambda x: not obj(x) or all(p(x[k]) for k, p in props.items() if k in x))
        if "required" in s:
            req = strings(s["required"], "required")
            checks.append(lambda x: not obj(x) or all(k in x for k in req))
        if "additionalProperties" in s:
            extra = node(s["additionalProperties"])
            names = frozenset(s.get("properties", {}))
            checks.append(lambda x: not obj(x) or all(extra(v) for k, v in x.items() if k not in names))
        if "items" in s:
            item = node(s["items"])
            arr = is_type("array")
            checks.append(lambda x: not arr(x) or all(item(v) for v in x))
        if "anyOf" in s:
            if not isinstance(s["anyOf"], list) or not s["anyOf"]:
                raise Unsupported(f"anyOf {s['anyOf']!r}")
            alts = [node(a) for a in s["anyOf"]]
            checks.append(lambda x: any(a(x) for a in alts))
        if "$ref" in s:
            checks.append(ref(s["$ref"]))
        if len(checks) == 1:
            return checks[0]
        return lambda x: all(c(x) for c in checks)

    return node(schema, root=True)
