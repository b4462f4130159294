"""Claim-by-claim verdicts: pure rules over a results file (and the infant analyses).

Verdicts are one of ``replicated``, ``partially``, ``not replicated`` or ``untestable``.  Every
rule is stated in one sentence in its row (``rule``) and has a table-driven test for each branch
(``tests/test_scorecard.py``); no verdict is typed anywhere.  The rules were written and rewritten
while results were being looked at: ``CHANGELOG.md`` ("Rule history") records, for each rule, the
version that set it, what it changed and the verdicts before and after; every later change is
recorded there the same way.  The rules find their test distances by role (near / border / far,
:func:`replication.core.roles.distance_roles`), not by typed numbers; a protocol without the role a
rule needs makes that rule *untestable under this protocol*.  Tolerances are the run's own input
unit.  Sensitivity sweeps live in :mod:`replication.study.sensitivity`.  The rules read the results
through their typed view (:mod:`replication.study.views`); each accepts the view or a results dictionary.
"""
from __future__ import annotations

import numpy as np

from ..core.paper import CLAIMS, INPUT_RANGE_CM, INPUT_UNITS, TRAINING_STEPS  # noqa: F401 (CLAIMS: the claims' texts)
from ..core.roles import ALL_CASES_PERCENT, PAPER_BORDER_CM
from .views import Results, as_results, plain

REPLICATED, PARTIAL, NOT, UNTESTABLE = "replicated", "partially", "not replicated", "untestable"
INCONCLUSIVE = "inconclusive"  # infant claims: the pre-declared test decides neither way
VERDICTS = (REPLICATED, PARTIAL, NOT, UNTESTABLE, INCONCLUSIVE)

# Reach-rate bands: with perfect decisions and the 20 % coin noise the robot would reach on 90 %
# of trials at a reachable and 10 % at an unreachable distance; halfway to chance (50 %) is 70 / 30.
HIGH_RATE, LOW_RATE = 70.0, 30.0
# "Reachable" for a decision: reached on more than half of the trials.
DECISION_LEVEL = 50.0
# The paper's own input unit (62 units over 13-142 cm), for text that quotes the paper; the rules
# use the run's unit (input_unit_cm), i.e. what the model can resolve.
PAPER_UNIT_CM = (INPUT_RANGE_CM[1] - INPUT_RANGE_CM[0]) / INPUT_UNITS
# Shares of seeds for the border rule.
MOST, HALF = 0.8, 0.5
# Exp. 1 vs infants: largest absolute difference in reach rate at matched distances.
MATCH_CLOSE, MATCH_LOOSE = 20.0, 35.0
# Training length: the paper needs "approximately 50,000" steps; a seed that settles before half
# of that did not need them.
LENGTH_LOW = TRAINING_STEPS // 2
SETTLED_BEFORE = 0.9  # a border that only "settles" in the last 10 % of training has not settled


def _arr(x):
    if x is None:
        return np.array([], float)
    if np.isscalar(x):
        x = [x]
    return np.array([np.nan if v is None else v for v in x], float)


def _row(cid, value, ci95, verdict, rule, **extra):
    claim, source = CLAIMS[cid] if cid in CLAIMS else (extra.pop("claim"), extra.pop("source"))
    assert verdict in VERDICTS, verdict
    return {"id": cid, "claim": claim, "source": source, "value": value, "ci95": ci95,
            "verdict": verdict, "rule": rule, **extra}


def roles(results: Results | dict) -> list[str]:
    """Each test distance's role: the results' ``distance_roles`` if it has one per distance, else
    derived from ``distances_cm`` in the paper's frame (:attr:`replication.study.views.Results.roles`)."""
    return list(as_results(results).roles)


def _untestable(cid: str, res: Results, needs: str) -> dict:
    d = ", ".join(f"{x:g}" for x in res.distances_cm)
    return _row(cid, None, None, UNTESTABLE,
                f"untestable under this protocol: the rule needs {needs}; the protocol's distances "
                f"({d} cm) have the roles {', '.join(res.roles)}")


