"""The scorecard chapter (``book/scorecard.md``): the verdict counts, the sensitivity and
multiverse summaries."""
from __future__ import annotations

from ...study.views.multiverse import as_multiverse
from . import multiverse_tables as mvtables
from . import tables
from .page import Page
from .common import design_facts


def page(ctx) -> Page:
    """Facts and tables of the scorecard chapter: the counts of each verdict, the sensitivity
    summary and the multiverse (its shares, what decides each claim, the paper's world, the
    erratum readings beside it, and its checks)."""
    import collections

    from ...study import sensitivity

    page = Page(figures=("fig-multiverse", "fig-spec-curve", "fig-spec-curve-border"))
    f = page.facts
    f.update(design_facts(ctx.cfg))
    rows = ctx.scorecard_rows
    counts = collections.Counter(r["verdict"] for r in rows)
    for v in ("replicated", "partially", "not replicated", "untestable"):
        f[f"n_{v.replace(' ', '_')}"] = int(counts.get(v, 0))
    f["n_claims"] = len(rows)
    sens = ctx.sensitivity
    f["sens_summary"] = sensitivity.summary_sentence(sens)
    mv = as_multiverse(ctx.multiverse)  # read once, for every table below
    f.update(multiverse_facts(mv))
    f["n_seeds"] = ctx.results.n_seeds
    page.table("scorecard", tables.scorecard_frame(rows), "Every claim: the paper's source, the reproduced value, its "
               "95 % interval, the verdict and the rule that decides it", scroll=True)
    labels = sensitivity.claim_labels(ctx.cfg.protocol.success_tolerance_cm)
    page.table("mv_shares", mvtables.shares_table(mv, labels),
               "The multiverse per claim: % of readings giving each verdict, with 95 % Wilson intervals (readings "
               "as units), and the primary reading's verdict (the defaults, measured like every reading)", scroll=True)
    page.table("mv_decided", mvtables.decided_table(mv, labels),
               "What decides each claim: the choices of the logistic model of \"replicated\" ranked by their "
               "likelihood-ratio test, with the % of readings replicating the claim at each value", scroll=True)
    page.table("mv_world", mvtables.world_table(mv),
               "The paper's world: readings in which every claim replicates at once, and the choice values "
               "over-represented among them (enrichment = their share there / their share in all readings)",
               scroll=True)
    page.table("mv_errata", mvtables.errata_table(mv, labels),
               "Beside the multiverse: the primary reading with each value the paper itself rules out "
               "(not sampled), and the primary reading itself, measured like every reading", scroll=True)
    return page


def multiverse_facts(mv) -> dict:
    """The multiverse's numbers for the pages' prose."""
    from ...study import multiverse
    from ...study.multiverse.stats import DECIDES_ALPHA, MIN_WORLD_READINGS
    from ...study.views.multiverse import as_multiverse
    from ..figures import SPEC_CURVE_CHOICES
    from .multiverse_tables import multiverse_sentence

    mv = as_multiverse(mv)
    st = mv.stability
    counts = multiverse.equivalence_counts(mv.declaration)
    worst = max(st.shares.values(), key=lambda v: abs(v.difference) / max(v.mc_se, 1e-12))
    min_p = min(u.p for u in mv.uniformity.values())
    level = 0.05 / len(mv.uniformity)
    bonferroni = f"(5 %, Bonferroni over the {len(st.shares)} shares)"
    return {"mv_readings": len(mv.table), "mv_choices": len(mv.sampled_fields),
            "mv_seeds": mv.seeds_per_reading, "mv_dropped": len(mv.dropped),
            "mv_sampler_seed": mv.sampler_seed, "mv_hash": mv.declaration_hash[:12],
            "mv_n_equivalent": counts["equivalent"], "mv_n_uncertain": counts["uncertain"],
            "mv_n_excluded": counts["not equivalent"], "mv_sentence": multiverse_sentence(mv),
            "mv_half": st.half_readings,
            "mv_stability": (f"every share over the first half of the readings lies within {st.z:.2f} Monte-Carlo "
                             f"standard errors {bonferroni} of the share over all of them" if st.all_within else
                             f"not every share over the first half lies within {st.z:.2f} Monte-Carlo standard errors "
                             f"{bonferroni} of the share over all readings"),
            "mv_worst_diff": f"{100 * abs(worst.difference):.1f}",
            "mv_worst_se": f"{100 * worst.mc_se:.1f}",
            "mv_max_se": f"{100 * max(v.mc_se for v in st.shares.values()):.1f}",
            "mv_uniform_p": f"{min_p:.2g}", "mv_uniform_level": f"{level:.2g}",
            "mv_uniform_ok": "so none departs from uniform" if min_p > level else "so at least one choice departs from uniform",
            "mv_world_n": mv.paper_world.readings,
            "mv_curve_choices": SPEC_CURVE_CHOICES, "mv_world_min": MIN_WORLD_READINGS,
            "mv_alpha_pct": f"{100 * DECIDES_ALPHA:g}"}
