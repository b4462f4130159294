"""Small-sample inference on per-infant summaries (the infant is the unit of analysis).

With 8-24 infants, large-sample tests mislead (robust-SE GEE rejected 8.7 % at nominal 5 % in
simulation).  Used by the claims (:mod:`.claims_analysis`):

* :func:`studentized_permutation_test` -- Welch's statistic over all relabellings (exact when
  there are at most ``max_exact``, else a seeded Monte-Carlo set with the observed labelling
  counted, so p >= 1/(B+1)): the permutation half of the group claims' test, valid when the
  groups' spreads differ (the raw difference of means is not);
* :func:`t_interval`, :func:`welch_interval`, :func:`clopper_pearson` -- intervals whose
  coverage is checked by simulation (:func:`.operating.interval_coverage`);
* :func:`gee_small_sample`, :func:`gee_contrast` -- secondary: GEE with the bias-reduced
  (Mancl-DeRouen type) covariance, separation detected first, and a t reference on clusters -
  parameters degrees of freedom.
"""

# Notes:
# Kept as tools, no longer any claim's primary test (their level fails for bounded rates or
# unequal spreads, see ``benchmarks/bench_infant_test_size.py`` and the CHANGELOG, 0.3.0):
# :func:`permutation_test` (raw difference of means), :func:`sign_flip_test` (assumes symmetry),
# :func:`tost` (t-based equivalence), :func:`bootstrap_ci` (percentile; covered 84-94 %).  The
# calibrated tests on the bounded rate scale are in :mod:`.calibrated`.
#
# Every random draw comes from a ``numpy.random.Generator`` the caller passes.
from __future__ import annotations

import functools
import itertools
import math
import warnings

import numpy as np
from scipy import stats as sps

from . import patterns

MAX_EXACT = 20_000


@functools.lru_cache(maxsize=8)
def _exact_masks(n: int, k: int) -> np.ndarray:
    idx = np.array(list(itertools.combinations(range(n), k)))
    mask = np.zeros((len(idx), n), bool)
    mask[np.arange(len(idx))[:, None], idx] = True
    mask.setflags(write=False)
    return mask


@functools.lru_cache(maxsize=4)
def _exact_signs(n: int) -> np.ndarray:
    s = np.array(list(itertools.product((-1.0, 1.0), repeat=n)))
    s.setflags(write=False)
    return s


def _relabellings(n: int, k: int, rng: np.random.Generator, n_resamples: int, max_exact: int):
    """Group-``b`` masks (R, n): every relabelling when there are at most ``max_exact``, else a
    seeded Monte-Carlo set; with the count to add for the observed labelling (0 exact, 1 MC) and
    the number of relabellings."""
    total = math.comb(n, k)
    if total <= max_exact:
        return _exact_masks(n, k), 0, total
    mask = np.zeros((n_resamples, n), bool)
    perm = np.argsort(rng.random((n_resamples, n)), axis=1)[:, :k]
    mask[np.arange(n_resamples)[:, None], perm] = True
    return mask, 1, total


def _comb_exceeds(n: int, k: int, limit: int) -> bool:
    """Whether C(n, k) > ``limit``, stopping as soon as it is (C(66,667, 22,222) itself takes seconds)."""
    k = min(k, n - k)
    c = 1
    for i in range(k):
        c = c * (n - i) // (i + 1)
        if c > limit:
            return True
    return c > limit


