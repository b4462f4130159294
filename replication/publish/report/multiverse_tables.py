"""The multiverse in readers' words: the landing page's opening paragraph, the sentence the other
pages quote, and the tables of the scorecard and deviations chapters (choices and values by their
labels, shares in %)."""
from __future__ import annotations

from ...study.multiverse.stats import DECIDES_ALPHA, MIN_WORLD_READINGS
from ...study.views.multiverse import as_multiverse
from ..sentences import _and, choice_label, verdict_counts


def _pct(x) -> str:
    return "—" if x is None else f"{100 * x:.0f} %"


def _ci(ci) -> str:
    return "—" if ci is None or ci[0] is None else f"[{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"


def shares_table(mv, claim_labels: dict):
    """Per claim: % of readings per verdict with its 95 % interval, and the primary reading's verdict."""
    import pandas as pd

    rows = []
    for cid, c in as_multiverse(mv).claims.items():
        row = {"claim": claim_labels.get(cid, cid)}
        for o in ("replicated", "partially", "not replicated"):
            v = c.shares.by_verdict.get(o)
            row[f"{o}: % of readings [95 % interval]"] = "—" if v is None else f"{100 * v.share:.1f} {_ci(v.ci95)}"
        row["primary reading's verdict"] = c.primary_verdict or "—"
        rows.append(row)
    return pd.DataFrame(rows)


def decided_table(mv, claim_labels: dict):
    """Per claim and deciding choice: the likelihood-ratio test and each value's replicated share."""
    import pandas as pd

    from ..sentences import choice_label, value_label

    rows = []
    for cid, c in as_multiverse(mv).claims.items():
        model = c.logistic
        per = {(p.choice, str(p.value)): p for p in c.per_value}
        if not model.choices:
            rows.append({"claim": claim_labels.get(cid, cid), "choice": "—", "LR χ² (df)": "—", "p": "—",
                         "replicated (% of readings) at each value": model.status})
            continue
        level = DECIDES_ALPHA / len(model.choices)
        shown = [m for m in model.choices if m.p < level][:4]
        if not shown:
            rows.append({"claim": claim_labels.get(cid, cid), "choice": "—", "LR χ² (df)": "—", "p": "—",
                         "replicated (% of readings) at each value":
                             f"no choice at p < {level:.2g} (5 %, Bonferroni over the choices)"})
        for m in shown:
            vals = [p for (f, _v), p in per.items() if f == m.choice]
            rows.append({"claim": claim_labels.get(cid, cid), "choice": choice_label(m.choice),
                         "LR χ² (df)": f"{m.lr_chi2:.1f} ({m.df})", "p": f"{m.p:.2g}",
                         "replicated (% of readings) at each value": "; ".join(
                             f"{value_label(p.value)}: {_pct(p.replicated_share)} of {p.readings}" for p in vals)})
    return pd.DataFrame(rows)


def world_table(mv):
    """The values most over-represented among the readings that replicate every claim."""
    import pandas as pd

    from ..sentences import choice_label, value_label

    pw = as_multiverse(mv).paper_world
    if pw.readings < MIN_WORLD_READINGS:
        return pd.DataFrame([{"readings replicating every claim": pw.readings,
                              "readings replicating at least k claims": ", ".join(
                                  f"k = {k}: {n}" for k, n in pw.at_least.items())}])
    top = [e for e in pw.enrichment if (e.enrichment or 0) > 1][:10]
    return pd.DataFrame([{"choice": choice_label(e.choice), "value": value_label(e.value),
                          "share among all readings (%)": round(100 * e.share_all, 1),
                          "share among the paper's world (%)": round(100 * e.share_paper_world, 1),
                          "enrichment": round(e.enrichment, 2)} for e in top])


def errata_table(mv, claim_labels: dict):
    """The primary reading, and the primary reading with each not-equivalent value, with their verdicts."""
    import pandas as pd

    from ..sentences import choice_label, value_label

    mv = as_multiverse(mv)
    rows = [{"reading": "the primary reading (defaults)", "why it is not sampled": "—",
             **{claim_labels.get(c, c): v for c, v in mv.defaults_reading.verdicts.items()}}]
    for e in mv.errata:
        rows.append({"reading": f"{choice_label(e.field)}: {value_label(e.value)}", "why it is not sampled": e.reason,
                     **{claim_labels.get(c, c): v for c, v in e.verdicts.items()}})
    return pd.DataFrame(rows)


def declaration_table(mv_or_decl: dict):
    """The declaration: every open choice's values with their class and reason."""
    import pandas as pd

    from ..sentences import choice_label, value_label

    decl = mv_or_decl.get("declaration", mv_or_decl)
    rows = []
    for c in decl["choices"]:
        for v in c["values"]:
            rows.append({"choice": choice_label(c["field"]), "value": value_label(v["value"])
                         + (" (default)" if v["value"] == c["default"] else ""),
                         "class": v["class"], "reason": v["reason"]})
    return pd.DataFrame(rows)


