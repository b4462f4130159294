"""The verdicts' figures: the sensitivity grid (one open choice changed at a time), the
multiverse's verdict shares per claim, and the specification curves."""
from __future__ import annotations

import numpy as np

import matplotlib
import matplotlib.pyplot as plt

from ...study.views import SensitivityTable, as_table
from ...study.views.multiverse import as_multiverse
from ._style import OKABE_ITO, PHONE_FONT_PT, PHONE_WIDTH_IN, _legend_below, _title_lines, styled


#: Short, horizontal column labels for the claims in the verdict grids (two lines each).
CLAIM_SHORT = {"border": "border\nat reach", "exp1_pattern": "Exp. 1\nnear/\nfar", "exp1_infant_match": "Exp. 1\n~infants",
               "exp2_became_reachable": "Exp. 2\nfar\nreached", "exp2_near_space_kept": "Exp. 2\nnear\nkept",
               "exp2_walking_enabled": "walking\nenabled", "training_length": "training\nlength"}


#: How many characters a line of the verdict grid's row labels holds (longer labels wrap).
SENSITIVITY_LABEL_CHARS = 32


@styled
def fig_sensitivity(table: SensitivityTable | dict):
    """Verdicts (rows: open choices and their values, in words; columns: claims, short labels,
    horizontal) as a coloured grid with the verdict written in each cell."""
    from ..sentences import choice_label, value_label

    def row_label(r):
        if r.value in ("-", None) or r.choice in ("defaults", "default"):
            return "all defaults"
        name, value = choice_label(r.choice), value_label(r.value)
        if "=" in str(r.value):  # a joint sweep: its name says what it sets
            return name if len(name) <= 60 else name[:59] + "…"
        name = name if len(name) <= 34 else name[:33] + "…"  # the value is cut only past 24 characters
        return f"{name}: {value if len(value) <= 24 else value[:23] + '…'}"

    t = as_table(table)
    claims = list(t.claims)
    rows = t.rows
    colour = {"replicated": 2, "partially": 1, "not replicated": 0, "untestable": 3}
    grid = np.array([[colour.get(r.verdicts[c], 3) for c in claims] for r in rows], float)
    # readable on a phone: row labels wrapped to short lines (their words unchanged), every row as
    # tall as the longest label, the claims' labels on one line each, turned upright
    labels = [_title_lines(row_label(r), SENSITIVITY_LABEL_CHARS) for r in rows]
    lines = max([lab.count("\n") + 1 for lab in labels] + [1])
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, (0.2 * lines + 0.06) * len(rows) + 1.7))
    cmap = matplotlib.colors.ListedColormap([OKABE_ITO[1], OKABE_ITO[6], OKABE_ITO[2], "#dddddd"])
    ax.imshow(grid, cmap=cmap, vmin=0, vmax=3, aspect="auto", gid="verdict")
    # named for the figure's data file (replication.publish.figdata), not drawn: the ticks say what they are
    ax.set_xlabel("claim", visible=False)
    ax.set_ylabel("open choice: value", visible=False)

    ax.set_yticks(range(len(rows)), labels, fontsize=PHONE_FONT_PT)
    ax.set_xticks(range(len(claims)), [CLAIM_SHORT.get(c, t.claim_labels[c][:14]).replace("\n", " ")
                                       for c in claims], fontsize=PHONE_FONT_PT, rotation=90)
    ax.xaxis.tick_top()
    ax.tick_params(length=0)
    for i in range(len(rows)):
        for j in range(len(claims)):
            v = rows[i].verdicts[claims[j]]
            ax.text(j, i, {"replicated": "yes", "partially": "part", "not replicated": "no"}.get(v, "n/a"),
                    ha="center", va="center", fontsize=PHONE_FONT_PT)
    for i in range(1, len(rows)):
        if rows[i].choice != rows[i - 1].choice:
            ax.axhline(i - 0.5, color="white", lw=2, gid="_separator")
    for side in ("top", "right", "left", "bottom"):
        ax.spines[side].set_visible(False)
    fig.tight_layout()
    return fig


VERDICT_COLOURS = {"replicated": OKABE_ITO[2], "partially": OKABE_ITO[6], "not replicated": OKABE_ITO[1],
                   "untestable": "#dddddd"}


