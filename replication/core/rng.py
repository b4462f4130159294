"""Seed streams: one ``numpy.random.Generator`` per seed and purpose.

``default_rng([seed, stream code])`` for each purpose (weights, Exp. 1, Exp. 2, test decisions,
presentations), so a seed's results do not depend on which other seeds run beside it, and
adding a purpose never shifts another purpose's draws.
"""
from __future__ import annotations

import numpy as np

STREAMS = {"reach_init": 11, "walk_init": 12, "exp1": 21, "exp2": 22, "test_exp1": 31,
           "test_exp2": 32, "presentations": 41}


def seed_rngs(seeds, stream: str) -> list[np.random.Generator]:
    """One Generator per seed for one purpose: ``default_rng([seed, stream code])``."""
    code = STREAMS[stream]
    return [np.random.default_rng([int(s), code]) for s in seeds]