#: The claims in the landing page's opening sentence, in words.
OPENING_CLAIM_WORDS = {"border": "the border of reachable space where this body's reach ends",
                       "exp1_pattern": "Exp. 1's near/far pattern",
                       "exp2_became_reachable": "far balls becoming reachable after walking",
                       "exp2_near_space_kept": "near space kept",
                       "exp2_walking_enabled": "walking then reaching within the tolerance in all cases",
                       "training_length": "the need for about 50,000 training steps"}


def _counts_text(c: dict) -> str:
    words = {"replicated": "replicated", "partially": "partially replicated", "not replicated": "not replicated"}
    parts = [f"{c[k]} {words[k]}" for k in ("replicated", "partially", "not replicated") if c.get(k)]
    return ", ".join(parts[:-1]) + (" and " if len(parts) > 1 else "") + parts[-1] if parts else "none decided"


def deciding_choices(mv, n: int = 3) -> list[str]:
    """The choices that decide the most claims (``decided_by``: logistic model, Bonferroni), most
    claims first, ties broken by the summed likelihood-ratio statistic."""
    count: dict = {}
    lr: dict = {}
    for c in as_multiverse(mv).claims.values():
        for f in dict.fromkeys(d.choice for d in c.decided_by):
            count[f] = count.get(f, 0) + 1
        for m in c.logistic.choices:
            lr[m.choice] = lr.get(m.choice, 0.0) + m.lr_chi2
    return [f for f in sorted(count, key=lambda f: (-count[f], -lr.get(f, 0.0)))][:n]


def opening(robot: list[dict], infant: list[dict], mv, printed: dict) -> str:
    """The landing page's first paragraph: the claim, what the multiverse finds, the primary
    reading under both placements of the test distances, and what the verdicts hang on."""
    testable = [r for r in robot if r["verdict"] != "untestable"]
    n_untest = len(robot) - len(testable) + sum(r["verdict"] == "untestable" for r in infant)
    mv = as_multiverse(mv)
    n = mv.n_readings
    per = [f"{OPENING_CLAIM_WORDS.get(cid, cid)} in {100 * c.shares.by_verdict['replicated'].share:.0f} %"
           for cid, c in mv.claims.items()]
    pw = mv.paper_world
    world = (f"all of them at once in {pw.readings} ({100 * pw.share:.0f} %)" if pw.readings
             else "all of them at once in none")
    deciders = deciding_choices(mv)
    hang = (f"**The verdicts hang on** {_and(choice_label(f) for f in deciders)} above all. " if deciders else
            "**No single choice clearly decides** a verdict (logistic models, 5 %, Bonferroni). ")
    other = {"printed": "at the paper's printed distances", "border": "with the distances placed by this body's border"}
    return (
        "**The paper claims** that a robot which learns to reach, then to walk, comes to treat balls it "
        "could reach *by walking* as reachable, and reaches for them even when it cannot walk — the "
        "distance error of 12-month-olds learning to walk. "
        f"**This replication finds**, on a simulated NAO over {n} readings drawn at random from the "
        f"choices the paper leaves unstated (a multiverse), that the claims replicate in these shares of "
        f"the readings: {_and(per)}; {world}. "
        f"This book's primary reading (its defaults), one point of that distribution: "
        f"{_counts_text(verdict_counts(testable))} ({other[printed['anchor']]}: "
        f"{_counts_text(printed['counts'])}). " + hang +
        f"{n_untest} claims, most about infants, cannot be tested: no infant data are published.")


def multiverse_sentence(mv) -> str:
    """One sentence for the pages that point to the multiverse: per claim, the share of readings
    that replicate it, and how many readings replicate every claim."""
    mv = as_multiverse(mv)
    n = mv.n_readings
    per = [f"{OPENING_CLAIM_WORDS.get(cid, cid)}: {100 * c.shares.by_verdict['replicated'].share:.0f} %"
           for cid, c in mv.claims.items()]
    return (f"Over the multiverse's {n} readings, the share that replicates each claim is: {_and(per)}; "
            f"{mv.paper_world.readings} of the {n} readings replicate every claim at once.")


def claim_share_text(mv, claim: str) -> str:
    """One claim's fate over the multiverse, in a table cell: each verdict's share with its interval."""
    shares = as_multiverse(mv).claims[claim].shares
    parts = [f"{o} {100 * v.share:.0f} % [{100 * v.ci95[0]:.0f}, {100 * v.ci95[1]:.0f}]"
             for o, v in shares.by_verdict.items()]
    return "; ".join(parts) + f" of {shares.readings} readings"
