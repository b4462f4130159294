"""Size and verdict operating characteristics of the infant claims' tests, by simulation.

Both run the claims' own cores (:func:`.claims_analysis.claim_core`) on D simulated data sets
of one design at once (vectorised), from the null families and operating points each claim
declares in ``data/infants/claims.json``:

* :func:`size_table` -- for every claim and every declared null, the rejection rate at alpha of
  the test that null is for, with its Monte-Carlo standard error;
* :func:`operating_characteristics` -- for every claim, the probability of each verdict when the
  claim is true at its smallest effect of interest, null, and reversed, at the real design and
  at 16 and 32 infants a group.
"""

# Notes:
# The design of a simulated infant: 2 reachable distances x 3 presentations (``near``), 3
# unreachable distances x 3 presentations, the first of each being the ``first`` presentation
# (3 trials) and the others ``later`` (6 trials) -- the reconstruction's design (trials per
# distance are unpublished).  Infant i's log-odds are ``mu_kind + u_i`` with ``u_i ~ N(0, sigma^2)``
# shared by its kinds; each ``mu_kind`` puts the kind's *population mean* rate at its stated value.
# Every draw comes from the Generator passed in.
from __future__ import annotations

import numpy as np
from scipy.special import expit

from . import calibrated as cal
from .claims_analysis import VERDICTS, claim_core, claim_tables, effect_claim_ids, intervals
from .data import claims_document

TRIALS = {"near": 6, "first": 3, "later": 6}
#: The group sizes (infants a group) beside the real design at which the operating characteristics are computed.
OC_GROUP_SIZES = (16, 32)
DESIGN_N = {"9m": 8, "12m": 8, "non_walker": 8, "walkers": 16, "infants": 24}
# which simulated group feeds which of a claim's group slots
SLOTS = {"s1_12m_more": {"a": "9m", "b": "12m"}, "s1_9m_aligned": {"g": "9m", "gn": "9m"},
         "s1_12m_persistent": {"g": "12m", "gc": "12m"}, "s2_walkers_more": {"a": "non_walker", "b": "walkers"},
         "s2_first_trial": {"g": "infants"}, "s2_nonwalkers_adjust": {"gnw": "non_walker", "gwk": "walkers"}}


def _claim(cid: str) -> dict:
    return next(c for c in claims_document()["claims"] if c["id"] == cid)


def simulate_group(rng: np.random.Generator, D: int, n: int, spec: dict, sigma: float | None = None) -> dict:
    """Count arrays (D, n) of one group: ``spec`` gives population-mean rates (0-1) ``far`` (first =
    later), or ``first`` and ``later``, optionally ``near`` (default 0.8), or ``first_share`` (the
    share of infants reaching on most first presentations), and ``sigma``."""
    s = float(spec.get("sigma", 1.0 if sigma is None else sigma))
    first = spec.get("first", spec.get("far"))
    later = spec.get("later", spec.get("far"))
    u = s * rng.standard_normal((D, n))
    out = {}
    mus = {"near": cal.location(spec.get("near", 0.8), s)}
    if "first_share" in spec:
        mus["first"] = mus["later"] = cal.location_for_share(spec["first_share"], s, TRIALS["first"])
    else:
        mus["first"], mus["later"] = cal.location(first, s), cal.location(later, s)
    for kind in ("near", "first", "later"):
        out[f"{kind}_k"] = rng.binomial(TRIALS[kind], expit(mus[kind] + u))
        out[f"{kind}_m"] = np.full((D, n), TRIALS[kind])
    out["far_k"] = out["first_k"] + out["later_k"]
    out["far_m"] = out["first_m"] + out["later_m"]
    return out


def _simulate(cid, rng, D, groups_spec, n_override=None, sigma=None):
    sims = {}
    for gname, spec in groups_spec.items():
        n = spec.get("n", n_override or DESIGN_N[gname])
        sims[gname] = simulate_group(rng, D, n, spec, sigma)
    return {slot: sims[g] for slot, g in SLOTS[cid].items()}


