"""The scorecard chapter (``book/scorecard.md``) and the limitations chapter
(``book/limitations.md``): the verdict counts, the sensitivity and robustness summaries, and how
far each kind of conclusion reaches."""
from __future__ import annotations

from . import tables
from .page import Page
from .common import design_facts


def scorecard(ctx) -> Page:
    """Facts and tables of the scorecard chapter: the counts of each verdict, the sensitivity
    summary and the robustness design."""
    import collections

    from .. import robustness, sensitivity, summary

    page = Page()
    f = page.facts
    f.update(design_facts(ctx.cfg))
    rows = ctx.scorecard_rows
    counts = collections.Counter(r["verdict"] for r in rows)
    for v in ("replicated", "partially", "not replicated", "untestable"):
        f[f"n_{v.replace(' ', '_')}"] = int(counts.get(v, 0))
    f["n_claims"] = len(rows)
    sens = ctx.sensitivity
    f["sens_summary"] = sensitivity.summary_sentence(sens)
    rob = ctx.robustness
    f["n_factors"] = len(rob["factors"])
    f["n_readings"] = len(rob["readings"])
    f["n_pairs"] = len(rob["readings"]) // 2
    f["design_seeds"] = len(rob["seeds"])
    f["outside_design"] = "; ".join(
        f"{summary.choice_text(o['choice'])} = {summary.value_text(str(o['value']))} "
        f"(moves {', '.join(sens['claim_labels'].get(c, c) for c in o['claims moved'])})"
        for o in robustness.outside_design(sens)) or "none"
    page.table("scorecard", tables.scorecard_frame(rows), "Every claim: the paper's source, the reproduced value, its "
               "95 % interval, the verdict and the rule that decides it", scroll=True)
    page.table("design", tables.design_table(rob),
               "The robustness design's factors: default, alternative and why each is a factor", scroll=True)
    page.table("robustness", tables.robustness_table(rob, sensitivity.DESIGN_CLAIM_LABELS),
               "Robustness per claim: share of readings (%) with the headline verdict, verdicts seen, and the share of "
               "one-factor changes that flip it, per factor", scroll=True)
    return page


def limitations(ctx) -> Page:
    """Facts of the limitations chapter.  Where success holds despite the resolution bound is the
    scorecard's finding ("distances where it holds"), not re-decided here."""
    import collections

    from .. import summary
    from ..scorecard import ALL_CASES_PERCENT, CLAIMS, walking_enabled_claim

    page = Page()
    f = page.facts
    f.update(design_facts(ctx.cfg))
    res = ctx.results
    rows = ctx.scorecard_rows
    robot_rows = [r for r in rows if r["id"] in CLAIMS]
    counts = collections.Counter(r["verdict"] for r in robot_rows)
    decided = [r for r in robot_rows if r["verdict"] != "untestable"]
    f["n_robot_claims"] = len(decided)
    f["n_robot_untestable"] = len(robot_rows) - len(decided)
    f["n_robot_replicated"] = counts.get("replicated", 0)
    f["robustness_caveat"] = (summary.robustness_caveat(decided).strip().replace("**", "")
                              or "Every decided verdict is given by at least half of the robustness design's readings.")
    f["agreement_check"] = summary.agreement_check_sentence(res["exp2_walking_enabled"]["agreement"], res["distances_cm"])
    f["n_untestable"] = sum(1 for r in rows if r["verdict"] == "untestable" and r["id"] not in CLAIMS)
    w = res["exp2_walking_enabled"]
    f["res_bound_min"] = round(min(w["resolution_bound_cm"]), 2)
    f["res_bound_max"] = round(max(w["resolution_bound_cm"]), 2)
    holds = walking_enabled_claim(res)["value"]["distances where it holds"]
    ok = [f"{x:g} cm" for x, b in zip(res["distances_cm"], w["resolution_bound_cm"])
          if b >= res["success_tolerance_cm"] and x in holds]
    f["bound_not_success"] = (f"success is at least {ALL_CASES_PERCENT:g} % at {', '.join(ok)}, "
                              "although their bounds exceed the tolerance" if ok else
                              "on this run no distance whose bound exceeds the tolerance happens to succeed in all cases")
    f["n_seeds"] = len(res["meta"]["seeds"])
    c = ctx.cfg.coding
    f["n_units"] = c.n_units
    f["unit_cm"] = round((c.high_cm - c.low_cm) / c.n_units, 2)
    return page
