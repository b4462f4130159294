"""The Monte-Carlo tests of large studies by pattern: linear in the data, bounded in memory.

Above :data:`PATTERN_ABOVE` infants a test's relabellings and null simulations are drawn by
*pattern* instead of infant by infant; at or below it the infant-by-infant code of
:mod:`.inference` and :mod:`.calibrated` runs unchanged, so the project's own designs (the
reconstruction's 24 infants, the operating characteristics' at most 32 a group) give the same
numbers to the byte.  The relabellings have exactly the distribution of the infant-by-infant
path; the null simulations have it up to the accuracy of the 80-point quadrature (the
infant-by-infant path draws an exact normal Z per infant), which ``tests/test_infant_patterns.py``
checks by comparing the two paths' tables and p-values.  The notes below give both methods.
"""

# Notes:
# * **Relabellings** (:func:`permutation_p`): Welch's statistic depends on a relabelling only
#   through how many infants of each distinct per-infant value land in group b.  For a uniformly
#   random relabelling those counts are multivariate hypergeometric (the values' multiplicities,
#   group b's size), so each relabelling is one such draw (``Generator.multivariate_hypergeometric``)
#   instead of a shuffle of every infant's label: work per relabelling grows with the number of
#   distinct values, not of infants.
# * **Null simulations** (:class:`PatternSims`): under the null family of :mod:`.calibrated` the
#   infants are independent and infants with the same trial numbers (the same *design*) are
#   exchangeable; an infant's outcome pattern (its reaches per presentation kind) has the
#   logit-normal-binomial distribution ``P(k) = E_Z[prod_kind Binom(k_kind; m_kind,
#   expit(mu_kind + sigma Z))]`` (the 80-point Gauss-Hermite rule that defines
#   :func:`.calibrated.location`), so the numbers of infants of a design with each pattern are one
#   multinomial draw.  The studentized statistics are computed from those counts.  Every grid point
#   of a table uses the same seed (common random numbers, as the infant-by-infant path does).
#
# Memory: the counts are made in chunks of at most :data:`CHUNK_CELLS` numbers (200 MB); time per
# simulation grows with the number of patterns, bounded by :data:`MAX_PATTERNS` (checked before any
# test runs, :func:`.claims_analysis.check_design_size`).  Every draw comes from a
# ``numpy.random.Generator`` passed in (the chunks' Generators are seeded from one draw of it).
from __future__ import annotations

import numpy as np
from scipy.special import expit
from scipy.stats import binom

#: Tests on more infants than this draw by pattern; at or below it, infant by infant (unchanged).
PATTERN_ABOVE = 200
#: Numbers held at once by a chunk of relabelling or simulation counts (8 bytes each: 200 MB).
CHUNK_CELLS = 25_000_000
#: The most outcome patterns a pattern-path test simulates (sum over designs of the product of
#: (trials + 1) over the presentation kinds the test reads): time per simulation grows with it
#: (measured: 243 patterns, a change test's 75 null tables x 6,000 simulations, 12 s of CPU; the
#: protocol's 3 first and 6 later presentations make 28).
MAX_PATTERNS = 300
TOL = 1e-9
_Z, _W = np.polynomial.hermite_e.hermegauss(80)
_W = _W / _W.sum()


def use_patterns(n_infants: int) -> bool:
    return int(n_infants) > PATTERN_ABOVE


def _flat(d):
    return np.where(d > TOL, np.inf, np.where(d < -TOL, -np.inf, 0.0))


def studentized_from_moments(mean, var, n, ref=0.0):
    """:func:`.calibrated.studentized` from the mean and variance (ddof 1) of ``n`` values."""
    d = np.asarray(mean, float) - ref
    sd = np.sqrt(np.maximum(var, 0.0)) if n > 1 else np.zeros_like(d)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d / (sd / np.sqrt(n))
    return np.where(sd <= TOL, _flat(d), t)


def welch_from_moments(ma, va, na, mb, vb, nb):
    """:func:`.calibrated.welch` ((mean b - mean a) / SE) from the groups' means and variances."""
    d = np.asarray(mb, float) - np.asarray(ma, float)
    se = np.sqrt(np.maximum(va, 0.0) / na + np.maximum(vb, 0.0) / nb)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d / se
    return np.where(se <= TOL, _flat(d), t)


# --- relabellings ---------------------------------------------------------------------------------

def welch_from_sums(s1b, s2b, s1a, s2a, n: int, k: int) -> np.ndarray:
    """Welch's t of group b (``k`` infants) minus group a (the other ``n - k``) from each group's sum
    and sum of squares, as every relabelling gives them (:func:`permutation_p` and
    :func:`.inference.studentized_permutation_test`); a zero standard error gives +-inf or 0."""
    mb, ma = s1b / k, s1a / (n - k)
    vb = np.maximum(s2b - k * mb**2, 0) / (k - 1)
    va = np.maximum(s2a - (n - k) * ma**2, 0) / (n - k - 1)
    d = mb - ma
    se = np.sqrt(va / (n - k) + vb / k)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(se <= 1e-9, np.where(d > 1e-9, np.inf, np.where(d < -1e-9, -np.inf, 0.0)), d / se)


