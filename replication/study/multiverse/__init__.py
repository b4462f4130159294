"""The multiverse: every robot verdict over random readings of the paper's unstated choices.

A paper that leaves choices open has no single replication; it has a distribution of outcomes
over the readings that are equally defensible (Steegen, Tuerlinckx, Gelman & Vanpaemel 2016;
the specification curve of Simonsohn, Simmons & Nelson 2020).  :func:`declaration` takes every
OPEN choice's plausible values and their classes from the configuration's metadata
(:func:`replication.core.config.open_choices`): values the paper itself rules out are *not
equivalent* (Del Giudice & Gangestad 2021) and are shown as erratum rows beside the multiverse,
never sampled inside it.  :func:`sample` draws readings uniformly from the product of the retained
values with a seeded Generator; :func:`run` measures each exactly like the headline run (same
body, protocol and rules, its first seeds; batched as rows, in chunks that are cached as they
finish), and :func:`summarise` gives per claim the share of every verdict with its interval, what
decides it (per value, and a logistic model), and the readings in which every claim holds.
"""
from __future__ import annotations

from .space import (DROP_RULE, SAMPLER_SEED, configs, declaration, declaration_hash, equivalence_counts, errata, sample,
                          sampled_fields)
from .run import (CHUNK, QUICK_READINGS, QUICK_SEEDS_PER_READING, READINGS, SEEDS_PER_READING,
                  csv_rows, key_values, reading_spec, run)
from .stats import (CLAIMS, OUTCOMES, SCHEMA, decided_by, logistic, paper_world, per_value, scorecard_entry,
                    shares, stability, summarise, uniformity, wilson)

__all__ = ["CHUNK", "CLAIMS", "DROP_RULE", "OUTCOMES", "QUICK_READINGS", "QUICK_SEEDS_PER_READING", "READINGS",
           "SAMPLER_SEED", "SCHEMA", "SEEDS_PER_READING", "configs", "csv_rows", "decided_by", "declaration",
           "declaration_hash", "equivalence_counts", "errata", "key_values", "logistic", "paper_world", "per_value",
           "reading_spec", "run", "sample", "sampled_fields", "scorecard_entry", "shares",
           "stability", "summarise", "uniformity", "wilson"]