def input_unit_cm(results: Results | dict, true_distance: bool = True) -> float:
    """One input unit of the run's coding, (high - low) / n_units, in cm of depth estimate, or as a
    true distance (divided by ``estimate_scale``).  Falls back to the border record's unit width,
    then to the paper's unit, for results files without the coding config."""
    res = as_results(results)
    scale = res.estimate_scale or 1.0
    if res.coding:
        w = res.coding.unit_width_cm
    else:
        wt = res.exp1.border_at_resolution.unit_width_true_cm if res.exp1 and res.exp1.border_at_resolution else None
        w = wt * scale if wt else PAPER_UNIT_CM
    return float(w / scale if true_distance else w)


def _accepted_span(res: Results, u: float, reference_cm: float):
    """The true distances covered by the input units the border rule accepts (None: grid unknown)."""
    coding = res.coding
    if not coding:
        return None
    scale = res.estimate_scale or 1.0
    e = (coding.low_cm + coding.unit_width_cm * np.arange(coding.n_units + 1)) / scale
    ok = np.abs((e[:-1] + e[1:]) / 2 - reference_cm) <= u
    return (float(e[:-1][ok].min()), float(e[1:][ok].max())) if ok.any() else None


def modal_border_unit(res: Results):
    """The seeds' modal border unit as a true-distance span [low, high] (cm), None without one;
    and each seed's lower and upper edge (NaN: no border)."""
    b = res.exp1.border_at_resolution
    lo, hi = _arr(b.low_true_cm), _arr(b.high_true_cm)
    units = np.asarray(b.unit_index, int)
    mode = int(np.bincount(units[units >= 0]).argmax()) if np.any(units >= 0) else -1
    sel = (units == mode) & np.isfinite(lo) & np.isfinite(hi)
    return ([float(np.mean(lo[sel])), float(np.mean(hi[sel]))] if sel.any() else None), lo, hi


#: What the border rule compares the learned border with: this body's measured success border
#: (the paper's claim is that the network finds its own body's border: on the paper's NAO that was
#: about 21 cm), or, as the printed reading, the paper's 21 cm itself.
BORDER_REFERENCES = ("body", "printed")

#: The border row's value key for the printed reading's share of seeds (read back by the model
#: chapter; the key is the reader's text, built from the paper's border).
PRINTED_SHARE_KEY = f"printed reading: share of seeds near {PAPER_BORDER_CM:g} cm"


def body_border_cm(results: Results | dict) -> float | None:
    """This body's measured success border (cm ahead of the shoulder), None if the results lack it."""
    res = as_results(results)
    a = res.distance_anchor
    b = None if a is None else a.success_border_cm
    return float(b) if b is not None and np.isfinite(b) else None


def _border_share(lo, hi, reference_cm: float, u: float) -> float:
    with np.errstate(invalid="ignore"):
        near = np.abs((lo + hi) / 2 - reference_cm) <= u
    return float(np.mean(near)) if near.size else 0.0


def _border_verdict(share: float) -> str:
    return REPLICATED if share >= MOST else PARTIAL if share >= HALF else NOT


def border_claim(results: Results | dict, unit_width_cm: float | None = None, reference: str = "body") -> dict:
    """§3/§4.2: the border of reachable space emerges where the body's reach ends (about 21 cm on the
    paper's NAO), judged at the model's resolution.

    Per seed the border is the receptive field (as a true distance) of the farthest input unit
    whose max-Q is above the decision threshold; no sub-unit precision is claimed.  The border
    "emerges" when that unit's centre lies within one input unit (the run's own, as a true
    distance) of this body's measured success border (``reference="body"``), or of the paper's
    printed 21 cm (``reference="printed"``, the printed reading, reported beside it in the row).
    """
    if reference not in BORDER_REFERENCES:
        raise ValueError(f"reference = {reference!r}: use one of {', '.join(BORDER_REFERENCES)}")
    res = as_results(results)
    u = input_unit_cm(res) if unit_width_cm is None else float(unit_width_cm)
    modal, lo, hi = modal_border_unit(res)
    body = body_border_cm(res)
    if reference == "body" and body is None:
        return _row("border", None, None, UNTESTABLE, "untestable: the results do not record this body's "
                    "measured success border (distance_anchor.success_border_cm)")
    ref = body if reference == "body" else PAPER_BORDER_CM
    share = _border_share(lo, hi, ref, u)
    printed_share = _border_share(lo, hi, PAPER_BORDER_CM, u)
    value = {"modal border unit (true cm)": modal, "share of seeds near the reference": share,
             "reference border (cm)": ref, "body border (cm)": body, "input unit (true cm)": u,
             PRINTED_SHARE_KEY: printed_share,
             "printed reading: verdict": _border_verdict(printed_share)}
    span = _accepted_span(res, u, ref)
    accepts = f" (under this coding: units spanning {span[0]:.1f}-{span[1]:.1f} cm)" if span else ""
    what = f"this body's measured border, {ref:.2f} cm" if reference == "body" else f"the paper's {PAPER_BORDER_CM:g} cm"
    return _row("border", value, None, _border_verdict(share),
                f"per seed, the border unit's centre lies within one input unit ({u:.2f} cm as a true "
                f"distance) of {what}{accepts}, in >= {100 * MOST:g} % of seeds: replicated; >= {100 * HALF:g} %: "
                "partially; else not replicated")


