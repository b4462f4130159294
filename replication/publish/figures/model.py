"""The model chapter's figures: Eq. (3) under each reading, the learning curves, the Q-value map,
and the Exp. 2 reach net's max-Q over the whole input range."""
from __future__ import annotations

import numpy as np

import matplotlib
import matplotlib.pyplot as plt

from ...core.config import ReplicationConfig
from ...study.views import Condition, Results, as_condition, as_results
from ._style import EXP2_C, PHONE_FONT_PT, PHONE_WIDTH_IN, ROBOT_C, _band, _legend_below, _title_lines, styled


@styled
def fig_reward_readings(cfg: ReplicationConfig | None = None):
    """Eq. (3) under each reading, rho = 4 (reach) and rho = 0 (walk)."""
    from ...model.reward import reward

    d = np.arange(0, 9)
    fig, axes = plt.subplots(1, 2, figsize=(PHONE_WIDTH_IN, 3.6), sharey=True)
    for ax, rho in zip(axes, (4.0, 0.0)):
        for reading, ls in (("as_printed", "-"), ("as_described", "--"), ("exact_hit", ":")):
            ax.plot(d, reward(d, rho, reading), ls, marker="o", label=reading)
        ax.set_title(f"rho = {rho:g}")
        ax.set_xlabel("|k - k_t| (bins)")
    axes[0].set_ylabel("reward")
    _legend_below(fig, axes, ncol=3)
    return fig


@styled
def fig_learning_curves(results: Results | dict):
    """Exp. 1 training: mean reward and the border of reachable space, across seeds (95 % CI)."""
    res = as_results(results)
    tr = res.training
    x = np.asarray(tr.exp1_steps)
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 6.8))  # stacked: readable on a phone
    _band(axes[0], x, tr.exp1_reward, ROBOT_C, "reward per step", marker="")
    axes[0].set_xlabel("training step")
    axes[0].set_ylabel("mean reward (Eq. 3)")
    axes[0].set_title("reward", fontsize=11)
    bx = np.asarray(tr.exp1_border_steps, float)
    _band(axes[1], bx, tr.exp1_border_cm, ROBOT_C, "border", marker=".")
    mean = np.array(tr.exp1_border_cm.mean, float)
    if not np.isfinite(mean).any():
        axes[1].text(0.5, 0.5, "no seed has a border in this run\n(no input above the decision threshold)",
                     transform=axes[1].transAxes, ha="center", va="center", fontsize=10, color="0.3")
    elif not np.isfinite(mean[0]):
        first = bx[np.flatnonzero(np.isfinite(mean))[0]]
        axes[1].axvspan(0, first, color="0.9", lw=0, zorder=0, gid="no border yet")
        axes[1].text(first / 2, 12, f"no border yet\n(before step {first:,.0f})", ha="center",
                     va="bottom", fontsize=10, color="0.3")
    axes[1].set_xlabel("training step")
    axes[1].set_ylabel("border (depth estimate, cm)")
    axes[1].set_ylim(10, 45)
    axes[1].set_title("border of reachable space", fontsize=11)
    thousands = matplotlib.ticker.FuncFormatter(lambda v, _: "0" if abs(v) < 0.5 else f"{v / 1000:g}k")
    for ax in axes:
        ax.set_xlim(0, max(float(x[-1]), float(bx[-1])) * 1.02)
        ax.xaxis.set_major_formatter(thousands)
    fig.suptitle(_title_lines(f"Exp. 1 training: {res.n_seeds} seeds, mean and 95 % CI (t interval over seeds)",
                              48), fontsize=PHONE_FONT_PT)
    fig.tight_layout()
    return fig


