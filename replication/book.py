"""Helpers the book's chapters call: the shared context, tables, and glue for numbers/figures.

Chapters hold narration only; anything worth testing lives in the package.  Tables are pandas
DataFrames (rendered as HTML by MyST-NB); figures are glued under an id and placed with a
numbered, captioned ``{glue:figure}`` directive whose caption names its CLI command.

The module is over 300 lines because it is the one place the chapters' tables are made (each a
short function with its caption, units and wording), so that every page formats alike.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from .config import ReplicationConfig
from .context import Context
from .formatting import value_text  # the one value formatter (the chapters call book.value_text)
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


def _table_html(df, caption: str | None = None) -> str:
    import html

    import pandas as pd

    plain = isinstance(df.index, pd.RangeIndex)
    # a missing value is a blank cell (never "NaN" or "None")
    body = df.to_html(index=not plain, border=0, classes="dataframe", float_format=_number, na_rep="")
    if caption:
        head, rest = body.split(">", 1)
        body = f"{head}><caption>{html.escape(caption)}</caption>{rest}"
    return '<div style="overflow-x:auto">' + _code_spans(body) + "</div>"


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


def at_most(value: float, unit: str, decimals: int = 3) -> str:
    """A largest difference in words chosen by its value: "at most 0.012 mm", or "less than
    0.001 mm" when it rounds to zero at ``decimals`` (never "at most 0.000 mm")."""
    v = abs(float(value))
    if round(v, decimals) == 0:
        return f"less than {10.0 ** -decimals:.{decimals}f} {unit}"
    return f"at most {v:.{decimals}f} {unit}"


def _number(x) -> str:
    """A table's float: at most three decimals, trailing zeros dropped (no "90.500"); below 0.01,
    two significant digits (a small value never shows as 0)."""
    import math

    if not math.isfinite(x):
        return "—" if math.isnan(x) else str(x)
    if x != 0 and abs(x) < 0.01:
        return f"{x:.2g}"
    text = f"{x:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def table(df, caption: str):
    """A table with a caption (every table in the book has one: the browser checks fail on a
    table without), no 0..n-1 index, booleans as yes/no, missing values blank (:func:`cell`),
    text in backticks as code, and its own scroll box when wide."""
    from IPython.display import HTML

    if not caption or not caption.strip():
        raise ValueError("book.table: give the table a caption (what it shows, with units)")
    df = df.copy()
    for c in df.columns:
        if df[c].dtype == bool:
            df[c] = df[c].map({True: "yes", False: "no"})
        elif df[c].dtype == object:
            df[c] = df[c].map(cell)
    return HTML(_table_html(df, caption))


def glue_figure(fig_id: str, fig=None):
    """Build figure ``fig_id`` (or take ``fig``), check its layout
    (:func:`replication.figcheck.check_layout`: a defect fails the build) and glue it, as the very
    PNG the CLI writes.  Its alt text -- the figure registry's description -- is recorded under the
    PNG's sha256 (the file name MyST-NB gives it), for :mod:`replication.sphinx_ext` to set."""
    import hashlib

    from IPython.display import Image
    from myst_nb import glue

    from .figcheck import check_layout

    fig = fig if fig is not None else FIGURES[fig_id][1](context())
    check_layout(fig, fig_id)
    png = render_png(fig)
    ALT_DIR.mkdir(parents=True, exist_ok=True)
    (ALT_DIR / f"{hashlib.sha256(png).hexdigest()}.txt").write_text(alt_text(fig_id), encoding="utf-8")
    glue(fig_id, Image(data=png, format="png"), display=False)


def alt_text(fig_id: str) -> str:
    """A figure's alt text: its description in the figure registry (never a file path)."""
    desc = FIGURES[fig_id][0] if fig_id in FIGURES else fig_id
    return f"{desc}."


GENERATED = Path(__file__).resolve().parent.parent / "book" / "_generated"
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


def figure_download(fig_id: str):
    """Write figure ``fig_id`` into ``book/_generated`` as ``reproduce`` writes it (PNG and its
    manifest entry) and return how to cite it, as Markdown (the page links the PNG with the
    ``{download}`` role beside it)."""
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


def command(fig_id: str) -> str:
    return figure_command(fig_id)




