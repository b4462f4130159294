"""The glossary (``book/glossary.md``): the book's own words -- reading, input unit, placement,
border unit, seed, partially -- with the numbers each definition needs, from the config and the
scorecard's rules."""
from __future__ import annotations

from .page import Page


def page(ctx) -> Page:
    """Facts of the glossary page (the context's config; the scorecard's thresholds)."""
    from ...study import scorecard
    from ...core.paper import BORDER_CM

    cfg = ctx.cfg
    page = Page()
    f = page.facts
    f["n_units"] = cfg.coding.n_units
    f["coding_low"] = f"{cfg.coding.low_cm:g}"
    f["coding_high"] = f"{cfg.coding.high_cm:g}"
    f["unit_width"] = f"{cfg.coding.unit_width_cm:.2f}"
    f["paper_border"] = f"{BORDER_CM:g}"
    f["n_seeds"] = len(ctx.spec.seeds)
    f["most_pct"] = f"{100 * scorecard.MOST:g}"
    f["half_pct"] = f"{100 * scorecard.HALF:g}"
    f["high_rate"] = f"{scorecard.HIGH_RATE:g}"
    f["low_rate"] = f"{scorecard.LOW_RATE:g}"
    return page