def _run(cid, rng, D, groups_spec, n_override=None, sigma=None, n_resamples=2000, cache=None, scale=1.0):
    """Simulate D data sets and run the claim's core; the null tables depend on the design only
    and are built once per (claim, design) in ``cache``."""
    groups = _simulate(cid, rng, D, groups_spec, n_override, sigma)
    key = (cid, tuple((k, g["far_k"].shape[-1]) for k, g in sorted(groups.items())))
    cache = {} if cache is None else cache
    if key not in cache:
        cache[key] = claim_tables(cid, {k: {kk: v[:1] for kk, v in g.items()} for k, g in groups.items()}, rng,
                                  scale)
    return claim_core(cid, groups, cache[key], rng, n_resamples=n_resamples, max_exact=0)


def size_table(rng: np.random.Generator, n_sims: int = 2000, claims=None, scale: float = 1.0,
               n_resamples: int = 2000, n_override: int | None = None) -> list[dict]:
    """Every declared null of every claim: the rejection rate at alpha of the test it is for
    (``scale``: of the null tables' simulations, see :func:`.claims_analysis.claim_tables`;
    ``n_override``: infants in every group instead of the design's, unless a null names its own)."""
    alpha = claims_document()["alpha"]
    rows, cache = [], {}
    for cid in claims or effect_claim_ids():
        for null in _claim(cid)["null_family"]["nulls"]:
            r = _run(cid, rng, n_sims, null["groups"], n_override=n_override, cache=cache, scale=scale,
                     n_resamples=n_resamples)
            p = np.asarray(r["p"][null["test"]])
            size = float(np.mean(p < alpha))
            se = float(np.sqrt(max(size * (1 - size), alpha * (1 - alpha)) / n_sims))
            rows.append({"claim": cid, "null": null["name"], "test": null["test"], "size": size, "mc_se": se,
                         "n_sims": n_sims, "holds": bool(size <= alpha + 2 * se)})
    return rows


def null_rejection_rates(rng: np.random.Generator, n_sims: int = 1000, alpha: float = 0.05) -> dict:
    """Each declared null's rejection rate at alpha, ``{"CLAIM: NULL (test)": rate}`` (the size
    table of :func:`size_table` in the shape older callers read)."""
    return {f"{r['claim']}: {r['null']} ({r['test']})": r["size"] for r in size_table(rng, n_sims)}


def operating_characteristics(rng: np.random.Generator, n_sims: int = 1000, claims=None,
                              sizes=("design", *OC_GROUP_SIZES), scale: float = 1.0, n_resamples: int = 2000) -> list[dict]:
    """P(each verdict) for every claim when true at its smallest effect of interest, null, and
    reversed, at the real design and at 16 and 32 infants a group (Study 2's walkers: twice the
    non-walkers, as in the design; ``s2_first_trial``: 24, 48, 96 infants)."""
    from .data import group_label

    rows, cache = [], {}
    for cid in claims or effect_claim_ids():
        op = _claim(cid)["operating_points"]
        for size in sizes:
            for point in ("true", "null", "reversed"):
                spec = {g: {**v, "sigma": v.get("sigma", op["sigma"])} for g, v in op[point].items()}
                if size != "design":
                    for g, v in spec.items():
                        v["n"] = size * DESIGN_N[g] // 8
                r = _run(cid, rng, n_sims, spec, cache=cache, scale=scale, n_resamples=n_resamples)
                v = np.asarray(r["verdict"])
                ns = ", ".join(f"{group_label(g)} {spec[g].get('n', DESIGN_N[g])}" for g in spec)
                rows.append({"claim": cid, "infants": ns, "design": "real" if size == "design" else f"{size} a group",
                             "truth": point, **{VERDICTS[i]: float(np.mean(v == i)) for i in range(3)},
                             "n_sims": n_sims})
    return rows


def size_report(rng: np.random.Generator, n_sims: int = 2000) -> str:
    """The benchmark's lines: ``size CLAIM NULL : p (MC SE s)``."""
    return "\n".join(f"size {r['claim']} {r['null']} : {r['size']:.4f} (MC SE {r['mc_se']:.4f})"
                     + ("" if r["holds"] else "  EXCEEDS alpha + 2 MC SE") for r in size_table(rng, n_sims))


