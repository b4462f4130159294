"""Each infant claim's test core: its null tables and its decision, on D data sets at once.

:mod:`.claims_analysis` groups a file's infants per claim and calls these; the size benchmark and
the verdict operating characteristics (:mod:`.operating`) call them on simulated data sets, so a
lab's file and the simulations run the very same code.  Group differences: a studentized
permutation test combined with a test calibrated on the bounded rate scale; rates against a fixed
value and changes (with their equivalence forms): calibrated tests (:mod:`.calibrated`,
:mod:`.calibrated_compare`); "most infants": an exact binomial test on the share of infants.
"""
from __future__ import annotations

import numpy as np

from . import calibrated as cal, calibrated_compare as cmp, inference

REPLICATED, NOT, INCONCLUSIVE, UNTESTABLE = "replicated", "not replicated", "inconclusive", "untestable"
VERDICTS = (REPLICATED, NOT, INCONCLUSIVE)
KINDS = ("near", "far", "first", "later")


def rate(k, m):
    """Per-infant rate (%) from counts."""
    return 100.0 * np.asarray(k, float) / np.asarray(m, float)


def _pick(p, mask, kinds=KINDS):
    """The count arrays of the infants in ``mask`` (shape (1, n): one data set)."""
    return {f"{kd}_{x}": p[f"{kd}_{x}"][mask][None, :] for kd in kinds for x in "km"}


# --- the claims' cores: D data sets of one design at once ------------------------------------------
# Each core takes the groups' count arrays (D, n) and the claim's null tables and returns the
# estimates, every p-value the verdict uses, and the verdict (an index into VERDICTS) per data set.

def _design(g: dict, kind: str) -> np.ndarray:
    return np.asarray(g[f"{kind}_m"][0], int)


def tables_difference(ga, gb, rng, delta, scale=1.0):
    ma, mb = _design(ga, "far"), _design(gb, "far")
    n = int(4000 * scale)
    return {"cal": cmp.group_tables(ma, mb, 0.0, rng, two_sided=True, n_sims=n),
            "eq": (cmp.group_tables(ma, mb, -delta, rng, n_sims=n), cmp.group_tables(ma, mb, delta, rng, n_sims=n))}


def core_difference(ga, gb, tables, rng, alpha, delta, n_resamples=20_000, max_exact=inference.MAX_EXACT):
    """Group claims: b reaches more than a.  Difference test: the larger of a studentized
    permutation p and a calibrated Welch p (valid if either's assumptions hold); equivalence:
    calibrated Welch TOST."""
    a, b = rate(ga["far_k"], ga["far_m"]), rate(gb["far_k"], gb["far_m"])
    perm = inference.studentized_permutation_test(a, b, rng, n_resamples=n_resamples, max_exact=max_exact)
    cw = cmp.groups_test(ga["far_k"], _design(ga, "far"), gb["far_k"], _design(gb, "far"), rng,
                         tables=tables["cal"])
    eq = cmp.tost_groups(ga["far_k"], _design(ga, "far"), gb["far_k"], _design(gb, "far"), delta, rng,
                         tables=tables["eq"])
    p = np.maximum(np.atleast_1d(perm["p"]), np.atleast_1d(cw["p"]))
    est = b.mean(axis=-1) - a.mean(axis=-1)
    v = np.where((est > 0) & (p < alpha), 0, np.where(((est < 0) & (p < alpha)) | (eq["p"] < alpha), 1, 2))
    return {"estimate": est, "p": {"difference": p, "equivalence": np.atleast_1d(eq["p"])}, "verdict": v,
            "methods": {"difference": f"larger p of: {perm['method']}; {cw['method']}",
                        "equivalence": eq["method"]},
            "smallest_p": {"difference": max(perm["smallest_p"], cw["smallest_p"]),
                           "equivalence": eq["smallest_p"]}}


def tables_mean(g, kind, ref, rng, scale=1.0):
    return cal.mean_tables(_design(g, kind), ref, rng, n_sims=int(20_000 * scale))


def _mean_both(g, kind, ref, tab, rng):
    lo = cal.mean_test(g[f"{kind}_k"], _design(g, kind), ref, "less", rng, tables=tab)
    hi = cal.mean_test(g[f"{kind}_k"], _design(g, kind), ref, "greater", rng, tables=tab)
    return lo, hi


def tables_change(g, delta, rng, scale=1.0):
    m1, m2 = _design(g, "first"), _design(g, "later")
    n = int(6000 * scale)
    return {"eq": (cmp.change_tables(m1, m2, -delta, rng, n_sims=n), cmp.change_tables(m1, m2, delta, rng, n_sims=n)),
            "dec": cmp.change_tables(m1, m2, 0.0, rng, n_sims=n)}


def _change_tests(g, tabs, delta, rng):
    args = (g["first_k"], _design(g, "first"), g["later_k"], _design(g, "later"))
    return (cmp.tost_change(*args, delta, rng, tables=tabs["eq"]),
            cmp.decline_test(*args, rng, tables=tabs["dec"]))


def share_most(g):
    """Per infant: reached on more than half of its first presentations of the unreachable
    distances (a tie counts as not most)."""
    return 2 * np.asarray(g["first_k"]) > np.asarray(g["first_m"])


def core_share(g, alpha, ref=0.5):
    """"Most infants": exact one-sided binomial tests of the share of infants against ``ref``."""
    from scipy.stats import binom

    x = share_most(g).sum(axis=-1)
    n = g["first_k"].shape[-1]
    p_gt = binom.sf(x - 1, n, ref)
    p_lt = binom.cdf(x, n, ref)
    share = 100.0 * x / n
    v = np.where(p_gt < alpha, 0, np.where(p_lt < alpha, 1, 2))
    return {"estimate": share, "p": {"share above 50 %": p_gt, "share below 50 %": p_lt}, "verdict": v,
            "methods": {"share above 50 %": f"exact one-sided binomial test of the share of infants vs {100 * ref:g} %"},
            "smallest_p": {"share above 50 %": float(ref ** n)}}


