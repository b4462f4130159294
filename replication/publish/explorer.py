"""The sensitivity explorer: one select box per open choice swaps precomputed Fig. 4a/4b panels
and the verdict row.  Plain HTML and JavaScript, images embedded as data URIs: it works offline,
with no server, in the built book and as a saved page.

Only one choice changes at a time (that is what the sensitivity analysis computed), so choosing a
value in one box sets every other box back to its default.  The sensitivity table is read
through its view (:class:`replication.study.views.SensitivityTable`; the view or the dictionary is
accepted).
"""
from __future__ import annotations

import base64
import html
import json

from . import figures
from ..study.views import SensitivityRow, SensitivityTable, as_row, as_table


def _key(choice: str, value: str) -> str:
    return "defaults" if choice == "defaults" else f"{choice} = {value}"


@figures.styled
def panels(row: SensitivityRow | dict, base: SensitivityRow | dict):
    """Paper Fig. 4a and 4b (reproduced) for one sensitivity row, the defaults in grey beside it
    (rows of :class:`replication.study.views.SensitivityTable`, or their dictionaries; ``row is base``:
    the defaults alone)."""
    import matplotlib.pyplot as plt

    row, base = (as_row(row), as_row(base)) if row is not base else (as_row(row),) * 2
    d = row.distances_cm
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 3.6), sharey=True)
    for ax, title, key in ((axes[0], "Paper Fig. 4a (reproduced)\nExp. 1, before walking", "exp1"),
                           (axes[1], "Paper Fig. 4b (reproduced)\nExp. 2, walking blocked", "exp2")):
        get = (lambda r: r.exp1_reach_percent) if key == "exp1" else (lambda r: list(r.exp2_reach_percent.values()))
        if row is not base:
            ax.plot(d, get(base), "o--", color=figures.INFANT_C, label="defaults")
        ax.plot(d, get(row), "o-", color=figures.ROBOT_C if key == "exp1" else figures.EXP2_C,
                label="this reading" if row is not base else "defaults")
        ax.set_title(title, fontsize=10)
        ax.set_xticks(d, [f"{x:g}" for x in d])
        ax.set_xlabel("distance (cm)")
        ax.set_ylim(-3, 103)
        ax.legend(frameon=False, fontsize=10, loc="lower left")
    axes[0].set_ylabel("% reach attempts (mean of seeds)")
    fig.tight_layout()
    return fig


def _png_data_uri(fig) -> str:
    from .outputs import render_png

    return "data:image/png;base64," + base64.b64encode(render_png(fig)).decode()


def _choices_and_views(t: SensitivityTable) -> tuple[dict, dict]:
    from .sentences import choice_label, value_label

    base = t.defaults
    choices: dict[str, list[str]] = {}
    for r in t.changes:
        choices.setdefault(r.choice, []).append(r.value)
    views = {}
    for r in t.rows:
        v = r.verdicts
        views[_key(r.choice, r.value)] = {
            "image": _png_data_uri(panels(r, base)),
            "verdicts": [{"claim": t.claim_labels[c], "verdict": v[c],
                          "moved": v[c] != base.verdicts[c]} for c in t.claims],
            "border_cm": None if r.exp1_border_true_cm is None else round(float(r.exp1_border_true_cm), 2),
            "label": "every choice at its default" if r is base else
            f"{choice_label(r.choice)}: {value_label(r.value)}"}
    return choices, views


def explorer_data(table: SensitivityTable | dict) -> dict:
    """Everything the page shows, keyed by ``"choice = value"`` (``"defaults"`` for the base)."""
    choices, views = _choices_and_views(as_table(table))
    return {"choices": choices, "views": views}


