"""The pre-declared test of every infant effect claim, turned into a verdict by its stated rule.

The estimand, primary test, smallest effect of interest and rule of each claim are declared in
``data/infants/claims.json`` (``preregistration``) and implemented here, one function per claim.
All primary tests work on one number per infant (:mod:`.inference`), so their size holds with 8
infants a group (checked by simulation: :func:`null_rejection_rates`).  Verdicts are
``replicated``, ``not replicated``, ``inconclusive``, or ``untestable`` (no data for the claim's
study).  On reconstructed data the verdicts illustrate the pipeline and are labelled so.
"""
from __future__ import annotations

import numpy as np

from . import inference
from .data import InfantData, claims_document

REPLICATED, NOT, INCONCLUSIVE, UNTESTABLE = "replicated", "not replicated", "inconclusive", "untestable"
WALKERS = ("walker_with_help", "independent_walker")
SEED = 20120901  # the Monte-Carlo tests' and bootstraps' fixed seed (results are reproducible)


def _prereg(cid: str) -> dict:
    doc = claims_document()
    c = next(c for c in doc["claims"] if c["id"] == cid)
    return {**c["preregistration"], "alpha": doc["alpha"]}


def effect_claim_ids() -> list[str]:
    return [c["id"] for c in claims_document()["claims"] if c["kind"] == "effect"]


def unreachable_beyond_cm() -> float:
    return float(claims_document()["unreachable_beyond_cm"])


def per_infant(data: InfantData) -> dict:
    """One row per infant: group labels and far-reach rates (%) overall, first and later trials.

    An infant without far trials is left out and named in ``excluded`` (never a NaN rate); an
    infant without first or without later far presentations has no ``change`` and is named in
    ``no_change`` (the change claims leave it out)."""
    far = data["distance_cm"] > unreachable_beyond_cm()
    ids = data["infant_id"]
    out = {k: [] for k in ("infant_id", "age_group", "walking_group", "far", "first", "later", "change")}
    excluded, no_change = [], []
    for i in dict.fromkeys(ids.tolist()):
        m = (ids == i) & far
        r = data["reached"][m].astype(float)
        t = data["trial_index"][m]
        if not len(r):
            excluded.append(f"infant {i}: no trials at the unreachable distances (> {unreachable_beyond_cm():g} cm)")
            continue
        first = r[t == 0]
        later = r[t > 0]
        out["infant_id"].append(i)
        out["age_group"].append(str(data["age_group"][ids == i][0]))
        out["walking_group"].append(str(data["walking_group"][ids == i][0]))
        out["far"].append(100 * r.mean())
        out["first"].append(100 * first.mean() if len(first) else np.nan)
        out["later"].append(100 * later.mean() if len(later) else np.nan)
        out["change"].append(out["later"][-1] - out["first"][-1] if len(first) and len(later) else np.nan)
        if not (len(first) and len(later)):
            no_change.append(f"infant {i}: no {'first' if not len(first) else 'later'} presentation "
                             "of an unreachable distance (left out of the change claims)")
    res = {k: np.asarray(v, dtype=object if k in ("infant_id", "age_group", "walking_group") else float)
           for k, v in out.items()}
    for k in ("infant_id", "age_group", "walking_group"):
        res[k] = np.asarray([str(x) for x in out[k]], dtype=str) if out[k] else np.asarray([], dtype=str)
    res["excluded"] = excluded
    res["no_change"] = no_change
    return res


def _row(cid, test, estimate, ci, p, verdict, **extra):
    pr = _prereg(cid)
    return {"id": cid, "estimand": pr["estimand"], "test": test, "estimate": estimate, "ci95": ci,
            "p": p, "verdict": verdict, "rule": pr["rule"], **extra}


def _untestable(cid, why):
    return _row(cid, _prereg(cid)["primary_test"], None, None, None, UNTESTABLE, reason=why)


def _superiority(cid, a, b, rng, n_resamples=20_000):
    pr = _prereg(cid)
    alpha, delta = pr["alpha"], pr["smallest_effect_pp"]
    perm = inference.permutation_test(a, b, rng, n_resamples=n_resamples)
    eq = inference.tost(a, delta, y=b)
    est = perm["estimate"]
    if est > 0 and perm["p"] < alpha:
        v = REPLICATED
    elif (est < 0 and perm["p"] < alpha) or eq["p"] < alpha:
        v = NOT
    else:
        v = INCONCLUSIVE
    ci = inference.bootstrap_ci(np.concatenate([a, b]), rng, groups=np.r_[np.zeros(len(a)), np.ones(len(b))],
                                stat=lambda x, y: y.mean(axis=-1) - x.mean(axis=-1))
    return _row(cid, perm["method"], est, ci, perm["p"], v, equivalence_p=eq["p"],
                n={"a": int(len(a)), "b": int(len(b))})


