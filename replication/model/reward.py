"""Eq. (3): the reward for a chosen action k given the object's true position k_t.

Paper §3: "The reward is maximal when k equals the true object position k_t, decaying
quadratically with increasing distance within a surrounding area with radius rho and zero
otherwise", printed as ``r = max(0, (rho - |k - k_t|)^2)``.

Three readings, selected by name:

``as_printed``   ``max(0, (rho - d)^2)`` -- the square is never negative, so the max never
                 clips: for rho = 4 the reward is 16, 9, 4, 1, 0 and then rises again
                 (1, 4, 9, ...); for rho = 0 it is d^2, rewarding errors.
``as_described`` ``max(0, rho - d)^2`` -- the prose: quadratic decay inside the radius, zero
                 outside.  For rho = 0 it is zero everywhere (nothing to learn).
``exact_hit``    ``1 if d < 0.5 else 0`` -- the likely intent for rho = 0 (the walking network).
"""
from __future__ import annotations

import numpy as np

from ..core.config import REWARD_READINGS


def reward(error_bins, radius: float, reading: str) -> np.ndarray:
    """Reward for an absolute error ``|k - k_t|`` measured in action bins (any shape)."""
    d = np.abs(np.asarray(error_bins, dtype=float))
    if reading == "as_printed":
        return np.maximum(0.0, (radius - d) ** 2)
    if reading == "as_described":
        return np.maximum(0.0, radius - d) ** 2
    if reading == "exact_hit":
        return (d < 0.5).astype(float)
    raise ValueError(f"reward reading {reading!r} is unknown: use one of {', '.join(REWARD_READINGS)}")
