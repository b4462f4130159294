"""The model chapter (``book/model.md``, paper §3, Eqs. 1-5): the learned border, the reward's
readings, the open choices' border range and whether the walking network learns."""
from __future__ import annotations

import numpy as np

from ...study.views import as_results, plain
from .page import Page
from .common import design_facts

#: A difference in the walking network's final hit rate smaller than this (a share of trials) is
#: "barely" a change: below one trial in twenty, the spread of one seed's last recorded rate.
BARELY_CHANGES = 0.05


def change_word(gap: float) -> str:
    """How a change of the final hit rate by ``gap`` reads: "barely changes" below
    :data:`BARELY_CHANGES`, else "raises" or "lowers"."""
    return "barely changes" if abs(gap) < BARELY_CHANGES else ("raises" if gap > 0 else "lowers")


def page(ctx) -> Page:
    """Facts and tables of the model chapter."""
    import pandas as pd

    from ...study import sensitivity
    from ...model import reward
    from ..sentences import value_label

    page = Page(figures=("fig-reward", "fig-learning", "fig-qmap"))
    f = page.facts
    f.update(design_facts(ctx.cfg))
    res, cfg = ctx.results, ctx.cfg
    b, bt = res.exp1.border_estimate_cm, res.exp1.border_true_cm
    def cm(x):  # a quick run may learn no border at all (None): said so, not a crash
        return "none learned" if x is None else round(x, 2)

    f["border_mean"] = cm(plain(b.mean))
    f["border_lo"] = cm(plain(b.ci95_low))
    f["border_hi"] = cm(plain(b.ci95_high))
    f["border_true"] = cm(plain(bt.mean))
    f["border_true_lo"] = cm(plain(bt.ci95_low))
    f["border_true_hi"] = cm(plain(bt.ci95_high))
    f["est_pct"] = round(100 * (res.estimate_scale - 1), 2)
    f["n_seeds"] = res.n_seeds
    f["unit_width"] = round(cfg.coding.unit_width_cm, 3)
    f["n_units"] = cfg.coding.n_units
    f["span_cm"] = f"{cfg.coding.high_cm - cfg.coding.low_cm:g}"
    f["coding_low"] = f"{cfg.coding.low_cm:g}"
    f["threshold"] = res.reach_threshold
    f["n_hidden"] = cfg.reach.hidden_units
    f["tau_floor"] = (f"{cfg.reach.temperature_floor:g} for reaching, "
                      f"{100 * cfg.reach.temperature_floor_fraction:g} % of its reward scale {cfg.reach.reward_scale:g}; "
                      f"{cfg.walk.temperature_floor:g} for walking, {100 * cfg.walk.temperature_floor_fraction:g} % of "
                      f"{cfg.walk.reward_scale:g}")
    f["sens_border_range"] = sensitivity.border_range_sentence(ctx.sensitivity)
    f.update(border_compared(res))
    d = np.arange(0, 9)
    page.table("reward", pd.DataFrame({f"{value_label(r)}, rho={rho:g}": reward.reward(d, rho, r) for rho in (4.0, 0.0)
                                       for r in ("as_printed", "as_described", "exact_hit")},
                                      index=pd.Index(d, name="bins from the target")),
               "Reward of Eq. (3) against the distance in bins from the target, under each reading, for rho = 4 (reach) "
               "and rho = 0 (walk)")
    _walk_learns(page, ctx)
    return page


def border_compared(results) -> dict:
    """What the scorecard's border claim compares (:func:`replication.study.scorecard.border_claim`),
    as facts: the seeds' modal border unit (true cm), the input unit, its rule's share of seeds."""
    from ...study.scorecard import PRINTED_SHARE_KEY, border_claim

    row = border_claim(results)
    v = row["value"]
    unit = v["modal border unit (true cm)"]
    return {"border_unit": "none learned" if unit is None else f"{unit[0]:.1f}–{unit[1]:.1f}",
            "border_unit_width": f"{v['input unit (true cm)']:.2f}",
            "border_unit_share": f"{100 * v['share of seeds near the reference']:.0f}",
            "border_reference": f"{v['reference border (cm)']:.2f}",
            "border_unit_share_21": f"{100 * v[PRINTED_SHARE_KEY]:.0f}"}


def _walk_learns(page: Page, ctx) -> None:
    """Does the walking network learn, per reading of its reward (rho = 0), at the printed
    nu_epsilon and with the learning rate kept constant over Exp. 2 (nu_epsilon = its length)?"""
    import pandas as pd

    from ...study import sensitivity
    from ...core.config import ReplicationConfig
    from ..sentences import value_label

    cfg, f = ctx.cfg, page.facts
    printed_nu = ReplicationConfig().walk.learning_rate_decay_steps
    constant_nu = cfg.training.exp2_steps
    rows = []
    for reading in ("as_printed", "as_described", "exact_hit"):
        for nu in (printed_nu, constant_nu):
            ov = {"walk.reward_reading": reading, "walk.learning_rate_decay_steps": nu}
            is_default = reading == cfg.walk.reward_reading and nu == cfg.walk.learning_rate_decay_steps
            r = ctx.results if is_default else as_results(ctx.variant(execute_reach_for_ball=False, **ov))
            hit = plain(r.training.exp2_walk_hit.mean)[-1]
            rows.append({"reading": reading, "nu": nu, "hit": hit, "learns": sensitivity.walk_net_learns(r)})
    walk = pd.DataFrame(rows)
    exact = walk["reading"] == "exact_hit"
    printed = walk[~exact & (walk["nu"] == printed_nu)]
    minimal = walk[exact & (walk["nu"] == printed_nu)]
    slow = walk[exact & (walk["nu"] == constant_nu)]
    f["printed_learns"] = "learns" if printed["learns"].any() else "does not learn"
    f["minimal_learns"] = "learns" if minimal["learns"].all() else "does not learn either"
    f["minimal_hit"] = f"{100 * float(minimal['hit'].iloc[0]):.1f}"
    gap = float(slow["hit"].iloc[0] - minimal["hit"].iloc[0])
    f["nu_gap"] = f"{100 * gap:.1f}"
    f["nu_effect"] = change_word(gap)
    walk = pd.DataFrame({"reward reading (rho = 0)": walk["reading"].map(value_label),
                         "learning-rate decay ν_ε (steps)": walk["nu"],
                         "steps chosen correctly at the end (%)": (100 * walk["hit"]).round(1),
                         "learns": walk["learns"]})
    f["printed_nu"] = printed_nu
    f["constant_nu"] = f"{constant_nu:,}"
    page.table("walk", walk, "Does the walking network learn? Per reading of the walking reward: steps chosen "
                             "correctly (%) at the end of Exp. 2's training")
