"""The infant analyses a run draws (the book's chapters, the figures and the scorecard): each
study's summary, the power of the designs, the primary tests' sizes and every effect claim's
pre-declared test, on the data :func:`replication.infants.data.load_study` loads (the
reconstruction, or a lab's file named by ``REPLICATION_INFANT_DATA``).

Every simulation draws from its own seeded Generator, and the quick run simulates fewer datasets.
"""
from __future__ import annotations

import numpy as np

from .data import (CLAIM_LABELS, GROUP_LABELS, RECONSTRUCTED_LABEL, claim_label, claims, group_label,  # noqa: F401
                   is_reconstructed, load_study)

#: Simulated datasets per power estimate and per size estimate, in the full run and the quick run.
POWER_SIMS, QUICK_POWER_SIMS = 400, 150
NULL_SIZE_SIMS, QUICK_NULL_SIZE_SIMS = 1000, 200
#: The seed of each simulation's Generator.
POWER_SEEDS = {"curve": 8, "table": 9, "sample_size": 10}
NULL_SIZE_SEED = 11


def study_summary(study: int) -> dict:
    """Study 1 or 2 summarised (:func:`replication.infants.stats.study1`, ``study2``)."""
    from . import stats

    return (stats.study1 if study == 1 else stats.study2)(load_study(study))


def power(quick: bool = False) -> dict:
    """Power of the primary tests (design sizes, swept assumptions) and a sample-size table."""
    from . import power as pw

    n = QUICK_POWER_SIMS if quick else POWER_SIMS
    return {"curve": pw.power_curve(np.random.default_rng(POWER_SEEDS["curve"]), n_sims=n),
            "table": pw.primary_power_table(np.random.default_rng(POWER_SEEDS["table"]), n_sims=n),
            "sample_size": pw.sample_size_table(np.random.default_rng(POWER_SEEDS["sample_size"]), n_sims=n),
            "assumptions": pw.POWER_ASSUMPTIONS}


def null_sizes(quick: bool = False) -> dict:
    """Each primary test's rejection rate on data with no effect (its size), by simulation."""
    from .operating import null_rejection_rates

    n = QUICK_NULL_SIZE_SIMS if quick else NULL_SIZE_SIMS
    return {"n_sims": n, "rates": null_rejection_rates(np.random.default_rng(NULL_SIZE_SEED), n)}


def claim_analysis() -> list[dict]:
    """Every infant effect claim's pre-declared test (:mod:`replication.infants.claims_analysis`)."""
    from . import claims_analysis

    return claims_analysis.analyse({1: load_study(1), 2: load_study(2)})


def claim_texts() -> dict:
    """{claim id: (text, "source page")} of every infant claim (``claims.json``)."""
    return {c["id"]: (c["text"], f"{c['source']} {c['page']}") for c in claims()}


def is_real(study2: dict) -> bool:
    """Whether the summarised Study 2 is a lab's data, not the reconstruction."""
    return not is_reconstructed(study2["provenance"])


def non_walker_curve(study2: dict) -> list[float] | None:
    """The 12-month non-walkers' reach % per distance of a lab's data (``None`` for the
    reconstruction, which follows the claims by construction and so cannot test them)."""
    if not is_real(study2):
        return None
    return [float(v) for v in study2["curve_non_walkers"].to_numpy()]


def non_walker_label(study2: dict) -> str:
    """The legend of the non-walkers' curve drawn on the robot's scale (labelled when reconstructed)."""
    label = "12-month non-walkers, scaled by reach border"
    if not is_real(study2):
        label += f" ({RECONSTRUCTED_LABEL})"
    return label
