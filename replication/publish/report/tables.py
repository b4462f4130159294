"""Table builders several chapters' report functions share."""
from __future__ import annotations

from ...core.formatting import value_text


def per_distance_table(results: dict, condition: str, key: str = "reach_percent"):
    """Per test distance: the condition's mean and 95 % interval (``results[condition][key]``)."""
    import pandas as pd

    c = results[condition][key]
    return pd.DataFrame({"distance (cm)": results["distances_cm"], "mean": c["mean"],
                         "95 % CI low": c["ci95_low"], "95 % CI high": c["ci95_high"]}).round(2)


def fit_table(fit):
    """A model's coefficient table (p-values in words), or a line saying why there is none."""
    import pandas as pd

    from .format import p_text

    if fit.table is None:
        return pd.DataFrame({"model": [fit.name], "result": ["no coefficients: " + "; ".join(fit.notes)]})
    t = fit.table.copy()
    t["p"] = t["p"].map(p_text)
    return t.rename(columns={"ci_low": "95 % CI low", "ci_high": "95 % CI high"}).round(3)


def scorecard_frame(rows):
    """The scorecard table: every row's claim, the paper's source, what was found (in words, with units),
    its 95 % interval where the rule has one, the verdict and the rule."""
    import pandas as pd

    from ..summary import finding

    df = pd.DataFrame([{"claim": r["claim"], "paper": r["source"],
                        "reproduced": "—" if r["verdict"] == "untestable" else finding(r),
                        # the training-length sentence states its own interval
                        "95 % interval": value_text(r["ci95"]) if r.get("ci95") is not None
                        and r["id"] != "training_length" else "",
                        "verdict": r["verdict"],
                        "rule": r["rule"]} for r in rows])
    if not df["95 % interval"].str.strip().any():
        df = df.drop(columns="95 % interval")
    return df


def _pct_ci(share, ci) -> str:
    return f"{100 * share:.0f} % [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"


def multiverse_text(entry: dict | None) -> str:
    """One cell: the share of the multiverse's readings giving each verdict, with 95 % intervals."""
    if entry is None:
        return "—"
    parts = [f"{name} {_pct_ci(entry['shares'][k], entry['ci95'][k])}"
             for k, name in (("replicated", "replicated"), ("partially", "partially"), ("not", "not replicated"))
             if entry["shares"].get(k) is not None]
    return "; ".join(parts) + f" (of {entry['readings']} readings)"


def decided_text(entry: dict | None) -> str:
    """One cell: the choices that move the replicated share most, each value's replicated share."""
    from ..summary import choice_label, value_label

    if entry is None:
        return "—"
    by: dict = {}
    for d in entry["decided_by"]:
        if d["replicated_share"] is not None:
            by.setdefault(d["choice"], []).append(f"{value_label(d['value'])} {100 * d['replicated_share']:.0f} %")
    if not by:
        return "no choice moves it clearly (logistic model: none at 5 %, Bonferroni)"
    return "; ".join(f"{choice_label(c)}: {', '.join(v)}" for c, v in by.items())


def landing_verdicts(ctx):
    """The landing page's table: each claim; the share of the multiverse's readings that give each
    verdict and the choices that decide it; then the primary reading -- its verdict with the
    distances anchored at this body's border and at the printed numbers, and what it finds."""
    import pandas as pd

    from ...core.paper import CLAIMS
    from ...study.scorecard import robot_rows
    from ..summary import finding

    anchor = ctx.cfg.protocol.distance_anchor
    other = "printed" if anchor == "border" else "border"
    name = {"border": "distances by this robot's border", "printed": "the paper's printed distances"}
    alt = {r["id"]: r["verdict"] for r in robot_rows(ctx.variant(**{"protocol.distance_anchor": other}))}
    rows = []
    for r in ctx.scorecard_rows:
        if r["id"] not in CLAIMS:
            continue
        rows.append({"claim (paper section)": f"{r['claim']} ({r['source']})",
                     "multiverse: share of readings per verdict [95 % interval]": multiverse_text(r.get("multiverse")),
                     "decided by (replicated share per value)": decided_text(r.get("multiverse")),
                     f"primary reading: verdict ({name[anchor]})": r["verdict"],
                     f"primary reading: verdict ({name[other]})": alt.get(r["id"], "—"),
                     "what the primary reading finds": finding(r)})
    return pd.DataFrame(rows)


def opening(ctx) -> str:
    """The landing page's first paragraph (Markdown), computed from this build's verdicts."""
    from ...core.paper import CLAIMS
    from .multiverse_tables import opening as _opening

    rows = ctx.scorecard_rows
    return _opening([r for r in rows if r["id"] in CLAIMS], [r for r in rows if r["id"] not in CLAIMS],
                    ctx.multiverse, printed_anchor_counts(ctx))


def printed_anchor_counts(ctx) -> dict:
    """The primary reading's verdict counts with the distances at the paper's printed numbers."""
    from ...study.scorecard import robot_rows
    from ..summary import verdict_counts

    anchor = ctx.cfg.protocol.distance_anchor
    other = "printed" if anchor == "border" else "border"
    rows = [r for r in robot_rows(ctx.variant(**{"protocol.distance_anchor": other})) if r["verdict"] != "untestable"]
    return {"anchor": other, "counts": verdict_counts(rows)}


#: The infant claims' ``source`` and ``study`` codes (``data/infants/claims.json``) in words.
SOURCE_NAMES = {"P": "this paper (RobotDoC 2012)", "J": "journal version (2013; abstract only)"}
STUDY_NAMES = {0: "both studies / general", 1: "Study 1 (9 vs 12 months)", 2: "Study 2 (12 months, by walking)"}


def code_raw(text: str) -> str:
    """``text`` with every raw id or config key it names (:func:`replication.publish.labelcheck.raw_names`:
    a symbol such as ``nu_tau``, a field such as ``body.estimate_calibration``) in backticks, so the
    page shows them as code."""
    from ..labelcheck import raw_names

    return code_names(text, set(raw_names(text)))


def code_names(text: str, names) -> str:
    """``text`` with every whole-word occurrence of ``names`` (a data file's column names, say)
    in backticks, so the page shows them as code."""
    import re

    if not names:
        return text
    pattern = r"(?<![\w`])(" + "|".join(map(re.escape, sorted(names, key=len, reverse=True))) + r")(?![\w`])"
    return re.sub(pattern, r"`\1`", text)


def claims_table(claims, studies=None):
    """The infant claims with their codes in words: source P = this paper, J = its journal
    version; study 0 = a claim about both studies or none in particular."""
    import pandas as pd

    rows = [{"claim": c["text"], "study": STUDY_NAMES.get(c["study"], str(c["study"])), "kind": c["kind"],
             "source": SOURCE_NAMES.get(c["source"], c["source"]), "where": c["page"],
             "id": f"`{c['id']}`"}  # the claim's key in claims.json and the results: code
            for c in claims if studies is None or c["study"] in studies]
    return pd.DataFrame(rows)
