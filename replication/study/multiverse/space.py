"""The multiverse's space (the declaration, :mod:`replication.core.declaration`) and its sampler:
readings drawn uniformly and independently from the product of the retained values."""
from __future__ import annotations

import numpy as np

from ...core.config import EQUIVALENT, NOT_EQUIVALENT, ConfigError, ReplicationConfig, override
from ...core.declaration import DROP_RULE, declaration, declaration_hash  # noqa: F401 (the multiverse's declaration)

SAMPLER_SEED = 20_160_901  # the sampler's own seed, fixed before any run


def sampled_fields(decl: dict) -> list[str]:
    return [c["field"] for c in decl["choices"] if len(c["retained"]) > 1]


def errata(decl: dict) -> list[dict]:
    """The not-equivalent values: ``{"field", "value", "reason"}`` (each shown as the primary
    reading with that one value, beside the multiverse)."""
    return [{"field": c["field"], "value": v["value"], "reason": v["reason"]}
            for c in decl["choices"] for v in c["values"] if v["class"] == NOT_EQUIVALENT]


def sample(decl: dict, n: int, seed: int = SAMPLER_SEED) -> list[dict]:
    """``n`` readings drawn uniformly and independently from the product of the retained values:
    one ``{field: value}`` per reading, every sampled field set.  One uniform per reading and
    field, in reading order, so the first ``k`` readings of a larger sample are the ``k``-reading
    sample (the multiverse can grow without redrawing)."""
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"readings = {n!r}: give a whole number of readings >= 1")
    choices = [c for c in decl["choices"] if len(c["retained"]) > 1]
    u = np.random.default_rng(seed).random((n, len(choices)))
    out = []
    for row in u:
        out.append({c["field"]: c["retained"][min(int(x * len(c["retained"])), len(c["retained"]) - 1)]
                    for c, x in zip(choices, row)})
    return out


def configs(base_cfg: ReplicationConfig, readings: list[dict]) -> tuple[list, list[dict]]:
    """Each reading's configuration, and the readings dropped by :data:`DROP_RULE` (with the reason)."""
    cfgs, dropped = [], []
    for i, r in enumerate(readings):
        try:
            cfgs.append(override(base_cfg, **r))
        except ConfigError as exc:
            cfgs.append(None)
            dropped.append({"reading": i, "reason": str(exc)})
    return cfgs, dropped


def equivalence_counts(decl: dict) -> dict:
    """How many declared values are in each class (for the book's sentence on the declaration)."""
    out = {EQUIVALENT: 0, "uncertain": 0, NOT_EQUIVALENT: 0}
    for c in decl["choices"]:
        for v in c["values"]:
            out[v["class"]] += 1
    return out
