"""A figure's data as a table: the numbers a matplotlib figure draws, read back from its artists.

:func:`figure_table` walks a drawn figure and returns one row per plotted point (and per band,
bar, reference line, shaded region and image cell), with the panel and the series it belongs to;
:func:`figure_csv` writes it as CSV.  Because the table is read from the very artists the PNG
shows, the figure and its data file cannot disagree: ``reproduce`` writes ``<id>.csv`` beside
every ``<id>.png`` from the same Figure object.

Columns are named after the axes' labels, which carry the units ("ball distance (cm)",
"% reach attempts"); an interval drawn around a line (a band or error bars) adds the columns
"<y label>: interval low/high" to that line's rows.  The notes below list what is read.

A series is named by its legend label, else by the artist's ``gid`` (figures set one for series
without a legend entry), else by the labelled artist of the same kind and colour before it.  An
artist whose ``gid`` starts with ``_`` is layout, not data (e.g. a separator line), and is left out.
"""

# Notes:
# - lines in data coordinates (one row per vertex); horizontal/vertical reference lines (the value
#   only); error bars (the point and its interval); bars (the category and the height);
# - bands (``fill_between``): merged into the line they surround (same colour and x values),
#   else their own series with low and high;
# - rectangles and spans: their extent ("from"/"to" columns);
# - scatter points; images of numbers (one row per cell, the value under the colour bar's label,
#   or the text written in the cell); rendered pictures (one row per panel: the panel's title,
#   which holds the numbers it shows).
from __future__ import annotations

import io

import numpy as np

#: How many significant digits the CSV keeps (the figures plot values rounded to 1e-6 or coarser).
DIGITS = 8


def _flat(text: str) -> str:
    return " ".join(str(text).split())


def _name(artist) -> str:
    label = artist.get_label() if hasattr(artist, "get_label") else None
    if label and not str(label).startswith("_"):
        return _flat(label)
    gid = artist.get_gid() if hasattr(artist, "get_gid") else None
    return _flat(gid) if gid else ""


def _axis_name(ax, which: str, default: str) -> str:
    """An axis's label (up to a ``;`` note), else the label of an axis it shares (``sharey``
    labels only the first), else ``default``."""
    shared = ax.get_shared_x_axes() if which == "x" else ax.get_shared_y_axes()
    for a in [ax, *shared.get_siblings(ax)]:
        label = _flat((a.get_xlabel() if which == "x" else a.get_ylabel()).split(";")[0])
        if label:
            return label
    return default


def _categories(axis) -> dict:
    """The tick labels of a categorical axis ({position: text}); empty for a numeric axis."""
    out = {}
    for loc, lab in zip(axis.get_majorticklocs(), axis.get_majorticklabels()):
        text = _flat(lab.get_text())
        if not text:
            continue
        try:
            float(text.replace("−", "-").replace("k", "e3"))
            return {}
        except ValueError:
            out[float(loc)] = text
    return out


def _cat(cats: dict, v: float):
    """A categorical axis's label nearest ``v`` (within half a category), else ``v``."""
    if not cats or not np.isfinite(v):
        return v
    loc = min(cats, key=lambda c: abs(c - v))
    return cats[loc] if abs(loc - v) <= 0.5 else v


def _colour(artist):
    import matplotlib.colors as mcolors

    for get in ("get_color", "get_facecolor"):
        if hasattr(artist, get):
            try:
                c = np.asarray(mcolors.to_rgba_array(getattr(artist, get)()), float)
            except (TypeError, ValueError):
                return None
            return tuple(np.round(c[0, :3], 3)) if c.size else None
    return None


def _is_colorbar(ax) -> bool:
    return getattr(ax, "_colorbar", None) is not None


def _band_parts(coll):
    """The (x, low, high) of each polygon ``fill_between`` drew (its vertices: the start, the first
    curve forwards, the end, the second curve backwards)."""
    out = []
    for path in coll.get_paths():
        v = np.asarray(path.vertices, float)
        if path.codes is not None and len(path.codes) and path.codes[-1] == path.CLOSEPOLY:
            v = v[:-1]
        n = (len(v) - 2) // 2
        if n < 1 or len(v) != 2 * n + 2:
            continue
        x, y1 = v[1:n + 1, 0], v[1:n + 1, 1]
        y2 = v[n + 2:2 * n + 2, 1][::-1]
        out.append((x, np.minimum(y1, y2), np.maximum(y1, y2)))
    return out


