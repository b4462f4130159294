"""The experiments' figures: Paper Fig. 4a and 4b reproduced, the landing page's key figure, walking
enabled per distance, and the developmental trajectory beside the infants."""
from __future__ import annotations

import numpy as np

import matplotlib.pyplot as plt

from ...infants.data import is_reconstructed
from ...study.views import Results, as_results
from ._style import (EXP2_C, INFANT_C, INFANT_GROUPS, OKABE_ITO, PHONE_FONT_PT, PHONE_WIDTH_IN, ROBOT_C, SINGLE_C,
                     STEP_TICKS, _band, _distance_axis, _far_bands, _legend_below, _reach_axes, _rule_bands,
                     _title_lines, styled)


def infant_curve_on_robot_scale(s2: dict, robot_border_cm: float, infant_boundary_cm: float):
    """12-month non-walkers' reach % per distance, distances scaled by reach border ratio."""
    curve = s2["curve_non_walkers"]
    x = np.asarray(curve.index, float) * robot_border_cm / infant_boundary_cm
    return x, np.asarray(curve.values, float)


@styled
def fig4a(results: Results | dict, infant_x=None, infant_y=None, infant_label: str = ""):
    """Fig. 4a: Exp. 1 reach attempts per distance: single run, seeds' mean + CI, infants."""
    res = as_results(results)
    d = np.asarray(res.distances_cm)
    e1 = res.exp1
    fig, ax = plt.subplots(figsize=(5.4, 5.6))  # 5.4 in, text >= 10 pt: readable on a phone
    from ...study.scorecard import HIGH_RATE, LOW_RATE

    _rule_bands(ax, d, res.roles, HIGH_RATE, LOW_RATE, width=1.2)
    _band(ax, d, e1.reach_percent, ROBOT_C, f"robot, {res.n_seeds} seeds (mean, 95 % CI)")
    ax.plot(d, e1.single_run_percent, "s--", color=SINGLE_C, ms=4,
            label=f"robot, one {res.trials_per_distance}-trial run (seed {e1.single_run_seed})")
    if infant_x is not None:
        ax.plot(infant_x, infant_y, "^-", color=INFANT_C, label=infant_label.replace(" (", "\n("))
    _reach_axes(fig, ax, d, infant_x)
    return fig


@styled
def fig4b(results: Results | dict):
    """Fig. 4b: Exp. 2 with walking blocked beside Exp. 1."""
    res = as_results(results)
    d = np.asarray(res.distances_cm)
    fig, ax = plt.subplots(figsize=(5.4, 5.4))  # 5.4 in, text >= 10 pt: readable on a phone
    from ...study.scorecard import DECISION_LEVEL

    _far_bands(ax, d, res.roles, DECISION_LEVEL, f"paper's claim: far distances reached (> {DECISION_LEVEL:g} %)")
    _band(ax, d, res.exp1.reach_percent, ROBOT_C, "Exp. 1: before walking")
    _band(ax, d, res.exp2_walking_blocked.reach_percent, EXP2_C, "Exp. 2: after walking, walking blocked")
    ax.plot(d, res.exp2_walking_blocked.single_run_percent, "s--", color=EXP2_C, ms=4,
            alpha=0.6, label=f"Exp. 2, one {res.trials_per_distance}-trial run")
    _reach_axes(fig, ax, d)
    return fig


@styled
def fig_key(results: Results | dict, infant_x=None, infant_y=None, infant_label: str = ""):
    """The landing page's key figure: paper Fig. 4a and 4b reproduced side by side, compact --
    Exp. 1 (before walking) with the reconstructed infant curve and the rule's bands for the
    paper's near/far pattern; Exp. 2 (walking blocked) beside Exp. 1 with the band for the paper's
    claim that the far distances are then reached. Means over seeds with their 95 % intervals.
    5.6 in wide with 10 pt text and one legend below both panels: readable on a phone."""
    from ...study.scorecard import DECISION_LEVEL, HIGH_RATE, LOW_RATE

    res = as_results(results)
    d = np.asarray(res.distances_cm)
    fig, axes = plt.subplots(1, 2, figsize=(5.6, 5.8), sharey=True)
    exp1 = f"Exp. 1, robot ({res.n_seeds} seeds)"
    ax = axes[0]
    _rule_bands(ax, d, res.roles, HIGH_RATE, LOW_RATE, width=1.2)
    _band(ax, d, res.exp1.reach_percent, ROBOT_C, exp1)
    if infant_x is not None:
        ax.plot(infant_x, infant_y, "^-", color=INFANT_C, label=_title_lines(infant_label, 46))
    ax.set_title("Exp. 1, before walking\n(paper Fig. 4a)", fontsize=10)
    ax = axes[1]
    _far_bands(ax, d, res.roles, DECISION_LEVEL, f"paper: far reached (> {DECISION_LEVEL:g} %)")
    _band(ax, d, res.exp1.reach_percent, ROBOT_C, exp1)
    _band(ax, d, res.exp2_walking_blocked.reach_percent, EXP2_C, "Exp. 2, walking blocked")
    ax.set_title("Exp. 2, after learning to walk\n(paper Fig. 4b)", fontsize=10)
    for ax in axes:
        _distance_axis(ax, d, infant_x)
        ax.set_xlabel("distance (cm); long ticks\nat the test distances", fontsize=10)
        ax.set_ylim(-3, 103)
        ax.tick_params(labelsize=10)
    axes[0].set_ylabel("% reach attempts")
    _legend_below(fig, axes, ncol=1, fontsize=10)
    return fig


