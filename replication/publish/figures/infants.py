"""The infant chapter's figures: far reaching by walking group (Paper Fig. 1's layout), reaching
by age and distance (Study 1), and the power of the designs."""
from __future__ import annotations

import numpy as np

import matplotlib.pyplot as plt

from ...infants.data import unreachable_beyond_cm
from ._style import (EXP2_C, INFANT_GROUPS, OKABE_ITO, PHONE_FONT_PT, PHONE_WIDTH_IN, ROBOT_C, _legend_below,
                     _title_lines, styled)


@styled
def fig1_far_reach_by_walking_group(s2: dict):
    """Mean % reaches to far distances by walking group (per-infant dots, 95 % CI) in the layout of
    Paper Fig. 1: on reconstructed data an illustration (the data were generated to follow the
    paper's claims), titled so; on a lab's file, the figure re-drawn from its data."""
    from scipy import stats

    groups = INFANT_GROUPS
    labels = ("non-walkers", "walkers with help", "independent walkers")
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for i, g in enumerate(groups):
        r = np.asarray(s2["per_infant"][g], float)
        m = r.mean()
        half = stats.t.ppf(0.975, len(r) - 1) * r.std(ddof=1) / np.sqrt(len(r))
        ax.bar(i, m, color=("#bbbbbb", OKABE_ITO[5], OKABE_ITO[0])[i], width=0.6, gid="mean over infants")
        ax.errorbar(i, m, yerr=half, color="k", capsize=4, gid="mean over infants, 95 % CI (t)")
        jitter = np.linspace(-0.15, 0.15, len(r))
        ax.scatter(i + jitter, r, s=10, color="k", alpha=0.6, zorder=3, gid="one infant")
    ax.set_xticks(range(3), labels)
    ax.set_ylabel("% reaches to far distances")
    ax.set_ylim(0, 105)
    ax.set_title(_title_lines(fig1_title(s2["provenance"]), 60), fontsize=10)
    fig.tight_layout()
    return fig


def fig1_title(provenance: str) -> str:
    """Fig. 1's title by its data: an illustration on reconstructed data, else the lab's data named."""
    from ...infants.data import is_reconstructed

    if is_reconstructed(provenance):
        return ("Illustration on reconstructed data (not the authors'): far reaching by walking group, "
                "in the layout of Paper Fig. 1")
    return f"Far reaching by walking group (Paper Fig. 1 re-drawn)\n{provenance}"


@styled
def fig_infant_age_curves(s1: dict):
    """Reach rate by distance for 9- and 12-month-olds (Study 1)."""
    curve = s1["curve"]
    fig, ax = plt.subplots(figsize=(5.2, 4.2))
    for g, c in (("9m", OKABE_ITO[4]), ("12m", OKABE_ITO[0])):
        ax.plot(curve.index, curve[g], marker="o", color=c, label={"9m": "9 months", "12m": "12 months"}[g])
    ax.axvspan(unreachable_beyond_cm(), 72, color="0.9", zorder=0,
               label=f"beyond reach (assumed {unreachable_beyond_cm():g} cm)")
    ax.set_xlabel("ball distance (cm)")
    ax.set_ylabel("% trials with a reach")
    ax.set_ylim(-3, 103)
    ax.set_title(_title_lines(f"Study 1: reaching by age and distance\n{s1['provenance']}", 60), fontsize=10)
    # below the axes: over the grey span, the span's own grey swatch would vanish
    _legend_below(fig, ax, ncol=2)
    return fig


@styled
def fig_power(pw: dict):
    """Power of the primary test (permutation, per-infant far-reach rates) against the true
    difference, at the designs' real group sizes."""
    c = pw["curve"]
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, 4.8))
    for key, colour in (("Study 1, 8 vs 8", ROBOT_C), ("Study 2, 8 vs 16", EXP2_C)):
        ax.plot(c["diff_pp"], c[key], marker="o", color=colour, label=key)
    ax.axhline(0.8, color="k", lw=0.8, ls="--", label="80 % power")
    ax.axhline(0.05, color="grey", lw=0.8, ls=":", label="alpha = 0.05")
    ax.axvline(20, color="grey", lw=0.8, ls="-.", label="smallest effect of interest")
    ax.set_xlabel("true difference in far-reach rate\n(percentage points)")
    ax.set_ylabel("power of the permutation test")
    ax.set_ylim(0, 1)
    ax.set_title(_title_lines(f"base rate {c['base_rate']:g}, infant SD {c['infant_sd']:g}; {c['n_sims']} simulated "
                              "studies per point", 44), fontsize=PHONE_FONT_PT)
    _legend_below(fig, ax, ncol=2)  # below the axes: inside, it would cover a curve or a line
    return fig
