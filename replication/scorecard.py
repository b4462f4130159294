"""Claim-by-claim verdicts, computed from a results file (and the infant analyses).

Verdicts are one of ``replicated``, ``partially``, ``not replicated`` or ``untestable``.  Each rule
is written next to its claim, with the tolerance it uses and why; no verdict is typed anywhere.
"""
from __future__ import annotations

import numpy as np

REPLICATED, PARTIAL, NOT, UNTESTABLE = "replicated", "partially", "not replicated", "untestable"

# Reach-rate bands: with perfect decisions and the 20 % coin noise the robot would reach on 90 %
# of trials at a reachable and 10 % at an unreachable distance; halfway to chance (50 %) is 70 / 30.
HIGH_RATE, LOW_RATE = 70.0, 30.0

# Tolerance for "about 21 cm" and for a "stable" border: one input unit of the paper's coding
# (62 units over 13-142 cm).  Fixed, so that a sweep of the coding does not move the goalposts.
PAPER_UNIT_CM = (142.0 - 13.0) / 62


def _arr(x):
    return np.array([np.nan if v is None else v for v in x], float)


def _idx(results, d):
    return results["distances_cm"].index(float(d))


def border_claim(results: dict, unit_width_cm: float = PAPER_UNIT_CM) -> dict:
    """Paper §3/§4.2: the border of reachable space emerges at ~21 cm.

    The border is compared as a true distance (the learned border in depth-estimate space divided
    by the body's mean estimate/true ratio), since 21 cm is a physical distance.  Replicated if
    the 95 % CI across seeds lies within 21 cm +- one input unit (the resolution of the
    representation, ~2.08 cm); partially if only the mean does.
    """
    b = results["exp1"]["border_true_cm"]
    m, lo, hi = b["mean"], b["ci95_low"], b["ci95_high"]
    tol = unit_width_cm
    if m is None:
        v = NOT
    elif lo is not None and hi is not None and 21 - tol <= lo and hi <= 21 + tol:
        v = REPLICATED
    elif abs(m - 21) <= tol:
        v = PARTIAL
    else:
        v = NOT
    return {"claim": "The border of reachable space emerges at about 21 cm", "source": "§3, §4.2",
            "value": m, "ci": [lo, hi], "unit": "cm", "verdict": v,
            "rule": f"border as a true distance; 95 % CI within 21 +- {tol:.2f} cm (one input unit): "
                    "replicated; mean only: partially"}


def exp1_pattern_claim(results: dict) -> dict:
    """§4.3: before walking the robot reaches at 13, 15 cm and not at 23, 26 cm (like non-walkers)."""
    r = _arr(results["exp1"]["reach_percent"]["mean"])
    near = [r[_idx(results, d)] for d in (13, 15)]
    far = [r[_idx(results, d)] for d in (23, 26)]
    ok_near = all(x >= HIGH_RATE for x in near)
    ok_far = all(x <= LOW_RATE for x in far)
    v = REPLICATED if ok_near and ok_far else PARTIAL if ok_near or ok_far else NOT
    return {"claim": "Exp. 1: the robot reaches for near (13, 15 cm) but not far (23, 26 cm) balls",
            "source": "§4.2-4.3, Fig. 4a", "value": {"13,15 cm": near, "23,26 cm": far}, "ci": None,
            "unit": "% reaches", "verdict": v,
            "rule": f"mean >= {HIGH_RATE:g} % at 13 and 15 cm and <= {LOW_RATE:g} % at 23 and 26 cm"}


def exp1_infant_match_claim(infants_real: bool) -> dict:
    return {"claim": "Exp. 1 closely matches 12-month-old non-walking infants", "source": "§4.3, Fig. 4a",
            "value": None, "ci": None, "unit": "", "verdict": UNTESTABLE if not infants_real else PARTIAL,
            "rule": "needs the infants' per-distance reach rates, which are unpublished; the book's "
                    "infant curve is reconstructed" if not infants_real else
                    "qualitative comparison with user-supplied infant data (see Experiment 1)"}