def exp1_pattern_claim(results: Results | dict) -> dict:
    """§4.3: before walking the robot reaches at the near distances (the paper's 13, 15 cm) and not
    at the far ones (23, 26 cm), like non-walkers.  Distances by role, not by number."""
    res = as_results(results)
    dn, df = res.distances_with_role("near"), res.distances_with_role("far")
    if not dn or not df:
        return _untestable("exp1_pattern", res, "a near and a far distance")
    near = [float(res.exp1.reach_percent.at(d).mean) for d in dn]
    far = [float(res.exp1.reach_percent.at(d).mean) for d in df]
    ok_near = all(x >= HIGH_RATE for x in near)
    ok_far = all(x <= LOW_RATE for x in far)
    v = REPLICATED if ok_near and ok_far else PARTIAL if ok_near or ok_far else NOT
    dn, df = ", ".join(f"{d:g}" for d in dn), ", ".join(f"{d:g}" for d in df)
    return _row("exp1_pattern", {f"near ({dn} cm)": near, f"far ({df} cm)": far}, None, v,
                f"mean >= {HIGH_RATE:g} % at every near distance ({dn} cm) and <= {LOW_RATE:g} % at "
                f"every far one ({df} cm): replicated; one of the two: partially; else not replicated")


def exp1_infant_match_claim(results: Results | dict, infant_percent=None, label: str | None = None) -> dict:
    """§4.3: Exp. 1 "closely matches" 12-month non-walkers (Fig. 4a).

    ``infant_percent``: the real infants' reach rates at their five distances, matched to the
    robot's five by order (nearest to nearest; the paper pairs them in one figure).  Without real
    data the claim is untestable: the paper's Fig. 4a values are not published; with a protocol of
    another number of distances it is untestable under that protocol.
    """
    if infant_percent is None:
        return _row("exp1_infant_match", None, None, UNTESTABLE,
                    "needs the infants' per-distance reach rates, which are unpublished; a "
                    "reconstructed curve is no evidence")
    r = _arr(as_results(results).exp1.reach_percent.mean)
    inf = _arr(infant_percent)
    if len(inf) != len(r):
        return _row("exp1_infant_match", None, None, UNTESTABLE,
                    f"untestable under this protocol: the infant curve has {len(inf)} distances, the "
                    f"robot's protocol {len(r)}; they are matched by order")
    diff = float(np.nanmax(np.abs(r - inf)))
    v = REPLICATED if diff <= MATCH_CLOSE else PARTIAL if diff <= MATCH_LOOSE else NOT
    return _row("exp1_infant_match", {"largest difference (percentage points)": diff}, None, v,
                f"largest |robot - infant| reach rate at order-matched distances <= {MATCH_CLOSE:g} pp: "
                f"replicated; <= {MATCH_LOOSE:g}: partially; else not replicated"
                + (f" ({label})" if label else ""))


def became_reachable_claim(results: Results | dict) -> dict:
    """§4.4: after walking (blocked), the far distances (the paper's 23, 26 cm), unreachable before,
    became reachable: below the decision level (50 %) in Exp. 1 and above it in Exp. 2, both 95 %
    intervals (seeds x trials) clear of 50 %."""
    res = as_results(results)
    far = res.distances_with_role("far")
    if not far:
        return _untestable("exp2_became_reachable", res, "a far distance")
    out, ok = {}, []
    for d in far:
        e1, e2 = res.at(d).exp1_reach_percent, res.at(d).exp2_blocked_reach_percent
        (lo1, hi1), (lo2, hi2) = map(plain, e1.ci), map(plain, e2.ci)
        before = hi1 is not None and hi1 < DECISION_LEVEL
        after = lo2 is not None and lo2 > DECISION_LEVEL
        out[f"{d:g} cm"] = {"Exp. 1": plain(e1.mean), "Exp. 1 CI": [lo1, hi1], "Exp. 2": plain(e2.mean),
                            "Exp. 2 CI": [lo2, hi2]}
        ok.append(before and after)
    v = REPLICATED if all(ok) else PARTIAL if any(ok) else NOT
    df = ", ".join(f"{d:g}" for d in far)
    return _row("exp2_became_reachable", out, None, v,
                f"at every far distance ({df} cm): Exp. 1 CI below {DECISION_LEVEL:g} % and Exp. 2 CI above "
                "it: replicated; at some of them: partially; else not replicated")