def book_tables(quick: bool = False, cache_dir=None) -> dict:
    """The statistics chapter's size table and operating characteristics, small enough to compute
    at build time (the benchmark runs the size table with 2,000 data sets per null), cached by
    content hash (:func:`replication.core.cache.cached_json`).  The numbers of data sets are returned
    with the rows, so the page states them."""
    from ..core.cache import cached_json

    n_size, n_oc, n_cov = (100, 60, 60) if quick else (BOOK_N_SIZE, BOOK_N_OC, BOOK_N_COV)

    scale = BOOK_TABLE_SCALE / (3 if quick else 1)

    def compute():
        kw = {"scale": scale, "n_resamples": BOOK_RESAMPLES}
        return {"size": size_table(np.random.default_rng([SEED_BOOK, 1]), n_size, **kw),
                "oc": operating_characteristics(np.random.default_rng([SEED_BOOK, 2]), n_oc, **kw),
                "coverage": interval_coverage(np.random.default_rng([SEED_BOOK, 3]), n_cov, interval_sims=500,
                                              step_pct=1.0),
                "n_size": n_size, "n_oc": n_oc, "n_cov": n_cov, "alpha": claims_document()["alpha"], **kw}
    return cached_json("infant-operating", {"n_size": n_size, "n_oc": n_oc, "n_cov": n_cov, "scale": scale,
                                            "n_resamples": BOOK_RESAMPLES}, compute, cache_dir)


SEED_BOOK = 20121105
BOOK_N_SIZE, BOOK_N_OC, BOOK_N_COV = 250, 80, 150  # data sets per row on the book's pages (benchmark: 2,000)
BOOK_TABLE_SCALE = 0.15  # null tables of 3,000 / 900 / 600 simulations per grid point
BOOK_RESAMPLES = 500  # Monte-Carlo relabellings of the permutation half


def _truth(cid: str, spec: dict) -> dict:
    """The population value of each interval's estimand at a generating ``spec``."""
    def far(g):
        s = spec[g]
        f, l = s.get("first", s.get("far")), s.get("later", s.get("far"))
        return 100 * (TRIALS["first"] * f + TRIALS["later"] * l) / (TRIALS["first"] + TRIALS["later"])

    def change(g):
        s = spec[g]
        return 100 * (s.get("later", s.get("far")) - s.get("first", s.get("far")))
    if cid == "s1_12m_more":
        return {"difference (pp)": far("12m") - far("9m")}
    if cid == "s2_walkers_more":
        return {"difference (pp)": far("walkers") - far("non_walker")}
    if cid == "s1_9m_aligned":
        return {"far rate (%)": far("9m"), "near rate (%)": 100 * spec["9m"].get("near", 0.8)}
    if cid == "s1_12m_persistent":
        return {"far rate (%)": far("12m"), "change (pp)": change("12m")}
    if cid == "s2_first_trial":
        return {"share (%)": 100 * spec["infants"]["first_share"]}
    return {"non-walkers change (pp)": change("non_walker"), "walkers change (pp)": change("walkers"),
            "walkers later rate (%)": 100 * spec["walkers"].get("later", spec["walkers"].get("far"))}


def interval_coverage(rng: np.random.Generator, n_sims: int = 500, claims=None, points=("true", "null", "reversed"),
                      interval_sims: int = 1000, step_pct: float = 0.5) -> list[dict]:
    """How often each claim's 95 % intervals (:func:`.claims_analysis.intervals`) cover the
    population value, at its operating points and the real design."""
    rows = []
    for cid in claims or effect_claim_ids():
        op = _claim(cid)["operating_points"]
        for point in points:
            spec = {g: {**v, "sigma": v.get("sigma", op["sigma"])} for g, v in op[point].items()}
            groups = _simulate(cid, rng, n_sims, spec)
            truth = _truth(cid, spec)
            for name, ci in intervals(cid, groups, rng, n_sims=interval_sims, step_pct=step_pct).items():
                ci = np.asarray(ci).reshape(-1, 2)
                cover = float(np.mean((ci[:, 0] <= truth[name] + 1e-9) & (truth[name] - 1e-9 <= ci[:, 1])))
                rows.append({"claim": cid, "point": point, "estimand": name, "true value": round(truth[name], 2),
                             "coverage": cover, "mc_se": float(np.sqrt(0.95 * 0.05 / n_sims)),
                             "mean width": float(np.mean(ci[:, 1] - ci[:, 0])), "n_sims": n_sims})
    return rows
