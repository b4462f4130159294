"""The Experiment 2 chapter (``book/experiment2.md``, paper §4.4): walking blocked and enabled,
the primary reading, the margins, the readings and the far-input drift."""
from __future__ import annotations

import numpy as np

from ...study.views import plain
from .page import Page
from .common import design_facts
from . import tables
from .format import g_list

EXP2_CLAIMS = ("exp2_became_reachable", "exp2_near_space_kept", "exp2_walking_enabled")


def page(ctx) -> Page:
    """Facts and tables of the Experiment 2 chapter.  Which distances meet the paper's criterion
    is the scorecard's finding (its "distances where it holds"), never re-decided here."""
    from ...study import scorecard
    from .. import sentences
    from ...study.presentations import BIAS_SEARCH_PERCENT

    page = Page(figures=("fig-walk-reach-setup", "fig4b", "fig-qmap-exp2", "fig-walking-enabled", "fig-trajectory",
                         "fig-far-drift"))
    f = page.facts
    res, cfg = ctx.results, ctx.cfg
    rows = {r["id"]: r for r in scorecard.robot_rows(res)}
    from .multiverse_tables import claim_share_text

    for cid in EXP2_CLAIMS:
        f["v_" + cid] = rows[cid]["verdict"]
        f["rule_" + cid] = rows[cid]["rule"]
        f["mv_" + cid] = claim_share_text(ctx.multiverse, cid)
    d = res.distances_cm
    f["near_d"] = g_list(res.distances_with_role("near"), " and ")
    f["far_d"] = g_list(res.distances_with_role("far"), " and ")
    f["all_d"] = g_list(d)
    f["setup_d"] = g_list(ctx.setup_distances((2, 3, 4)))
    w = res.exp2_walking_enabled
    tol = res.success_tolerance_cm
    f["walk_exec"] = w.outcome_source
    f["tol"] = f"{tol:g}"
    holds = rows["exp2_walking_enabled"]["value"]["distances where it holds"]
    bound = np.array(plain(w.resolution_bound_cm))
    f["enabled_ok"] = g_list(holds)
    f["enabled_fail"] = g_list([x for x in d if x not in holds])
    f["bound_over"] = ", ".join(f"{x:g} cm ({b:.2f} cm)" for x, b in zip(d, bound) if b >= tol) or "none"
    f["all_cases"] = f"{scorecard.ALL_CASES_PERCENT:g}"
    f["bound_over_ok"] = ", ".join(f"{x:g} cm" for x, b in zip(d, bound) if b >= tol and x in holds) or "none of them"
    f["steps_sentence"] = sentences.steps_sentence(d, np.array(plain(w.steps_correct_percent.mean)))
    f["hand_error_sources"] = sentences.hand_error_sources_sentence(res)

    body = res.meta.body
    borders = tables.borders(ctx)
    f["success_border"] = borders["training_success"]["value (cm)"]
    f["arm_border"] = borders["arm_success"]["value (cm)"]
    f["b1"] = borders["exp1_true"]["value (cm)"]
    f["b2"] = borders["exp2_blocked"]["value (cm)"]
    f["floor_pct"] = f"{100 * cfg.walk.temperature_floor_fraction:g}"
    acts = cfg.reach.action_values()
    f["reach_cmds"] = f"{len(acts)} reach targets ({acts[0]:g}–{acts[-1]:g} cm"
    f["step_adv"] = ", ".join(f"{0.0 if abs(a) < 0.005 else a:.2f}" for a in plain(body.step_advance_cm))
    f["printed_sizes"] = (f"{cfg.coding.n_units} inputs over {cfg.coding.low_cm:g}–{cfg.coding.high_cm:g} cm, "
                          f"{cfg.reach.n_actions} and {cfg.walk.n_actions} actions")
    f.update({k: v for k, v in design_facts(cfg).items() if k in ("step_counts", "trials_per_distance")})
    f["bias_search"] = f"{max(BIAS_SEARCH_PERCENT):g}"
    f["unit_width"] = f"{cfg.coding.unit_width_cm:.1f}"
    _readings(f, ctx.sensitivity)
    _enabled(f, page, res)
    _drift(f, ctx.results_record, cfg)
    return page