def exp2_raise_claim(results: dict) -> dict:
    """§4.4: after walking (walking blocked), distances previously unreachable (23, 26 cm) become
    reachable.  Per seed, the paired difference Exp. 2 - Exp. 1 of the reach rate; replicated if its
    95 % CI is above 0 at both distances, partially at one."""
    from .experiments import mean_ci

    e1 = np.array(results["exp1"]["reach_percent"]["per_seed"], float)
    e2 = np.array(results["exp2_walking_blocked"]["reach_percent"]["per_seed"], float)
    out, ups = {}, []
    for d in (23, 26):
        j = _idx(results, d)
        m, lo, hi = mean_ci(e2[:, j] - e1[:, j])
        out[f"{d} cm"] = [float(m), float(lo), float(hi)]
        ups.append(bool(lo > 0))
    v = REPLICATED if all(ups) else PARTIAL if any(ups) else NOT
    return {"claim": "Exp. 2 (walking blocked): reaches to 23 and 26 cm increase over Exp. 1",
            "source": "§4.4, Fig. 4b", "value": out, "ci": None, "unit": "percentage points",
            "verdict": v, "rule": "paired (per seed) difference, 95 % CI above 0 at both distances"}


def walking_enabled_claim(results: dict) -> dict:
    """§4.4: with walking enabled the robot walked, reached and grasped in all cases, error < 1 cm."""
    w = results["exp2_walking_enabled"]
    succ = _arr(w["success_percent"]["mean"])
    mx = w["max_reach_error_cm"]
    overall = float(np.nanmean(succ))
    v = REPLICATED if np.all(succ >= 100 - 1e-9) and mx < 1.0 else PARTIAL if overall >= 80 else NOT
    return {"claim": "Walking enabled: success in all cases, reaching error < 1 cm", "source": "§4.4",
            "value": {"success % (mean over distances)": overall, "max error cm": mx}, "ci": None,
            "unit": "", "verdict": v,
            "rule": "100 % success at every distance and max error < 1 cm; >= 80 % overall: partially"}


def training_length_claim(results: dict, unit_width_cm: float = PAPER_UNIT_CM) -> dict:
    """§4: the reach network needs about 50,000 steps.  Replicated if the border is stable at the
    end (last 10 % of training within one input unit of the final value) but not yet at half the
    training; partially if it was already stable at half; not if it is not stable at the end."""
    tr = results["training"]
    steps = np.asarray(tr["exp1_steps"], float)
    b = _arr(tr["exp1_border_cm"]["mean"])
    final = b[-1]
    tail = steps >= 0.9 * steps[-1]
    stable_end = bool(np.all(np.abs(b[tail] - final) <= unit_width_cm))
    half = int(np.argmin(np.abs(steps - steps[-1] / 2)))
    stable_half = bool(np.all(np.abs(b[half:] - final) <= unit_width_cm))
    within = np.abs(b - final) <= unit_width_cm
    settle = next((int(steps[i]) for i in range(len(b)) if np.all(within[i:])), None)
    v = NOT if not stable_end else PARTIAL if stable_half else REPLICATED
    return {"claim": "The reach network needs about 50,000 training steps", "source": "§4",
            "value": settle, "ci": None, "unit": "steps until the border stays within one unit",
            "verdict": v, "rule": "border stable over the last 10 % but not from half-way on"}


def infant_claims(s1: dict | None, s2: dict | None, real: bool) -> list[dict]:
    rows = []
    specs = [
        ("12-month-olds reach more than 9-month-olds to unreachable distances", "§1-2",
         None if s1 is None else s1["far_rate_by_age"], "welch_p", "difference"),
        ("Walkers (with or without help) reach more to far distances than non-walkers", "§2, Fig. 1",
         None if s2 is None else s2["per_infant_comparison"], "welch_p", "difference"),
    ]
    for claim, src, comp, pkey, ekey in specs:
        if comp is None:
            continue
        if not real:
            v = UNTESTABLE
            rule = "the analysis runs on reconstructed data; the authors' data are unpublished"
        else:
            v = REPLICATED if comp[ekey] > 0 and comp[pkey] < 0.05 else PARTIAL if comp[ekey] > 0 else NOT
            rule = "difference > 0 with Welch p < 0.05 on per-infant far-reach rates"
        rows.append({"claim": claim, "source": src, "value": comp[ekey],
                     "ci": [comp["ci_low"], comp["ci_high"]], "unit": "percentage points",
                     "verdict": v, "rule": rule})
    return rows


def scorecard(results: dict, s1=None, s2=None, infants_real: bool = False,
              unit_width_cm: float = PAPER_UNIT_CM) -> list[dict]:
    return [border_claim(results, unit_width_cm), exp1_pattern_claim(results),
            exp1_infant_match_claim(infants_real), exp2_raise_claim(results),
            walking_enabled_claim(results), training_length_claim(results, unit_width_cm),
            *infant_claims(s1, s2, infants_real)]


