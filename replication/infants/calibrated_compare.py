"""Calibrated tests that compare two rates: a change within infants (first vs later
presentations) and a difference between walking groups, with their equivalence (TOST) forms.

The same construction as :mod:`replication.infants.calibrated` (a studentized statistic whose null
distribution is simulated from the random-intercept model on a grid of nuisance values, read off
by :func:`~replication.infants.calibrated.calibrated_p`), for two rates instead of one.
"""
from __future__ import annotations

import numpy as np

from .calibrated import (BASE_RATES, CHANGE_SD_RULE, SIGMA_MAX, SIGMAS_COARSE, Patterns, Uniforms,
                         _one_sample_ll, _sims, _smallest, calibrated_p, location, studentized, welch)


def change_tables(m_first, m_later, delta_pp: float, rng: np.random.Generator, *, n_sims: int = 6000,
                  sigmas=SIGMAS_COARSE, base_rates=BASE_RATES):
    """Null tables of the studentized mean change (later - first, pp) when the population mean
    change is exactly ``delta_pp``, for every (first-presentation rate, sigma) on the grid."""
    U = _sims(rng, n_sims, [m_first, m_later])
    tabs, grid = [], []
    for r1 in base_rates:
        r2 = r1 + delta_pp / 100
        if not 0.005 <= r2 <= 0.995:
            continue
        for s in sigmas:
            mus = (location(r1, s), location(r2, s))
            if isinstance(U, Uniforms):
                ch = U.rates(1, mus[1], s) - U.rates(0, mus[0], s)
                tabs.append(np.sort(studentized(ch, delta_pp)))
            else:  # by pattern (a large study): the same distribution
                tabs.append(np.sort(U.studentized(mus, s, delta_pp, weights=(-1.0, 1.0))))
            grid.append({"first_rate": r1, "sigma": s, "change_pp": delta_pp, "mus": mus})
    return {"tables": tabs, "grid": grid, "n_sims": U.n_sims, "nuisance_dof": 2, "sd_rule": CHANGE_SD_RULE}


def _change(k1, m1, k2, m2):
    return 100 * np.asarray(k2, float) / np.asarray(m2) - 100 * np.asarray(k1, float) / np.asarray(m1)


def decline_test(k1, m1, k2, m2, rng: np.random.Generator, *, n_sims: int = 6000, tables=None) -> dict:
    """Is the population mean change (later - first) below 0?  Calibrated one-sided test."""
    ch = _change(k1, m1, k2, m2)
    tables = tables or change_tables(m1, m2, 0.0, rng, n_sims=n_sims)
    ll = _one_sample_ll([(k1, m1), (k2, m2)])
    p = calibrated_p(studentized(ch, 0.0), tables, "less", ll)
    return {"estimate": ch.mean(axis=-1), "p": p if ch.ndim > 1 else float(p[0]),
            "smallest_p": _smallest(tables, "less"),
            "method": "studentized mean change < 0, calibrated on the logit-normal null (no change; "
                      f"first-presentation rate 1-99 %, infant SD 0-{SIGMA_MAX:g}; bootstrap at the constrained ML base rate, sup over SDs on "
                      f"{len(tables['grid'])} grid points x {tables['n_sims']} simulations)"}


def tost_change(k1, m1, k2, m2, delta_pp: float, rng: np.random.Generator, *, n_sims: int = 6000,
                tables=None) -> dict:
    """Equivalence of the mean change within +-``delta_pp``: two one-sided calibrated tests (TOST)
    whose nulls are the population mean change at -delta and at +delta, at every base rate and
    sigma of the grid (rates near 0 % and 100 % included); p is the larger of the two."""
    ch = _change(k1, m1, k2, m2)
    if tables is None:
        tables = (change_tables(m1, m2, -delta_pp, rng, n_sims=n_sims),
                  change_tables(m1, m2, delta_pp, rng, n_sims=n_sims))
    lo, hi = tables
    ll = _one_sample_ll([(k1, m1), (k2, m2)])
    p = np.maximum(calibrated_p(studentized(ch, -delta_pp), lo, "greater", ll),
                   calibrated_p(studentized(ch, delta_pp), hi, "less", ll))
    return {"estimate": ch.mean(axis=-1), "p": p if ch.ndim > 1 else float(p[0]),
            "smallest_p": max(_smallest(lo, "greater"), _smallest(hi, "less")),
            "method": f"TOST within +-{delta_pp:g} pp, each side calibrated on the logit-normal null "
                      f"(change at -+{delta_pp:g} pp; first-presentation rate 1-99 %, infant SD 0-{SIGMA_MAX:g}; "
                      f"bootstrap at the constrained ML base rate, sup over SDs on {len(lo['grid']) + len(hi['grid'])} grid points x {lo['n_sims']} simulations)"}


# --- two groups -----------------------------------------------------------------------------------------

