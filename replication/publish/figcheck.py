"""A layout check for the book's figures: defects a reader sees, found by code.

:func:`layout_problems` draws a matplotlib figure and reports, in words, text outside the canvas,
overlapping text, a line series hidden under another, touching tick labels, a legend over data and
(with ``phone_px``, :func:`phone_problems`) text too small on a phone; the notes below list the
exact rules.

:func:`check_layout` raises :class:`FigureLayoutError` listing them.  ``book.glue_figure`` runs it
on every figure the book shows, and the tests run it on every registered figure, so a defect fails
the build instead of reaching the page.
"""

# Notes:
# :func:`layout_problems` draws a matplotlib figure and reports, in words,
#
# - text that runs outside the canvas (it would be clipped in the PNG),
# - two pieces of text whose boxes overlap (titles, axis and tick labels, legend entries, notes),
# - a line series hidden under another one: every vertex of it coincides on screen with a line
#   drawn above it that is at least as wide and solid,
# - tick labels of one axis that touch (closer than :data:`MIN_TICK_GAP_EM` of their font size:
#   "22.84 24.84" reads as one label),
# - a legend drawn over data inside its axes (a line, band, span, bar or point under its entries),
# - and, with ``phone_px`` (:func:`phone_problems`; ``glue_figure`` passes it), text smaller than
#   :data:`MIN_PHONE_TEXT_PX` CSS pixels when the figure is shown ``phone_px`` wide (a page on a
#   390 px phone shows it :data:`PHONE_FIGURE_PX` wide).
from __future__ import annotations

import numpy as np

#: Overlaps smaller than this (pixels at the figure's dpi, in both directions) are not defects:
#: anti-aliased edges of neighbouring glyph boxes touch.
TOLERANCE_PX = 1.0


#: Two tick labels of one axis closer than this (in em of their font size) touch.
MIN_TICK_GAP_EM = 0.5
#: The smallest text a reader can read on a phone, in CSS pixels at the figure's displayed size.
MIN_PHONE_TEXT_PX = 8.0
#: How wide a figure is shown on a 390 px wide phone: measured in Chromium on the built book (a
#: page in a 390 px frame, as the browser checks load it: its figures' images are 327 px wide).
PHONE_FIGURE_PX = 327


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


def _tick_collisions(fig, renderer):
    problems = []
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        for axis, xy in ((ax.xaxis, "x"), (ax.yaxis, "y")):
            if not axis.get_visible():
                continue
            labels = []
            for tick in _drawn_ticks(axis):  # major and minor, inside the view limits
                for lab in (tick.label1, tick.label2):
                    if lab.get_visible() and lab.get_text().strip():
                        labels.append((lab.get_window_extent(renderer), lab))
            gaps = []
            along = (lambda b: (b.x0, b.x1), lambda b: (b.y0, b.y1)) if xy == "x" else \
                (lambda b: (b.y0, b.y1), lambda b: (b.x0, b.x1))
            for k, (a, la) in enumerate(labels):
                for b, lb in labels[k + 1:]:
                    (a0, a1), (b0, b1) = along[0](a), along[0](b)
                    (c0, c1), (d0, d1) = along[1](a), along[1](b)
                    if min(c1, d1) - max(c0, d0) <= TOLERANCE_PX:  # in different rows (or columns)
                        continue
                    gap = max(a0, b0) - min(a1, b1)
                    em = min(la.get_fontsize(), lb.get_fontsize()) * fig.dpi / 72
                    if gap < MIN_TICK_GAP_EM * em:
                        gaps.append(f"axes {i} {xy} tick labels {la.get_text()!r} and {lb.get_text()!r} touch")
            problems += gaps
    return problems


def _data_artists(ax):
    """The artists of ``ax`` that show data (lines, collections, patches, images), not layout."""
    import matplotlib.collections as mcoll
    import matplotlib.lines as mlines
    import matplotlib.patches as mpatches
    import matplotlib.spines as mspines

    for a in ax.get_children():
        if a is ax.patch or isinstance(a, mspines.Spine) or not a.get_visible() or (a.get_alpha() is not None and a.get_alpha() == 0):
            continue
        if str(a.get_gid() or "").startswith("_"):
            continue
        if isinstance(a, (mlines.Line2D, mcoll.Collection, mpatches.Patch)):
            yield a