@styled
def fig_multiverse_shares(mv):
    """Per claim, the share of the multiverse's readings giving each verdict (stacked bars, with the
    replicated share's 95 % interval), and the primary reading's verdict marked beside each bar."""
    mv = as_multiverse(mv)
    claims = list(mv.claims)
    shares = []  # (text, left, width) of each share written in its segment
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, 0.62 * len(claims) + 1.9))
    y = np.arange(len(claims))[::-1]
    left = np.zeros(len(claims))
    for o in ("replicated", "partially", "not replicated", "untestable"):
        by = [mv.claims[c].shares.by_verdict for c in claims]
        w = np.array([100 * b[o].share if o in b else 0.0 for b in by])
        if not w.any():
            continue
        ax.barh(y, w, left=left, color=VERDICT_COLOURS[o], edgecolor="white", label=o, height=0.62)
        for yi, li, wi in zip(y, left, w):
            if wi > 0:
                shares.append((ax.text(li + wi / 2, yi, f"{wi:.0f} %", ha="center", va="center",
                                       fontsize=PHONE_FONT_PT), li, wi))
        left = left + w
    for yi, c in zip(y, claims):
        lo, hi = mv.claims[c].shares.by_verdict["replicated"].ci95
        ax.plot([100 * lo, 100 * hi], [yi + 0.38, yi + 0.38], color="black", lw=1.5)
        prim = mv.claims[c].primary_verdict
        if prim:
            ax.text(102, yi, f"primary:\n{prim}", va="center", fontsize=PHONE_FONT_PT)
    ax.set_yticks(y, [CLAIM_SHORT.get(c, c) for c in claims], fontsize=PHONE_FONT_PT)
    ax.set_xlim(0, 100)
    ax.set_xlabel("% of the multiverse's readings", fontsize=PHONE_FONT_PT)
    ax.tick_params(labelsize=PHONE_FONT_PT)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    _legend_below(fig, ax, ncol=3)  # tight: the primary verdicts beside the bars stay inside
    # a share is written in its segment only where its text fits (every share is a bar's width,
    # and in the figure's data file)
    renderer = fig.canvas.get_renderer()
    for text, li, wi in shares:
        seg = ax.transData.transform([(li, 0), (li + wi, 0)])[:, 0]
        if text.get_window_extent(renderer).width > (seg[1] - seg[0]) - 4:
            text.remove()
    return fig


#: The choices a specification curve's dot matrix shows: the claim's strongest (logistic model).
SPEC_CURVE_CHOICES = 8


def spec_curve_choices(mv, claim: str, n: int = SPEC_CURVE_CHOICES) -> list[str]:
    """The sampled choices that move ``claim`` most: ranked by the logistic model's likelihood-ratio
    statistic, or (model not estimable) by the spread of their values' replicated shares."""
    mv = as_multiverse(mv)
    c = mv.claims[claim]
    if c.logistic.choices:
        return [m.choice for m in c.logistic.choices][:n]
    spread: dict = {}
    for r in c.per_value:
        if r.replicated_share is not None:
            lo, hi = spread.get(r.choice, (1.0, 0.0))
            spread[r.choice] = (min(lo, r.replicated_share), max(hi, r.replicated_share))
    ranked = sorted(mv.sampled_fields, key=lambda f: -(spread.get(f, (0, 0))[1] - spread.get(f, (0, 0))[0]))
    return ranked[:n]


@styled
def fig_spec_curve(mv, claim: str, value_key: str, value_label: str):
    """A specification curve (Simonsohn, Simmons & Nelson 2020): the readings sorted by one key
    value (top, coloured by ``claim``'s verdict), and beneath, a mark for each reading's value of
    the choices that move the claim most (:func:`spec_curve_choices`)."""
    from ..sentences import choice_label, value_label as vlabel

    mv = as_multiverse(mv)
    table = [r for r in mv.table if r.values.get(value_key) is not None]
    table.sort(key=lambda r: r.values[value_key])
    fields = spec_curve_choices(mv, claim)
    decl = {c["field"]: c for c in mv.declaration["choices"]}
    rows = [(f, v) for f in fields for v in decl[f]["retained"]]
    # each choice's row labelled on two lines (the choice, then its value): readable on a phone
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 3.4 + 0.5 * len(rows)), sharex=True,
                                      gridspec_kw={"height_ratios": [2.4, 0.5 * len(rows)]})
    x = np.arange(len(table))
    col = [VERDICT_COLOURS[r.verdicts[claim]] for r in table]
    top.scatter(x, [r.values[value_key] for r in table], c=col, s=8)
    top.set_ylabel(value_label, fontsize=PHONE_FONT_PT)
    top.tick_params(labelsize=PHONE_FONT_PT)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], marker="o", ls="", color=cl, label=o) for o, cl in VERDICT_COLOURS.items()
               if any(r.verdicts[claim] == o for r in table)]
    top.legend(handles=handles, fontsize=PHONE_FONT_PT, loc="lower left", bbox_to_anchor=(0.0, 1.02), frameon=False,
               ncol=2, borderaxespad=0)
    for i, (f, v) in enumerate(rows):
        xs = [j for j, r in enumerate(table) if r.choices[f] == v]
        bottom.scatter(xs, [i] * len(xs), s=1.5, color="#333333", marker="s")
    bottom.set_yticks(range(len(rows)), [f"{choice_label(f)[:30]}:\n{vlabel(v)[:16]}" for f, v in rows],
                      fontsize=PHONE_FONT_PT)
    bottom.set_ylim(len(rows) - 0.5, -0.5)
    bottom.set_xlabel("readings, sorted by the value above", fontsize=PHONE_FONT_PT)
    bottom.tick_params(axis="x", labelsize=PHONE_FONT_PT)
    for i in range(1, len(rows)):
        if rows[i][0] != rows[i - 1][0]:
            bottom.axhline(i - 0.5, color="#bbbbbb", lw=0.6)
    fig.tight_layout()
    return fig