def near_space_kept_claim(results: Results | dict) -> dict:
    """The paper's account (near space extends) implies no distance reached in Exp. 1 (> 50 %) is
    given up in Exp. 2.  Replicated if every such distance keeps an Exp. 2 CI above 50 %; not
    replicated if any such distance falls to a mean below 50 %; partially otherwise."""
    res = as_results(results)
    e1, e2 = res.exp1.reach_percent, res.exp2_walking_blocked.reach_percent
    m1, m2, lo2 = _arr(e1.mean), _arr(e2.mean), _arr(e2.ci95_low)
    d = res.distances_cm
    kept = [j for j in range(len(d)) if m1[j] > DECISION_LEVEL]
    lost = [d[j] for j in kept if not m2[j] >= DECISION_LEVEL]
    shaky = [d[j] for j in kept if not lo2[j] > DECISION_LEVEL]
    v = NOT if lost or not kept else PARTIAL if shaky else REPLICATED
    return _row("exp2_near_space_kept", {"reached in Exp. 1 (cm)": [d[j] for j in kept],
                                         "given up in Exp. 2 (cm)": lost, "uncertain (cm)": shaky}, None, v,
                f"every distance above {DECISION_LEVEL:g} % in Exp. 1 keeps an Exp. 2 CI above it: "
                "replicated; one falls to a mean below it: not replicated; else partially")


def walking_enabled_claim(results: Results | dict) -> dict:
    """§4.4: with walking enabled the robot walked, reached and grasped "in all cases", error < 1 cm.

    The claim holds at a distance when >= 95 % of its trials (seeds x trials; each command's outcome
    its cell of the walk-then-reach table, measured in the simulator) end within the tolerance.  At every distance: replicated ("in all cases"); at more
    than half of them: partially ("in most cases"); else not replicated.  The coding's resolution
    bound (the best worst-case error over every ball an input unit covers) is reported, not used:
    it bounds the error over a whole unit, not the success at the test balls (success is 100 %
    at distances whose bound exceeds 1 cm).
    """
    res = as_results(results)
    w = res.exp2_walking_enabled
    succ = _arr(w.success_percent.mean)
    tol = res.success_tolerance_cm
    ok = succ >= ALL_CASES_PERCENT
    share = float(np.mean(ok)) if ok.size else 0.0
    v = REPLICATED if ok.size and ok.all() else PARTIAL if share > HALF else NOT
    d = list(res.distances_cm)
    return _row("exp2_walking_enabled",
                {"success % per distance": succ.tolist(), "distances": d,
                 "distances where it holds": [d[j] for j in np.flatnonzero(ok)],
                 "worst case over each input unit's balls (cm)": plain(w.resolution_bound_cm)}, None, v,
                f">= {ALL_CASES_PERCENT:g} % success (< {tol:g} cm) at every distance: replicated; at more "
                f"than {100 * HALF:g} % of the distances: partially; else not replicated")


def settle_steps(steps, curves, unit_cm: float) -> np.ndarray:
    """Per seed: the first recorded step after which its border stays finite and within
    ``unit_cm`` of its final value (inf: never, or no final border)."""
    steps = np.asarray(steps, float)
    out = []
    for b in curves:
        b = _arr(b)
        final = b[-1] if b.size else np.nan
        if not np.isfinite(final):
            out.append(np.inf)
            continue
        with np.errstate(invalid="ignore"):
            bad = np.flatnonzero(~(np.abs(b - final) <= unit_cm))
        out.append(float(steps[bad[-1] + 1]) if bad.size else float(steps[0]))
    return np.asarray(out, float)