def _readings(f: dict, sens: dict) -> None:
    """The readings of Exp. 2's open choices that move its verdicts, and their summary."""
    from ...study import sensitivity
    from .. import sentences

    moved = sensitivity.moved_verdicts(sens)
    for cid in EXP2_CLAIMS:
        m = [f"{sentences.choice_text(c)} = {sentences.reading_text(str(v))} ({verdict})"
             for c, v, verdict in moved[cid] if c in sensitivity.EXP2_READINGS]
        f["moves_" + cid] = "; ".join(m) if m else "none of the readings below"
    exp2_sens = {**sens, "rows": [r for r in sens["rows"] if r["choice"] in sensitivity.EXP2_READINGS]}
    f["readings_summary"] = sensitivity.summary_sentence(exp2_sens, claims=EXP2_CLAIMS)


def _enabled(f: dict, page: Page, res) -> None:
    """Walking enabled: the chosen commands, the margins and the per-distance tables."""
    import pandas as pd

    from .. import sentences
    from .tables import per_distance_table

    w, d = res.exp2_walking_enabled, res.distances_cm
    tol = res.success_tolerance_cm
    grid = plain(w.training_body_lateral_cm)
    f["n_exec"] = w.distinct_commands
    f["lat_grid"] = g_list(grid) if grid else "none: no simulator"
    f["placement_sentence"] = sentences.placement_sentence(d, res.roles, plain(w.best_hand_error_cm),
                                                         grid or [], tol)
    m = w.margin
    over, bias = m.overshoot_cm, m.estimate_bias_percent
    flip = [(x, min(v for v in (a, b) if v is not None)) for x, a, b in
            zip(d, plain(over.farther), plain(over.nearer)) if a is not None or b is not None]
    x, v = min(flip, key=lambda t: t[1]) if flip else (None, None)
    f["min_margin"] = "none" if v is None else f"{v:.3f}"
    f["min_margin_d"] = "-" if x is None else f"{x:g}"
    f["rule_pct"] = f"{m.rule_percent:g}"

    t = per_distance_table(res, "exp2_walking_blocked")
    t.insert(1, "Exp. 1 mean (%)", np.round(res.exp1.reach_percent.mean, 2))
    t["single run (%)"] = plain(res.exp2_walking_blocked.single_run_percent)
    page.table("blocked", t, "Exp. 2, walking blocked, per distance: reach attempts (%, mean and 95 % interval over "
                             "seeds × trials) beside Exp. 1")
    page.table("enabled", pd.DataFrame({
        "distance (cm)": d,
        "steps needed (ball on the line)": [int(x) for x in w.steps_needed],
        "steps chosen (mean)": np.round(w.steps_chosen.mean, 2),
        "steps correct (%)": np.round(w.steps_correct_percent.mean, 1),
        f"success < {tol:g} cm (%)": np.round(w.success_percent.mean, 1),
        f"success <= {tol:g} cm (%)": np.round(w.success_le_tolerance_percent.mean, 1),
        "reach error, mean (cm)": np.round(w.reach_error_cm.mean, 3),
        "median (cm)": np.round(w.reach_error_median_cm, 3),
        "90th percentile (cm)": np.round(w.reach_error_p90_cm, 3),
        "resolution bound (cm)": np.round(w.resolution_bound_cm, 2)}),
        "Walking enabled, per distance: steps needed and chosen, success (%) at both tolerances, reach error (cm) "
        "and the resolution bound (cm)")
    page.table("margins", pd.DataFrame({
        "distance (cm)": d,
        "overshoot that flips it (cm)": plain(over.farther),
        "undershoot that flips it (cm)": plain(over.nearer),
        "estimates too far by (%)": plain(bias.over),
        "estimates too near by (%)": plain(bias.under)}).round(3),
        "Margins per distance: the smallest palm shift (cm) or estimate bias (%) that flips the distance's status "
        "under the rule (blank: none in range)")


def _drift(f: dict, res: dict, cfg) -> None:
    """The far inputs' Q-values drifting in Exp. 2 (:func:`replication.study.protocol.far_input_drift`)."""
    from ...study import protocol

    drift = protocol.far_input_drift(res)
    f["drift_room"] = f"{cfg.training.exp2_distance_low_cm:g}–{cfg.training.exp2_distance_high_cm:g} cm"
    f["drift_units"] = drift["n_units"]
    f["drift_from"] = f"{drift['far_from_cm']:g}"
    f["drift_q1"] = f"{drift['mean_max_q_exp1']:.2f}"
    f["drift_q2"] = f"{drift['mean_max_q_exp2']:.2f}"
    f["drift_thr"] = f"{drift['threshold']:g}"
    f["drift_share1"] = f"{100 * drift['share_above_threshold_exp1']:.0f}"
    f["drift_share2"] = f"{100 * drift['share_above_threshold_exp2']:.0f}"