_SCRIPT = """
(function () {
  var root = document.getElementById("choice-explorer");
  var data = JSON.parse(root.querySelector("script[type='application/json']").textContent);
  var img = root.querySelector("img.explorer-panels");
  var body = root.querySelector("tbody.explorer-verdicts");
  var label = root.querySelector(".explorer-current");
  var selects = root.querySelectorAll("select");
  function show(key) {
    var v = data.views[key];
    img.src = v.image;
    img.alt = "Paper Fig. 4a and 4b (reproduced) for " + key;
    label.textContent = (v.label || key) + (v.border_cm === null ? " (no Exp. 1 border)" : " (Exp. 1 border " + v.border_cm + " cm)");
    body.innerHTML = "";
    v.verdicts.forEach(function (r) {
      var tr = document.createElement("tr");
      if (r.moved) { tr.className = "explorer-moved"; }
      [r.claim, r.verdict + (r.moved ? " (moved)" : "")].forEach(function (t) {
        var td = document.createElement("td"); td.textContent = t; tr.appendChild(td);
      });
      body.appendChild(tr);
    });
  }
  selects.forEach(function (s) {
    s.addEventListener("change", function () {
      selects.forEach(function (o) { if (o !== s) { o.value = "defaults"; } });
      show(s.value === "defaults" ? "defaults" : s.dataset.choice + " = " + s.value);
    });
  });
  show("defaults");
})();
"""

_STYLE = """
#choice-explorer .explorer-controls { display: grid; grid-template-columns: minmax(12em, 22em) minmax(0, 1fr);
  gap: 0.3em 1em; align-items: center; margin-bottom: 1em; }
#choice-explorer select { width: 100%; max-width: 100%; min-width: 0; }
#choice-explorer label { overflow-wrap: anywhere; }
/* the figure stays in view while the reader works down the 24 boxes below it (its output box
   must not scroll, or the figure would stick inside that box, not to the screen) */
div.output:has(> #choice-explorer) { overflow-x: visible; }
#choice-explorer .explorer-view { position: sticky; top: var(--pst-header-height, 0); z-index: 2;
  background: var(--pst-color-background, #fff); padding-bottom: 0.3em; }
#choice-explorer img.explorer-panels { width: 100%; height: auto; max-height: 45vh; object-fit: contain; }
#choice-explorer caption, #design-explorer caption { caption-side: top; text-align: left; }
@media (max-width: 40em) {
  #choice-explorer .explorer-controls, #design-explorer .design-controls { grid-template-columns: minmax(0, 1fr); }
  #choice-explorer select, #design-explorer select { width: 100%; }
  #choice-explorer img.explorer-panels { max-height: 35vh; }
}
#choice-explorer tr.explorer-moved td { font-weight: bold; }
"""


def script_json(data) -> str:
    """``data`` as JSON safe inside ``<script type="application/json">``: every ``<``, ``>`` and ``&``
    written as a ``\\u`` escape (``JSON.parse`` reads the same value), so no string from data or
    config can close the element or open a comment (``</script>``, ``<!--<script>``)."""
    return (json.dumps(data).replace("&", "\\u0026").replace("<", "\\u003c").replace(">", "\\u003e"))


def choice_keys(table: SensitivityTable | dict, choice: str) -> list[str]:
    """The config keys the sweep rows of ``choice`` change (read from the rows' overrides), in order."""
    keys: list[str] = []
    for r in as_table(table).changes:
        if r.choice == choice:
            keys += [k for k in (r.overrides or {}) if k not in keys]
    return keys or ([choice] if "." in choice else [])


def default_text(keys: list[str], cfg=None) -> str:
    """The default value of a sweep's config keys in words: one value when the keys are one field
    with one default (both networks' layer size), else "name = value" for each (the key's reader's
    name); empty without keys."""
    from ..core.config import ReplicationConfig
    from .sentences import choice_text, value_label

    cfg = cfg or ReplicationConfig()

    def get(key):
        obj = cfg
        for part in key.split("."):
            obj = getattr(obj, part)
        return obj

    vals = [value_label(get(k)) for k in keys]
    if len(set(vals)) == 1 and len({k.split(".", 1)[-1] for k in keys}) == 1:
        return vals[0]
    return ", ".join(f"{choice_text(k)} = {v}" for k, v in zip(keys, vals))