def config_table(cfg: ReplicationConfig | None = None, sections=None):
    """Every configuration field with its value and where the value comes from
    (:func:`replication.overrides.config_rows`, the table ``python -m replication config show`` prints)."""
    import pandas as pd

    from .overrides import config_rows

    # booleans and None stay themselves: book.table shows them as yes/no and blank
    return pd.DataFrame([{"field": r["field"], "value": r["value"] if r["value"] is None
                          or isinstance(r["value"], bool) else str(r["value"]), "source": r["source"]}
                         for r in config_rows(cfg or ReplicationConfig())
                         if not sections or r["field"].split(".")[0] in sections])


def labelled(df, caption: str, precision: int = 3):
    """A table with a caption line (e.g. the data's provenance) and no index column.  Cells,
    column labels and caption are HTML-escaped: they may come from a lab's file or a config.
    Booleans show as yes/no and missing values blank, as in :func:`table`."""
    import html

    df = df.copy()
    for c in df.columns:
        if df[c].dtype == bool or df[c].dtype == object:
            df[c] = df[c].map(lambda v: cell(v, text=False))
    return (df.style.set_caption(html.escape(str(caption), quote=False)).hide(axis="index")
            .format(precision=precision, escape="html", na_rep="").format_index(escape="html", axis=1)
            .set_table_attributes('class="table dataframe"'))


def per_distance_table(results: dict, condition: str, key: str = "reach_percent"):
    import pandas as pd

    c = results[condition][key]
    return pd.DataFrame({"distance (cm)": results["distances_cm"], "mean": c["mean"],
                         "95 % CI low": c["ci95_low"], "95 % CI high": c["ci95_high"]}).round(2)


def p_text(p) -> str:
    """A p-value as a reader wants it: "< 0.001" below a thousandth, else two significant digits."""
    import math

    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "—"
    return "< 0.001" if p < 0.001 else f"{p:.2g}"


def fit_table(fit):
    """A model's coefficient table, or a line saying why there is none."""
    import pandas as pd

    if fit.table is None:
        return pd.DataFrame({"model": [fit.name], "result": ["no coefficients: " + "; ".join(fit.notes)]})
    t = fit.table.copy()
    t["p"] = t["p"].map(p_text)
    return t.round(3)


def scorecard_table(rows, caption: str | None = None):
    """Every scorecard row: the claim, the paper's source, what was found (in words, with units),
    its 95 % interval where the rule has one, the verdict and the rule."""
    import pandas as pd

    from .summary import finding

    df = pd.DataFrame([{"claim": r["claim"], "paper": r["source"],
                        "reproduced": "—" if r["verdict"] == "untestable" else finding(r),
                        # the training-length sentence states its own interval
                        "95 % interval": value_text(r["ci95"]) if r.get("ci95") is not None
                        and r["id"] != "training_length" else "",
                        "verdict": r["verdict"],
                        "rule": r["rule"]} for r in rows])
    if not df["95 % interval"].str.strip().any():
        df = df.drop(columns="95 % interval")
    return scroll_table(df, caption)


def scroll_table(df, caption: str | None = None):
    """A table without index that scrolls inside its own box when wider than the page."""
    from IPython.display import HTML

    if caption:
        return table(df.reset_index(drop=True), caption)
    return HTML(_table_html(df.reset_index(drop=True)))


def open_choices_table():
    """Every OPEN field with the values it could plausibly take and why (declared in the config
    before any sweep; the sensitivity analysis reruns the pipeline at each non-default value)."""
    import pandas as pd

    from .config import open_choices

    from .summary import choice_label, value_label

    return pd.DataFrame([{"choice": choice_label(c["field"]), "config key": c["field"],
                          "default": value_label(c["default"]),
                          "plausible values": ", ".join(map(value_label, c["plausible"])),
                          "swept": "yes" if len(c["plausible"]) > 1 else "no (one value)", "why": c["why"]}
                         for c in open_choices()])


def design_table(summary: dict):
    """The robustness design's factors: default, alternative and why each is a factor."""
    import pandas as pd

    from .summary import choice_label, value_label

    return pd.DataFrame([{"factor": choice_label(f["field"]), "config key": f["field"],
                          "default": value_label(f["default"]), "alternative": value_label(f["alternative"]),
                          "why": f["why"]} for f in summary["factors"]])