def s1_12m_more(p1, rng):
    a = p1["far"][p1["age_group"] == "9m"]
    b = p1["far"][p1["age_group"] == "12m"]
    if len(a) < 2 or len(b) < 2:
        return _untestable("s1_12m_more", "needs at least 2 infants in each age group")
    return _superiority("s1_12m_more", a, b, rng)


def s1_9m_aligned(p1, rng):
    cid = "s1_9m_aligned"
    x = p1["far"][p1["age_group"] == "9m"]
    if len(x) < 2:
        return _untestable(cid, "needs at least 2 nine-month-olds")
    pr = _prereg(cid)
    lim = pr["smallest_effect_pp"]
    less = inference.sign_flip_test(x, lim, rng, alternative="less")
    more = inference.sign_flip_test(x, lim, rng, alternative="greater")
    m = float(x.mean())
    v = REPLICATED if m < lim and less["p"] < pr["alpha"] else NOT if m > lim and more["p"] < pr["alpha"] else INCONCLUSIVE
    return _row(cid, less["method"] + f", one-sided, against {lim:g} %", m, inference.bootstrap_ci(x, rng),
                less["p"], v, n={"9m": int(len(x))})


def _no_decline(cid, change, rng, label):
    pr = _prereg(cid)
    change = change[np.isfinite(change)]
    eq = inference.tost(change, pr["smallest_effect_pp"])
    dec = inference.sign_flip_test(change, 0.0, rng, alternative="less")
    return eq, dec, change


def s1_12m_persistent(p1, rng):
    cid = "s1_12m_persistent"
    ch = p1["change"][p1["age_group"] == "12m"]
    if np.sum(np.isfinite(ch)) < 2:
        return _untestable(cid, "needs at least 2 twelve-month-olds with first and later presentations")
    eq, dec, ch = _no_decline(cid, ch, rng, "12m")
    alpha = _prereg(cid)["alpha"]
    v = REPLICATED if eq["p"] < alpha else NOT if (dec["estimate"] < 0 and dec["p"] < alpha) else INCONCLUSIVE
    return _row(cid, eq["method"], float(ch.mean()), inference.bootstrap_ci(ch, rng), eq["p"], v,
                decline_p=dec["p"], n={"12m": int(len(ch))})


def s2_walkers_more(p2, rng):
    walk = np.isin(p2["walking_group"], WALKERS)
    a, b = p2["far"][p2["walking_group"] == "non_walker"], p2["far"][walk]
    if len(a) < 2 or len(b) < 2:
        return _untestable("s2_walkers_more", "needs at least 2 non-walkers and 2 walkers")
    return _superiority("s2_walkers_more", a, b, rng)


def s2_first_trial(p2, rng):
    cid = "s2_first_trial"
    x = p2["first"][np.isfinite(p2["first"])]
    if len(x) < 2:
        return _untestable(cid, "needs first presentations of the far distances")
    alpha = _prereg(cid)["alpha"]
    gt = inference.sign_flip_test(x, 50.0, rng, alternative="greater")
    lt = inference.sign_flip_test(x, 50.0, rng, alternative="less")
    m = float(x.mean())
    v = REPLICATED if m > 50 and gt["p"] < alpha else NOT if m < 50 and lt["p"] < alpha else INCONCLUSIVE
    return _row(cid, gt["method"] + ", one-sided, against 50 %", m, inference.bootstrap_ci(x, rng), gt["p"], v,
                n={"infants": int(len(x))})


def s2_nonwalkers_adjust(p2, rng):
    cid = "s2_nonwalkers_adjust"
    nw = p2["change"][p2["walking_group"] == "non_walker"]
    wk = p2["change"][np.isin(p2["walking_group"], WALKERS)]
    nw, wk = nw[np.isfinite(nw)], wk[np.isfinite(wk)]
    if len(nw) < 2 or len(wk) < 2:
        return _untestable(cid, "needs non-walkers and walkers with first and later presentations")
    pr = _prereg(cid)
    alpha, delta = pr["alpha"], pr["smallest_effect_pp"]
    nw_dec = inference.sign_flip_test(nw, 0.0, rng, alternative="less")
    nw_eq = inference.tost(nw, delta)
    wk_eq = inference.tost(wk, delta)
    wk_dec = inference.sign_flip_test(wk, 0.0, rng, alternative="less")
    if nw_dec["p"] < alpha and nw_dec["estimate"] < 0 and wk_eq["p"] < alpha:
        v = REPLICATED
    elif nw_eq["p"] < alpha or (wk_dec["p"] < alpha and wk_dec["estimate"] < 0):
        v = NOT
    else:
        v = INCONCLUSIVE
    return _row(cid, "non-walkers: " + nw_dec["method"] + "; walkers: " + wk_eq["method"],
                {"non-walkers change (pp)": float(nw.mean()), "walkers change (pp)": float(wk.mean())},
                {"non-walkers": inference.bootstrap_ci(nw, rng), "walkers": inference.bootstrap_ci(wk, rng)},
                {"non-walkers decline": nw_dec["p"], "walkers equivalence": wk_eq["p"]}, v,
                n={"non-walkers": int(len(nw)), "walkers": int(len(wk))})