def choice_heading(table: SensitivityTable | dict, choice: str, defaults: dict) -> tuple[str, str]:
    """A select box's label (HTML: the choice's name, its config key in parentheses, or nothing
    for a sweep of several keys, whose name says it) and its first option ("default: value")."""
    from .sentences import choice_label, value_label

    keys = choice_keys(table, choice)
    where = f" (<code>{html.escape(keys[0])}</code>)" if len(keys) == 1 else ""
    value = value_label(defaults[choice]) if choice in defaults else default_text(keys)
    return html.escape(choice_label(choice)) + where, ("default: " + value) if value else "default"


def explorer_html(table: SensitivityTable | dict) -> str:
    """The explorer as one self-contained HTML fragment (data, style and script inline)."""
    from ..core.config import open_choices
    from .sentences import reading_text

    table = as_table(table)
    choices, views = _choices_and_views(table)
    defaults = {c["field"]: c["default"] for c in open_choices()}
    controls = []
    for i, (choice, values) in enumerate(choices.items()):
        label, default = choice_heading(table, choice, defaults)
        opts = [f'<option value="defaults">{html.escape(default)}</option>'] + [
            f'<option value="{html.escape(v)}">{html.escape(reading_text(v))}</option>' for v in values]
        controls.append(f'<label for="explorer-choice-{i}">{label}</label>'
                        f'<select id="explorer-choice-{i}" data-choice="{html.escape(choice)}">{"".join(opts)}</select>')
    payload = script_json({"choices": choices, "views": views})
    image, verdict_rows = views["defaults"]["image"], views["defaults"]["verdicts"]
    rows = "".join(f"<tr><td>{html.escape(r['claim'])}</td><td>{html.escape(r['verdict'])}</td></tr>"
                   for r in verdict_rows)
    return (f'<div id="choice-explorer"><style>{_STYLE}</style>'
            f'<div class="explorer-view"><p>Showing: <span class="explorer-current">defaults</span></p>'
            f'<img class="explorer-panels" src="{image}" alt="Paper Fig. 4a and 4b (reproduced) for the defaults"/></div>'
            f'<div class="explorer-controls">{"".join(controls)}</div>'
            f'<table class="explorer-table"><caption>Verdicts under the choice shown (bold: moved '
            f'from the defaults)</caption><thead><tr><th>claim</th><th>verdict</th></tr></thead>'
            f'<tbody class="explorer-verdicts">{rows}</tbody></table>'
            f'<noscript><p>The explorer needs JavaScript; the same rows are in the scorecard\'s '
            f'sensitivity table.</p></noscript>'
            f'<script type="application/json">{payload}</script><script>{_SCRIPT}</script></div>')



# ---------------------------------------------------------------------------------------
# the multiverse: filter the sampled readings by any choice's value
_MV_SCRIPT = """
(function () {
  var root = document.getElementById("multiverse-explorer");
  var data = JSON.parse(root.querySelector("script[type='application/json']").textContent);
  var selects = root.querySelectorAll("select");
  var body = root.querySelector("tbody.mv-shares");
  var count = root.querySelector(".mv-count");
  function pct(k, n) { return n ? Math.round(100 * k / n) + " %" : "-"; }
  function show() {
    var want = Array.prototype.map.call(selects, function (s) { return s.value; });
    var rows = data.readings.filter(function (r) {
      return want.every(function (w, i) { return w === "" || String(r.c[i]) === w; });
    });
    count.textContent = rows.length + " of " + data.readings.length + " readings";
    body.innerHTML = "";
    data.claims.forEach(function (c, j) {
      var k = {}; data.outcomes.forEach(function (o) { k[o] = 0; });
      rows.forEach(function (r) { k[data.outcomes[r.v[j]]] += 1; });
      var tr = document.createElement("tr");
      var cells = [c.label].concat(data.outcomes.map(function (o, m) {
        return pct(k[o], rows.length) + " (all: " + pct(c.all[m], data.readings.length) + ")";
      }));
      cells.forEach(function (t) { var td = document.createElement("td"); td.textContent = t; tr.appendChild(td); });
      body.appendChild(tr);
    });
  }
  selects.forEach(function (s) { s.addEventListener("change", show); });
  show();
})();
"""

