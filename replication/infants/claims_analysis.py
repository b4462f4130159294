"""The pre-declared test of every infant effect claim, turned into a verdict by its stated rule.

The estimand, primary test(s), smallest effect of interest, rule and null family of each claim are
declared in ``data/infants/claims.json`` (``preregistration``, ``null_family``) and implemented
here, one function per claim, on per-infant counts (the infant is the unit of analysis): group
differences by a studentized permutation test combined with a test calibrated on the bounded rate
scale (:mod:`.calibrated`), rates and changes (including TOST equivalence) by calibrated tests,
"most infants" by an exact binomial test on the share of infants.  Each claim's core works on D
simulated data sets at once, so the size benchmark and :mod:`.operating` run the very code a lab's
file runs.  Verdicts are ``replicated``, ``not replicated``, ``inconclusive`` or ``untestable``
(with a reason).  On reconstructed data (:func:`.data.is_reconstructed`) every row's ``verdict``
is :data:`PIPELINE_CHECK` and the rule's answer is kept as ``rule_outcome``: the data were
generated to follow the claims, so it shows that the pipeline runs, not anything about infants
(:func:`label_verdict`).
"""
from __future__ import annotations

import numpy as np

from . import calibrated as cal, inference
from .claim_tests import (INCONCLUSIVE, KINDS, NOT, REPLICATED, UNTESTABLE, VERDICTS,  # noqa: F401 (verdict names)
                          _design, _pick, core_adjust, core_aligned, core_difference, core_persistent,
                          core_share, rate, share_most, tables_change, tables_difference, tables_mean)
from .data import InfantData, claims_document, is_reconstructed, unreachable_beyond_cm

#: The verdict of every claim on reconstructed data: the rule ran (its answer is ``rule_outcome``),
#: which checks the pipeline and is no evidence about infants.
PIPELINE_CHECK = "pipeline check"

WALKERS = ("walker_with_help", "independent_walker")
SEED = 20120901  # the Monte-Carlo tests' and bootstraps' fixed seed (results are reproducible)


def _prereg(cid: str) -> dict:
    doc = claims_document()
    c = next(c for c in doc["claims"] if c["id"] == cid)
    return {**c["preregistration"], "alpha": doc["alpha"]}


def effect_claim_ids() -> list[str]:
    return [c["id"] for c in claims_document()["claims"] if c["kind"] == "effect"]


