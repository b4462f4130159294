"""The multiverse's summary: pure functions of the declaration and the readings' verdicts -- the
share of every verdict per claim (Wilson intervals, readings as units), what decides it (per value;
a logistic model), the readings in which every claim holds, and the sampler's checks."""
from __future__ import annotations

import math

import numpy as np

from .space import declaration_hash, sampled_fields

SCHEMA = "reachable-by-walking-multiverse/1"
#: The claims the multiverse judges (a results file alone decides them).
CLAIMS = ("border", "exp1_pattern", "exp2_became_reachable", "exp2_near_space_kept",
          "exp2_walking_enabled", "training_length")
OUTCOMES = ("replicated", "partially", "not replicated", "untestable")
#: The logistic model is fitted only with at least this many readings per parameter (else saturated).
MIN_READINGS_PER_PARAMETER = 5
#: A choice "decides" a claim at this family-wise level, Bonferroni-corrected over the sampled choices.
DECIDES_ALPHA = 0.05
#: Enrichment among the readings that replicate every claim is shown only with at least this many.
MIN_WORLD_READINGS = 10


def wilson(k: int, n: int, z: float = 1.959963984540054) -> list:
    """Wilson score interval of a proportion ``k / n`` (readings as units)."""
    if n == 0:
        return [None, None]
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return [0.0 if k == 0 else max(0.0, c - h), 1.0 if k == n else min(1.0, c + h)]


def shares(table: list[dict], claim: str) -> dict:
    """The share of each verdict of ``claim`` over the readings, each with its Wilson 95 % interval
    and Monte-Carlo standard error."""
    v = [r["verdicts"][claim] for r in table]
    n = len(v)
    out = {}
    for o in OUTCOMES:
        k = sum(x == o for x in v)
        if o == "untestable" and k == 0:
            continue
        p = k / n if n else None
        out[o] = {"share": p, "count": k, "ci95": wilson(k, n),
                  "mc_se": None if not n else math.sqrt(p * (1 - p) / n)}
    return {"readings": n, "by_verdict": out}


def per_value(decl: dict, table: list[dict], claim: str) -> list[dict]:
    """Per sampled choice and value: readings with that value and their replicated share."""
    out = []
    for f in sampled_fields(decl):
        c = next(c for c in decl["choices"] if c["field"] == f)
        for val in c["retained"]:
            sel = [r for r in table if r["choices"][f] == val]
            k = sum(r["verdicts"][claim] == "replicated" for r in sel)
            out.append({"choice": f, "value": val, "readings": len(sel),
                        "replicated_share": k / len(sel) if sel else None, "ci95": wilson(k, len(sel))})
    return out


def _design(decl: dict, table: list[dict]):
    """Treatment-coded design matrix (reference: each choice's default) and its column labels."""
    cols, labels = [np.ones(len(table))], [("intercept", None)]
    for f in sampled_fields(decl):
        c = next(c for c in decl["choices"] if c["field"] == f)
        for val in c["retained"]:
            if val == c["default"]:
                continue
            cols.append(np.array([r["choices"][f] == val for r in table], float))
            labels.append((f, val))
    return np.column_stack(cols), labels


def logistic(decl: dict, table: list[dict], claim: str) -> dict:
    """A logistic model of "replicated" on every sampled choice (treatment coding, each choice's
    default the reference; statsmodels GLM, binomial).  Per choice a likelihood-ratio test (the
    model without the choice), per value the odds ratio with its Wald 95 % interval.  A verdict
    that never or always replicates, or a value that separates the outcome, makes the model not
    estimable there: it says so (``status``) instead of printing infinite odds."""
    import warnings

    import statsmodels.api as sm

    y = np.array([r["verdicts"][claim] == "replicated" for r in table], float)
    if len(y) == 0 or y.min() == y.max():
        return {"status": "not estimable: every reading gives the same outcome", "choices": []}
    X, labels = _design(decl, table)
    rank = int(np.linalg.matrix_rank(X))
    if rank < X.shape[1] or len(y) < MIN_READINGS_PER_PARAMETER * X.shape[1]:
        return {"status": f"not estimable: {len(y)} readings for {X.shape[1]} parameters (rank {rank}; the model "
                          f"needs at least {MIN_READINGS_PER_PARAMETER} readings a parameter and full rank)",
                "choices": []}

    def fit(cols):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return sm.GLM(y, X[:, cols], family=sm.families.Binomial()).fit(maxiter=100)

    full = fit(list(range(X.shape[1])))
    from scipy import stats

    choices = []
    for f in sampled_fields(decl):
        idx = [j for j, (g, _v) in enumerate(labels) if g == f]
        rest = [j for j in range(X.shape[1]) if j not in idx]
        red = fit(rest)
        lr = max(0.0, float(red.deviance - full.deviance))
        vals = []
        for j in idx:
            b, se = float(full.params[j]), float(full.bse[j])
            separated = not (math.isfinite(b) and math.isfinite(se)) or abs(b) > 15 or se > 50
            vals.append({"value": labels[j][1], "log_odds": None if separated else b,
                         "odds_ratio_ci95": None if separated else [math.exp(b - 1.96 * se), math.exp(b + 1.96 * se)],
                         "separated": separated})
        choices.append({"choice": f, "lr_chi2": lr, "df": len(idx), "p": float(stats.chi2.sf(lr, len(idx))),
                        "values": vals})
    choices.sort(key=lambda c: -c["lr_chi2"])
    sep = any(v["separated"] for c in choices for v in c["values"])
    return {"status": "estimated" + (" (some values separate the outcome: their odds ratios are not shown)"
                                     if sep else ""), "deviance": float(full.deviance), "choices": choices}


