"""Table builders several chapters' report functions share."""
from __future__ import annotations

from ..formatting import value_text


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


def design_table(summary: dict):
    """The robustness design's factors: default, alternative and why each is a factor."""
    import pandas as pd

    from ..summary import choice_label, value_label

    return pd.DataFrame([{"factor": choice_label(f["field"]), "config key": f"`{f['field']}`",
                          "default": value_label(f["default"]), "alternative": value_label(f["alternative"]),
                          "why": f["why"]} for f in summary["factors"]])


def robustness_text(entry: dict | None) -> str:
    """One cell: the share of design readings with this verdict and what flips it."""
    if entry is None:
        return "—"
    from ..summary import choice_label

    share = f"{100 * entry['share_same_verdict']:.0f} % of {entry['readings']} readings"
    flips = ", ".join(f"{choice_label(f)} (changing it alone flips it in {100 * entry['flip_share'][f]:.0f} % of cases)"
                      for f in entry["flipped_by"])
    return share + ("; flipped by " + flips if flips else "; no factor flips it")


def robustness_table(summary: dict, claim_labels: dict):
    """Per claim: the headline verdict, the share of design readings that give it, every verdict
    seen, and the share of one-factor changes that flip it, per factor."""
    import pandas as pd

    from ..summary import choice_label

    rows = []
    for c, s in summary["claims"].items():
        rows.append({"claim": claim_labels.get(c, c), "headline verdict": s["headline_verdict"],
                     "same verdict (% of readings)": round(100 * s["share_same_verdict"], 1),
                     "verdicts seen": ", ".join(s["verdicts_seen"]),
                     **{f"flipped by: {choice_label(f)}": f"{100 * x:.0f} %" for f, x in s["flip_share"].items()}})
    return pd.DataFrame(rows)


def landing_verdicts(ctx):
    """The landing page's table: each claim, what this replication finds (in words, with units;
    a "partially" says which part held), its verdict with the distances anchored at this body's
    border and at the printed numbers, and its robustness over the design."""
    import pandas as pd

    from ..paper import CLAIMS
    from ..scorecard import robot_rows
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
                     "what this replication finds": finding(r),
                     f"verdict ({name[anchor]})": r["verdict"],
                     f"verdict ({name[other]})": alt.get(r["id"], "—"),
                     "robustness (share of readings with this verdict)": robustness_text(r.get("robustness"))})
    return pd.DataFrame(rows)


def opening(ctx) -> str:
    """The landing page's first paragraph (Markdown), computed from this build's verdicts."""
    from ..paper import CLAIMS
    from ..summary import opening as _opening

    rows = ctx.scorecard_rows
    return _opening([r for r in rows if r["id"] in CLAIMS], [r for r in rows if r["id"] not in CLAIMS],
                    top_flippers(ctx.robustness))


def top_flippers(summary: dict, n: int = 3) -> str:
    """The design's factors ranked by how many claims' verdicts they flip (mean flip share)."""
    fields = [f["field"] for f in summary["factors"]]
    claims = summary["claims"].values()
    flips = {f: sum(s["flip_share"][f] > 0 for s in claims) for f in fields}
    share = {f: sum(s["flip_share"][f] for s in claims) for f in fields}
    ranked = [f for f in sorted(fields, key=lambda f: (-flips[f], -share[f])) if flips[f]][:n]
    if not ranked:
        return "none (no factor of the design flips any verdict)"
    from ..summary import choice_label

    return "; ".join(f"{choice_label(f)} (`{f}`, flips {flips[f]} claim{'s' if flips[f] != 1 else ''})"
                     for f in ranked)


#: The infant claims' ``source`` and ``study`` codes (``data/infants/claims.json``) in words.
SOURCE_NAMES = {"P": "this paper (RobotDoC 2012)", "J": "journal version (2013; abstract only)"}
STUDY_NAMES = {0: "both studies / general", 1: "Study 1 (9 vs 12 months)", 2: "Study 2 (12 months, by walking)"}


def code_raw(text: str) -> str:
    """``text`` with every raw id or config key it names (:func:`replication.labelcheck.raw_names`:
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