def group_tables(trials_a, trials_b, delta_pp: float, rng: np.random.Generator, *, n_sims: int = 4000,
                 sigmas=(0.0, 0.5, 1.0, 2.0), base_rates=BASE_RATES[::2], two_sided: bool = False):
    """Null tables of Welch's statistic of (mean(b) - mean(a) - delta) when the population means
    differ by exactly ``delta_pp``, for every (rate of a, sigma_a, sigma_b) on the grid
    (``two_sided``: of its absolute value)."""
    from . import patterns

    if patterns.use_patterns(len(np.atleast_1d(trials_a)) + len(np.atleast_1d(trials_b))):
        return _group_tables_by_pattern(trials_a, trials_b, delta_pp, rng, n_sims, sigmas, base_rates, two_sided)
    U = Uniforms(rng, n_sims, [trials_a, trials_b])
    za, zb = U.z, rng.standard_normal((U.n_sims, len(np.atleast_1d(trials_b))))
    tabs, grid = [], []
    b_cache = {}
    for ra in base_rates:
        rb = ra + delta_pp / 100
        if not 0.005 <= rb <= 0.995:
            continue
        for sa in sigmas:
            mua = location(ra, sa)
            a = U.rates(0, mua, sa, za)
            for sb in sigmas:
                mub = location(rb, sb)
                if (rb, sb) not in b_cache:
                    b_cache[(rb, sb)] = U.rates(1, mub, sb, zb) - delta_pp
                t = welch(a, b_cache[(rb, sb)])
                tabs.append(np.sort(np.abs(t) if two_sided else t))
                grid.append({"rate_a": ra, "sigma_a": sa, "sigma_b": sb, "difference_pp": delta_pp,
                             "mus": (mua, mub)})
    return {"tables": tabs, "grid": grid, "n_sims": U.n_sims, "nuisance_dof": 3}


def _group_tables_by_pattern(trials_a, trials_b, delta_pp, rng, n_sims, sigmas, base_rates, two_sided):
    """:func:`group_tables` of a large study (more than :data:`.patterns.PATTERN_ABOVE` infants in
    the two groups): each group simulated by pattern (:class:`.patterns.PatternSims`), the same
    grid and statistic."""
    from .patterns import PatternSims, welch_from_moments

    A, B = PatternSims(rng, n_sims, [trials_a]), PatternSims(rng, n_sims, [trials_b])
    tabs, grid, a_cache, b_cache = [], [], {}, {}
    for ra in base_rates:
        rb = ra + delta_pp / 100
        if not 0.005 <= rb <= 0.995:
            continue
        for sa in sigmas:
            mua = location(ra, sa)
            if (ra, sa) not in a_cache:
                a_cache[(ra, sa)] = A.moments((mua,), sa)
            for sb in sigmas:
                mub = location(rb, sb)
                if (rb, sb) not in b_cache:
                    b_cache[(rb, sb)] = B.moments((mub,), sb)
                (ma, va), (mb, vb) = a_cache[(ra, sa)], b_cache[(rb, sb)]
                t = welch_from_moments(ma, va, A.n, mb - delta_pp, vb, B.n)
                tabs.append(np.sort(np.abs(t) if two_sided else t))
                grid.append({"rate_a": ra, "sigma_a": sa, "sigma_b": sb, "difference_pp": delta_pp,
                             "mus": (mua, mub)})
    return {"tables": tabs, "grid": grid, "n_sims": A.n_sims, "nuisance_dof": 3}


def _two_group_ll(ka, ma, kb, mb):
    pa, pb = Patterns([(ka, ma)]), Patterns([(kb, mb)])
    return lambda g: pa.loglik(g["mus"][:1], g["sigma_a"]) + pb.loglik(g["mus"][1:], g["sigma_b"])


def groups_test(ka, ma, kb, mb, rng: np.random.Generator, *, n_sims: int = 4000, tables=None) -> dict:
    """Two-sided test of equal population mean rates (Welch statistic), calibrated on the
    logit-normal null with unequal infant SDs (0-SIGMA_MAX) and any common base rate."""
    a, b = 100 * np.asarray(ka, float) / ma, 100 * np.asarray(kb, float) / mb
    tables = tables or group_tables(ma, mb, 0.0, rng, n_sims=n_sims, two_sided=True)
    p = calibrated_p(np.abs(welch(a, b)), tables, "greater", _two_group_ll(ka, ma, kb, mb))
    return {"estimate": b.mean(axis=-1) - a.mean(axis=-1), "p": p if a.ndim > 1 else float(p[0]),
            "smallest_p": _smallest(tables, "greater"),
            "method": "two-sided Welch statistic calibrated on the logit-normal null (equal population "
                      f"means, unequal infant SDs 0-{SIGMA_MAX:g}, base rates 1-99 %; bootstrap at the constrained ML base rate, sup over SDs on "
                      f"{len(tables['grid'])} grid points x {tables['n_sims']} simulations)"}


def tost_groups(ka, ma, kb, mb, delta_pp: float, rng: np.random.Generator, *, n_sims: int = 4000,
                tables=None) -> dict:
    """Equivalence of two groups' mean rates within +-``delta_pp`` (Welch statistics), each side
    calibrated on the logit-normal null with unequal infant SDs and base rates near 0 and 100 %."""
    a, b = 100 * np.asarray(ka, float) / ma, 100 * np.asarray(kb, float) / mb
    if tables is None:
        tables = (group_tables(ma, mb, -delta_pp, rng, n_sims=n_sims),
                  group_tables(ma, mb, delta_pp, rng, n_sims=n_sims))
    lo, hi = tables
    ll = _two_group_ll(ka, ma, kb, mb)
    p = np.maximum(calibrated_p(welch(a, b + delta_pp), lo, "greater", ll),
                   calibrated_p(welch(a, b - delta_pp), hi, "less", ll))
    return {"estimate": b.mean(axis=-1) - a.mean(axis=-1), "p": p if a.ndim > 1 else float(p[0]),
            "smallest_p": max(_smallest(lo, "greater"), _smallest(hi, "less")),
            "method": f"TOST within +-{delta_pp:g} pp (Welch statistics), each side calibrated on the "
                      f"logit-normal null (unequal infant SDs 0-{SIGMA_MAX:g}, base rates 1-99 %; "
                      f"bootstrap at the constrained ML base rate, sup over SDs on {len(lo['grid']) + len(hi['grid'])} grid points x {lo['n_sims']} simulations)"}


# --- intervals ------------------------------------------------------------------------------------------
