"""The scorecard assembled: every claim's row, from the domain that decides it.

The robot claims' rows come from the results file (:func:`replication.study.scorecard.scorecard`), the
infant claims' from their pre-declared tests (:func:`replication.infants.analyses.claim_analysis`;
untestable on the reconstruction), and each robot row carries how its verdict fares over the
multiverse of the paper's open choices (:func:`replication.study.multiverse.scorecard_entry`).
"""
from __future__ import annotations

from ..infants import analyses
from .multiverse import scorecard_entry
from .scorecard import infant_rows, robot_rows, scorecard


def headline_verdicts(results: dict) -> dict:
    """{claim id: verdict} of the headline run's robot rows: the primary reading of the multiverse."""
    return {r["id"]: r["verdict"] for r in robot_rows(results)}


def scorecard_rows(results: dict, infant_analysis: list[dict], study2: dict, multiverse: dict) -> list[dict]:
    """Every claim's row: robot claims from ``results``, then the infant claims; a lab's
    non-walkers' curve (none for the reconstruction) is what Exp. 1 is matched against."""
    real = analyses.is_real(study2)
    infant_curve = analyses.non_walker_curve(study2)
    rows = scorecard(results, infant_rows(infant_analysis, analyses.claim_texts(), real),
                     infant_curve, None if infant_curve is None else "user-supplied non-walkers")
    for row in rows:  # robot rows: the verdict's distribution over the multiverse
        entry = scorecard_entry(multiverse, row["id"])
        if entry is not None:
            row["multiverse"] = entry
    return rows