def per_infant(data: InfantData) -> dict:
    """One row per infant: group labels and reach counts per presentation kind.

    ``<kind>_k`` / ``<kind>_m``: reaches / trials at the reachable distances (``near``), at the
    unreachable ones (``far``), and at the first (``first``, trial_index 0) and later presentations
    (``later``) of the unreachable ones.  An infant without far trials is left out and named in
    ``excluded`` (never a NaN rate); an infant without first or without later far presentations
    is named in ``no_change`` (the change tests leave it out), one without near trials in
    ``no_near``."""
    lim = unreachable_beyond_cm()
    far = data["distance_cm"] > lim
    ids = data["infant_id"]
    r, t = data["reached"].astype(int), data["trial_index"]
    # One pass over the rows (linear in the file): each row's infant index, infants in order of
    # first appearance.
    uniq, first, inv = np.unique(ids, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    g, n = rank[np.ravel(inv)], len(uniq)
    sel = {"near": ~far, "far": far, "first": far & (t == 0), "later": far & (t > 0)}
    km = {kind: (np.bincount(g[m], weights=r[m], minlength=n).round().astype(int),
                 np.bincount(g[m], minlength=n)) for kind, m in sel.items()}
    first_row = first[order]
    out = {k: [] for k in ("infant_id", "age_group", "walking_group",
                           *[f"{kind}_{x}" for kind in KINDS for x in "km"])}
    excluded, no_change, no_near, no_change_ids, no_near_ids = [], [], [], [], []
    for j in range(n):
        i = ids[first_row[j]]
        if not km["far"][1][j]:
            excluded.append(f"infant {i}: no trials at the unreachable distances (> {lim:g} cm), left out")
            continue
        out["infant_id"].append(str(i))
        out["age_group"].append(str(data["age_group"][first_row[j]]))
        out["walking_group"].append(str(data["walking_group"][first_row[j]]))
        for kind in sel:
            out[f"{kind}_k"].append(int(km[kind][0][j]))
            out[f"{kind}_m"].append(int(km[kind][1][j]))
        if not (km["first"][1][j] and km["later"][1][j]):
            no_change.append(f"infant {i}: no {'first' if not km['first'][1][j] else 'later'} presentation "
                             "of an unreachable distance (left out of the change tests)")
            no_change_ids.append(str(i))
        if not km["near"][1][j]:
            no_near.append(f"infant {i}: no trials at the reachable distances (left out of the near test)")
            no_near_ids.append(str(i))
    res = {k: np.asarray(v, dtype=str if k in ("infant_id", "age_group", "walking_group") else int)
           for k, v in out.items()}
    res.update(excluded=excluded, no_change=no_change, no_near=no_near, no_change_ids=no_change_ids,
               no_near_ids=no_near_ids)
    return res


def _notes_of(p: dict, kind: str, members) -> list[str]:
    """The ``no_change`` / ``no_near`` notes of the infants in ``members`` (one set look-up each)."""
    ids = p.get(f"{kind}_ids")
    keep = set(map(str, members))
    if ids is None:  # a table built by hand: match the notes' infant names
        return [x for x in p[kind] if any(x.startswith(f"infant {i}:") for i in keep)]
    return [x for x, i in zip(p[kind], ids) if i in keep]


def _groups(cid: str, p: dict) -> tuple[dict, list[str]]:
    """The claim's groups as count arrays (1, n), and what was left out (named)."""
    notes = []
    change_ok = (p["first_m"] > 0) & (p["later_m"] > 0)
    if cid in ("s1_12m_more", "s1_9m_aligned", "s1_12m_persistent"):
        g9, g12 = p["age_group"] == "9m", p["age_group"] == "12m"
        if cid == "s1_12m_more":
            return {"a": _pick(p, g9), "b": _pick(p, g12)}, notes
        if cid == "s1_9m_aligned":
            return {"g": _pick(p, g9), "gn": _pick(p, g9 & (p["near_m"] > 0))}, \
                _notes_of(p, "no_near", p["infant_id"][g9])
        return {"g": _pick(p, g12), "gc": _pick(p, g12 & change_ok)}, _notes_of(p, "no_change", p["infant_id"][g12])
    wk = np.isin(p["walking_group"], WALKERS)
    nw = p["walking_group"] == "non_walker"
    unknown = ~(wk | nw)
    if unknown.any():
        notes.append(f"{int(unknown.sum())} Study 2 infant(s) whose walking group is not non-walker or "
                     f"walker left out of the group claims: {', '.join(p['infant_id'][unknown])}")
    if cid == "s2_walkers_more":
        return {"a": _pick(p, nw), "b": _pick(p, wk)}, notes
    if cid == "s2_first_trial":
        ok = p["first_m"] > 0
        return {"g": _pick(p, ok)}, [f"{int((~ok).sum())} infant(s) without a first presentation of an "
                                      "unreachable distance left out"] if (~ok).any() else []
    return {"gnw": _pick(p, nw & change_ok), "gwk": _pick(p, wk & change_ok)}, notes + \
        _notes_of(p, "no_change", p["infant_id"][nw | wk])


MIN_INFANTS = 2  # a studentized statistic needs two infants a group


def _too_small(cid: str, groups: dict) -> str | None:
    for name, g in groups.items():
        n = g["far_k"].shape[-1]
        if n < (1 if cid == "s2_first_trial" else MIN_INFANTS):
            label = {"a": "first group", "b": "second group", "g": "group", "gn": "group (near trials)",
                     "gc": "group (first and later presentations)", "gnw": "non-walkers (first and later)",
                     "gwk": "walkers (first and later)"}[name]
            return f"needs at least {MIN_INFANTS} infants in the {label}; has {n}"
    return None


def claim_tables(cid: str, groups: dict, rng: np.random.Generator, scale: float = 1.0) -> dict:
    """The null tables a claim's calibrated tests read (they depend on the design only).
    ``scale`` multiplies their numbers of simulations (20,000 per mean-test grid point, 6,000 per
    change-test and 4,000 per group-test grid point); a lab's file always gets 1."""
    pr = _prereg(cid)
    d = pr["smallest_effect_pp"]
    if cid in ("s1_12m_more", "s2_walkers_more"):
        return tables_difference(groups["a"], groups["b"], rng, d, scale)
    if cid == "s1_9m_aligned":
        return {"far": tables_mean(groups["g"], "far", pr["far_reference_pct"], rng, scale),
                "near": tables_mean(groups["gn"], "near", pr["near_reference_pct"], rng, scale)}
    if cid == "s1_12m_persistent":
        return {"far": tables_mean(groups["g"], "far", pr["reach_reference_pct"], rng, scale),
                "change": tables_change(groups["gc"], d, rng, scale)}
    if cid == "s2_first_trial":
        return {}
    return {"nw": tables_change(groups["gnw"], d, rng, scale), "wk": tables_change(groups["gwk"], d, rng, scale),
            "wk_later": tables_mean(groups["gwk"], "later", pr["reach_reference_pct"], rng, scale)}


def claim_core(cid: str, groups: dict, tables: dict, rng: np.random.Generator, n_resamples: int = 20_000,
               max_exact: int = inference.MAX_EXACT) -> dict:
    """The claim's tests and verdict on D data sets (count arrays (D, n) per group)."""
    pr = _prereg(cid)
    alpha, d = pr["alpha"], pr["smallest_effect_pp"]
    if cid in ("s1_12m_more", "s2_walkers_more"):
        r = core_difference(groups["a"], groups["b"], tables, rng, alpha, d, n_resamples, max_exact)
        r["primary_p"] = r["p"]["difference"]
        return r
    if cid == "s1_9m_aligned":
        return core_aligned(groups["g"], groups["gn"], tables, rng, alpha, pr["far_reference_pct"],
                            pr["near_reference_pct"])
    if cid == "s1_12m_persistent":
        return core_persistent(groups["g"], groups["gc"], tables, rng, alpha, pr["reach_reference_pct"], d)
    if cid == "s2_first_trial":
        r = core_share(groups["g"], alpha)
        r["primary_p"] = r["p"]["share above 50 %"]
        return r
    return core_adjust(groups["gnw"], groups["gwk"], tables, rng, alpha, pr["reach_reference_pct"], d)


def _scalar(v):
    if isinstance(v, dict):
        return {k: _scalar(x) for k, x in v.items()}
    a = np.asarray(v)
    return float(a.ravel()[0]) if a.dtype.kind == "f" else (int(a.ravel()[0]) if a.size else None)


def intervals(cid: str, groups: dict, rng, n_sims: int = 2000, step_pct: float = 0.5) -> dict:
    """95 % intervals of the estimates, each of the kind whose coverage was checked by
    simulation (:func:`.operating.interval_coverage`): mean rates by inverting the calibrated
    test (0.5 pp grid), shares by Clopper-Pearson, changes by Student t, group differences by
    Welch.  Count arrays (D, n); returns {estimate: (D, 2)} (a plain list for one data set by
    :func:`analyse_claim`)."""
    r = lambda g, k: rate(g[f"{k}_k"], g[f"{k}_m"])  # noqa: E731
    mean_ci = lambda g, k: cal.mean_interval(g[f"{k}_k"], _design(g, k), rng, n_sims=n_sims,  # noqa: E731
                                             step_pct=step_pct)
    if cid in ("s1_12m_more", "s2_walkers_more"):
        return {"difference (pp)": inference.welch_interval(r(groups["a"], "far"), r(groups["b"], "far"))}
    if cid == "s1_9m_aligned":
        return {"far rate (%)": mean_ci(groups["g"], "far"), "near rate (%)": mean_ci(groups["gn"], "near")}
    if cid == "s1_12m_persistent":
        gc = groups["gc"]
        return {"far rate (%)": mean_ci(groups["g"], "far"),
                "change (pp)": inference.t_interval(r(gc, "later") - r(gc, "first"))}
    if cid == "s2_first_trial":
        g = groups["g"]
        return {"share (%)": inference.clopper_pearson(share_most(g).sum(-1), g["first_k"].shape[-1])}
    nw, wk = groups["gnw"], groups["gwk"]
    return {"non-walkers change (pp)": inference.t_interval(r(nw, "later") - r(nw, "first")),
            "walkers change (pp)": inference.t_interval(r(wk, "later") - r(wk, "first")),
            "walkers later rate (%)": mean_ci(wk, "later")}


def _interval_row(cid, groups, rng):
    ci = {k: [float(x) for x in np.asarray(v).reshape(-1, 2)[0]] for k, v in intervals(cid, groups, rng).items()}
    return next(iter(ci.values())) if len(ci) == 1 else ci


def analyse_claim(cid: str, p: dict, rng: np.random.Generator) -> dict:
    """One claim on one study's per-infant table: estimate, interval, every p, verdict, notes."""
    pr = _prereg(cid)
    groups, notes = _groups(cid, p)
    why = _too_small(cid, groups)
    n = {name: int(g["far_k"].shape[-1]) for name, g in groups.items()}
    if why:
        return _untestable(cid, why, n=n, notes=notes)
    tables = claim_tables(cid, groups, rng)
    r = claim_core(cid, groups, tables, rng)
    smallest = _scalar(r["smallest_p"])
    alpha = pr["alpha"]
    if any(v is not None and v >= alpha for v in smallest.values()):
        notes.append("with these numbers of infants and trials a test cannot reach p < alpha: smallest "
                     "attainable p " + "; ".join(f"{k} {v:.3g}" for k, v in smallest.items()))
    return {"id": cid, "estimand": pr["estimand"], "test": "; ".join(f"{k}: {v}" for k, v in r["methods"].items()),
            "estimate": _scalar(r["estimate"]), "ci95": _interval_row(cid, groups, rng),
            "p": _scalar(r["primary_p"]), "p_values": _scalar(r["p"]), "verdict": VERDICTS[int(r["verdict"][0])],
            "rule": pr["rule"], "n": n, "smallest_p": smallest, "notes": notes}


def _untestable(cid, why, n=None, notes=()):
    pr = _prereg(cid)
    return {"id": cid, "estimand": pr["estimand"], "test": pr["primary_test"], "estimate": None, "ci95": None,
            "p": None, "p_values": None, "verdict": UNTESTABLE, "rule": pr["rule"], "reason": why,
            "n": n or {}, "smallest_p": None, "notes": list(notes)}


STUDY_OF = {"s1_12m_more": 1, "s1_9m_aligned": 1, "s1_12m_persistent": 1, "s2_walkers_more": 2,
            "s2_first_trial": 2, "s2_nonwalkers_adjust": 2}
GROUP_NAMES = {"s1_12m_more": {"a": "9m", "b": "12m"}, "s1_9m_aligned": {"g": "9m", "gn": "9m with near trials"},
               "s1_12m_persistent": {"g": "12m", "gc": "12m with first and later presentations"},
               "s2_walkers_more": {"a": "non-walkers", "b": "walkers"}, "s2_first_trial": {"g": "infants"},
               "s2_nonwalkers_adjust": {"gnw": "non-walkers", "gwk": "walkers"}}


#: The most infants a study may have.  At or below :data:`.patterns.PATTERN_ABOVE` infants the
#: Monte-Carlo tests run infant by infant (20,000 x infants numbers per test, as before); above it
#: they draw by pattern (:mod:`.patterns`: chunks of at most 200 MB, time per simulation set by the
#: number of outcome patterns, not of infants), so what grows with infants is the file itself: the
#: loader and the per-infant step hold about 2 GB per million rows (measured:
#: ``benchmarks/bench_infant_large.py``), and 200,000 infants of 15 trials are 3 million rows.
MAX_ANALYSED_INFANTS = 200_000


def _trial_designs(d: InfantData) -> dict:
    """Per infant: its numbers of trials at the reachable and unreachable distances and at the first
    and later presentations of the unreachable ones (arrays (infants,); the per-infant step's
    counts, without its table)."""
    far = d["distance_cm"] > unreachable_beyond_cm()
    t = d["trial_index"]
    _, inv = np.unique(d["infant_id"], return_inverse=True)
    inv = np.ravel(inv)
    n = int(inv.max(initial=-1)) + 1
    return {kind: np.bincount(inv[m], minlength=n) for kind, m in
            {"near": ~far, "far": far, "first": far & (t == 0), "later": far & (t > 0)}.items()}


def study_patterns(d: InfantData) -> int:
    """The most outcome patterns one of the study's pattern-path tests simulates
    (:func:`.patterns.n_patterns` of the far, near and later trials alone and of the (first, later)
    pairs of the change tests), over the infants the tests keep."""
    from .patterns import n_patterns

    m = _trial_designs(d)
    keep = m["far"] > 0
    change = keep & (m["first"] > 0) & (m["later"] > 0)
    sets = [[m["far"][keep]], [m["near"][keep & (m["near"] > 0)]], [m["later"][change]],
            [m["first"][change], m["later"][change]]]
    return max(n_patterns(x) for x in sets if len(x[0]))


def check_design_size(studies: dict) -> None:
    """Refuse, before any test runs, a study with more infants than :data:`MAX_ANALYSED_INFANTS`,
    or, above :data:`.patterns.PATTERN_ABOVE` infants, with more outcome patterns than
    :data:`.patterns.MAX_PATTERNS` (the pattern path's time per simulation)."""
    from . import patterns
    from .data import InfantDataError

    for s, d in studies.items():
        if d is None:
            continue
        n = len(np.unique(d["infant_id"]))
        if n > MAX_ANALYSED_INFANTS:
            raise InfantDataError(
                f"{d.path}: Study {s} has {n:,} infants; the pre-declared tests run on at most "
                f"{MAX_ANALYSED_INFANTS:,} infants a study (loading and the per-infant step hold about 2 GB "
                f"per million rows: {MAX_ANALYSED_INFANTS:,} infants of 15 trials are about 6 GB); analyse "
                f"sites or cohorts in files of at most {MAX_ANALYSED_INFANTS:,} infants")
        if patterns.use_patterns(n) and len(d):
            k = study_patterns(d)
            if k > patterns.MAX_PATTERNS:
                raise InfantDataError(
                    f"{d.path}: Study {s} has {n:,} infants whose numbers of trials per presentation make {k:,} "
                    f"outcome patterns; above {patterns.PATTERN_ABOVE:,} infants the Monte-Carlo tests simulate "
                    f"by pattern and take at most {patterns.MAX_PATTERNS:,} (their time grows as simulations x "
                    f"patterns: at {patterns.MAX_PATTERNS:,}, about 15 s of CPU per change test's null tables); "
                    "give the infants "
                    "the same numbers of trials (the protocol's), or analyse the infants with unusual "
                    "numbers in a separate file")


def label_verdict(row: dict, provenance: str | None) -> dict:
    """``row`` (an :func:`analyse_claim` answer) with its rule's answer moved to ``rule_outcome``,
    ``evidence`` (whether the data are a lab's own: ``provenance`` not reconstructed) and the
    ``verdict`` a reader sees: the rule's answer on a lab's data, :data:`PIPELINE_CHECK` on the
    reconstruction.  ``provenance`` ``None``: the study is absent, nothing was tested (untestable,
    no evidence)."""
    out = dict(row)
    outcome = out.pop("verdict")
    evidence = provenance is not None and not is_reconstructed(provenance)
    reconstructed = provenance is not None and is_reconstructed(provenance)
    out.update(rule_outcome=outcome, evidence=evidence, verdict=PIPELINE_CHECK if reconstructed else outcome)
    return out


def analyse(studies: dict) -> list[dict]:
    """Every effect claim's pre-declared test on ``{study number: InfantData}`` (either may be absent).

    Each row's ``verdict`` is the rule's answer only on a lab's own file; on reconstructed data it
    is :data:`PIPELINE_CHECK` (:func:`label_verdict`; the rule's answer is ``rule_outcome``).

    Each claim draws from its own Generator seeded from (:data:`SEED`, claim index), so a claim's
    answer does not depend on which other claims run.  A study larger than
    :data:`MAX_ANALYSED_INFANTS` infants (or, above :data:`.patterns.PATTERN_ABOVE` infants, with
    more outcome patterns than :data:`.patterns.MAX_PATTERNS`) is refused first
    (:func:`check_design_size`).
    """
    check_design_size(studies)
    ids = effect_claim_ids()
    assert set(ids) == set(STUDY_OF), "claims.json and the analysis functions disagree"
    pers = {s: per_infant(d) for s, d in studies.items() if d is not None and len(d)}
    rows = []
    for k, cid in enumerate(ids):
        study = STUDY_OF[cid]
        if study not in pers:
            rows.append(label_verdict(_untestable(cid, f"no Study {study} rows in the data"), None))
            continue
        row = analyse_claim(cid, pers[study], np.random.default_rng([SEED, k]))
        row["n"] = {GROUP_NAMES[cid].get(g, g): v for g, v in row["n"].items()}
        row["provenance"] = studies[study].provenance
        row["exclusions"] = list(pers[study]["excluded"]) + row.pop("notes")
        rows.append(label_verdict(row, row["provenance"]))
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
