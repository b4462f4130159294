"""The statistics chapter (``book/statistics.md``): the infant claims' pre-declared tests, their
size, operating characteristics and interval coverage, and the secondary trial-level models."""
from __future__ import annotations

from ...core import formatting
from .page import Page
from .format import p_text, value_text
from .tables import fit_table


def _find(obj, key):
    """The first value under ``key`` anywhere in a nested declaration (dicts and lists)."""
    if isinstance(obj, dict):
        if key in obj:
            return obj[key]
        obj = list(obj.values())
    if isinstance(obj, list):
        for x in obj:
            v = _find(x, key)
            if v is not None:
                return v
    return None


def verdict_cell(row: dict) -> str:
    """The verdict a reader sees: the rule's answer on a lab's data; on reconstructed data a
    pipeline check, with what the rule gave."""
    from ...infants.claims_analysis import PIPELINE_CHECK

    if row["verdict"] == PIPELINE_CHECK:
        return f"{PIPELINE_CHECK}, not evidence (the rule gives: {row['rule_outcome']})"
    return row["verdict"]


def _evidence(rows: list[dict]) -> bool:
    return any(r["evidence"] for r in rows)


def claims_table(rows: list[dict], texts: dict, prov: str):
    """The first table of the chapter (frame, caption): every effect claim's pre-declared test.
    Its verdict column says *verdict* only on a lab's data; on reconstructed data it is the
    rule's answer, headed and captioned as a pipeline check."""
    import pandas as pd

    evidence = _evidence(rows)
    head = "verdict" if evidence else "pipeline check (what the rule gives)"
    from ...infants.analyses import claim_label

    frame = pd.DataFrame([{
        # a short name to follow the claim through the page's tables, then the paper's words
        "claim": claim_label(r["id"]), "in the paper's words": texts[r["id"]][0] if r["id"] in texts else "—",
        head: verdict_cell(r),
        "n": formatting.value_text(r.get("n") or None),
        "estimate": value_text(r["estimate"]), "95 % CI": value_text(r["ci95"]),
        "p-values the rule uses": value_text(r.get("p_values") or r["p"], pct=True),
        "notes": "; ".join([r["reason"]] if r.get("reason") else []) + "; ".join(r.get("exclusions") or []) or "—"}
        for r in rows])
    if evidence:
        caption = (f"The infant claims' pre-declared tests on {prov}: n, estimate, 95 % interval, p-values and "
                   "the verdict each claim's rule gives")
    else:
        caption = ("The infant claims' pre-declared tests on reconstructed data (not the authors' data): n, "
                   "estimate, 95 % interval, p-values and what each claim's rule gives: a pipeline check, not "
                   "evidence, since the data were generated to follow the claims")
    return frame, caption


def verdict_note(rows: list[dict]) -> str:
    """The sentence after the declarations: what the first table's verdicts are, by the data."""
    if _evidence(rows):
        return ("On this file each row's verdict is the pre-declared rule's answer: evidence about these "
                "infants, at each claim's own alpha.")
    return ("On reconstructed data no row is a verdict: the data were generated to follow the claims, so "
            "each rule's answer only shows that the test and the rule run (a pipeline check), and the "
            "scorecard marks every infant claim untestable. Only a lab's own file gets verdicts.")


