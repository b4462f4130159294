"""Helpers the book's chapters call: the shared context, tables, and glue for numbers/figures.

Chapters hold narration only; anything worth testing lives in the package.  Tables are pandas
DataFrames (rendered as HTML by MyST-NB); figures are glued under an id and placed with a
numbered, captioned ``{glue:figure}`` directive whose caption names its CLI command.
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache
from pathlib import Path

from .config import ReplicationConfig
from .context import Context
from .reproduce import FIGURES, figure_command, render_png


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


def _table_html(df) -> str:
    import pandas as pd

    plain = isinstance(df.index, pd.RangeIndex)
    return ('<div style="overflow-x:auto">' + df.to_html(index=not plain, border=0, classes="dataframe",
                                                        float_format=lambda x: f"{x:.6g}") + "</div>")


def glue_figure(fig_id: str, fig=None):
    """Build figure ``fig_id`` (or take ``fig``) and glue it, as the very PNG the CLI writes."""
    from IPython.display import Image
    from myst_nb import glue

    fig = fig if fig is not None else FIGURES[fig_id][1](context())
    glue(fig_id, Image(data=render_png(fig), format="png"), display=False)


GENERATED = Path(__file__).resolve().parent.parent / "book" / "_generated"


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


def command(fig_id: str) -> str:
    return figure_command(fig_id)




def config_table(cfg: ReplicationConfig | None = None, sections=None):
    """Every configuration field with its value and where the value comes from."""
    import pandas as pd

    cfg = cfg or ReplicationConfig()
    rows = []
    for sec in dataclasses.fields(cfg):
        if sections and sec.name not in sections:
            continue
        sub = getattr(cfg, sec.name)
        for f in dataclasses.fields(sub):
            if f.name == "name":
                continue
            key = f"{sec.name}.{f.name}"
            rows.append({"field": key, "value": str(getattr(sub, f.name)), "source": f.metadata.get("source", "")})
    return pd.DataFrame(rows)


def labelled(df, caption: str, precision: int = 3):
    """A table with a caption line (e.g. the data's provenance) and no index column.  Cells,
    column labels and caption are HTML-escaped: they may come from a lab's file or a config."""
    import html

    return (df.style.set_caption(html.escape(str(caption), quote=False)).hide(axis="index")
            .format(precision=precision, escape="html").format_index(escape="html", axis=1)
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


def scorecard_table(rows):
    import pandas as pd

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.2f}"
        if isinstance(v, dict):
            return "; ".join(f"{k}: {fmt(x)}" for k, x in v.items())
        if isinstance(v, list):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        return "" if v is None else str(v)

    return scroll_table(pd.DataFrame([{"claim": r["claim"], "paper": r["source"],
                                       "reproduced": "—" if r["verdict"] == "untestable" else fmt(r["value"]),
                                       "95 % CI": fmt(r["ci95"]), "verdict": r["verdict"], "rule": r["rule"]}
                                      for r in rows]))


def scroll_table(df):
    """A table without index that scrolls inside its own box when wider than the page."""
    from IPython.display import HTML

    return HTML(_table_html(df.reset_index(drop=True)))


def open_choices_table():
    """Every OPEN field with the values it could plausibly take and why (declared in the config
    before any sweep; the sensitivity analysis reruns the pipeline at each non-default value)."""
    import pandas as pd

    from .config import open_choices

    return pd.DataFrame([{"field": c["field"], "default": str(c["default"]),
                          "plausible values": ", ".join(map(str, c["plausible"])),
                          "swept": "yes" if len(c["plausible"]) > 1 else "no (one value)", "why": c["why"]}
                         for c in open_choices()])


def design_table(summary: dict):
    """The robustness design's factors: default, alternative and why each is a factor."""
    import pandas as pd

    return pd.DataFrame([{"factor": f["field"], "default": str(f["default"]),
                          "alternative": str(f["alternative"]), "why": f["why"]} for f in summary["factors"]])


def robustness_text(entry: dict | None) -> str:
    """One cell: the share of design readings with this verdict and what flips it."""
    if entry is None:
        return "—"
    share = f"{100 * entry['share_same_verdict']:.0f} % of {entry['readings']}"
    flips = ", ".join(f"{f} ({100 * entry['flip_share'][f]:.0f} %)" for f in entry["flipped_by"])
    return share + ("; flipped by " + flips if flips else "; no factor flips it")


def robustness_table(summary: dict, claim_labels: dict):
    """Per claim: the headline verdict, the share of design readings that give it, every verdict
    seen, and the share of one-factor changes that flip it, per factor."""
    import pandas as pd

    rows = []
    for c, s in summary["claims"].items():
        rows.append({"claim": claim_labels.get(c, c), "headline verdict": s["headline_verdict"],
                     "same verdict (% of readings)": round(100 * s["share_same_verdict"], 1),
                     "verdicts seen": ", ".join(s["verdicts_seen"]),
                     **{f"flips: {f}": f"{100 * x:.0f} %" for f, x in s["flip_share"].items()}})
    return pd.DataFrame(rows)


def landing_verdicts(ctx):
    """The landing page's table: each claim's verdict with the distances anchored at this body's
    border and at the printed numbers, its robustness over the design, and the reproduced value."""
    import pandas as pd

    from .scorecard import CLAIMS, robot_rows

    other = "printed" if ctx.cfg.protocol.distance_anchor == "border" else "border"
    alt = {r["id"]: r["verdict"] for r in robot_rows(ctx.variant(**{"protocol.distance_anchor": other}))}
    rows = []
    for r in ctx.scorecard_rows:
        if r["id"] not in CLAIMS:
            continue
        rows.append({"claim": r["claim"],
                     f"verdict ({ctx.cfg.protocol.distance_anchor} distances)": r["verdict"],
                     f"verdict ({other} distances)": alt.get(r["id"], "—"),
                     "robustness (readings with this verdict)": robustness_text(r.get("robustness"))})
    return pd.DataFrame(rows)


def top_flippers(summary: dict, n: int = 3) -> str:
    """The design's factors ranked by how many claims' verdicts they flip (mean flip share)."""
    fields = [f["field"] for f in summary["factors"]]
    claims = summary["claims"].values()
    flips = {f: sum(s["flip_share"][f] > 0 for s in claims) for f in fields}
    share = {f: sum(s["flip_share"][f] for s in claims) for f in fields}
    ranked = [f for f in sorted(fields, key=lambda f: (-flips[f], -share[f])) if flips[f]][:n]
    if not ranked:
        return "none (no factor of the design flips any verdict)"
    return "; ".join(f"{f} (flips {flips[f]} claims)" for f in ranked)