def permutation_test(a, b, rng: np.random.Generator, *, alternative: str = "two-sided",
                     n_resamples: int = 10_000, max_exact: int = MAX_EXACT) -> dict:
    """Permutation test of mean(b) - mean(a) (per-infant values); returns estimate, p, method."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    x = np.concatenate([a, b])
    n, k = len(x), len(b)
    obs = b.mean() - a.mean()
    mask, extra, total = _relabellings(n, k, rng, n_resamples, max_exact)
    method = (f"exact permutation ({total} relabellings)" if not extra else
              f"Monte-Carlo permutation ({n_resamples} relabellings, seeded)")
    sb = (mask * x).sum(axis=1) / k
    sa = ((~mask) * x).sum(axis=1) / (n - k)
    return {"estimate": float(obs), "p": _resampling_p(sb - sa, obs, alternative, extra), "method": method}


def studentized_permutation_test(a, b, rng: np.random.Generator, *, alternative: str = "two-sided",
                                 n_resamples: int = 20_000, max_exact: int = MAX_EXACT, chunk: int = 64) -> dict:
    """Permutation test of Welch's statistic (mean(b) - mean(a)) / SE_Welch on per-infant values.

    Exact under exchangeability (all relabellings when there are at most ``max_exact``, else a
    seeded Monte-Carlo set with the observed labelling counted) and, because the statistic is
    studentized, asymptotically valid when the groups' spreads differ (Janssen 1997, Statist.
    Probab. Lett. 36:9) -- a raw difference of means is not (measured: 10 % at nominal 5 % for
    8 vs 16 infants with infant SDs 2 and 0.5).  ``a``, ``b``: shape (n,) or (D, n) for D data sets
    sharing one set of relabellings.  Zero spread in both groups gives an infinite statistic.
    Above :data:`.patterns.PATTERN_ABOVE` infants the relabellings are drawn by pattern
    (:func:`.patterns.permutation_p`: the same distribution, memory bounded; each data set its own
    draws)."""
    from .calibrated import welch

    a, b = np.asarray(a, float), np.asarray(b, float)
    single = a.ndim == 1
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    x = np.concatenate([a, b], axis=1)
    n, k = x.shape[1], b.shape[1]
    if patterns.use_patterns(n) and _comb_exceeds(n, k, max_exact):  # a large study: relabel by pattern
        obs, est = welch(a, b), b.mean(axis=1) - a.mean(axis=1)
        p = np.array([patterns.permutation_p(ai, bi, oi, rng, n_resamples, alternative)
                      for ai, bi, oi in zip(a, b, obs)])
        return {"estimate": float(est[0]) if single else est, "p": float(p[0]) if single else p,
                "method": f"Monte-Carlo studentized permutation (Welch t, {n_resamples} relabellings drawn by "
                          "pattern, seeded)",
                "smallest_p": float(_smallest_two_sided(None, 1, n_resamples, alternative))}
    mask, extra, total = _relabellings(n, k, rng, n_resamples, max_exact)
    method = (f"exact studentized permutation (Welch t, {total} relabellings)" if not extra else
              f"Monte-Carlo studentized permutation (Welch t, {n_resamples} relabellings, seeded)")
    M = mask.astype(float)
    obs = welch(a, b)
    est = b.mean(axis=1) - a.mean(axis=1)
    p = np.empty(len(x))
    x = x - x.mean(axis=1, keepdims=True)  # Welch's t is shift-invariant; centring keeps the sums exact
    for s in range(0, len(x), chunk):
        xs = x[s:s + chunk]
        s1b, s2b = xs @ M.T, (xs**2) @ M.T
        s1a, s2a = xs.sum(1, keepdims=True) - s1b, (xs**2).sum(1, keepdims=True) - s2b
        t = patterns.welch_from_sums(s1b, s2b, s1a, s2a, n, k)
        o = obs[s:s + chunk, None]
        eps = np.where(np.isfinite(o), 1e-9 * np.maximum(1.0, np.abs(o)), 0.0)
        if alternative == "greater":
            hits = np.sum(t >= o - eps, axis=1)
        elif alternative == "less":
            hits = np.sum(t <= o + eps, axis=1)
        else:
            hits = np.sum(np.abs(t) >= np.abs(o) - eps, axis=1)
        p[s:s + chunk] = (hits + extra) / (t.shape[1] + extra)
    return {"estimate": float(est[0]) if single else est, "p": float(p[0]) if single else p,
            "method": method, "smallest_p": float(_smallest_two_sided(total, extra, n_resamples, alternative))}


def _smallest_two_sided(total, extra, n_resamples, alternative):
    """The smallest p a permutation test can return (the observed labelling and, two-sided, its
    mirror image when the groups are of equal size, always count)."""
    if extra:
        return 1 / (n_resamples + 1)
    return (2 if alternative == "two-sided" else 1) / total


def _resampling_p(null_stats: np.ndarray, obs: float, alternative: str, extra: int) -> float:
    """The share of resampled statistics at least as extreme as ``obs`` (``extra`` = 1 counts the
    observed arrangement for Monte-Carlo sets, so p >= 1/(B+1)); ties within 1e-12 count."""
    eps = 1e-9 * max(1.0, abs(obs)) if np.isfinite(obs) else 0.0
    if alternative == "greater":
        hits = np.sum(null_stats >= obs - eps)
    elif alternative == "less":
        hits = np.sum(null_stats <= obs + eps)
    else:
        hits = np.sum(np.abs(null_stats) >= abs(obs) - eps)
    return float(min(1.0, (hits + extra) / (len(null_stats) + extra)))


def sign_flip_test(x, mu0: float, rng: np.random.Generator, *, alternative: str = "two-sided",
                   n_resamples: int = 20_000) -> dict:
    """Test the mean of per-infant values against ``mu0`` by flipping the signs of x - mu0
    (exact for up to 14 infants; symmetric null)."""
    d = np.asarray(x, float) - mu0
    n = len(d)
    if n <= 14:
        signs = _exact_signs(n)
        extra, method = 0, f"exact sign-flip ({2 ** n} flips)"
    else:
        signs = rng.choice((-1.0, 1.0), size=(n_resamples, n))
        extra, method = 1, f"Monte-Carlo sign-flip ({n_resamples} flips, seeded)"
    stat = (signs * d).mean(axis=1)
    return {"estimate": float(np.mean(x)), "p": _resampling_p(stat, d.mean(), alternative, extra),
            "method": method}


def tost(x, delta: float, *, y=None) -> dict:
    """Equivalence within +-``delta``: two one-sided t tests on per-infant values ``x`` (or on the
    difference of two groups, Welch, when ``y`` is given).  p is the larger one-sided p; a
    degenerate sample (zero spread) is equivalent iff its mean lies strictly inside the bounds."""
    x = np.asarray(x, float)
    if y is None:
        m, se, df = x.mean(), x.std(ddof=1) / np.sqrt(len(x)), len(x) - 1
    else:
        y = np.asarray(y, float)
        va, vb = x.var(ddof=1) / len(x), y.var(ddof=1) / len(y)
        m, se = y.mean() - x.mean(), np.sqrt(va + vb)
        df = (va + vb) ** 2 / (va**2 / (len(x) - 1) + vb**2 / (len(y) - 1)) if va + vb > 0 else 1
    if se == 0:
        p = 0.0 if -delta < m < delta else 1.0
    else:
        p_low = sps.t.sf((m + delta) / se, df)   # H0: mean <= -delta
        p_high = sps.t.cdf((m - delta) / se, df)  # H0: mean >= +delta
        p = float(max(p_low, p_high))
    return {"estimate": float(m), "p": float(p), "delta": float(delta),
            "method": f"TOST (t, +-{delta:g})"}


def bootstrap_ci(values, rng: np.random.Generator, *, groups=None, level: float = 0.95,
                 n_resamples: int = 5_000, stat=None) -> list:
    """Percentile CI resampling infants (within each group if ``groups`` is given)."""
    v = np.asarray(values, float)
    stat = stat or (lambda s: s.mean(axis=-1))
    if groups is None:
        idx = rng.integers(0, len(v), (n_resamples, len(v)))
        boots = stat(v[idx])
    else:
        groups = np.asarray(groups)
        labels = list(dict.fromkeys(groups.tolist()))
        parts = []
        for g in labels:
            vg = v[groups == g]
            parts.append(vg[rng.integers(0, len(vg), (n_resamples, len(vg)))])
        boots = stat(*parts)
    lo, hi = np.quantile(boots, [(1 - level) / 2, (1 + level) / 2])
    return [float(lo), float(hi)]


def t_interval(x, level: float = 0.95) -> np.ndarray:
    """Student t interval for the mean of per-infant values ``x`` ((n,) or (D, n))."""
    x = np.atleast_2d(np.asarray(x, float))
    n = x.shape[1]
    m, se = x.mean(1), x.std(1, ddof=1) / np.sqrt(n)
    q = sps.t.ppf(0.5 + level / 2, n - 1)
    out = np.stack([m - q * se, m + q * se], axis=1)
    return out[0] if out.shape[0] == 1 else out


def welch_interval(a, b, level: float = 0.95) -> np.ndarray:
    """Welch interval for mean(b) - mean(a) ((n,) or (D, n) each); zero spread: a point."""
    a, b = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(b, float))
    va, vb = a.var(1, ddof=1) / a.shape[1], b.var(1, ddof=1) / b.shape[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        df = (va + vb) ** 2 / (va**2 / (a.shape[1] - 1) + vb**2 / (b.shape[1] - 1))
    df = np.where(np.isfinite(df), df, min(a.shape[1], b.shape[1]) - 1)
    q = sps.t.ppf(0.5 + level / 2, df)
    d = b.mean(1) - a.mean(1)
    out = np.stack([d - q * np.sqrt(va + vb), d + q * np.sqrt(va + vb)], axis=1)
    return out[0] if out.shape[0] == 1 else out


def clopper_pearson(x, n, level: float = 0.95) -> np.ndarray:
    """Exact (Clopper-Pearson) interval for a share x / n, in %."""
    x = np.asarray(x, float)
    a = (1 - level) / 2
    with np.errstate(invalid="ignore"):
        lo = np.where(x > 0, sps.beta.ppf(a, x, n - x + 1), 0.0)
        hi = np.where(x < n, sps.beta.ppf(1 - a, x + 1, n - x), 1.0)
    return 100 * np.stack([lo, hi], axis=-1)


def separation(y, groups) -> list[str]:
    """Groups (e.g. age groups at the far distances) whose responses are all 0 or all 1."""
    y = np.asarray(y)
    groups = np.asarray(groups)
    out = []
    for g in dict.fromkeys(groups.tolist()):
        s = y[groups == g]
        if len(s) and (s.min() == s.max()):
            out.append(f"{g}: all {int(s[0])} ({len(s)} trials)")
    return out


def gee_small_sample(formula: str, df, groups: str = "infant_id", separation_by: str | None = None) -> dict:
    """Secondary: binomial GEE, exchangeable, bias-reduced covariance, t(clusters - params) reference.

    Separation is handled as for the mixed model: a level of ``separation_by`` with all-0 or
    all-1 responses is detected before fitting and no coefficient is given (the per-infant tests
    are the answer); a coefficient that diverges anyway (|log-odds| > 10) is not reported either.
    """
    import statsmodels.api as sm
    import statsmodels.formula.api as smf

    notes = []
    if separation_by is not None:
        sep = separation(df["reached"].to_numpy(), df[separation_by].to_numpy())
        if sep:
            return {"table": None, "separated": True, "result": None,
                    "notes": [f"separation ({'; '.join(sep)}): the log-odds diverge; no coefficient is "
                              "reported -- see the per-infant tests"]}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            m = smf.gee(formula, groups=groups, data=df, family=sm.families.Binomial(),
                        cov_struct=sm.cov_struct.Exchangeable())
            res = m.fit(cov_type="bias_reduced")
        except Exception as exc:  # noqa: BLE001 - a failed fit is a result to report
            return {"table": None, "notes": [f"{type(exc).__name__}: {exc}"], "separated": False, "result": None}
    notes += sorted({f"{w.category.__name__}: {str(w.message).splitlines()[0]}" for w in caught})
    n_clusters = df[groups].nunique()
    dfree = max(1, n_clusters - len(res.params))
    se = np.asarray(res.bse, float)
    est = np.asarray(res.params, float)
    huge = np.abs(est) > 10
    separated = bool(np.any(huge) or not np.all(np.isfinite(se)))
    q = sps.t.ppf(0.975, dfree)
    tab = []
    for name, b, s, big in zip(res.params.index, est, se, huge):
        if big or not np.isfinite(s):
            tab.append({"term": name, "estimate": None, "ci_low": None, "ci_high": None, "p": None})
        else:
            tab.append({"term": name, "estimate": float(b), "ci_low": float(b - q * s),
                        "ci_high": float(b + q * s), "p": float(2 * sps.t.sf(abs(b / s), dfree))})
    if separated:
        notes.append("separation: a coefficient diverged (|log-odds| > 10) and is not reported; "
                     "the per-infant permutation test is the answer")
    return {"table": tab, "notes": notes, "separated": separated, "df": int(dfree),
            "method": f"GEE, bias-reduced covariance, t({dfree}) reference", "result": res}


def gee_contrast(g: dict, weights: dict, level: float = 0.95) -> dict | None:
    """A linear contrast sum(w * coefficient) of a :func:`gee_small_sample` fit with the fit's
    t(clusters - parameters) reference and bias-reduced covariance; ``None`` when the fit failed
    or is separated (the per-infant tests are the answer then)."""
    res = g.get("result")
    if res is None or g["separated"]:
        return None
    names = list(res.params.index)
    L = np.array([weights.get(n, 0.0) for n in names])
    b = float(L @ np.asarray(res.params, float))
    se = float(np.sqrt(L @ np.asarray(res.cov_params(), float) @ L))
    q = sps.t.ppf(0.5 + level / 2, g["df"])
    return {"log_odds": b, "ci_low": b - q * se, "ci_high": b + q * se,
            "p": float(2 * sps.t.sf(abs(b / se), g["df"])) if se > 0 else None,
            "odds_ratio": float(np.exp(b)), "reference": f"t({g['df']})"}
