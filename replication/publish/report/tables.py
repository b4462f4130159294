"""Table builders several chapters' report functions share, and the one source of every border
the book shows (:func:`border_rows`, :func:`borders`, :func:`ball_height_margins`)."""
from __future__ import annotations

import numpy as np

from ...core.formatting import value_text
from ...study.views import as_results, plain


def per_distance_table(results, condition: str, key: str = "reach_percent"):
    """Per test distance: the condition's mean and 95 % interval (``results.<condition>.<key>``;
    ``results`` a view or a results dictionary or fragment, read through the view)."""
    import pandas as pd

    res = as_results(results)
    c = getattr(getattr(res, condition), key)
    return pd.DataFrame({"distance (cm)": list(res.distances_cm), "mean": plain(c.mean),
                         "95 % CI low": plain(c.ci95_low), "95 % CI high": plain(c.ci95_high)}).round(2)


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

    from ..sentences import finding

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
    from ..sentences import choice_label, value_label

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
    from ..sentences import finding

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
    from ..sentences import verdict_counts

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


#: A border no seed learned (max-Q never crosses the threshold: short or quick training).
NO_BORDER = "none learned"


def _learned(mean) -> float | None:
    """A mean learned border (cm), or None when the seeds learned none (null in the results file)."""
    v = plain(mean)
    return None if v is None or not np.isfinite(float(v)) else float(v)


def border_rows(results, robot_data: dict, margins_row: dict, paper_border_cm: float,
                infant_boundary_cm: float) -> dict[str, dict]:
    """Every border figure the book shows, keyed by name, each with what it measures and where it
    comes from -- the one source every page reads a border from, so that 21.7, 21.9, 22.7, 22.8
    and 137.6 cm are not mistaken for one number.

    ``margins_row`` is the ball height's row of :func:`replication.robot.margins.reach_margins`;
    ``paper_border_cm`` is the paper's stated value (a claim, not a result);
    ``infant_boundary_cm`` the reconstruction's assumed infant border (an OPEN parameter). The
    success borders are named with the run's success tolerance (``success_tolerance_cm``), which
    ``margins_row`` must have been measured with.
    Keys: ``paper``, ``arm_palm``, ``arm_success`` (fixed base, kinematic best pose, by bisection),
    ``training_success`` (the training body's measured reach commands), ``exp1_true``,
    ``exp1_resolution``, ``exp2_blocked``, ``infants``.
    """
    from ...study.scorecard import modal_border_unit

    res = as_results(results)
    e1, e2 = res.exp1, res.exp2_walking_blocked
    modal = modal_border_unit(res)[0]  # as the scorecard shows it
    hi_range = res.meta.config["coding"]["high_cm"]  # a fragment may carry this key alone
    e1_mean, e2_mean = _learned(e1.border_true_cm.mean), _learned(e2.border_true_cm.mean)
    body = res.meta.body
    tol = res.success_tolerance_cm
    if tol is None:
        raise ValueError("borders: the results lack success_tolerance_cm (the success borders are "
                         "named with it); pass a results file or a fragment that has it")

    def row(what, value, measures, source):
        return {"border": what, "value (cm)": value, "what it measures": measures, "source": source}

    out = {
        "paper": row("paper: border of reachable space", f"≈ {paper_border_cm:g}", "the paper's statement",
                     "paper §3, §4.2 (a claim, not a result)"),
        "arm_palm": row("arm: farthest palm along the ball line", round(float(robot_data["reach_border_cm"]), 2),
                        "how far ahead of the shoulder the palm gets (geometry)", "simulated NAO, border probes"),
        "arm_success": row(f"arm: success border, fixed base ({tol:g} cm rule)",
                           round(float(margins_row["success_border_cm"]), 2),
                           f"farthest ball at Exp. 1's height the best arm pose reaches within {tol:g} cm "
                           "(kinematic reach, bisection to 0.01 cm)",
                           "simulated NAO, `robot.margins.reach_margins` (robot chapter)"),
    }
    if body is not None and body.success_border_cm is not None:
        out["training_success"] = row(
            f"training body: success border ({tol:g} cm rule)", round(float(body.success_border_cm), 2),
            "farthest ball, standing, that one of the measured reach commands the networks can issue "
            f"hits within {tol:g} cm (0.01 cm grid); the border the training reward and the steps needed use",
            "simulated NAO's walk-then-reach table, results.json `meta.body.success_border_cm`")
    out.update({
        "exp1_true": row("Exp. 1: learned border, true distance (mean of seeds)",
                         NO_BORDER if e1_mean is None else round(e1_mean, 2),
                         "where max-Q crosses the threshold, interpolated", "model, results.json `exp1.border_true_cm`"),
        "exp1_resolution": row("Exp. 1: learned border at the model's resolution",
                               f"{modal[0]:.2f}–{modal[1]:.2f}" if modal else "—",
                               "the farthest input unit predicted reachable (its receptive field), the seeds' modal unit",
                               "model, `exp1.border_at_resolution` (the scorecard's rule)"),
        "exp2_blocked": row("Exp. 2 (walking blocked): learned border", NO_BORDER if e2_mean is None else round(e2_mean, 2),
                            "as for Exp. 1" + (f"; at the range's end ({hi_range:g} cm): everything is reachable"
                                               if e2_mean is not None and e2_mean >= 0.95 * hi_range else ""),
                            "model, `exp2_walking_blocked.border_true_cm`"),
        "infants": row("infants: assumed reachable border", f"{infant_boundary_cm:g}",
                       "the reconstruction's border for a seated infant (leaning allowed)",
                       "OPEN parameter of the reconstruction (not the authors' data)"),
    })
    return out


def ball_height_margins(ctx) -> dict:
    """The reach margins' row at Exp. 1's ball height (:func:`replication.robot.margins.cached_reach_margins`
    at the run's success tolerance): the arm's success border there and the best pose's error."""
    from ...robot import margins

    below = ctx.cfg.robot.ball_below_shoulder_cm
    return next(r for r in margins.cached_reach_margins(ctx.cache_dir, tolerance_cm=ctx.cfg.protocol.success_tolerance_cm,
                                                        ball_below_cm=below)
                if r["ball_below_shoulder_cm"] == below)


def borders(ctx) -> dict[str, dict]:
    """Every border figure of this run (:func:`border_rows`): the robot's border probes, the
    margins at Exp. 1's ball height, the paper's border and the reconstruction's infant border."""
    from ...core.roles import PAPER_BORDER_CM
    from ...infants.reconstruct import ReconstructionParams

    return border_rows(ctx.results, ctx.robot_data, ball_height_margins(ctx), PAPER_BORDER_CM,
                       ReconstructionParams().boundary_cm)
