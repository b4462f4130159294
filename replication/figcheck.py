"""A layout check for the book's figures: defects a reader sees, found by code.

:func:`layout_problems` draws a matplotlib figure and reports, in words,

- text that runs outside the canvas (it would be clipped in the PNG),
- two pieces of text whose boxes overlap (titles, axis and tick labels, legend entries, notes),
- a line series hidden under another one: every vertex of it coincides on screen with a line
  drawn above it that is at least as wide and solid.

:func:`check_layout` raises :class:`FigureLayoutError` listing them.  ``book.glue_figure`` runs it
on every figure the book shows, and the tests run it on every registered figure, so a defect fails
the build instead of reaching the page.
"""
from __future__ import annotations

import numpy as np

#: Overlaps smaller than this (pixels at the figure's dpi, in both directions) are not defects:
#: anti-aliased edges of neighbouring glyph boxes touch.
TOLERANCE_PX = 1.0


class FigureLayoutError(ValueError):
    """A figure has text outside its canvas, overlapping text or a hidden series."""


def _drawn_ticks(axis):
    try:
        return axis._update_ticks()  # the ticks matplotlib will draw (inside the view limits)
    except AttributeError:  # pragma: no cover - a matplotlib without the private helper
        return axis.get_major_ticks()


def _texts(fig):
    """Every visible, non-empty text of the figure with a short description of what it is."""
    out = []

    def add(t, what):
        if t is not None and t.get_visible() and t.get_text().strip() and t.get_alpha() != 0:
            out.append((t, what))

    for t in fig.texts:
        add(t, "figure text")
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        name = f"axes {i}"
        for t in (ax.title, ax._left_title, ax._right_title):
            add(t, f"{name} title")
        for axis, xy in ((ax.xaxis, "x"), (ax.yaxis, "y")):
            if not axis.get_visible():
                continue
            add(axis.label, f"{name} {xy} label")
            add(axis.get_offset_text(), f"{name} {xy} offset")
            for tick in _drawn_ticks(axis):
                for lab in (tick.label1, tick.label2):
                    add(lab, f"{name} {xy} tick")
        for t in ax.texts:
            add(t, f"{name} note")
        leg = ax.get_legend()
        if leg is not None and leg.get_visible():
            add(leg.get_title(), f"{name} legend title")
            for t in leg.get_texts():
                add(t, f"{name} legend")
    for leg in fig.legends:
        for t in leg.get_texts():
            add(t, "figure legend")
    return out


def _overlap(a, b) -> bool:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w > TOLERANCE_PX and h > TOLERANCE_PX


def _line_width(line) -> float:
    w = line.get_linewidth() if line.get_linestyle() not in ("None", "", " ", "none") else 0.0
    if line.get_marker() not in (None, "None", "", " ", "none"):
        w = max(w, line.get_markersize())
    return w


def _hidden_lines(fig, renderer):
    problems = []
    for i, ax in enumerate(fig.axes):
        lines = [ln for ln in ax.get_lines() if ln.get_visible() and len(ln.get_xdata()) > 0]
        order = {id(ln): k for k, ln in enumerate(ax.get_children())}
        for a in lines:
            pa = a.get_transform().transform(np.column_stack([a.get_xdata(), a.get_ydata()]).astype(float))
            ok = np.all(np.isfinite(pa), axis=1)
            if not ok.any():
                continue
            for b in lines:
                if b is a:
                    continue
                above = (b.get_zorder(), order[id(b)]) > (a.get_zorder(), order[id(a)])
                if not above or b.get_linestyle() not in ("-", "solid") or (b.get_alpha() or 1) < 1:
                    continue
                if _line_width(b) < _line_width(a):
                    continue
                pb = b.get_transform().transform(np.column_stack([b.get_xdata(), b.get_ydata()]).astype(float))
                if pb.shape != pa.shape:
                    continue
                okb = np.all(np.isfinite(pb), axis=1)
                if np.array_equal(ok, okb) and np.all(np.abs(pa[ok] - pb[ok]) <= TOLERANCE_PX):
                    problems.append(f"axes {i}: series {a.get_label()!r} is hidden under {b.get_label()!r}")
                    break
    return problems


def layout_problems(fig) -> list[str]:
    """Every layout defect of ``fig`` as a sentence (empty: none found)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    width, height = fig.bbox.width, fig.bbox.height
    problems = []
    boxes = []
    for t, what in _texts(fig):
        bb = t.get_window_extent(renderer)
        label = f"{what} {t.get_text()!r}"
        if (bb.x0 < -TOLERANCE_PX or bb.y0 < -TOLERANCE_PX or bb.x1 > width + TOLERANCE_PX
                or bb.y1 > height + TOLERANCE_PX):
            problems.append(f"{label} runs outside the canvas")
        boxes.append((bb, label))
    for k, (a, la) in enumerate(boxes):
        for b, lb in boxes[k + 1:]:
            if _overlap(a, b):
                problems.append(f"{la} overlaps {lb}")
    problems += _hidden_lines(fig, renderer)
    return problems


def check_layout(fig, name: str = "figure"):
    """Raise :class:`FigureLayoutError` naming every defect of ``fig``; return ``fig`` if none."""
    problems = layout_problems(fig)
    if problems:
        raise FigureLayoutError(f"{name}: " + "; ".join(problems)
                                + " (fix the figure's layout in replication/figures.py)")
    return fig
