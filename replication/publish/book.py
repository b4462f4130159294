"""Helpers the book's chapters call: the shared context, how a page shows its report (glued facts
and figures, captioned tables), and glue for numbers/figures.

Chapters hold narration only: each gets its facts and tables from its report function
(:mod:`replication.publish.report`) and shows them with :func:`glue_page` and :func:`show`.  Tables are
pandas DataFrames (rendered as HTML by MyST-NB); figures are glued under an id and placed with a
numbered, captioned ``{glue:figure}`` directive whose caption names its CLI command.  The table
builders live in :mod:`replication.publish.report`; every table cell's value is written by
:func:`replication.core.formatting.value_text`.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from ..core.config import ReplicationConfig
from .report import format as _format, tables as _tables
from .context import Context
from .outputs import render_png
from .reproduce import FIGURES, figure_command


@lru_cache(maxsize=1)
def context() -> Context:
    """The context every chapter shares (results are cached on disk, so chapters agree)."""
    import pandas as pd

    # Tables carry full claim texts and rules: never truncate a cell.
    pd.set_option("display.max_colwidth", None)
    pd.set_option("display.max_columns", None)
    # Every table the chapters show: no default 0..n-1 index, and a wide one scrolls in its own box.
    pd.DataFrame._repr_html_ = lambda df: _table_html(df)
    return Context.from_env(progress=False)


def _table_html(df, caption: str | None = None, cards: bool = False) -> str:
    import html

    import pandas as pd

    plain = isinstance(df.index, pd.RangeIndex)
    # a missing value is a blank cell (never "NaN" or "None")
    body = df.to_html(index=not plain, border=0, classes="dataframe cards" if cards else "dataframe",
                      float_format=_number, na_rep="")
    if cards:
        body = card_labels(body, [str(c) for c in df.columns], index=not plain)
    if caption:
        head, rest = body.split(">", 1)
        body = f"{head}><caption>{html.escape(caption)}</caption>{rest}"
    return '<div style="overflow-x:auto">' + _code_spans(body) + "</div>"


def card_labels(table_html: str, columns: list[str], index: bool = False) -> str:
    """``table_html`` (pandas' ``to_html`` of a one-level header) with each body cell labelled by
    its column (``data-label``), which ``_static/book.css`` shows above the cell when a narrow
    screen turns each row into a card; the cells keep their text, so the data are the table's."""
    import html
    import re

    # a label is plain text: backticks (code in a cell) are dropped, not turned into tags
    labels = ([""] if index else []) + [c.replace("`", "") for c in columns]
    head, sep, rest = table_html.partition("<tbody>")
    if not sep or "rowspan" in rest:  # a spanning index cell would shift the labels: leave the table
        return table_html

    def row(m):
        cells = iter(labels)
        return re.sub(r"<(td|th)(?=[ >])", lambda c: f'<{c.group(1)} data-label="{html.escape(next(cells, ""), quote=True)}"',
                      m.group(0))

    return head + sep + re.sub(r"<tr>.*?</tr>", row, rest, flags=re.S)


def _code_spans(escaped_html: str) -> str:
    """Text between backticks in a cell (e.g. a schema's description naming a command) as code,
    as Markdown would show it; the text was HTML-escaped before, so no tag can come from it."""
    import re

    return re.sub(r"`([^`<>]+)`", r"<code>\1</code>", escaped_html)


def cell(value, text: bool = True):
    """A table cell as a reader wants it: booleans as yes/no, a missing value (None, NaN) blank,
    anything else as given.  With ``text``, a value already written as text the Python way
    (``"True"``, ``"False"``, ``"None"``, e.g. a sweep's value label) is read the same; data
    tables pass ``text=False`` so that a lab's own text stays as written."""
    import math

    if type(value).__name__ in ("bool", "bool_"):  # Python's and numpy's booleans
        return "yes" if value else "no"
    if text and isinstance(value, str) and value in ("True", "False"):
        return "yes" if value == "True" else "no"
    if value is None or (text and isinstance(value, str) and value == "None") or (isinstance(value, float) and math.isnan(value)):
        return ""
    return value


#: The number formats of :mod:`replication.publish.report.format`, under the names the chapters use.
at_most = _format.at_most
_number = _format.number
p_text = _format.p_text


def table(df, caption: str, cards: bool = False):
    """A table with a caption (every table in the book has one: the browser checks fail on a
    table without), no 0..n-1 index, booleans as yes/no, missing values blank (:func:`cell`),
    text in backticks as code, and its own scroll box when wide (``cards``: on a narrow screen
    each row a card instead, :func:`card_labels`)."""
    from IPython.display import HTML

    if not caption or not caption.strip():
        raise ValueError("book.table: give the table a caption (what it shows, with units)")
    df = df.copy()
    for c in df.columns:
        if df[c].dtype == bool:
            df[c] = df[c].map({True: "yes", False: "no"})
        elif df[c].dtype == object:
            df[c] = df[c].map(cell)
    return HTML(_table_html(df, caption, cards=cards))


def glue_figure(fig_id: str, fig=None):
    """Build figure ``fig_id`` (or take ``fig``), check its layout
    (:func:`replication.publish.figcheck.check_layout`: a defect fails the build; a figure registered as
    laid out for phones, also text too small on one) and glue it, as the very
    PNG the CLI writes.  Its alt text -- the figure registry's description -- is recorded under the
    PNG's sha256 (the file name MyST-NB gives it), for :mod:`replication.publish.sphinx_ext` to set."""
    import hashlib

    from IPython.display import Image
    from myst_nb import glue

    from .figcheck import PHONE_FIGURE_PX, check_layout

    fig = fig if fig is not None else FIGURES[fig_id][1](context())
    check_layout(fig, fig_id, phone_px=PHONE_FIGURE_PX if fig_id in FIGURES and FIGURES[fig_id].phone else None)
    png = render_png(fig)
    ALT_DIR.mkdir(parents=True, exist_ok=True)
    (ALT_DIR / f"{hashlib.sha256(png).hexdigest()}.txt").write_text(alt_text(fig_id), encoding="utf-8")
    glue(fig_id, Image(data=png, format="png"), display=False)


def alt_text(fig_id: str) -> str:
    """A figure's alt text: its description in the figure registry (never a file path)."""
    desc = FIGURES[fig_id][0] if fig_id in FIGURES else fig_id
    return f"{desc}."


GENERATED = Path(__file__).resolve().parents[2] / "book" / "_generated"
ALT_DIR = GENERATED / "alt"


@lru_cache(maxsize=1)
def generated_outputs() -> dict:
    """Write the book's downloadable outputs (``results.json``, ``scorecard.json``, Paper Fig. 4a
    and their ``manifest.json``) into ``book/_generated`` exactly as ``reproduce`` writes them, and
    return the manifest.  The pages link them with the ``{download}`` role."""
    import json

    from .reproduce import reproduce

    reproduce(GENERATED, context(), only=["fig4a"], with_results=True)
    return json.loads((GENERATED / "manifest.json").read_text())


def glue_value(name: str, value):
    """Glue a number or text for the prose; numpy scalars become plain Python numbers (their repr,
    ``np.float64(0.16)``, would otherwise reach the page)."""
    from myst_nb import glue

    if hasattr(value, "item") and getattr(value, "shape", None) == ():
        value = value.item()
    glue(name, value, display=False)


def glue_page(page):
    """Glue a chapter's report (:class:`replication.publish.report.Page`): every fact for the prose's
    ``{glue:text}`` roles and every figure for its ``{glue:figure}`` directives."""
    for name, value in page.facts.items():
        glue_value(name, value)
    for fig_id in page.figures:
        glue_figure(fig_id)


def show(tab):
    """Show a report's table (:class:`replication.publish.report.Table`) with its caption, or its
    Markdown block (:class:`replication.publish.report.Text`).  A table whose labels would mislead -- a
    "(%)" column of fractions, a raw id or config key outside code, a Python literal
    (:func:`replication.publish.labelcheck.table_problems`) -- fails the build, as a figure defect does;
    a file's own rows (``preview``) are shown as written."""
    from .labelcheck import raw_names, table_problems

    if not hasattr(tab, "frame"):
        from IPython.display import Markdown

        names = raw_names(tab.markdown)
        if names:
            raise ValueError(f"a report's text shows raw names {sorted(set(names))}: use the reader's words "
                             "or put them in backticks (code)")
        return Markdown(tab.markdown)
    problems = [] if tab.preview else table_problems(tab.frame, tab.caption, literals=tab.precision is not None)
    if problems:
        raise ValueError(f"table {tab.caption[:60]!r}: " + "; ".join(problems))
    if tab.precision is not None:
        return labelled(tab.frame, tab.caption, tab.precision, preview=tab.preview)
    if tab.scroll:
        return scroll_table(tab.frame, tab.caption)
    return table(tab.frame, tab.caption, cards=getattr(tab, "cards", False))


def figure_download(fig_id: str):
    """Write figure ``fig_id`` into ``book/_generated`` as ``reproduce`` writes it (PNG, its data
    as CSV and their manifest entries) and return how to cite it, as Markdown (the page links the
    PNG, the CSV and the BibTeX with the ``{download}`` role beside it)."""
    import json
    import warnings

    from IPython.display import Markdown

    from .citation import cite_figure
    from .reproduce import reproduce

    with warnings.catch_warnings():  # tqdm.auto's notice that the kernel has no ipywidgets
        warnings.filterwarnings("ignore", message="IProgress not found")
        reproduce(GENERATED, context(), only=[fig_id], with_results=False)
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    return Markdown("> **Cite this figure:** " + cite_figure(manifest, fig_id))


def source(*functions):
    """The source code of ``functions`` (one after another, a blank line between), shown as Python."""
    import inspect

    from IPython.display import Code

    return Code("\n".join(inspect.getsource(fn) for fn in functions), language="python")


def command(fig_id: str) -> str:
    return figure_command(fig_id)




def config_table(cfg: ReplicationConfig | None = None, sections=None):
    """Every configuration field with its value and where the value comes from
    (:func:`replication.core.overrides.config_rows`, the table ``python -m replication config show`` prints)."""
    import pandas as pd

    from ..core.overrides import config_rows

    # booleans and None stay themselves: book.table shows them as yes/no and blank
    return pd.DataFrame([{"field": r["field"], "value": r["value"] if r["value"] is None
                          or isinstance(r["value"], bool) else str(r["value"]), "source": r["source"]}
                         for r in config_rows(cfg or ReplicationConfig())
                         if not sections or r["field"].split(".")[0] in sections])


def labelled(df, caption: str, precision: int = 3, preview: bool = False):
    """A table with a caption line (e.g. the data's provenance) and no index column.  Cells,
    column labels and caption are HTML-escaped: they may come from a lab's file or a config.
    Booleans show as yes/no and missing values blank, as in :func:`table`."""
    import hashlib
    import html

    df = df.copy()
    for c in df.columns:
        if df[c].dtype == bool or df[c].dtype == object:
            df[c] = df[c].map(lambda v: cell(v, text=False))
    # The table's HTML ids from its caption and cells, not pandas' random uuid: same build, same page bytes.
    uuid = hashlib.sha256(repr((str(caption), [str(c) for c in df.columns])).encode() + df.to_csv().encode()).hexdigest()[:8]
    return (df.style.set_uuid(uuid).set_caption(html.escape(str(caption), quote=False)).hide(axis="index")
            .format(precision=precision, escape="html", na_rep="").format_index(escape="html", axis=1)
            # a file's own rows carry "file-preview": the browser's label check leaves them as written
            .set_table_attributes('class="table dataframe file-preview"' if preview else 'class="table dataframe"'))


def scorecard_table(rows, caption: str | None = None):
    """Every scorecard row (:func:`replication.publish.report.tables.scorecard_frame`), scrolling in its box."""
    return scroll_table(_tables.scorecard_frame(rows), caption)


def scroll_table(df, caption: str | None = None):
    """A table without index that scrolls inside its own box when wider than the page."""
    from IPython.display import HTML

    if caption:
        return table(df.reset_index(drop=True), caption)
    return HTML(_table_html(df.reset_index(drop=True)))


