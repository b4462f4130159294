"""The chapters' table and wording helpers (replication.publish.book) and the explorer's select labels:
booleans as yes/no, missing values blank, backticked text as code, bounds worded by value."""
import math

import numpy as np
import pandas as pd

from replication.publish import book, explorer
from replication.study.sensitivity import CLAIM_LABELS
from replication.publish.sentences import value_label


def test_cell_yes_no_blank_and_numbers_untouched():
    assert [book.cell(v) for v in (True, np.bool_(False), "True", "False")] == ["yes", "no", "yes", "no"]
    assert [book.cell(v) for v in (None, "None", float("nan"), np.float64("nan"))] == ["", "", "", ""]
    assert book.cell(3) == 3 and book.cell(2.5) == 2.5 and book.cell("none") == "none"


def test_table_shows_missing_blank_and_booleans_as_words():
    html = book.table(pd.DataFrame({"x (cm)": [0.072, math.nan], "flag": [True, None],
                                    "v": ["False", 3]}), "caption").data
    assert "NaN" not in html and "None" not in html and "True" not in html and "False" not in html
    assert "<td>0.072</td>" in html and "<td></td>" in html
    assert "<td>yes</td>" in html and "<td>no</td>" in html and "<td>3</td>" in html


def test_backticked_text_is_code_and_still_escaped():
    html = book.table(pd.DataFrame({"meaning": ["chosen with `infants analyse --coder ID`", "<b>x</b>"]}),
                      "c").data
    assert "<code>infants analyse --coder ID</code>" in html and "`" not in html
    assert "<b>" not in html and "&lt;b&gt;" in html


def test_a_card_table_labels_every_cell_by_its_column_and_keeps_the_text():
    df = pd.DataFrame({"claim (paper section)": ["border <21 cm> & more", "b"], 'say "x"': ["R", None]})
    plain = book.table(df, "c").data
    html = book.table(df, "c", cards=True).data
    assert 'dataframe cards"' in html and "cards" not in plain
    assert html.count('data-label="claim (paper section)"') == 2 and html.count('data-label="say &quot;x&quot;"') == 2
    assert "border &lt;21 cm&gt; &amp; more" in html and "<script" not in html
    # the same cells, only labelled
    import re
    strip = lambda h: re.sub(r' data-label="[^"]*"', "", h).replace("dataframe cards", "dataframe")
    assert strip(html) == plain
    # a backticked column name labels its cells as plain text, never as a tag
    coded = book.table(pd.DataFrame({"key `x`": [1]}), "c", cards=True).data
    assert 'data-label="key x"' in coded and "<code>x</code></th>" in coded


def test_config_table_has_no_python_literals():
    html = book.table(book.config_table(), "c").data
    assert "<td>True</td>" not in html and "<td>False</td>" not in html and "<td>None</td>" not in html
    assert "<td>yes</td>" in html


def test_at_most_is_worded_by_value():
    assert book.at_most(0.0004, "mm") == "less than 0.001 mm"
    assert book.at_most(0.0, "cm") == "less than 0.001 cm"
    assert book.at_most(0.0123, "mm") == "at most 0.012 mm"
    assert book.at_most(-0.5, "cm", decimals=1) == "at most 0.5 cm"


def _table():
    rows = [{"choice": "defaults", "value": "-", "overrides": {}},
            {"choice": "reach.hidden_units", "value": "5", "overrides": {"reach.hidden_units": 5}},
            {"choice": "hidden units H (both nets)", "value": "5",
             "overrides": {"reach.hidden_units": 5, "walk.hidden_units": 5}},
            {"choice": "walk.learning_rate_decay_steps", "value": "50000",
             "overrides": {"walk.learning_rate_decay_steps": 50000}}]
    return {"rows": rows}


def test_select_label_names_the_config_key_or_nothing_and_the_default_value():
    from replication.core.config import ReplicationConfig

    cfg = ReplicationConfig()
    t = _table()
    label, default = explorer.choice_heading(t, "reach.hidden_units", {"reach.hidden_units": 20})
    assert label.endswith("(<code>reach.hidden_units</code>)") and default == "default: 20"
    label, default = explorer.choice_heading(t, "hidden units H (both nets)", {})
    assert label == "hidden units H (both nets)"  # several keys: no key in parentheses, no repeat
    assert cfg.reach.hidden_units == cfg.walk.hidden_units
    assert default == f"default: {cfg.reach.hidden_units}"
    label, default = explorer.choice_heading(t, "walk.learning_rate_decay_steps", {})
    assert "(<code>walk.learning_rate_decay_steps</code>)" in label
    assert default == f"default: {cfg.walk.learning_rate_decay_steps}"


def test_default_text_names_each_key_when_defaults_differ():
    from replication.core.config import ReplicationConfig

    cfg = ReplicationConfig()
    text = explorer.default_text(["reach.hidden_units", "protocol.success_tolerance_cm"], cfg)
    assert text == (f"reach net: hidden units = {cfg.reach.hidden_units}, "
                    f"success tolerance (cm) = {cfg.protocol.success_tolerance_cm}")
    assert explorer.default_text([]) == ""


def test_labelled_table_shows_missing_blank_and_booleans_as_words():
    df = pd.DataFrame({"model": ["GEE"], "converged": [True], "reason": [math.nan], "x": [0.5]})
    html = book.labelled(df, "Fit status").to_html()
    assert ">yes<" in html and "True" not in html and ">nan<" not in html
    assert ">0.500<" in html
    # a lab's own text is data: kept as written
    assert ">None<" in book.labelled(pd.DataFrame({"reason": ["None"]}), "c").to_html()
    assert book.cell("None", text=False) == "None" and book.cell(None, text=False) == ""


def test_default_text_of_two_fields_names_both_even_when_equal():
    from replication.core.config import ReplicationConfig

    cfg = ReplicationConfig()
    text = explorer.default_text(["coding.high_cm", "training.distance_high_cm"], cfg)
    from replication.publish.sentences import choice_text

    assert text == (f"{choice_text('coding.high_cm')} = {value_label(cfg.coding.high_cm)}, "
                    f"{choice_text('training.distance_high_cm')} = {value_label(cfg.training.distance_high_cm)}")
    assert "coding.high_cm" not in text  # the reader's names, not the keys


def test_the_configuration_pages_caption_names_every_source_the_column_shows():
    """The caption's list of sources is the source column's own vocabulary (no PUBLISHED/DERIVED
    promised beside a column that says "paper §3")."""
    import re
    from pathlib import Path

    from replication.core.config import ReplicationConfig
    from replication.core.overrides import config_rows

    page = (Path(__file__).resolve().parent.parent / "book" / "configuration.md").read_text(encoding="utf-8")
    caption = re.search(r"book\.table\(book\.config_table\(\),\s*(.*?)\)\n", page, re.S).group(1)
    caption = re.sub(r"'\s+'", "", caption)
    kinds = {re.split(r" §| \(| /", s.strip())[0] for r in config_rows(ReplicationConfig())
             for s in r["source"].split(" / ")}
    assert kinds and all(k in caption for k in kinds), (kinds, caption)
    assert "PUBLISHED" not in caption and "DERIVED" not in caption