@styled
def fig_walking_enabled(results: Results | dict):
    """Walking enabled, per distance: success at both tolerances (each command's outcome from the
    walk-then-reach table), the resolution bound and the reach error
    (mean with CI, median and 90th percentile over seeds and trials)."""
    res = as_results(results)
    d = np.asarray(res.distances_cm)
    w = res.exp2_walking_enabled
    tol = res.success_tolerance_cm
    fig, axes = plt.subplots(2, 1, figsize=(5.4, 9.6))  # 5.4 in, text >= 10 pt: readable on a phone
    # the two success lines often coincide: the first is drawn wide underneath so both stay visible
    _band(axes[0], d, w.success_percent, EXP2_C, f"success, error < {tol:g} cm",
          lw=5, ms=10, alpha=0.6)
    _band(axes[0], d, w.success_le_tolerance_percent, ROBOT_C, f"success, error <= {tol:g} cm", marker="s",
          ms=4)
    axes[0].set_title("success per distance", fontsize=11)
    axes[0].set_ylim(-3, 103)
    axes[0].set_ylabel("% successful walk-and-reach")
    axes[0].set_xlabel("distance (cm)")
    axes[0].legend(frameon=False, fontsize=10, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    axes[0].set_xticks(d, [f"{x:g}" for x in d])
    _band(axes[1], d, w.reach_error_cm, EXP2_C, "mean reach error")
    if w.reach_error_median_cm is not None:
        axes[1].plot(d, w.reach_error_median_cm, "_", color="k", ms=12, mew=1.5, label="median")
        axes[1].plot(d, w.reach_error_p90_cm, "^", color="k", ms=5, mfc="none",
                     label="90th percentile")
    axes[1].plot(d, w.resolution_bound_cm, "v--", color="grey", label="resolution bound")
    axes[1].axhline(tol, color="k", ls=":", lw=0.8, label=f"tolerance {tol:g} cm")
    axes[1].set_ylim(0, None)
    axes[1].set_ylabel("reach error (cm)")
    axes[1].set_xlabel("distance (cm)")
    axes[1].legend(frameon=False, fontsize=10, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    axes[1].set_xticks(d, [f"{x:g}" for x in d])
    fig.tight_layout()
    return fig


@styled
def fig_trajectory(results: Results | dict, study2: dict):
    """Beyond the paper: walking-blocked reach rates at the border and far distances and the border along Exp. 2's
    training (the model's developmental trajectory), beside the infants' far-reach rates."""
    res = as_results(results)
    tr = res.trajectory
    x = np.asarray(tr.exp2_steps, float)
    d = res.distances_cm
    # the rates across the top, the border and the infants beneath: readable on a phone
    fig = plt.figure(figsize=(PHONE_WIDTH_IN, 8.2))
    grid = fig.add_gridspec(2, 2, width_ratios=[1.15, 1], height_ratios=[1, 1.05])
    axes = [fig.add_subplot(grid[0, :]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])]
    m, (lo, hi) = np.array(tr.reach_percent.mean, float), (np.array(c, float) for c in tr.reach_percent.ci)
    roles = res.distance_roles or ()  # as recorded
    shown = [j for j, r in enumerate(roles) if r in ("border", "far")] or list(range(len(d)))[-3:]
    for j, c in zip(shown, (ROBOT_C, EXP2_C, OKABE_ITO[3], OKABE_ITO[4], OKABE_ITO[5])):
        axes[0].plot(x, m[:, j], "o-", ms=3, color=c, label=f"{d[j]:g} cm")
        axes[0].fill_between(x, lo[:, j], hi[:, j], color=c, alpha=0.2)
    ticks, tick_labels = STEP_TICKS
    axes[0].set_xscale("symlog", linthresh=1000)
    axes[0].set_xticks(ticks, tick_labels)
    axes[0].set_xlabel("Exp. 2 training steps (walking experience)")
    axes[0].set_ylabel("% reach attempts (walking blocked)")
    axes[0].set_ylim(-3, 103)
    # below the panel: inside, it would cover the curves and their bands
    axes[0].legend(frameon=False, fontsize=PHONE_FONT_PT, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=3,
                   handlelength=1.2, columnspacing=0.8)
    b = tr.border_true_cm
    axes[1].plot(x, b.mean, "o-", ms=3, color=ROBOT_C, gid="border, mean over seeds")
    axes[1].fill_between(x, *(np.array(c, float) for c in b.ci), color=ROBOT_C, alpha=0.2)
    axes[1].set_xscale("symlog", linthresh=1000)
    axes[1].set_xticks(ticks, tick_labels)
    axes[1].set_xlabel("Exp. 2 training steps")
    axes[1].set_ylabel("border of reachable space (true cm)")
    groups = [g for g in INFANT_GROUPS if g in study2["far_percent_by_group"]]
    vals = [float(study2["far_percent_by_group"][g]) for g in groups]
    # greys: the infant groups share no colour with the robot's distances
    axes[2].bar(range(len(groups)), vals, color=("#d9d9d9", "#a6a6a6", "#6e6e6e")[:len(groups)],
                gid="infants' far-reach rate")
    names = {"non_walker": "non-\nwalkers", "walker_with_help": "with\nhelp", "independent_walker": "indep.\nwalkers"}
    axes[2].set_xticks(range(len(groups)), [names[g] for g in groups], fontsize=PHONE_FONT_PT)
    axes[2].set_ylabel("% far reaches (infants)")
    axes[2].set_ylim(0, 100)
    if is_reconstructed(study2["provenance"]):
        axes[2].set_title("infants: reconstructed,\nnot the authors' data", fontsize=10, pad=12)
    fig.tight_layout()
    return fig