def robustness_text(entry: dict | None) -> str:
    """One cell: the share of design readings with this verdict and what flips it."""
    if entry is None:
        return "—"
    from .summary import choice_label

    share = f"{100 * entry['share_same_verdict']:.0f} % of {entry['readings']} readings"
    flips = ", ".join(f"{choice_label(f)} (changing it alone flips it in {100 * entry['flip_share'][f]:.0f} % of cases)"
                      for f in entry["flipped_by"])
    return share + ("; flipped by " + flips if flips else "; no factor flips it")


def robustness_table(summary: dict, claim_labels: dict):
    """Per claim: the headline verdict, the share of design readings that give it, every verdict
    seen, and the share of one-factor changes that flip it, per factor."""
    import pandas as pd

    from .summary import choice_label

    rows = []
    for c, s in summary["claims"].items():
        rows.append({"claim": claim_labels.get(c, c), "headline verdict": s["headline_verdict"],
                     "same verdict (% of readings)": round(100 * s["share_same_verdict"], 1),
                     "verdicts seen": ", ".join(s["verdicts_seen"]),
                     **{f"flipped by: {choice_label(f)}": f"{100 * x:.0f} %" for f, x in s["flip_share"].items()}})
    return pd.DataFrame(rows)


def landing_verdicts(ctx):
    """The landing page's table: each claim, what this replication finds (in words, with units;
    a "partially" says which part held), its verdict with the distances anchored at this body's
    border and at the printed numbers, and its robustness over the design."""
    import pandas as pd

    from .paper import CLAIMS
    from .scorecard import robot_rows
    from .summary import finding

    anchor = ctx.cfg.protocol.distance_anchor
    other = "printed" if anchor == "border" else "border"
    name = {"border": "distances by this robot's border", "printed": "the paper's printed distances"}
    alt = {r["id"]: r["verdict"] for r in robot_rows(ctx.variant(**{"protocol.distance_anchor": other}))}
    rows = []
    for r in ctx.scorecard_rows:
        if r["id"] not in CLAIMS:
            continue
        rows.append({"claim (paper section)": f"{r['claim']} ({r['source']})",
                     "what this replication finds": finding(r),
                     f"verdict ({name[anchor]})": r["verdict"],
                     f"verdict ({name[other]})": alt.get(r["id"], "—"),
                     "robustness (share of readings with this verdict)": robustness_text(r.get("robustness"))})
    return pd.DataFrame(rows)


def opening(ctx) -> str:
    """The landing page's first paragraph (Markdown), computed from this build's verdicts."""
    from .paper import CLAIMS
    from .summary import opening as _opening

    rows = ctx.scorecard_rows
    return _opening([r for r in rows if r["id"] in CLAIMS], [r for r in rows if r["id"] not in CLAIMS],
                    top_flippers(ctx.robustness))


def top_flippers(summary: dict, n: int = 3) -> str:
    """The design's factors ranked by how many claims' verdicts they flip (mean flip share)."""
    fields = [f["field"] for f in summary["factors"]]
    claims = summary["claims"].values()
    flips = {f: sum(s["flip_share"][f] > 0 for s in claims) for f in fields}
    share = {f: sum(s["flip_share"][f] for s in claims) for f in fields}
    ranked = [f for f in sorted(fields, key=lambda f: (-flips[f], -share[f])) if flips[f]][:n]
    if not ranked:
        return "none (no factor of the design flips any verdict)"
    from .summary import choice_label

    return "; ".join(f"{choice_label(f)} (`{f}`, flips {flips[f]} claim{'s' if flips[f] != 1 else ''})"
                     for f in ranked)


#: The infant claims' ``source`` and ``study`` codes (``data/infants/claims.json``) in words.
SOURCE_NAMES = {"P": "this paper (RobotDoC 2012)", "J": "journal version (2013; abstract only)"}
STUDY_NAMES = {0: "both studies / general", 1: "Study 1 (9 vs 12 months)", 2: "Study 2 (12 months, by walking)"}


def claims_table(claims, studies=None):
    """The infant claims with their codes in words: source P = this paper, J = its journal
    version; study 0 = a claim about both studies or none in particular."""
    import pandas as pd

    rows = [{"claim": c["text"], "study": STUDY_NAMES.get(c["study"], str(c["study"])), "kind": c["kind"],
             "source": SOURCE_NAMES.get(c["source"], c["source"]), "where": c["page"], "id": c["id"]}
            for c in claims if studies is None or c["study"] in studies]
    return pd.DataFrame(rows)