CHANGE_CLAIMS = ("s1_12m_persistent", "s2_nonwalkers_adjust")
STUDY_OF = {"s1_12m_more": 1, "s1_9m_aligned": 1, "s1_12m_persistent": 1, "s2_walkers_more": 2,
            "s2_first_trial": 2, "s2_nonwalkers_adjust": 2}
_FUNCS = {"s1_12m_more": s1_12m_more, "s1_9m_aligned": s1_9m_aligned, "s1_12m_persistent": s1_12m_persistent,
          "s2_walkers_more": s2_walkers_more, "s2_first_trial": s2_first_trial,
          "s2_nonwalkers_adjust": s2_nonwalkers_adjust}


def analyse(studies: dict) -> list[dict]:
    """Every effect claim's pre-declared test on ``{study number: InfantData}`` (either may be absent).

    Each claim draws from its own Generator seeded from (:data:`SEED`, claim index), so a claim's
    answer does not depend on which other claims run.
    """
    ids = effect_claim_ids()
    assert set(ids) == set(_FUNCS), "claims.json and the analysis functions disagree"
    pers = {s: per_infant(d) for s, d in studies.items() if d is not None and len(d)}
    rows = []
    for k, cid in enumerate(ids):
        study = STUDY_OF[cid]
        if study not in pers:
            rows.append(_untestable(cid, f"no Study {study} rows in the data"))
            continue
        row = _FUNCS[cid](pers[study], np.random.default_rng([SEED, k]))
        row["provenance"] = studies[study].provenance
        row["exclusions"] = list(pers[study]["excluded"]) + (
            list(pers[study]["no_change"]) if cid in CHANGE_CLAIMS else [])
        rows.append(row)
    return rows


def json_safe(value):
    """``value`` with every non-finite float replaced by ``None`` (JSON has no NaN or infinity);
    numpy scalars become Python numbers."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def simulate_null_study(rng: np.random.Generator, n_a: int = 8, n_b: int = 8, distances=(30, 37, 47, 60, 70),
                        trials: int = 3, infant_sd: float = 0.8, base_logit: float = 0.0) -> dict:
    """Per-infant summaries of one data set with no group, trial or first-trial effect.

    Reach log-odds: ``base_logit`` + an infant random intercept; the far distances share it (the
    primary tests use far trials only).  Returns arrays like :func:`per_infant` for two groups.
    """
    far = sum(1 for d in distances if d > unreachable_beyond_cm())
    n = n_a + n_b
    u = infant_sd * rng.standard_normal(n)
    p = 1 / (1 + np.exp(-(base_logit + u)))
    y = rng.random((n, far, trials)) < p[:, None, None]
    first = 100 * y[:, :, 0].mean(axis=1)
    later = 100 * y[:, :, 1:].mean(axis=(1, 2))
    return {"far": 100 * y.mean(axis=(1, 2)), "first": first, "later": later, "change": later - first,
            "group": np.r_[np.zeros(n_a, int), np.ones(n_b, int)]}


def null_rejection_rates(rng: np.random.Generator, n_sims: int = 1000, alpha: float = 0.05) -> dict:
    """How often each primary test rejects at ``alpha`` on data with no effect (its size)."""
    hits = {"s1_12m_more (8 vs 8 permutation)": 0, "s2_walkers_more (8 vs 16 permutation)": 0,
            "s1_12m_persistent decline (sign-flip)": 0, "s2_first_trial vs 50 % (sign-flip)": 0,
            "s1_9m_aligned vs 25 % (sign-flip, rate 25 %)": 0}
    for _ in range(n_sims):
        s = simulate_null_study(rng)
        g = s["group"]
        hits["s1_12m_more (8 vs 8 permutation)"] += inference.permutation_test(
            s["far"][g == 0], s["far"][g == 1], rng)["p"] < alpha
        s2 = simulate_null_study(rng, 8, 16)
        g2 = s2["group"]
        hits["s2_walkers_more (8 vs 16 permutation)"] += inference.permutation_test(
            s2["far"][g2 == 0], s2["far"][g2 == 1], rng, n_resamples=2000)["p"] < alpha
        hits["s1_12m_persistent decline (sign-flip)"] += inference.sign_flip_test(
            s["change"][g == 1], 0.0, rng, alternative="less")["p"] < alpha
        hits["s2_first_trial vs 50 % (sign-flip)"] += inference.sign_flip_test(
            s2["first"], 50.0, rng, alternative="greater", n_resamples=2000)["p"] < alpha
        s9 = simulate_null_study(rng, 8, 0, base_logit=float(np.log(0.25 / 0.75)))
        hits["s1_9m_aligned vs 25 % (sign-flip, rate 25 %)"] += inference.sign_flip_test(
            s9["far"], 25.0, rng, alternative="less")["p"] < alpha
    return {k: v / n_sims for k, v in hits.items()}
