"""Power of the infant designs: what effects could 8 infants per group detect?

A vectorised simulation: for each effect size (odds ratio of far reaching between two groups) and
number of trials per distance (unpublished), simulate ``n_sims`` studies under the reconstruction's
generative model (infant random intercepts), compute each infant's far-reach percentage, and test
the groups with Welch's t at alpha = 0.05 (the per-infant comparison of :mod:`.stats`).  Power is
the share of simulated studies with p < alpha.
"""
from __future__ import annotations

import numpy as np
from scipy import stats as sps


def simulate_power(odds_ratios, trials_per_distance, rng: np.random.Generator, *,
                   n_per_group: int = 8, n_far_distances: int = 3, base_rate: float = 0.3,
                   infant_sd: float = 0.8, n_sims: int = 2000, alpha: float = 0.05) -> dict:
    """Power[trials, odds ratio] for a two-group comparison of far-reach rates."""
    ors = np.asarray(odds_ratios, float)
    trials = np.asarray(trials_per_distance, int)
    if np.any(ors <= 0):
        raise ValueError(f"odds ratios must be > 0, got {ors[ors <= 0][:3]}")
    if np.any(trials < 1):
        raise ValueError(f"trials per distance must be >= 1, got {trials[trials < 1][:3]}")
    if not 0 < base_rate < 1:
        raise ValueError(f"base_rate = {base_rate} must be a probability in (0, 1)")
    b0 = np.log(base_rate / (1 - base_rate))
    power = np.zeros((len(trials), len(ors)))
    for i, T in enumerate(trials):
        n_obs = n_far_distances * T
        u = infant_sd * rng.standard_normal((n_sims, 2, n_per_group))
        shift = np.stack([np.zeros_like(ors), np.log(ors)])  # (2, n_or)
        logit = b0 + u[:, :, :, None] + shift[None, :, None, :]  # (sims, 2, n, n_or)
        p = 1 / (1 + np.exp(-logit))
        k = rng.binomial(n_obs, p)
        rate = k / n_obs
        import warnings

        with warnings.catch_warnings():
            # Groups whose rates are all equal give NaN (no evidence), handled below.
            warnings.simplefilter("ignore", RuntimeWarning)
            t = sps.ttest_ind(rate[:, 1], rate[:, 0], axis=1, equal_var=False)
        pv = np.nan_to_num(t.pvalue, nan=1.0)  # identical groups (all 0 or 1): no evidence
        power[i] = np.mean(pv < alpha, axis=0)
    mde = {}
    for i, T in enumerate(trials):
        above = np.nonzero(power[i] >= 0.8)[0]
        mde[int(T)] = float(ors[above[0]]) if above.size else None
    return {"odds_ratios": ors, "trials_per_distance": trials, "power": power,
            "min_detectable_odds_ratio_80": mde, "n_per_group": n_per_group,
            "base_rate": base_rate, "infant_sd": infant_sd, "n_sims": n_sims, "alpha": alpha}
