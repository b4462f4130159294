"""The multiverse's declaration: every OPEN choice's plausible values, each with its class and
reason, read from the configuration's metadata only (:func:`replication.core.config.open_choices`) --
no result and no verdict is read.  Values the paper itself rules out are *not equivalent* (Del
Giudice & Gangestad 2021): shown beside the multiverse as erratum readings, never sampled in it.
Every results file records the declaration and its hash (``meta.open_choices``)."""
from __future__ import annotations

from .config import NOT_EQUIVALENT, ConfigError, open_choices
from .io import content_hash

#: Stated before any reading ran: a sampled reading is dropped, and counted, exactly when the
#: configuration's own validation rejects it (no verdict is read).
DROP_RULE = ("a sampled reading is dropped (and counted) when the configuration rejects it "
             "(ConfigError) before anything runs; no reading is dropped for its results")


def declaration() -> dict:
    """Every OPEN choice with more than one declared value: each value with its class and reason.

    Read from the configuration's metadata only (no results, no verdicts): ``{"choices": [{field,
    default, values: [{value, class, reason}], retained: [...]}], "drop_rule"}``.  The sampled
    choices are those with two or more retained values; the others are fixed at their one retained
    value."""
    choices = []
    for c in open_choices():
        if len(c["plausible"]) < 2:
            continue
        values = [{"value": v, "class": NOT_EQUIVALENT if v in c["excluded"] else c["equivalence"],
                   "reason": c["excluded"].get(v, c["why"])} for v in c["plausible"]]
        retained = [v["value"] for v in values if v["class"] != NOT_EQUIVALENT]
        if c["default"] not in retained:
            raise ConfigError(f"{c['field']}: the default {c['default']!r} is declared not equivalent; "
                              "the headline reading must be one of the retained values")
        choices.append({"field": c["field"], "default": c["default"], "values": values, "retained": retained})
    return {"choices": choices, "drop_rule": DROP_RULE}


def declaration_hash(decl: dict) -> str:
    return content_hash(decl)


def record() -> dict:
    """What a results file records of the declaration: the declaration and its hash."""
    decl = declaration()
    return {"declaration": decl, "hash": declaration_hash(decl)}