def _legends_over_data(fig, renderer):
    from matplotlib.transforms import Bbox

    problems = []
    for i, ax in enumerate(fig.axes):
        leg = ax.get_legend()
        if leg is None or not leg.get_visible():
            continue
        parts = [t.get_window_extent(renderer) for t in leg.get_texts() if t.get_text().strip()]
        parts += [h.get_window_extent(renderer) for h in getattr(leg, "legend_handles", []) if h is not None]
        if not parts:
            continue
        box = Bbox.intersection(Bbox.union(parts), ax.bbox)
        if box is None or box.width <= TOLERANCE_PX or box.height <= TOLERANCE_PX:
            continue  # the legend sits outside its axes
        hits = []
        for a in _data_artists(ax):
            try:
                paths = a.get_paths() if hasattr(a, "get_paths") else [a.get_path()]
                if hasattr(a, "get_offsets") and len(a.get_offsets()) and a.get_offset_transform() is not None \
                        and not hasattr(a, "get_segments") and type(a).__name__ == "PathCollection":
                    pts = a.get_offset_transform().transform(np.asarray(a.get_offsets(), float))
                    inside = np.any((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0)
                                    & (pts[:, 1] < box.y1))
                    if inside:
                        hits.append(a)
                    continue
                tr = a.get_transform()
                if hasattr(a, "get_patch_transform") and not hasattr(a, "get_paths"):
                    tr = a.get_patch_transform() + a.get_data_transform()
                filled = not (hasattr(a, "get_fill") and not a.get_fill()) and type(a).__name__ != "Line2D"
                for path in paths:
                    if path.transformed(tr).intersects_bbox(box, filled=filled):
                        hits.append(a)
                        break
            except (AttributeError, ValueError, TypeError):  # pragma: no cover - an artist without a path
                continue
        if hits:
            names = sorted({h.get_label() if not str(h.get_label()).startswith("_") else type(h).__name__
                            for h in hits})
            problems.append(f"axes {i}: the legend is drawn over data ({', '.join(map(str, names))[:120]})")
    return problems


def phone_problems(fig, phone_px: float = PHONE_FIGURE_PX) -> list[str]:
    """Every text of ``fig`` smaller than :data:`MIN_PHONE_TEXT_PX` CSS pixels when the figure is
    shown ``phone_px`` pixels wide (its font size in points scaled by the displayed width over the
    figure's width in points)."""
    fig.canvas.draw()
    px_per_pt = phone_px / (fig.get_figwidth() * 72)
    out = []
    for t, what in _texts(fig):
        px = t.get_fontsize() * px_per_pt
        if px < MIN_PHONE_TEXT_PX - 1e-9:
            out.append(f"{what} {t.get_text()[:40]!r} is {px:.1f} px on a phone (under {MIN_PHONE_TEXT_PX:g} px "
                       f"when the figure is shown {phone_px:g} px wide)")
    return out


def layout_problems(fig, phone_px: float | None = None) -> list[str]:
    """Every layout defect of ``fig`` as a sentence (empty: none found); with ``phone_px``, also
    text too small to read at that displayed width (:func:`phone_problems`)."""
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
    problems += _tick_collisions(fig, renderer)
    problems += _legends_over_data(fig, renderer)
    if phone_px is not None:
        problems += phone_problems(fig, phone_px)
    return problems


def check_layout(fig, name: str = "figure", phone_px: float | None = None):
    """Raise :class:`FigureLayoutError` naming every defect of ``fig``; return ``fig`` if none."""
    problems = layout_problems(fig, phone_px)
    if problems:
        raise FigureLayoutError(f"{name}: " + "; ".join(problems)
                                + " (fix the figure's layout in replication/publish/figures/)")
    return fig