_MV_STYLE = """
#multiverse-explorer .mv-controls { display: grid; grid-template-columns: minmax(12em, 22em) minmax(0, 1fr);
  gap: 0.3em 1em; align-items: center; margin-bottom: 1em; }
#multiverse-explorer select { width: 100%; max-width: 100%; min-width: 0; }
#multiverse-explorer label { overflow-wrap: anywhere; }
#multiverse-explorer caption { caption-side: top; text-align: left; }
#multiverse-explorer table { margin-bottom: 1em; }
@media (max-width: 40em) { #multiverse-explorer .mv-controls { grid-template-columns: minmax(0, 1fr); } }
"""


def multiverse_data(mv, claim_labels: dict) -> dict:
    """The multiverse's readings compactly: each reading's value index per sampled choice and its
    verdict index per claim, with the labels the explorer shows."""
    from ..study.views.multiverse import as_multiverse
    from .sentences import value_label

    mv = as_multiverse(mv)
    fields = list(mv.sampled_fields)
    retained = {c["field"]: c["retained"] for c in mv.declaration["choices"]}
    claims = list(mv.claims)
    outcomes = [o for o in ("replicated", "partially", "not replicated", "untestable")
                if any(r.verdicts[c] == o for r in mv.table for c in claims)]
    readings = [{"c": [retained[f].index(r.choices[f]) for f in fields],
                 "v": [outcomes.index(r.verdicts[c]) for c in claims]} for r in mv.table]
    return {"fields": [{"field": f, "values": [value_label(v) for v in retained[f]]} for f in fields],
            "outcomes": outcomes, "readings": readings,
            "claims": [{"id": c, "label": claim_labels.get(c, c),
                        "all": [sum(r.verdicts[c] == o for r in mv.table) for o in outcomes]} for c in claims]}


def multiverse_explorer_html(mv, claim_labels: dict | None = None) -> str:
    """A select box per sampled choice ("any value" or one of its values): the table gives each
    claim's verdict shares over the readings that match every box, beside the shares over all."""
    from ..study.sensitivity import CLAIM_LABELS
    from .sentences import choice_label

    data = multiverse_data(mv, CLAIM_LABELS if claim_labels is None else claim_labels)
    controls = []
    for i, f in enumerate(data["fields"]):
        opts = '<option value="">any value</option>' + "".join(
            f'<option value="{j}">{html.escape(v)}</option>' for j, v in enumerate(f["values"]))
        controls.append(f'<label for="mv-choice-{i}">{html.escape(choice_label(f["field"]))}</label>'
                        f'<select id="mv-choice-{i}">{opts}</select>')
    head = "".join(f"<th>{html.escape(o)}</th>" for o in data["outcomes"])
    n = len(data["readings"])
    rows = "".join("<tr><td>" + html.escape(c["label"]) + "</td>" + "".join(
        f"<td>{round(100 * k / n) if n else 0} % (all: {round(100 * k / n) if n else 0} %)</td>" for k in c["all"])
        + "</tr>" for c in data["claims"])
    # the shares first, the boxes beneath (the table is what changes: it stays where the reader looks)
    return (f'<div id="multiverse-explorer"><style>{_MV_STYLE}</style>'
            f'<p>Showing: <span class="mv-count">{n} of {n} readings</span></p>'
            f'<table class="explorer-table"><caption>Share of each verdict over the readings that match every '
            f'box below (in parentheses: over all readings)</caption><thead><tr><th>claim</th>{head}</tr></thead>'
            f'<tbody class="mv-shares">{rows}</tbody></table>'
            f'<div class="mv-controls">{"".join(controls)}</div>'
            f'<noscript><p>The explorer needs JavaScript; the same shares per choice and value are in the '
            f'scorecard\'s multiverse tables.</p></noscript>'
            f'<script type="application/json">{script_json(data)}</script><script>{_MV_SCRIPT}</script></div>')
