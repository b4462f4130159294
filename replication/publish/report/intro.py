"""The landing page (``book/intro.md``): its opening paragraph, the verdict table, the claims and the design."""
from __future__ import annotations

from .common import design_facts
from .format import g_list
from .page import Page


def page(ctx) -> Page:
    """The landing page: its opening paragraph, the verdict table, the claims and the design."""
    import pandas as pd

    from ...core import paper
    from ...infants import data
    from . import tables

    page = Page()
    f = page.facts
    f.update(design_facts(ctx.cfg))
    mv = ctx.multiverse
    f["anchor"] = ctx.cfg.protocol.distance_anchor
    f["n_seeds"] = ctx.results.n_seeds
    f["mv_readings"] = len(mv["table"])
    f["mv_choices"] = len(mv["sampled_fields"])
    f["mv_seeds"] = mv["seeds_per_reading"]
    f["distances"] = g_list(ctx.results.distances_cm)
    page.text("opening", tables.opening(ctx))
    page.table("verdicts", tables.landing_verdicts(ctx), "The paper's robot and model claims: the share of the "
               "multiverse's readings giving each verdict and the choices that decide it, then the primary reading's "
               "verdict under each placement of the test distances and what it finds", cards=True)
    page.table("robot_claims", pd.DataFrame(paper.ROBOT_CLAIMS).assign(id=lambda t: "`" + t["id"] + "`")
               .rename(columns={"id": "key in results"})
               [["claim", "section", "key in results"]], "The paper's robot and model claims (section of the paper)")
    page.table("infant_claims", tables.claims_table(data.claims()),
               "The infant claims, where each is stated, and what kind of claim it is")
    return page