def page(ctx) -> Page:
    """Facts and tables of the statistics chapter (data tables carry the data's provenance)."""
    import inspect

    import pandas as pd

    from ...infants import analyses, claims_analysis, data, operating, stats

    page = Page(figures=("fig-power",))
    f = page.facts
    s1, s2 = ctx.study1, ctx.study2
    prov = data.provenance_label(s1["provenance"])
    f["provenance"] = prov
    ops = operating.book_tables(quick=ctx.quick)
    size_rows = ops["size"]
    f["n_null"] = ops["n_size"]
    f["n_oc"] = ops["n_oc"]
    f["oc_sizes"] = " and ".join(str(n) for n in operating.OC_GROUP_SIZES)
    f["design_n"] = operating.DESIGN_N["9m"]
    f["design_trials"] = operating.TRIALS["first"] + operating.TRIALS["later"]
    f["n_cov"] = ops["n_cov"]
    f["table_scale"] = f"{ops['scale']:g}"
    f["n_nulls"] = len(size_rows)
    f["max_size"] = f"{100 * max(r['size'] for r in size_rows):.1f}"
    f["size_se"] = f"{100 * max(r['mc_se'] for r in size_rows):.1f}"
    f["n_over"] = sum(not r["holds"] for r in size_rows)
    f["beyond"] = claims_analysis.unreachable_beyond_cm()
    f["multiplicity"] = data.claims_document()["_multiplicity"]
    doc = data.claims_document()
    f["cluster_range"] = f"{min(operating.DESIGN_N.values())}–{max(operating.DESIGN_N.values())}"
    f["alpha_pct"] = f"{100 * doc['alpha']:g}"
    f["book_resamples"] = operating.BOOK_RESAMPLES
    f["s1_clusters"] = operating.DESIGN_N["9m"] + operating.DESIGN_N["12m"]
    f["n_12m"] = operating.DESIGN_N["12m"]
    persistent = next(c for c in doc["claims"] if c["id"] == "s1_12m_persistent")
    f["persistent_margin"] = f"{_find(persistent, 'smallest_effect_pp'):g}"
    f["n_nodes"] = inspect.signature(stats.ml_mixed_logit).parameters["n_nodes"].default
    df_ = s1.get("distance_form")
    f["dist_p"] = "not computed" if not df_ or df_["p"] is None else p_text(df_["p"])

    rows = ctx.infant_analysis
    frame, caption = claims_table(rows, analyses.claim_texts(), prov)
    page.table("claims", frame, caption, scroll=True)
    f["verdict_note"] = verdict_note(rows)
    page.text("declarations", "\n".join(f"- **{analyses.claim_label(r['id'])}** (`{r['id']}` in `claims.json`) — "
                                        f"*estimand:* {r['estimand']}; *primary test:* {r['test']}; "
                                        f"*rule:* {r['rule']}." for r in rows))
    label = analyses.claim_label
    page.table("size", pd.DataFrame([{"claim": label(r["claim"]), "null": r["null"], "test": r["test"],
                                      "rejection rate at alpha = 0.05 (%)": round(100 * r["size"], 1),
                                      "MC SE (%)": round(100 * r["mc_se"], 1),
                                      "within 5 % + 2 MC SE": "yes" if r["holds"] else "NO"} for r in size_rows]),
               "Size of each test: rejection rate (%) at alpha = 0.05 on simulated null data, with its Monte Carlo SE",
               scroll=True)
    oc = pd.DataFrame(ops["oc"])
    oc["claim"] = oc["claim"].map(label)
    for v in ("replicated", "not replicated", "inconclusive"):
        oc[v] = (100 * oc[v]).round(0).astype(int).astype(str) + " %"
    page.table("oc", oc[["claim", "design", "infants", "truth", "replicated", "not replicated", "inconclusive"]],
               "Operating characteristics: share of simulated studies (%) giving each verdict, by design, group size and truth",
               scroll=True)
    cov = pd.DataFrame(ops["coverage"])
    cov["claim"] = cov["claim"].map(label)
    cov["coverage (%)"] = (100 * cov["coverage"]).round(1)
    cov["MC SE (%)"] = (100 * cov["mc_se"]).round(1)
    page.table("coverage", cov[["claim", "point", "estimand", "true value", "coverage (%)", "MC SE (%)", "mean width"]].round(1),
               "Coverage (%) of each interval at the claims' operating points, its Monte Carlo SE and mean width", scroll=True)
    _models(page, s1, s2, prov)
    return page


def _models(page: Page, s1: dict, s2: dict, prov: str) -> None:
    """The secondary trial-level models and the coding's reliability, captioned with the provenance."""
    import pandas as pd

    from ...infants import analyses, data

    def lab(name, df, what, precision=3):
        page.table(name, df, f"{what}. {prov}.", precision=precision)

    lab("s1_gee", fit_table(s1["gee"]), "Study 1, GEE")
    lab("s1_mixed", fit_table(s1["mixed"]), "Study 1, ML mixed logistic")
    notes = [(fit.name, fit.converged, "; ".join(fit.notes) or "none") for fit in (s1["gee"], s1["mixed"])]
    lab("fit_status", pd.DataFrame(notes, columns=["model", "converged", "notes"]), "Fit status")
    lab("alignment", pd.Series(s1["alignment_percent_contact"], name="% of reaches with contact").round(1)
        .rename_axis("age group").reset_index(), "Study 1, alignment")
    lab("s2_gee", fit_table(s2["gee"]), "Study 2, GEE")
    by = s2["by_group_and_trial"].rename(columns={0: "first presentation (%)", 1: "later presentations (%)"})
    by = by.rename(index=analyses.group_label).rename_axis("walking group").reset_index()
    lab("s2_presentation", by, "Study 2, far reaching by presentation", precision=1)
    rel_rows = []
    for st in (1, 2):
        d_ = data.load_study(st)
        rel = d_.reliability or {}
        rel_rows.append({"study": st, "analysed coder": d_.coder, "coders in the file": ", ".join(d_.coders),
                         "double-coded trials": rel.get("n_double_coded", 0),
                         **{f"kappa ({b})": (f"{rel[f'kappa_{b}']:.2f}" if f"kappa_{b}" in rel else "no second coder")
                            for b in ("reached", "contact", "leaned")},
                         "loader notes": "; ".join(d_.notes) or "none"})
    lab("reliability", pd.DataFrame(rel_rows), "Coding and inter-rater reliability")
