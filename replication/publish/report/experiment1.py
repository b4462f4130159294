"""The Experiment 1 chapter (``book/experiment1.md``, paper §4.3): reaching before walking, where
the test distances stand on this robot, every border figure, and the as-printed Eq. (3)."""
from __future__ import annotations

import numpy as np

from ...study.views import as_results, plain
from .page import Page
from .common import design_facts
from .format import g_list
from . import tables
from .tables import per_distance_table


def _unit(row) -> str:
    u = row["value"]["modal border unit (true cm)"]
    return "none" if u is None else f"{u[0]:.1f}-{u[1]:.1f}"


def page(ctx) -> Page:
    """Facts and tables of the Experiment 1 chapter (the as-printed reading and the other distance
    anchor are run as variants of the context)."""
    import pandas as pd

    from ...study import protocol, scorecard
    from .. import sentences
    from ...infants.reconstruct import ReconstructionParams

    page = Page(figures=("fig-reach-setup", "fig4a"))
    f = page.facts
    f.update(design_facts(ctx.cfg))
    res, cfg = ctx.results, ctx.cfg
    e1 = res.exp1
    f["n_seeds"] = res.n_seeds
    f["threshold"] = res.reach_threshold
    f["noise"] = int(100 * cfg.protocol.noise_fraction)
    f["single_seed"] = e1.single_run_seed
    f["hand_error_sources"] = sentences.hand_error_sources_sentence(res)
    pattern, border = scorecard.exp1_pattern_claim(res), scorecard.border_claim(res)
    f["v_pattern"] = pattern["verdict"]
    f["high_rate"] = scorecard.HIGH_RATE
    f["low_rate"] = scorecard.LOW_RATE
    f["tol"] = round(scorecard.input_unit_cm(res), 2)
    f["infant_border"] = ReconstructionParams().boundary_cm
    f["v_border"] = border["verdict"]
    f["border_mean"] = _unit(border)
    f["body_border"] = f"{scorecard.body_border_cm(res):.2f}"
    f["v_border_21"] = border["value"]["printed reading: verdict"]
    from .multiverse_tables import claim_share_text

    f["mv_pattern"] = claim_share_text(ctx.multiverse, "exp1_pattern")
    f["mv_border"] = claim_share_text(ctx.multiverse, "border")
    printed = ctx.variant(execute_reach_for_ball=False, **{"reach.reward_reading": "as_printed"})
    f["v_pattern_printed"] = scorecard.exp1_pattern_claim(printed)["verdict"]
    pb = scorecard.border_claim(printed)
    f["v_border_printed"] = pb["verdict"]
    f["border_printed"] = _unit(pb)
    other = "printed" if cfg.protocol.distance_anchor == "border" else "border"
    anchor_runs = {cfg.protocol.distance_anchor: ctx.results_record, other: ctx.variant(**{"protocol.distance_anchor": other})}
    d = res.distances_cm
    f["near_d"] = g_list(res.distances_with_role("near"), " and ")
    f["far_d"] = g_list(res.distances_with_role("far"), " and ")
    f["all_d"] = g_list(d)
    f["anchor"] = cfg.protocol.distance_anchor
    f["setup_d"] = g_list(ctx.setup_distances((1, 2, 4)))
    placement = protocol.distance_placement(anchor_runs)
    pl = {(r["anchor"], r["position"]): r for r in placement}
    p4, b4 = pl[("printed", 4)], pl[("border", 4)]
    f["d4_printed"] = f"{p4['tested at (cm)']:g}"
    f["d4_past"] = f"{p4['past the success border (cm)']:.2f}"
    borders = tables.borders(ctx)
    f["succ_border"] = borders["training_success"]["value (cm)"]
    f["d4_unit_text"] = (f" and inside the border's own input unit ({p4['input unit (true cm)']} cm)"
                         if p4["in the border's unit"] else f", in the input unit {p4['input unit (true cm)']} cm")
    f["d4_reach"] = f"{p4['Exp. 1 reach (% mean)']:g}"
    f["d4_border"] = f"{b4['tested at (cm)']:g}"
    f["d4_past_border"] = f"{b4['past the success border (cm)']:.2f}"

    page.table("placement", pd.DataFrame(placement),
               "Where the five test distances stand on this robot, under each placement (cm, true distance ahead of the shoulder)",
               scroll=True)
    page.table("borders", pd.DataFrame(list(borders.values())),
               "Every border of reachable space in this book: what each measures, and its value (cm)", scroll=True)
    t = per_distance_table(res, "exp1")
    t["single run (%)"] = plain(e1.single_run_percent)
    t["decision before noise (%)"] = np.round(e1.intended_reach_percent.mean, 1)
    t["hand error when reaching (cm)"] = np.round(np.mean(res.presentations.hand_error_cm_reaching_for_ball, axis=1), 3)
    t["reach succeeds (%)"] = plain(res.presentations.success_reaching_for_ball_percent)
    page.table("per_distance", t, "Exp. 1 per distance: reach attempts (%, mean and 95 % interval over seeds × trials), "
                                  "the single run, the decision before noise, hand error (cm) and success")
    page.table("printed", pd.DataFrame({"distance (cm)": d,
                                        "default reading (%)": np.round(e1.reach_percent.mean, 1),
                                        "Eq. 3 as printed (%)": np.round(as_results(printed).exp1.reach_percent.mean, 1)}),
               "Exp. 1 reach attempts (%, mean of seeds) under the default and the as-printed reading of Eq. (3)")
    return page
