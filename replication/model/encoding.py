"""Depth estimate -> the index of the one active input unit (the binary x_i of Eq. 1).

Paper §3: "The input layer ... is composed of n (n = 62) binary neurons, that cover the range of
distances from 13cm up to 142cm ... The activity of the neurons x_i is one at depth estimated by
the corresponding cue, otherwise zero."  The unit width is therefore (142-13)/62 ~ 2.08 cm.
"""
from __future__ import annotations

import numpy as np

from ..core.config import InputCoding


class EncodingError(ValueError):
    """A depth estimate the input layer cannot represent."""


def unit_edges(coding: InputCoding) -> np.ndarray:
    """The n+1 edges (cm) of the input units' receptive fields."""
    return np.linspace(coding.low_cm, coding.high_cm, coding.n_units + 1)


def unit_centres(coding: InputCoding) -> np.ndarray:
    e = unit_edges(coding)
    return 0.5 * (e[:-1] + e[1:])


def outside_range(estimate_cm, coding: InputCoding) -> np.ndarray:
    """Mask of estimates the input layer does not cover (saturated under the ``edge`` rule)."""
    est = np.asarray(estimate_cm, dtype=float)
    return (est < coding.low_cm) | (est > coding.high_cm)


def encode(estimate_cm, coding: InputCoding, *, what: str = "depth estimate") -> np.ndarray:
    """Index of the active input unit for each estimate (any shape).

    Estimates outside [low_cm, high_cm] raise :class:`EncodingError` under the rule ``"error"``;
    under ``"edge"`` they activate the first/last unit.  The upper edge belongs to the last unit.
    """
    est = np.asarray(estimate_cm, dtype=float)
    if not np.all(np.isfinite(est)):
        raise EncodingError(f"{what} contains a non-finite value ({est[~np.isfinite(est)][:3]})")
    outside = outside_range(est, coding)
    if np.any(outside) and coding.out_of_range == "error":
        bad = est[outside]
        raise EncodingError(
            f"{what} {bad.flat[0]:.3f} cm (and {bad.size - 1} more) is outside the input range "
            f"[{coding.low_cm}, {coding.high_cm}] cm; restrict the distances, or set "
            f"coding.out_of_range='edge' to saturate at the end units")
    idx = np.floor((est - coding.low_cm) / coding.unit_width_cm).astype(np.int64)
    return np.clip(idx, 0, coding.n_units - 1)
