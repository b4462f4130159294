"""Tests on per-infant reach rates calibrated on the bounded (0-100 %) scale.

Per-infant rates are bounded and, away from 50 %, skewed: a sign-flip test or a t test against a
fixed rate assumes a symmetric (or normal) per-infant distribution and over-rejects when the
*population mean* sits at the reference (measured: up to 9.7 % at nominal 5 % for 8 infants).
The tests here are calibrated on the model the claims' null family declares
(``data/infants/claims.json``, ``null_family``):

    infant i reaches on each trial with probability  p_i = expit(mu + u_i),  u_i ~ N(0, sigma^2),
    trials independent given p_i,  sigma in [0, SIGMA_MAX] (SD of the log-odds between infants).

A zero spread (every infant the same rate) gives an infinite statistic and the p-value is the
probability of so extreme a sample under the worst null, never 0; :func:`smallest_p` reports the
smallest p a design can reach.  Every draw comes from a ``numpy.random.Generator`` passed in.
"""

# Notes:
# The model holds the *population mean* E[p_i] at the null value (for a change: the first and later
# presentations share u_i and differ by a log-odds shift; for two groups each has its own SD).
# The statistic is studentized ((mean - reference) / SE on the rate scale, or Welch's), and its
# null distribution is simulated on a grid of nuisance values (the base rate 1-99 %, the infant
# SD 0-SIGMA_MAX).  :func:`calibrated_p` reads the p-value off the grid: a parametric bootstrap at
# the constrained maximum-likelihood base rate, maximised over infant SDs at or above their ML
# value.  Whether that holds the level is a measured fact, not a theorem: the benchmark
# ``benchmarks/bench_infant_test_size.py`` checks it at every null the claims declare, on and off
# the grid.  All grid points share common random numbers (smooth in the nuisance).
from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import brentq
from scipy.special import expit, logit

SIGMA_MAX = 2.0
CHANGE_SD_RULE = "all"  # every test: the ML base rate, the largest p over every infant SD on the grid
SIGMAS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
SIGMAS_COARSE = (0.0, 0.5, 1.0, 1.5, 2.0)
BASE_RATES = (0.01, 0.03, 0.06, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.94, 0.97, 0.99)
_Z, _W = np.polynomial.hermite_e.hermegauss(80)
_W = _W / _W.sum()
TOL = 1e-9


@functools.lru_cache(maxsize=4096)
def location(mean: float, sigma: float) -> float:
    """The log-odds ``mu`` whose population mean ``E[expit(mu + sigma Z)]`` is ``mean`` (0-1)."""
    if not 0 < mean < 1:
        raise ValueError(f"population mean rate {mean} must be strictly between 0 and 1")
    if sigma == 0:
        return float(logit(mean))
    return float(brentq(lambda mu: float(_W @ expit(mu + sigma * _Z)) - mean, -60, 60, xtol=1e-12))