def median_ci(x, level: float = 0.95):
    """Median and its distribution-free CI (order statistics, binomial(n, 1/2)); with too few
    values for the level, the range (its coverage is then 1 - 2^(1-n))."""
    from scipy import stats

    x = np.sort(np.asarray(x, float))
    n = x.size
    k = 1
    while k + 1 <= n // 2 and stats.binom.cdf(k, n, 0.5) <= (1 - level) / 2:
        k += 1
    return float(np.median(x)), float(x[k - 1]), float(x[n - k])


def training_length_claim(results: Results | dict, unit_width_cm: float | None = None) -> dict:
    """§4: the reach network needs about 50,000 steps.  Per seed the border "settles" at the first
    recorded step after which it stays within one input unit (the run's) of its final value; a seed
    settling only in the last 10 % of training has not settled.  The median over seeds decides."""
    res = as_results(results)
    u = input_unit_cm(res, true_distance=False) if unit_width_cm is None else float(unit_width_cm)
    steps = np.asarray(res.training.exp1_border_steps, float)
    total = int(steps[-1])
    s = settle_steps(steps, res.training.exp1_border_cm.per_seed, u)
    s[s > SETTLED_BEFORE * total] = np.inf
    low = min(LENGTH_LOW, total // 2)
    m, lo, hi = median_ci(s)
    v = NOT if not np.isfinite(m) else REPLICATED if m >= low else PARTIAL
    fin = lambda x: float(x) if np.isfinite(x) else None  # noqa: E731
    value = {"median settle step": fin(m), "share of seeds settled by " + f"{low:,}": float(np.mean(s <= low)),
             "seeds never settled": int(np.sum(~np.isfinite(s))), "seeds": int(s.size), "of": total}
    return _row("training_length", value, [fin(lo), fin(hi)], v,
                f"per seed, the border settles (stays within one input unit, {u:.2f} cm, of its end value); "
                f"median over seeds >= {low:,} steps: replicated; earlier: partially (fewer suffice); "
                f"more than half of the seeds not settled before the last {1 - SETTLED_BEFORE:.0%} of "
                "training: not replicated")


def robot_rows(results: Results | dict, infant_percent=None, infant_label=None) -> list[dict]:
    res = as_results(results)
    return [border_claim(res), exp1_pattern_claim(res),
            exp1_infant_match_claim(res, infant_percent, infant_label),
            became_reachable_claim(res), near_space_kept_claim(res),
            walking_enabled_claim(res), training_length_claim(res)]


def verdicts(results: Results | dict) -> dict:
    """{claim id: verdict} for the robot claims that a results file alone decides."""
    return {r["id"]: r["verdict"] for r in robot_rows(results) if r["id"] != "exp1_infant_match"}


def infant_rows(analysis: list[dict], claim_texts: dict, real: bool) -> list[dict]:
    """Scorecard rows for the infant effect claims from :func:`.infants.claims_analysis.analyse`.

    On reconstructed data every row is untestable (the data follow the claims by construction);
    what the rule gave (the analysis' ``rule_outcome``, a pipeline check) is kept as
    ``pipeline_verdict`` to show the rule runs.  ``real`` and each row's ``evidence`` must both say
    a lab's data for a row to carry the analysis' verdict.
    """
    rows = []
    for a in analysis:
        text, source = claim_texts[a["id"]]
        real_row = real and a["evidence"]
        row = {"id": a["id"], "claim": text, "source": source, "value": a["estimate"] if real_row else None,
               "ci95": a["ci95"] if real_row else None, "verdict": a["verdict"] if real_row else UNTESTABLE,
               "rule": a["rule"] if real_row else "untestable: the data are reconstructed, not the authors' "
               "(the pre-declared rule is in the Statistics chapter)", "declared_rule": a["rule"],
               "test": a["test"], "p": a["p"], "pipeline_verdict": a["rule_outcome"]}
        rows.append(row)
    return rows


def scorecard(results: Results | dict, infant_rows=(), infant_percent=None, infant_label=None) -> list[dict]:
    """Every row: the robot claims from ``results``, then the infant claims' rows.  A number that
    cannot be computed is ``None`` (null in scorecard.json), never NaN."""
    return _no_nan([*robot_rows(results, infant_percent, infant_label), *infant_rows])


def _no_nan(x):
    import math

    if isinstance(x, dict):
        return {k: _no_nan(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return type(x)(_no_nan(v) for v in x)
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
