"""The limitations chapter (``book/limitations.md``): how far each kind of conclusion reaches."""
from __future__ import annotations

from . import multiverse_tables as mvtables
from ...study.views import plain
from .page import Page
from .common import design_facts


def page(ctx) -> Page:
    """Facts of the limitations chapter.  Where success holds despite the resolution bound is the
    scorecard's finding ("distances where it holds"), not re-decided here."""
    import collections

    from ...study.scorecard import ALL_CASES_PERCENT, CLAIMS, walking_enabled_claim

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
    f["mv_sentence"] = mvtables.multiverse_sentence(ctx.multiverse)
    f["n_untestable"] = sum(1 for r in rows if r["verdict"] == "untestable" and r["id"] not in CLAIMS)
    bound = plain(res.exp2_walking_enabled.resolution_bound_cm)
    f["res_bound_min"] = round(min(bound), 2)
    f["res_bound_max"] = round(max(bound), 2)
    holds = walking_enabled_claim(res)["value"]["distances where it holds"]
    ok = [f"{x:g} cm" for x, b in zip(res.distances_cm, bound) if b >= res.success_tolerance_cm and x in holds]
    f["bound_not_success"] = (f"success is at least {ALL_CASES_PERCENT:g} % at {', '.join(ok)}, "
                              "although their bounds exceed the tolerance" if ok else
                              "on this run no distance whose bound exceeds the tolerance happens to succeed in all cases")
    f["n_seeds"] = res.n_seeds
    c = ctx.cfg.coding
    f["n_units"] = c.n_units
    f["unit_cm"] = round((c.high_cm - c.low_cm) / c.n_units, 2)
    return page