def decided_by(decl: dict, table: list[dict], claim: str, model: dict, top: int = 3) -> list[dict]:
    """The choices that move ``claim``'s replicated share most, ranked by the logistic model's
    likelihood-ratio statistic (the per-value shares when the model is not estimable): for each,
    every value's replicated share."""
    pv = per_value(decl, table, claim)
    if model["choices"]:
        level = DECIDES_ALPHA / len(model["choices"])  # Bonferroni over the choices tested
        order = [c["choice"] for c in model["choices"] if c["p"] < level][:top]
    else:
        spread = {}
        for r in pv:
            if r["replicated_share"] is not None:
                lo, hi = spread.get(r["choice"], (1.0, 0.0))
                spread[r["choice"]] = (min(lo, r["replicated_share"]), max(hi, r["replicated_share"]))
        order = [f for f, (lo, hi) in sorted(spread.items(), key=lambda kv: kv[1][0] - kv[1][1]) if hi > lo][:top]
    return [{"choice": r["choice"], "value": r["value"], "replicated_share": r["replicated_share"],
             "readings": r["readings"]} for f in order for r in pv if r["choice"] == f]


def paper_world(decl: dict, table: list[dict]) -> dict:
    """The readings in which every claim replicates at once: their share (with its interval) and,
    per choice and value, how much more often the value occurs among them than among all readings
    (enrichment = share among them / share among all)."""
    allrep = [r for r in table if all(r["verdicts"][c] == "replicated" for c in CLAIMS)]
    n, k = len(table), len(allrep)
    counts = {}
    for need in range(len(CLAIMS), 0, -1):
        counts[need] = sum(sum(r["verdicts"][c] == "replicated" for c in CLAIMS) >= need for r in table)
    enrich = []
    if k >= MIN_WORLD_READINGS:
        for f in sampled_fields(decl):
            c = next(c for c in decl["choices"] if c["field"] == f)
            for val in c["retained"]:
                base = sum(r["choices"][f] == val for r in table) / n
                among = sum(r["choices"][f] == val for r in allrep) / k
                enrich.append({"choice": f, "value": val, "share_all": base, "share_paper_world": among,
                               "enrichment": among / base if base else None})
        enrich.sort(key=lambda e: -(e["enrichment"] or 0))
    return {"readings": k, "share": k / n if n else None, "ci95": wilson(k, n),
            "at_least": {str(m): counts[m] for m in counts}, "enrichment": enrich}


def stability(table: list[dict]) -> dict:
    """Per claim and verdict: the share over the first half of the readings and over all, their
    difference and its Monte-Carlo standard error (the first half is part of the whole: SE of the
    difference = sqrt(p(1-p)/n)), each within ``z`` SE (Bonferroni over the cells, so that 18
    true nulls pass together 95 % of the time)."""
    from scipy import stats

    n = len(table)
    half = table[: n // 2]
    cells = [(c, o) for c in CLAIMS for o in OUTCOMES[:3]]
    z = float(stats.norm.ppf(1 - 0.025 / len(cells)))  # two-sided 5 %, Bonferroni over the cells
    out = {}
    for c, o in cells:
        a = sum(r["verdicts"][c] == o for r in half) / max(1, len(half))
        b = sum(r["verdicts"][c] == o for r in table) / max(1, n)
        se = math.sqrt(max(b * (1 - b), 1e-12) / max(1, n))
        out[f"{c}: {o}"] = {"half": a, "all": b, "difference": a - b, "mc_se": se,
                            "within": abs(a - b) <= z * se + 1e-12}
    return {"half_readings": len(half), "readings": n, "z": z, "shares": out,
            "all_within": all(v["within"] for v in out.values())}


def uniformity(decl: dict, readings: list[dict]) -> dict:
    """Chi-square test, per sampled choice, that the sampler's value counts are uniform."""
    from scipy import stats

    out = {}
    for f in sampled_fields(decl):
        c = next(c for c in decl["choices"] if c["field"] == f)
        counts = [sum(r[f] == v for r in readings) for v in c["retained"]]
        out[f] = {"counts": counts, "p": float(stats.chisquare(counts).pvalue)}
    return out


def summarise(decl: dict, table: list[dict], primary: dict | None = None) -> dict:
    """Everything ``multiverse.json`` reports from the declaration and the readings' verdicts."""
    claims = {}
    for c in CLAIMS:
        model = logistic(decl, table, c)
        claims[c] = {"shares": shares(table, c), "primary_verdict": (primary or {}).get(c),
                     "per_value": per_value(decl, table, c), "logistic": model,
                     "decided_by": decided_by(decl, table, c, model)}
    return {"schema": SCHEMA, "declaration": decl, "declaration_hash": declaration_hash(decl),
            "sampled_fields": sampled_fields(decl), "claims": claims, "paper_world": paper_world(decl, table),
            "stability": stability(table), "uniformity": uniformity(decl, [r["choices"] for r in table])}


def scorecard_entry(mv: dict, claim: str) -> dict | None:
    """The ``multiverse`` object of a scorecard row (``None`` for a claim the multiverse does not judge)."""
    c = mv["claims"].get(claim)
    if c is None:
        return None
    by = c["shares"]["by_verdict"]
    return {"shares": {"replicated": by.get("replicated", {}).get("share"),
                       "partially": by.get("partially", {}).get("share"),
                       "not": by.get("not replicated", {}).get("share")},
            "ci95": {k: by.get(o, {}).get("ci95") for k, o in (("replicated", "replicated"),
                                                              ("partially", "partially"), ("not", "not replicated"))},
            "readings": c["shares"]["readings"], "seeds_per_reading": mv["seeds_per_reading"],
            "decided_by": c["decided_by"]}