class _Table:
    def __init__(self):
        self.rows, self.columns = [], ["panel", "series"]

    def add(self, **cells):
        for k in cells:
            if k not in self.columns:
                self.columns.append(k)
        self.rows.append(cells)


def _panel_names(axes) -> list[str]:
    names = []
    for i, ax in enumerate(axes):
        title = _flat(ax.get_title() or ax.get_title(loc="left") or "")
        names.append(title or (f"panel {i + 1}" if len(axes) > 1 else ""))
    return names


def _read_axes(ax, panel: str, t: _Table) -> None:
    import matplotlib.collections as mcoll
    import matplotlib.container as mcont
    import matplotlib.image as mimage
    import matplotlib.lines as mlines
    import matplotlib.patches as mpatches

    xcats, ycats = _categories(ax.xaxis), _categories(ax.yaxis)
    xname = _axis_name(ax, "x", "category" if xcats else "x")
    yname = _axis_name(ax, "y", "category" if ycats and not xcats else "y")
    low, high = f"{yname}: interval low", f"{yname}: interval high"
    skip = set()
    pictures = [im for im in ax.get_images() if np.ndim(im.get_array()) == 3]
    if pictures:  # a rendered picture: its numbers are in the panel's title, the marks are pixels
        t.add(panel=panel, series="rendered image")
        return
    rows_of_line = {}  # id(line) -> the indices of its rows, for a band to join
    last_named = {}  # (kind, colour) -> the last name given

    def series(artist, kind):
        name = _name(artist)
        key = (kind, _colour(artist))
        if name:
            last_named[key] = name
            return name
        return last_named.get(key, "")

    for cont in ax.containers:
        if isinstance(cont, mcont.ErrorbarContainer):
            data_line, caps, cols = cont.lines
            skip.update(id(a) for a in (data_line, *caps, *cols) if a is not None)
            name = _name(cont) or (series(data_line, "line") if data_line is not None else "")
            xs = np.atleast_1d(data_line.get_xdata()) if data_line is not None else []
            ys = np.atleast_1d(data_line.get_ydata()) if data_line is not None else []
            segs = [np.asarray(s, float) for c in cols for s in c.get_segments()]
            for k, (xv, yv) in enumerate(zip(xs, ys)):
                cells = {xname: _cat(xcats, float(xv)), yname: float(yv)}
                if k < len(segs):
                    cells[low], cells[high] = float(segs[k][:, 1].min()), float(segs[k][:, 1].max())
                t.add(panel=panel, series=name or "error bars", **cells)
        elif isinstance(cont, mcont.BarContainer):
            skip.update(id(p) for p in cont.patches)
            name = _name(cont) or next((_name(p) for p in cont.patches if _name(p)), "") or "bars"
            horizontal = getattr(cont, "orientation", "vertical") == "horizontal"  # barh: category on y
            for p in cont.patches:
                if horizontal:
                    yc, w = p.get_y() + p.get_height() / 2, p.get_width()
                    t.add(panel=panel, series=name, **{yname: _cat(ycats, float(yc)), xname: float(w)})
                    continue
                xc, h = p.get_x() + p.get_width() / 2, p.get_height()
                t.add(panel=panel, series=name, **{xname: _cat(xcats, float(xc)), yname: float(h)})

    for child in ax.get_children():
        if id(child) in skip or not child.get_visible() or str(child.get_gid() or "").startswith("_"):
            continue
        if isinstance(child, mlines.Line2D):
            x = np.asarray(child.get_xdata(), float)
            y = np.asarray(child.get_ydata(), float)
            tr = child.get_transform()
            name = series(child, "line")
            if tr is ax.transData:
                start = len(t.rows)
                for xv, yv in zip(x, y):
                    t.add(panel=panel, series=name or "line", **{xname: _cat(xcats, float(xv)),
                                                                  yname: _cat(ycats, float(yv))})
                rows_of_line[id(child)] = (x, _colour(child), list(range(start, len(t.rows))))
            elif tr is ax.get_yaxis_transform(which="grid") and len(y):
                t.add(panel=panel, series=name or "reference line", **{yname: float(y[0])})
            elif tr is ax.get_xaxis_transform(which="grid") and len(x):
                t.add(panel=panel, series=name or "reference line", **{xname: float(x[0])})
        elif isinstance(child, mcoll.FillBetweenPolyCollection if hasattr(mcoll, "FillBetweenPolyCollection")
                        else mcoll.PolyCollection) and not isinstance(child, mcoll.PathCollection):
            name, colour = _name(child), _colour(child)
            for bx, blo, bhi in _band_parts(child):
                host = None
                if not name:  # an unlabelled band joins the line it surrounds
                    for lx, lc, idx in reversed(list(rows_of_line.values())):
                        if lc == colour and len(lx) == len(bx) and np.allclose(lx, bx, equal_nan=True):
                            host = idx
                            break
                if host is not None:
                    for r, lo_v, hi_v in zip(host, blo, bhi):
                        for k, v in ((low, lo_v), (high, hi_v)):
                            if k not in t.columns:
                                t.columns.append(k)
                            t.rows[r][k] = float(v)
                    continue
                for xv, lo_v, hi_v in zip(bx, blo, bhi):
                    t.add(panel=panel, series=name or "band", **{xname: float(xv), low: float(lo_v),
                                                                  high: float(hi_v)})
        elif isinstance(child, mcoll.PathCollection):
            name = series(child, "points") or "points"
            for xv, yv in np.asarray(child.get_offsets(), float):
                t.add(panel=panel, series=name, **{xname: _cat(xcats, float(xv)), yname: float(yv)})
        elif isinstance(child, mpatches.Rectangle) and child is not ax.patch:
            name = series(child, "region") or "shaded region"
            tr = child.get_data_transform()
            x0, w = child.get_x(), child.get_width()
            y0, h = child.get_y(), child.get_height()
            cells = {f"{xname} from": float(min(x0, x0 + w)), f"{xname} to": float(max(x0, x0 + w))}
            if tr is ax.transData:
                cells.update({f"{yname} from": float(min(y0, y0 + h)), f"{yname} to": float(max(y0, y0 + h))})
            elif tr is not ax.get_xaxis_transform(which="grid"):
                continue
            t.add(panel=panel, series=name, **cells)
        elif isinstance(child, mimage.AxesImage):
            _read_image(ax, child, panel, xname, yname, xcats, ycats, t)