def permutation_p(a, b, obs, rng: np.random.Generator, n_resamples: int, alternative: str) -> float:
    """The Monte-Carlo p of :func:`.inference.studentized_permutation_test` for one data set, its
    relabellings drawn by pattern: ``n_resamples`` multivariate hypergeometric draws of how many
    infants of each distinct value land in group b (the observed labelling counted once)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    x = np.concatenate([a, b])
    n, k = len(x), len(b)
    x = x - x.mean()  # Welch's t is shift-invariant; centring keeps the sums exact
    vals, mult = np.unique(x, return_counts=True)
    s1, s2 = float(x.sum()), float((x**2).sum())
    step = max(1, CHUNK_CELLS // max(1, len(vals)))
    eps = 1e-9 * max(1.0, abs(obs)) if np.isfinite(obs) else 0.0
    hits = 0
    for s in range(0, n_resamples, step):
        c = rng.multivariate_hypergeometric(mult, k, size=min(step, n_resamples - s)).astype(float)
        s1b, s2b = c @ vals, c @ vals**2
        s1a, s2a = s1 - s1b, s2 - s2b
        t = welch_from_sums(s1b, s2b, s1a, s2a, n, k)
        if alternative == "greater":
            hits += int(np.sum(t >= obs - eps))
        elif alternative == "less":
            hits += int(np.sum(t <= obs + eps))
        else:
            hits += int(np.sum(np.abs(t) >= abs(obs) - eps))
    return (hits + 1) / (n_resamples + 1)


# --- null simulations -----------------------------------------------------------------------------

def pattern_pmf(trials, mus, sigma: float) -> np.ndarray:
    """P(k_1, ..., k_K) of one infant with ``trials`` (m_1..m_K) per kind, log-odds ``mu_kind +
    sigma Z`` shared by its kinds (shape (m_1 + 1, ..., m_K + 1), sums to 1)."""
    pmf = None
    for m, mu in zip(trials, mus):
        pk = binom.pmf(np.arange(m + 1)[None, :], m, expit(mu + sigma * _Z)[:, None])  # (Q, m+1)
        pmf = pk if pmf is None else (pmf[..., None] * pk[:, None, :]).reshape(len(_Z), -1)
    pmf = _W @ pmf
    pmf = np.clip(pmf, 0, None)
    return (pmf / pmf.sum()).reshape([int(m) + 1 for m in trials])


def n_patterns(trials) -> int:
    """The outcome patterns a pattern-path test on these per-infant ``trials`` (list of (n,) arrays,
    one per kind) simulates: the sum over distinct designs of prod (m + 1)."""
    designs = np.unique(np.stack([np.asarray(t, int) for t in trials], axis=1), axis=0)
    return int(np.prod(designs + 1, axis=1).sum())


class PatternSims:
    """Null simulations of one group's per-infant values by pattern (the pattern path's
    :class:`.calibrated.Uniforms`): ``trials`` one (n,) array per presentation kind; each call
    returns the mean and variance (ddof 1) over the group's infants of a per-infant value, for
    ``n_sims`` simulated groups, at the same seed (common random numbers across grid points)."""

    def __init__(self, rng: np.random.Generator, n_sims: int, trials):
        trials = [np.asarray(t, int) for t in trials]
        self.n = len(trials[0])
        self.designs, self.sizes = np.unique(np.stack(trials, axis=1), axis=0, return_counts=True)
        self.n_sims = int(n_sims)
        self.seed = int(rng.integers(2**63))
        self.patterns = int(np.prod(self.designs + 1, axis=1).sum())
        if self.patterns > MAX_PATTERNS:
            raise ValueError(f"{self.patterns} outcome patterns exceed the pattern path's bound {MAX_PATTERNS}")

    def moments(self, mus, sigma: float, weights=(1.0,)):
        """(mean, variance) arrays (n_sims,) of the per-infant value ``sum_kind weights[kind] *
        100 k_kind / m_kind`` (a rate: ``(1,)``; a change later - first: ``(-1, 1)``)."""
        pmfs, vals = [], []
        for m in self.designs:
            pmfs.append(pattern_pmf(m, mus, sigma).ravel())
            grids = np.meshgrid(*[100.0 * np.arange(mk + 1) / max(mk, 1) for mk in m], indexing="ij")
            vals.append(sum(w * g for w, g in zip(weights, grids)).ravel())
        step = max(1, CHUNK_CELLS // max(1, self.patterns))
        mean, var = np.empty(self.n_sims), np.empty(self.n_sims)
        for c0 in range(0, self.n_sims, step):
            b = min(step, self.n_sims - c0)
            counts = np.concatenate(
                [np.random.default_rng([self.seed, j, c0]).multinomial(int(nc), p, size=b)
                 for j, (nc, p) in enumerate(zip(self.sizes, pmfs))], axis=1).astype(float)
            v = np.concatenate(vals)
            mu = counts @ v / self.n
            mean[c0:c0 + b] = mu
            var[c0:c0 + b] = np.einsum("bj,bj->b", counts, (v[None, :] - mu[:, None]) ** 2) / max(self.n - 1, 1)
        return mean, var

    def studentized(self, mus, sigma: float, ref: float, weights=(1.0,)) -> np.ndarray:
        mean, var = self.moments(mus, sigma, weights)
        return studentized_from_moments(mean, var, self.n, ref)
