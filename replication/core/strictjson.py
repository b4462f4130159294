"""JSON read back from disk (results files, manifests, cache entries), parsed trusting nothing."""
from __future__ import annotations

import json

MAX_DEPTH = 32  # the results file nests 6 deep; anything deeper is not one


def _pairs(pairs):
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(f"duplicate key {dup!r}")
    return dict(pairs)


def _no_constant(name):
    raise ValueError(f"{name} is not a JSON number (write null for a value that cannot be computed)")


def _depth(x, limit: int, d: int = 0) -> None:
    if d > limit:
        raise ValueError(f"nested deeper than {limit} levels")
    if isinstance(x, dict):
        for v in x.values():
            _depth(v, limit, d + 1)
    elif isinstance(x, list):
        for v in x:
            if isinstance(v, (dict, list)):
                _depth(v, limit, d + 1)


def strict_json_loads(text: str, max_depth: int = MAX_DEPTH):
    """JSON that trusts nothing: duplicate keys, ``NaN``/``Infinity`` and nesting deeper than
    ``max_depth`` raise ``ValueError`` (the standard parser keeps the last duplicate, reads
    ``NaN`` and recurses without bound)."""
    try:
        value = json.loads(text, object_pairs_hook=_pairs, parse_constant=_no_constant)
    except RecursionError:
        raise ValueError(f"nested deeper than {max_depth} levels") from None
    _depth(value, max_depth)
    return value