def location_for_share(share: float, sigma: float, trials: int) -> float:
    """``mu`` such that a share ``share`` of infants reach on more than half of ``trials``."""
    from scipy.stats import binom

    def f(mu):
        p = expit(mu + sigma * _Z)
        return float(_W @ binom.sf(trials // 2, trials, p)) - share
    return float(brentq(f, -60, 60, xtol=1e-12))


def studentized(x, ref=0.0, axis=-1):
    """(mean - ref) / (SD / sqrt(n)) along ``axis``; a zero spread gives +-inf (0 at the reference)."""
    x = np.asarray(x, float)
    n = x.shape[axis]
    d = x.mean(axis=axis) - ref
    sd = x.std(axis=axis, ddof=1) if n > 1 else np.zeros_like(d)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d / (sd / np.sqrt(n))
    flat = np.where(d > TOL, np.inf, np.where(d < -TOL, -np.inf, 0.0))
    return np.where(sd <= TOL, flat, t)


def welch(a, b, axis=-1):
    """Welch's statistic (mean(b) - mean(a)) / sqrt(var_a/n_a + var_b/n_b); zero spread: +-inf or 0."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    na, nb = a.shape[axis], b.shape[axis]
    d = b.mean(axis=axis) - a.mean(axis=axis)
    se = np.sqrt(a.var(axis=axis, ddof=1) / na + b.var(axis=axis, ddof=1) / nb)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d / se
    flat = np.where(d > TOL, np.inf, np.where(d < -TOL, -np.inf, 0.0))
    return np.where(se <= TOL, flat, t)


class Uniforms:
    """Common random numbers: one (B, n, max trials) block of uniforms per presentation kind, reused
    at every grid point of the null family (so the supremum is over a smooth surface)."""

    MAX_CELLS = 30_000_000  # uniforms per block: large designs get fewer simulations (reported)

    def __init__(self, rng: np.random.Generator, n_sims: int, trials):
        trials = [np.asarray(t, int) for t in trials]
        cells = max(1, max(len(t) * max(1, int(t.max(initial=1))) for t in trials))
        n_sims = int(min(n_sims, max(1000, self.MAX_CELLS // cells)))
        self.n_sims = n_sims
        self.trials = trials
        self.z = rng.standard_normal((n_sims, len(trials[0])))
        self.u = [rng.random((n_sims, len(t), max(1, int(t.max(initial=1))))) for t in trials]
        self.mask = [np.arange(u.shape[2])[None, :] < t[:, None] for u, t in zip(self.u, trials)]

    def rates(self, kind: int, mu: float, sigma: float, z=None) -> np.ndarray:
        """(B, n) per-infant rates (%) at log-odds ``mu + sigma * z_i``."""
        z = self.z if z is None else z
        p = expit(mu + sigma * z)
        k = np.sum((self.u[kind] < p[:, :, None]) & self.mask[kind][None], axis=2)
        return 100.0 * k / np.maximum(self.trials[kind], 1)[None, :]


def sup_p(t_obs, tables, side: str) -> tuple[np.ndarray, np.ndarray]:
    """The largest Monte-Carlo p-value over the null ``tables`` (sorted null statistics, one row per
    grid point); ``side`` 'less' rejects for small, 'greater' for large statistics.  Returns (p, the
    index of the worst grid point).  Ties count as at least as extreme; p >= 1/(B+1)."""
    t = np.atleast_1d(np.asarray(t_obs, float))
    ps = []
    for tab in tables:
        B = len(tab)
        if side == "less":
            hits = np.searchsorted(tab, t + TOL, side="right")
        elif side == "greater":
            hits = B - np.searchsorted(tab, t - TOL, side="left")
        else:
            raise ValueError(f"side must be 'less' or 'greater', got {side!r}")
        ps.append((1 + hits) / (B + 1))
    ps = np.array(ps)
    return ps.max(axis=0), ps.argmax(axis=0)


_ZQ, _WQ = np.polynomial.hermite_e.hermegauss(40)
_LWQ = np.log(_WQ / _WQ.sum())


class Patterns:
    """Per-infant count patterns of D data sets, deduplicated: the likelihood of a grid point is
    computed once per distinct (k, m) pattern (there are few), not once per infant."""

    def __init__(self, counts):
        arrs = [np.broadcast_to(np.asarray(x, float), np.shape(counts[0][0])) for km in counts for x in km]
        self.shape = arrs[0].shape
        stacked = np.stack([a.reshape(-1) for a in arrs], axis=1)
        self.unique, self.inverse = np.unique(stacked, axis=0, return_inverse=True)
        self.inverse = self.inverse.reshape(self.shape)
        self.n_kinds = len(counts)

    def loglik(self, mus, sigma: float) -> np.ndarray:
        """Sum over infants of the log-likelihood (up to a constant) at kinds' log-odds ``mus``."""
        from scipy.special import log_expit, logsumexp

        ll = 0.0
        for j, mu in enumerate(mus):
            eta = mu + sigma * _ZQ
            k, m = self.unique[:, 2 * j, None], self.unique[:, 2 * j + 1, None]
            ll = ll + k * log_expit(eta) + (m - k) * log_expit(-eta)
        per_pattern = logsumexp(ll + _LWQ, axis=-1)
        return per_pattern[self.inverse].sum(axis=-1)


def loglik(counts, mus, sigma: float) -> np.ndarray:
    """Log-likelihood (up to a constant) of per-infant counts under the random-intercept model:
    ``counts`` a list of (k, m) pairs, one per presentation kind (arrays (..., n)), ``mus`` the
    kinds' log-odds; the infant's u is shared by its kinds.  Returns the sum over infants (...)."""
    return Patterns(counts).loglik(mus, sigma)


def _admissible(grid, sd_rule: str) -> np.ndarray:
    """(grid, grid) matrix: grid point j is used when the ML grid point is i iff j has i's base
    rate and (``sd_rule`` 'above_ml') every infant SD at least i's, or ('all') any SD."""
    rk = [k for k in ("first_rate", "rate_a") if k in grid[0]]
    sk = [k for k in ("sigma", "sigma_a", "sigma_b") if k in grid[0]]
    return np.array([[all(gj[k] == gi[k] for k in rk) and
                      (sd_rule == "all" or all(gj[k] >= gi[k] - 1e-12 for k in sk))
                      for gj in grid] for gi in grid])


def calibrated_p(t_obs, tables: dict, side: str, loglik_fn) -> np.ndarray:
    """The p-value of a parametric bootstrap under the constrained null, maximised over the
    infant SD: the null model's base rate is the grid's maximum-likelihood value under the null
    (a parametric bootstrap from the ML mixed model under the constrained null), and the p-value
    is the largest Monte-Carlo p over the infant SDs on the grid (ML underestimates the SD with
    8 infants, and a too-small SD makes a bootstrap liberal).  Every test
    uses ``sd_rule`` 'all' (the supremum over every SD on the grid): 'above_ml' (SDs at or above
    the ML SD only) was measured liberal (6.25 % at nominal 5 % for a decline test at a 10 % rate,
    SD 2)."""
    t = np.atleast_1d(np.asarray(t_obs, float))
    ps = np.array([sup_p(t, [tab], side)[0] for tab in tables["tables"]])  # (grid, D)
    ll = np.array([loglik_fn(g) for g in tables["grid"]]).reshape(len(tables["grid"]), -1)
    if "admissible" not in tables:
        tables["admissible"] = _admissible(tables["grid"], tables.get("sd_rule", "all"))
    use = tables["admissible"][ll.argmax(axis=0)].T  # (grid, D)
    return np.where(use, ps, 0.0).max(axis=0)


# --- one sample: a mean rate against a fixed reference ------------------------------------------------

def mean_tables(trials, ref_pct: float, rng: np.random.Generator, n_sims: int = 20_000, sigmas=SIGMAS):
    """Null tables of the studentized mean rate when the population mean is ``ref_pct`` (above
    :data:`.patterns.PATTERN_ABOVE` infants simulated by pattern, :class:`.patterns.PatternSims`)."""
    U = _sims(rng, n_sims, [trials])
    tabs, grid = [], []
    for s in sigmas:
        mu = location(ref_pct / 100, s)
        tabs.append(np.sort(_null_t(U, mu, s, ref_pct)))
        grid.append({"sigma": s, "mus": (mu,)})
    return {"tables": tabs, "grid": grid, "n_sims": U.n_sims, "nuisance_dof": 1}


def _sims(rng, n_sims, trials):
    """The null simulations of a design: infant by infant (:class:`Uniforms`), or by pattern above
    :data:`.patterns.PATTERN_ABOVE` infants (:class:`.patterns.PatternSims`, the same distribution)."""
    from . import patterns

    if patterns.use_patterns(len(np.atleast_1d(trials[0]))):
        return patterns.PatternSims(rng, n_sims, trials)
    return Uniforms(rng, n_sims, trials)


def _null_t(U, mu, sigma, ref):
    """Simulated studentized mean rates (kind 0) at log-odds ``mu + sigma z`` against ``ref``."""
    if isinstance(U, Uniforms):
        return studentized(U.rates(0, mu, sigma), ref)
    return U.studentized((mu,), sigma, ref)


def _one_sample_ll(counts):
    pat = Patterns(counts)
    return lambda g: pat.loglik(g["mus"], g["sigma"])


def _smallest(tables, side):
    """The smallest p the design can give (the most extreme sample, at the least favourable grid
    point)."""
    return float(sup_p(-np.inf if side == "less" else np.inf, tables["tables"], side)[0][0])


def mean_test(k, trials, ref_pct: float, alternative: str, rng: np.random.Generator, *,
              n_sims: int = 20_000, tables=None) -> dict:
    """Is the population mean rate below (``alternative='less'``) or above ``ref_pct``?

    ``k``, ``trials``: per-infant successes and trials, shape (n,) or (D, n) for D data sets of one
    design.  Calibrated on the logit-normal null with the population mean at ``ref_pct`` and infant
    SD in [0, SIGMA_MAX] (:func:`calibrated_p`)."""
    k = np.asarray(k, float)
    trials = np.asarray(trials, int)
    tables = tables or mean_tables(trials, ref_pct, rng, n_sims)
    rates = 100 * k / trials
    t = studentized(rates, ref_pct)
    p = calibrated_p(t, tables, alternative, _one_sample_ll([(k, trials)]))
    return {"estimate": rates.mean(axis=-1), "p": p if k.ndim > 1 else float(p[0]),
            "smallest_p": _smallest(tables, alternative),
            "method": f"studentized mean vs {ref_pct:g} %, calibrated on the logit-normal null "
                      f"(population mean {ref_pct:g} %, infant SD 0-{SIGMA_MAX:g}; bootstrap at the constrained ML base rate, sup over SDs on "
                      f"{len(tables['grid'])} grid points x {tables['n_sims']} simulations, seeded)"}


# --- one sample: a change between first and later presentations ----------------------------------------

def mean_interval(k, trials, rng: np.random.Generator, *, level: float = 0.95, step_pct: float = 0.5,
                  n_sims: int = 2000, sigmas=SIGMAS) -> np.ndarray:
    """Interval for the population mean rate (%) by inverting the calibrated test: every value
    r0 on a grid of ``step_pct`` whose two one-sided calibrated p-values both exceed
    (1 - level) / 2.  ``k``: (n,) or (D, n); returns (2,) or (D, 2).  Coverage checked by
    simulation (:func:`.operating.interval_coverage`)."""
    k = np.atleast_2d(np.asarray(k, float))
    trials = np.asarray(trials, int)
    rates = 100 * k / trials
    U = _sims(rng, n_sims, [trials])
    a2 = (1 - level) / 2
    if len(k) == 1:  # one data set: bisect each end (the accepted set is an interval)
        return _bisect_interval(rates[0], U, a2, step_pct, sigmas)
    grid = np.arange(step_pct, 100, step_pct)
    ok = np.zeros((len(k), len(grid)), bool)
    for j, r0 in enumerate(grid):
        tabs = [np.sort(_null_t(U, location(r0 / 100, s), s, r0)) for s in sigmas]
        t = studentized(rates, r0)
        ok[:, j] = (sup_p(t, tabs, "less")[0] > a2) & (sup_p(t, tabs, "greater")[0] > a2)
    lo = np.where(ok.any(1), grid[np.argmax(ok, axis=1)] - step_pct / 2, rates.mean(1))
    hi = np.where(ok.any(1), grid[len(grid) - 1 - np.argmax(ok[:, ::-1], axis=1)] + step_pct / 2, rates.mean(1))
    out = np.stack([np.clip(lo, 0, 100), np.clip(hi, 0, 100)], axis=1)
    return out[0] if out.shape[0] == 1 else out


def _accepts(rates, U, r0, a2, sigmas) -> bool:
    tabs = [np.sort(_null_t(U, location(r0 / 100, s), s, r0)) for s in sigmas]
    t = studentized(rates, r0)
    return bool((sup_p(t, tabs, "less")[0][0] > a2) & (sup_p(t, tabs, "greater")[0][0] > a2))


def _bisect_interval(rates, U, a2, step_pct, sigmas) -> np.ndarray:
    """The ends of the accepted set for one data set by bisection to ``step_pct``."""
    m = float(np.clip(rates.mean(), step_pct, 100 - step_pct))
    ends = []
    for target in (step_pct / 2, 100 - step_pct / 2):
        if _accepts(rates, U, target, a2, sigmas):
            ends.append(0.0 if target < 50 else 100.0)
            continue
        inside, outside = m, target  # accepted (the estimate), rejected
        while abs(inside - outside) > step_pct:
            mid = 0.5 * (inside + outside)
            if _accepts(rates, U, mid, a2, sigmas):
                inside = mid
            else:
                outside = mid
        ends.append(outside)
    return np.array([min(ends[0], m), max(ends[1], m)])