def _read_image(ax, im, panel, xname, yname, xcats, ycats, t: _Table) -> None:
    a = np.ma.asarray(im.get_array()).astype(float).filled(np.nan)
    ny, nx = a.shape
    left, right, bottom, top = im.get_extent()
    if im.origin == "upper":
        bottom, top = top, bottom  # row 0 is drawn at the top
    cb = getattr(im, "colorbar", None)
    vname = _flat(cb.ax.get_ylabel() or cb.ax.get_xlabel()) if cb is not None else ""
    vname = vname or _name(im) or "value"
    texts = {}
    for tx in ax.texts:
        px, py = tx.get_position()
        texts[(round(float(px), 6), round(float(py), 6))] = _flat(tx.get_text())
    for i in range(ny):
        yc = bottom + (i + 0.5) * (top - bottom) / ny
        for j in range(nx):
            xc = left + (j + 0.5) * (right - left) / nx
            value = texts.get((round(xc, 6), round(yc, 6)), a[i, j]) if texts else a[i, j]
            t.add(panel=panel, series=_name(im) or "image", **{xname: _cat(xcats, xc), yname: _cat(ycats, yc),
                                                                 vname: value})


def figure_table(fig):
    """The numbers ``fig`` draws, one row per plotted item (a pandas DataFrame; see the module)."""
    import pandas as pd

    fig.canvas.draw()  # tick labels are set at draw time
    axes = [ax for ax in fig.axes if ax.get_visible() and not _is_colorbar(ax)]
    t = _Table()
    for ax, panel in zip(axes, _panel_names(axes)):
        _read_axes(ax, panel, t)
    df = pd.DataFrame(t.rows, columns=t.columns)
    if not df["panel"].astype(str).str.len().any():
        df = df.drop(columns="panel")
    return df


def _cell(v):
    if isinstance(v, (float, np.floating)):
        return "" if not np.isfinite(v) else f"{float(v):.{DIGITS}g}"
    return "" if v is None else v


def figure_csv(fig) -> bytes:
    """:func:`figure_table` as UTF-8 CSV bytes (numbers to :data:`DIGITS` significant digits, a
    missing value empty, ``\\n`` line ends): the same figure, the same bytes."""
    df = figure_table(fig)
    df = df.astype(object).where(df.notna(), None)
    for c in df.columns:
        df[c] = df[c].map(_cell)
    buf = io.StringIO()
    df.to_csv(buf, index=False, lineterminator="\n")
    return buf.getvalue().encode("utf-8")