def core_aligned(g, gn, tabs, rng, alpha, far_ref, near_ref):
    """9-month-olds aligned: they reach where contact is possible (near rate > ``near_ref``) and
    rarely where it is not (far rate < ``far_ref``); both at alpha (intersection-union test)."""
    far_lo, far_hi = _mean_both(g, "far", far_ref, tabs["far"], rng)
    near_lo, near_hi = _mean_both(gn, "near", near_ref, tabs["near"], rng)
    ps = {f"far below {far_ref:g} %": far_lo["p"], f"near above {near_ref:g} %": near_hi["p"],
          f"far above {far_ref:g} %": far_hi["p"], f"near below {near_ref:g} %": near_lo["p"]}
    ps = {k: np.atleast_1d(v) for k, v in ps.items()}
    rep = (ps[f"far below {far_ref:g} %"] < alpha) & (ps[f"near above {near_ref:g} %"] < alpha)
    neg = (ps[f"far above {far_ref:g} %"] < alpha) | (ps[f"near below {near_ref:g} %"] < alpha)
    return {"estimate": {"far rate (%)": np.atleast_1d(far_lo["estimate"]),
                         "near rate (%)": np.atleast_1d(near_lo["estimate"])},
            "p": ps, "primary_p": np.maximum(ps[f"far below {far_ref:g} %"], ps[f"near above {near_ref:g} %"]),
            "verdict": np.where(rep, 0, np.where(neg, 1, 2)),
            "methods": {"far": far_lo["method"], "near": near_lo["method"]},
            "smallest_p": {"far below": far_lo["smallest_p"], "near above": near_hi["smallest_p"]}}


def core_persistent(g, gc, tabs, rng, alpha, reach_ref, delta):
    """12-month-olds persistent: they reach to the unreachable distances on most trials (far rate >
    ``reach_ref``) and their rate does not change by ``delta`` or more from the first to later
    presentations (TOST); not replicated: a decline, or a far rate below ``reach_ref``."""
    r_lo, r_hi = _mean_both(g, "far", reach_ref, tabs["far"], rng)
    eq, dec = _change_tests(gc, tabs["change"], delta, rng)
    ps = {f"far above {reach_ref:g} %": r_hi["p"], f"change within +-{delta:g} pp": eq["p"],
          "decline": dec["p"], f"far below {reach_ref:g} %": r_lo["p"]}
    ps = {k: np.atleast_1d(v) for k, v in ps.items()}
    rep = (ps[f"far above {reach_ref:g} %"] < alpha) & (ps[f"change within +-{delta:g} pp"] < alpha)
    neg = (ps["decline"] < alpha) | (ps[f"far below {reach_ref:g} %"] < alpha)
    return {"estimate": {"far rate (%)": np.atleast_1d(r_lo["estimate"]),
                         "change (pp)": np.atleast_1d(eq["estimate"])},
            "p": ps, "primary_p": np.maximum(ps[f"far above {reach_ref:g} %"], ps[f"change within +-{delta:g} pp"]),
            "verdict": np.where(rep, 0, np.where(neg, 1, 2)),
            "methods": {"far": r_lo["method"], "change": eq["method"], "decline": dec["method"]},
            "smallest_p": {"far above": r_hi["smallest_p"], "equivalence": eq["smallest_p"]}}


def core_adjust(gnw, gwk, tabs, rng, alpha, reach_ref, delta):
    """Non-walkers decline from the first to later presentations; walkers keep reaching (later
    far rate > ``reach_ref``) without a change of ``delta`` or more (TOST)."""
    nw_eq, nw_dec = _change_tests(gnw, tabs["nw"], delta, rng)
    wk_eq, wk_dec = _change_tests(gwk, tabs["wk"], delta, rng)
    wr_lo, wr_hi = _mean_both(gwk, "later", reach_ref, tabs["wk_later"], rng)
    ps = {"non-walkers decline": nw_dec["p"], f"walkers change within +-{delta:g} pp": wk_eq["p"],
          f"walkers later rate above {reach_ref:g} %": wr_hi["p"],
          f"non-walkers change within +-{delta:g} pp": nw_eq["p"], "walkers decline": wk_dec["p"],
          f"walkers later rate below {reach_ref:g} %": wr_lo["p"]}
    ps = {k: np.atleast_1d(v) for k, v in ps.items()}
    keys = list(ps)
    rep = (ps[keys[0]] < alpha) & (ps[keys[1]] < alpha) & (ps[keys[2]] < alpha)
    neg = (ps[keys[3]] < alpha) | (ps[keys[4]] < alpha) | (ps[keys[5]] < alpha)
    return {"estimate": {"non-walkers change (pp)": np.atleast_1d(nw_eq["estimate"]),
                         "walkers change (pp)": np.atleast_1d(wk_eq["estimate"]),
                         "walkers later rate (%)": np.atleast_1d(wr_lo["estimate"])},
            "p": ps, "primary_p": np.maximum(np.maximum(ps[keys[0]], ps[keys[1]]), ps[keys[2]]),
            "verdict": np.where(rep, 0, np.where(neg, 1, 2)),
            "methods": {"decline": nw_dec["method"], "equivalence": wk_eq["method"], "later rate": wr_lo["method"]},
            "smallest_p": {"non-walkers decline": nw_dec["smallest_p"], "walkers equivalence": wk_eq["smallest_p"],
                           "walkers later rate": wr_hi["smallest_p"]}}


# --- the claims: which infants, which tables, which core ------------------------------------------
