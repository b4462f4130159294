"""The figures' one style: the palette, the text sizes and dpi (as ``matplotlib`` rc settings
applied while a figure is drawn, never at import), and the axis and legend code the figures share.

:func:`styled` wraps every figure function: it selects the Agg backend and draws the figure
inside :func:`style` (``matplotlib.rc_context``), so importing :mod:`replication.publish.figures`
changes no global matplotlib state; :func:`replication.publish.outputs.render_png` saves inside
the same style (the dpi is read when the PNG is written).
"""
from __future__ import annotations

import contextlib
import functools

import numpy as np

import matplotlib
import matplotlib.patches  # noqa: F401  (the rule's bands)

from ...study.views import Summary

# One style for every figure: images at 200 dpi (about twice their displayed width on the page),
# text no smaller than 9 pt at the displayed size, and the colour-blind-safe Okabe-Ito palette.
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
MIN_FONT_PT = 9
#: Figures laid out for a phone (``phone=True`` in the registry) are this wide, with text of at
#: least :data:`PHONE_FONT_PT`: a phone shows a figure about 327 CSS px wide, where 10 pt of a
#: 5.4 in figure is 8.4 px (``replication.publish.figcheck`` fails text under 8 px).  Side-by-side panels
#: are stacked instead, and long labels wrapped (their words unchanged: the data file reads them).
PHONE_WIDTH_IN = 5.4
PHONE_FONT_PT = 10
#: The rc settings every figure is drawn (and saved) with.
RC = {"figure.dpi": 100, "savefig.dpi": 200, "font.size": 11, "axes.titlesize": 11,
      "axes.labelsize": 11, "xtick.labelsize": 10, "ytick.labelsize": 10,
      "legend.fontsize": 10, "axes.spines.top": False, "axes.spines.right": False,
      "axes.prop_cycle": matplotlib.cycler(color=OKABE_ITO)}

ROBOT_C, INFANT_C, EXP2_C, SINGLE_C = OKABE_ITO[0], "#7f7f7f", OKABE_ITO[1], OKABE_ITO[2]
#: The infant studies' walking groups, in the order the figures draw them.
INFANT_GROUPS = ("non_walker", "walker_with_help", "independent_walker")
#: Training-step ticks of the trajectory's symlog axes, and their labels.
STEP_TICKS = ((0, 1_000, 10_000, 50_000), ("0", "1k", "10k", "50k"))


@contextlib.contextmanager
def style():
    """The figures' rc settings (:data:`RC`) while the block runs; the caller's are restored after."""
    with matplotlib.rc_context(RC):
        yield


def styled(draw):
    """A figure function drawn in :func:`style`, on the Agg backend (selected at the first figure,
    not at import: a file's bytes never depend on a display)."""
    @functools.wraps(draw)
    def drawn(*args, **kwargs):
        matplotlib.use("Agg")
        with style():
            return draw(*args, **kwargs)
    return drawn


def _band(ax, x, summ: Summary, color, label, marker="o", **line):
    m, (lo, hi) = np.array(summ.mean, float), (np.array(c, float) for c in summ.ci)
    ax.plot(x, m, marker=marker, color=color, label=label, **line)
    ax.fill_between(x, lo, hi, color=color, alpha=0.2, lw=0)


def _title_lines(text: str, width: int = 58) -> str:
    """A title wrapped to lines of at most ``width`` characters (a long provenance line would run
    off the canvas)."""
    import textwrap

    return "\n".join(textwrap.fill(part, width) for part in str(text).split("\n"))


def _far_bands(ax, x, roles, level, label):
    """The paper's claim that the far distances are reached: a light box above ``level`` % at each
    far distance, behind the curves (one legend entry)."""
    first = True
    for xi, r in zip(x, roles):
        if r == "far":
            ax.add_patch(matplotlib.patches.Rectangle((xi - 0.6, level), 1.2, 100 - level, color=OKABE_ITO[6],
                                                      alpha=0.3, lw=0, zorder=0, label=label if first else None))
            first = False


def _rule_bands(ax, x, roles, high, low, width):
    """The paper's stated pattern as the rule's bands: near distances at or above ``high`` %, far
    ones at or below ``low`` % (light boxes behind the curves)."""
    first = True
    for xi, r in zip(x, roles):
        if r not in ("near", "far"):
            continue
        y0, y1 = (high, 100) if r == "near" else (0, low)
        ax.add_patch(matplotlib.patches.Rectangle((xi - width / 2, y0), width, y1 - y0, color=OKABE_ITO[6],
                                                  alpha=0.3, lw=0, zorder=0,
                                                  label=f"paper's pattern: near >= {high:g} %, far <= {low:g} %"
                                                  if first else None))
        first = False


def _distance_axis(ax, tests, *others, step: float = 5.0):
    """A distance axis that every curve stays within: labelled ticks every ``step`` cm over the
    range of the test distances and of ``others`` (e.g. the infants' scaled distances), and the
    test distances as long unlabelled ticks (their labels, a cm or two apart, would touch)."""
    xs = np.concatenate([np.asarray(tests, float), *(np.asarray(o, float) for o in others if o is not None)])
    xs = xs[np.isfinite(xs)]
    lo, hi = np.floor(xs.min() / step) * step, np.ceil(xs.max() / step) * step
    ax.set_xticks(np.arange(lo, hi + step / 2, step))
    ax.set_xticks(np.asarray(tests, float), minor=True)
    ax.tick_params(axis="x", which="minor", length=7, width=1.2, color="0.35")
    ax.set_xlim(lo - 0.5, hi + 0.5)
    ax.set_xlabel("distance ahead of the shoulder (cm)")


def _legend_below(fig, axes, ncol: int = 1, fontsize: float = 10, **tight):
    """One legend for ``axes`` under the whole figure (entries of the same label once), and the
    axes laid out above it: no entry can cover data, and the text keeps the figure's width."""
    seen, handles, labels = set(), [], []
    for ax in np.atleast_1d(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in seen:
                seen.add(lab)
                handles.append(h)
                labels.append(lab)
    leg = fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=fontsize, frameon=False,
                     bbox_to_anchor=(0.5, 0.0))
    fig.canvas.draw()
    share = leg.get_window_extent(fig.canvas.get_renderer()).height / fig.bbox.height
    fig.tight_layout(rect=(0, share + 0.01, 1, 1), **tight)
    return leg


def _reach_axes(fig, ax, d, infant_x=None):
    """Paper Fig. 4a's and 4b's axes: the distance axis (over the infants' scaled distances too),
    % reach attempts, and the legend below."""
    _distance_axis(ax, d, infant_x)
    ax.set_xlabel("distance ahead of the shoulder (cm);\nlong ticks at the test distances")
    ax.set_ylabel("% reach attempts")
    ax.set_ylim(-3, 103)
    _legend_below(fig, ax, fontsize=11)