# ---------------------------------------------------------------------------------------------
# sensitivity
CLAIM_LABELS = {"border": "border ~21 cm", "exp1": "Exp. 1 near/far", "exp2": "Exp. 2 raises 23/26",
                "walk": "walk+reach <1 cm", "length": "needs ~50k steps"}


def variant_row(results: dict) -> dict:
    """Headline numbers of one run, for the model chapter's tables."""
    tr = results["training"]
    b1, b2 = results["exp1"]["border_true_cm"], results["exp2_walking_blocked"]["border_true_cm"]
    return {"Exp. 1 border (cm)": b1["mean"], "border CI low": b1["ci95_low"],
            "border CI high": b1["ci95_high"], "Exp. 1 final reward": tr["exp1_reward"]["mean"][-1],
            "Exp. 2 border (cm)": b2["mean"],
            "walk hit rate, end of Exp. 2": tr["exp2_walk_hit"]["mean"][-1]}


def verdicts(results: dict, unit_width_cm: float = PAPER_UNIT_CM) -> dict:
    return {"border": border_claim(results, unit_width_cm)["verdict"],
            "exp1": exp1_pattern_claim(results)["verdict"],
            "exp2": exp2_raise_claim(results)["verdict"],
            "walk": walking_enabled_claim(results)["verdict"],
            "length": training_length_claim(results, unit_width_cm)["verdict"]}


def default_sweeps() -> list[tuple[str, list[dict]]]:
    """(choice, [overrides, ...]) for every open choice the sensitivity analysis sweeps.

    Each overrides dict maps dotted config fields to values and is one rerun of the pipeline.
    """
    one = lambda f, *vals: [{f: v} for v in vals]  # noqa: E731
    return [
        ("hidden units H", [{"reach.hidden_units": h, "walk.hidden_units": h} for h in (5, 50)]),
        ("reach reward reading", one("reach.reward_reading", "as_printed")),
        ("decision threshold (fraction of max reward)", one("protocol.threshold_fraction", 0.25, 0.75)),
        ("decision rule", one("protocol.decision_rule", "softmax_reach_vs_rest")),
        ("noise mechanism", one("protocol.noise_mechanism", "flip", "none")),
        ("step length (cm)", one("body.step_length_cm", 6.0)),
        ("training distances, upper end (cm)", one("training.distance_high_cm", 40.0)),
        ("walk nu_epsilon", one("walk.learning_rate_decay_steps", 50_000)),
        ("walk reward reading", one("walk.reward_reading", "as_printed", "as_described")),
        ("Exp. 2 reach input", one("training.exp2_reach_input", "post_walk")),
        ("input units 1 cm (13-75 cm)", [{"coding.high_cm": 75.0, "training.distance_high_cm": 75.0}]),
    ]


def _describe(overrides: dict) -> str:
    vals = {str(v) for v in overrides.values()}
    return next(iter(vals)) if len(vals) == 1 else ", ".join(f"{k}={v}" for k, v in overrides.items())


def sensitivity(base_cfg, spec, sweeps=None, cache_dir=None, progress: bool = False) -> dict:
    """Rerun the experiments with one open choice changed at a time; verdicts for each.

    Uses the trial source replaying the simulated robot's data (training is cheap), the shared
    simulated test presentations, and the source's analytic walking-enabled check (labelled).
    """
    import dataclasses

    from .config import override
    from .experiments import load_or_run

    sweeps = sweeps or default_sweeps()
    rows = []
    base = load_or_run(base_cfg, spec, cache_dir=cache_dir)
    rows.append({"choice": "defaults", "value": "-", "verdicts": verdicts(base),
                 "exp1_border_cm": base["exp1"]["border_true_cm"]["mean"],
                 "exp2_border_cm": base["exp2_walking_blocked"]["border_true_cm"]["mean"]})
    items = [(lab, ov) for lab, ovs in sweeps for ov in ovs]
    if progress:
        from tqdm.auto import tqdm

        items = tqdm(items, desc="sensitivity", leave=False)
    for label, ov in items:
        cfg = override(base_cfg, **ov)
        # Same call as Context.variant: the model chapter's runs are reused from the cache.
        res = load_or_run(cfg, dataclasses.replace(spec, walking_enabled_in_simulator=False), cache_dir=cache_dir)
        rows.append({"choice": label, "value": _describe(ov), "overrides": ov,
                     "verdicts": verdicts(res),
                     "exp1_border_cm": res["exp1"]["border_true_cm"]["mean"],
                     "exp2_border_cm": res["exp2_walking_blocked"]["border_true_cm"]["mean"]})
    return {"claims": list(CLAIM_LABELS), "claim_labels": CLAIM_LABELS, "rows": rows}