@styled
def fig_q_map(cfg: ReplicationConfig, condition: Condition | dict, threshold: float):
    """Q-value map (input distance x reach action) for the first seed, and max-Q against distance
    across seeds with the decision threshold and the border's spread (``condition``: ``res.exp1`` or
    ``res.exp2_walking_blocked`` of the results view, or that block's dictionary)."""
    from ...model.encoding import unit_centres

    cond = as_condition(condition)
    q = np.asarray(cond.q_map_first_seed, float)
    mq = np.asarray(cond.max_q_per_seed, float)
    c = unit_centres(cfg.coding)
    a = cfg.reach.action_values()
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 8.4))  # stacked: readable on a phone
    im = axes[0].imshow(q.T, origin="lower", aspect="auto", cmap="viridis",
                        extent=(cfg.coding.low_cm, cfg.coding.high_cm, a[0] - 0.5, a[-1] + 0.5))
    fig.colorbar(im, ax=axes[0], label="Q (predicted reward)")
    axes[0].set_xlabel("depth estimate (cm) -> input unit")
    axes[0].set_ylabel("reach action (cm)")
    axes[0].set_xlim(cfg.coding.low_cm, min(80, cfg.coding.high_cm))
    m, lo, hi = np.mean(mq, 0), np.percentile(mq, 2.5, 0), np.percentile(mq, 97.5, 0)
    axes[1].plot(c, m, color=ROBOT_C, label="max-Q, mean over seeds")
    axes[1].fill_between(c, lo, hi, color=ROBOT_C, alpha=0.2, lw=0, label="2.5-97.5 % of seeds")
    axes[1].axhline(threshold, color="k", ls="--", lw=0.8, label="decision threshold")
    b = np.asarray(cond.border_estimate_cm.per_seed, float)
    b = b[~np.isnan(b)]  # the seeds with a border
    if b.size:
        axes[1].axvspan(np.percentile(b, 2.5), np.percentile(b, 97.5), color="orange", alpha=0.3,
                        label="border (95 % of seeds)")
    axes[1].set_xlim(cfg.coding.low_cm, min(60, cfg.coding.high_cm))
    axes[1].set_xlabel("depth estimate (cm)")
    axes[1].set_ylabel("max_k Q")
    # below the panels: inside, its entries would cover the border's band or the curve
    _legend_below(fig, axes[1], ncol=2)
    return fig


@styled
def fig_far_input_drift(results: Results | dict):
    """The Exp. 2 reach net's max-Q over the whole input range, beside Exp. 1's (true distances).

    Exp. 2 trains only inside its own room (``training.exp2_*_cm``); inputs never presented there
    keep their hidden activity, but the output weights they share with the trained inputs move,
    so their max-Q drifts too -- here upward past the decision threshold.
    """
    from ...model.encoding import unit_centres

    res = as_results(results)
    cfg = res.config
    x = unit_centres(cfg.coding) / res.estimate_scale
    lo, hi = cfg.training.exp2_distance_low_cm, cfg.training.exp2_distance_high_cm
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, 4.8))
    for cond, color, label in ((res.exp1, ROBOT_C, f"Exp. 1 (trained {cfg.training.distance_low_cm:g}-{cfg.training.distance_high_cm:g} cm)"),
                               (res.exp2_walking_blocked, EXP2_C, f"Exp. 2 (trained {lo:g}-{hi:g} cm)")):
        mq = np.asarray(cond.max_q_per_seed, float)
        ax.plot(x, mq.mean(axis=0), color=color, label=label + ", mean of seeds")
        ax.fill_between(x, np.percentile(mq, 2.5, 0), np.percentile(mq, 97.5, 0), color=color,
                        alpha=0.2, lw=0)
    ax.axvspan(lo, hi, color=EXP2_C, alpha=0.08, lw=0, label="Exp. 2 training room")
    ax.axhline(res.reach_threshold, color="k", ls="--", lw=0.8, label="decision threshold")
    ax.set_xlabel("true distance of the input unit's centre (cm)")
    ax.set_ylabel("max_k Q")
    _legend_below(fig, ax)  # below the axes: a phone-sized legend inside would cover the curves
    return fig
