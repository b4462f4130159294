"""The chapters' report functions (:mod:`replication.publish.report`): the deviations table covers every
open choice, the small rules the chapters used to hold have a test per branch, and every report
function runs on a small run (``slow``)."""
from __future__ import annotations

import dataclasses
import re

import pytest

from replication.publish import report
from replication.core.config import ReplicationConfig, override
from replication.publish.report import common, deviations, format as fmt, model, tables
from replication.publish.report.page import Page
from replication.study.views import Results, ViewError


def test_every_config_field_the_paper_leaves_open_has_a_deviations_row():
    covered = {f for c in deviations.CHOICES for f in c.fields}
    missing = [f for f in deviations.open_fields() if f not in covered]
    assert not missing, f"OPEN config fields without a row in report.deviations.CHOICES: {missing}"


def test_every_field_a_deviations_row_names_is_a_config_field():
    cfg = ReplicationConfig()
    known = {f"{s.name}.{f.name}" for s in dataclasses.fields(cfg) for f in dataclasses.fields(getattr(cfg, s.name))}
    assert {f for c in deviations.CHOICES for f in c.fields} <= known


def test_the_registry_of_non_config_choices_is_the_rest_of_the_table():
    rest = deviations.non_config_choices()
    names = {c.choice for c in rest}
    assert {"Reaching controller", "Walking", "Infant data", "Infant tests", "Distance reference point"} <= names
    assert all(not c.fields for c in rest)
    assert len(rest) + sum(1 for c in deviations.CHOICES if c.fields) == len(deviations.CHOICES)
    assert len({c.choice for c in deviations.CHOICES}) == len(deviations.CHOICES), "a choice listed twice"


class _Ctx:
    """The part of a context the deviations table reads (config, run spec, test distances, camera
    trials)."""

    def __init__(self, cfg, distances=(13.0, 15.0, 21.0, 23.0, 26.0)):
        from replication.study.experiments import RunSpec

        self.cfg = cfg
        self.spec = RunSpec()
        self.results_record = {"distances_cm": list(distances)}
        self.results = Results.from_dict(self.results_record, partial=True)  # a fragment, read through the view
        self.robot_data = {"trials": {"true_cm": [20.0, 40.0], "estimate_cm": [20.2, 40.4]}}


def test_the_deviations_table_reads_its_defaults_from_the_config():
    t = deviations.deviations_table(_Ctx(ReplicationConfig()))
    assert list(t.columns) == list(deviations.COLUMNS) and len(t) == len(deviations.CHOICES)
    row = t.set_index("choice").loc
    assert row["Hidden units H", "default here"] == "H = 20"
    assert row["Camera calibration", "default here"] == "the simulated camera as it is (bias +1.00 %, measured)"
    cfg = override(ReplicationConfig(), **{"reach.hidden_units": 50, "training.exp2_steps": 25_000})
    row = deviations.deviations_table(_Ctx(cfg)).set_index("choice").loc
    assert row["Hidden units H", "default here"] == "H = 50"
    assert "25,000 steps" in row["Exp. 2 start and length", "default here"]
    ctx = _Ctx(ReplicationConfig())
    assert deviations.deviations_table(ctx).set_index("choice").loc["Ball's sideways position", "default here"] \
        .startswith("one of -1, 0, 1 cm, each equally likely")
    ctx.cfg = override(ctx.cfg, **{"robot.lateral_jitter_cm": 2.0})  # the row follows the run's jitter
    assert deviations.deviations_table(ctx).set_index("choice").loc["Ball's sideways position", "default here"] \
        .startswith("one of -2, 0, 2 cm")


def test_barely_changes_below_the_cut_else_the_direction():
    assert model.change_word(0.0) == "barely changes"
    assert model.change_word(-0.049) == "barely changes"
    assert model.change_word(0.05) == "raises"
    assert model.change_word(-0.2) == "lowers"


def test_the_design_facts_are_the_papers_printed_design():
    f = common.design_facts(ReplicationConfig())
    assert f["paper_d"] == "13, 15, 21, 23 and 26" and f["paper_far"] == "23 and 26" and f["paper_near"] == "13 and 15"
    assert f["paper_offsets"] == "−8/−6/0/+2/+5" and f["paper_border"] == "21"
    assert (f["tol_cm"], f["noise_pct"], f["trials_per_distance"], f["step_counts"]) == ("1", "20", 10, "0–3")


def test_the_value_formatter():
    assert fmt.number(90.5) == "90.5" and fmt.number(0.004) == "0.004" and fmt.number(-0.0001) == "-0.0001"
    assert fmt.p_text(0.0004) == "< 0.001" and fmt.p_text(0.0123) == "0.012" and fmt.p_text(None) == "—"
    assert fmt.value_text({"a": 1.25, "b": [0.5, None]}) == "a: 1.2; b: [0.5, —]"
    assert fmt.value_text(0.0004, pct=True) == "< 0.001"
    assert fmt.g_list([13.0, 15.5]) == "13, 15.5" and fmt.g_list([], empty="none") == "none"
    assert fmt.at_most(0.0004, "mm") == "less than 0.001 mm"


def test_moves_per_choice_names_each_moved_verdict_and_a_dash_for_none():
    sens = {"claims": ["a", "b"], "claim_labels": {"a": "A", "b": "B"},
            "rows": [{"choice": "defaults", "value": None, "verdicts": {"a": "replicated", "b": "partially"}},
                     {"choice": "x", "value": 5, "verdicts": {"a": "not replicated", "b": "partially"}},
                     {"choice": "y", "value": True, "verdicts": {"a": "replicated", "b": "partially"}}]}
    assert deviations.moves_per_choice(sens) == [
        {"choice": "x", "value": "5", "verdicts it moves": "A: replicated → not replicated"},
        {"choice": "y", "value": "True", "verdicts it moves": "—"}]


def test_a_report_table_needs_a_caption():
    with pytest.raises(ValueError, match="caption"):
        Page().table("t", None, " ")


def test_per_distance_table_rounds_the_summary():
    res = {"distances_cm": [13.0, 26.0],
           "exp1": {"reach_percent": {"mean": [90.123, 10.0], "ci95_low": [80.0, 5.0], "ci95_high": [95.0, 20.0]}}}
    t = tables.per_distance_table(res, "exp1")
    assert list(t.columns) == ["distance (cm)", "mean", "95 % CI low", "95 % CI high"] and t["mean"][0] == 90.12


CHAPTER_REPORTS = report.CHAPTERS


@pytest.mark.slow
def test_every_report_function_runs_on_a_small_run(robot_cache, monkeypatch):
    """Each chapter's report on a small full-length run (two seeds, a private cache): every fact is
    a number or text, every table has a caption, every figure is in the registry.

    ``tools/test.sh`` skips it (``REPLICATION_REPORTS_RUN_BY_BOOK=1``): the strict book build it runs
    calls every report function on the full run, and fails on an exception, an uncaptioned table
    (``book.table``), a figure outside the registry (``book.glue_figure``) or a numpy scalar on a
    page (the browser checks) -- the same assertions, at five minutes less of CI."""
    import os

    if os.environ.get("REPLICATION_REPORTS_RUN_BY_BOOK") == "1":
        pytest.skip("the strict book build beside this run calls every report function on the full run")
    from replication.publish.context import Context
    from replication.publish.reproduce import FIGURES

    from replication.publish.labelcheck import raw_names, table_problems

    monkeypatch.setenv("REPLICATION_CACHE", str(robot_cache))
    ctx = Context(n_seeds=2, cache_dir=robot_cache)
    for name in CHAPTER_REPORTS:
        page = getattr(report, name).page(ctx)
        assert page.facts or (name == "deviations" and page.tables), name  # deviations: tables only
        assert all(isinstance(v, (str, int, float)) for v in page.facts.values()), name
        assert all(getattr(t, "caption", "x").strip() for t in page.tables.values()), name
        assert set(page.figures) <= set(FIGURES), name
        # honest labels: percentages under "(%)", no raw id or config key outside code
        problems = [f"{k}: {p}" for k, t in page.tables.items() if hasattr(t, "frame") and not t.preview
                    for p in table_problems(t.frame, t.caption, literals=t.precision is not None)]
        problems += [f"text {k}: {raw_names(t.markdown)}" for k, t in page.tables.items()
                     if not hasattr(t, "frame") and raw_names(t.markdown)]
        problems += [f"fact {k}: {raw_names(v)}" for k, v in page.facts.items()
                     if isinstance(v, str) and raw_names(v)]
        assert not problems, f"{name}: " + "\n".join(problems)


def test_the_robot_chapters_shared_choices_come_from_the_deviations_registry():
    from replication.publish.report import robot

    ctx = _Ctx(ReplicationConfig())
    rows = robot.modelling_choices(ctx)
    shared = [c for c in deviations.CHOICES if c.status]
    assert {"Ball height", "Step length", "Reaching controller", "Walking"} <= {c.choice for c in shared}
    for c in shared:
        assert (f"{c.choice}: {c.default_text(ctx)}", c.paper, c.status) in rows
    assert len({r[0] for r in rows}) == len(rows), "a modelling choice listed twice"


def _claim_rows(evidence: bool):
    from replication.infants import claims_analysis as ca

    row = {"id": "s1_12m_more", "estimate": 20.0, "ci95": [5.0, 35.0], "p": 0.01, "p_values": {"difference": 0.01},
           "n": {"9m": 8, "12m": 8}, "exclusions": [], "rule": "r", "test": "t", "verdict": ca.REPLICATED}
    return [ca.label_verdict(row, "User-supplied data: lab.csv" if evidence else "Reconstructed — not the authors' data")]


@pytest.mark.parametrize("evidence", [False, True])
def test_the_statistics_claims_table_gives_verdicts_only_on_a_labs_data(evidence):
    """Reconstructed data: the column, its cells, the caption and the note say pipeline check, never
    a bare verdict; a lab's file: the rule's verdict, and no pipeline-check wording."""
    from replication.publish.report import statistics

    rows = _claim_rows(evidence)
    frame, caption = statistics.claims_table(rows, {"s1_12m_more": ("12-month-olds reach more", "P 3")},
                                               "User-supplied data: lab.csv")
    note = statistics.verdict_note(rows)
    shown = " ".join([caption, note, *map(str, frame.columns), *map(str, frame.iloc[0])])
    if evidence:
        assert "verdict" in frame.columns and frame["verdict"].iloc[0] == "replicated"
        assert "pipeline check" not in shown and "lab.csv" in caption
    else:
        assert "verdict" not in frame.columns
        cell = frame["pipeline check (what the rule gives)"].iloc[0]
        assert cell.startswith("pipeline check, not evidence") and "pipeline check, not evidence" in caption
        assert "no row is a verdict" in note


@pytest.mark.parametrize("evidence", [False, True])
def test_scorecard_infant_rows_keep_the_rule_outcome_as_a_pipeline_verdict(evidence):
    from replication.study import scorecard

    rows = _claim_rows(evidence)
    sc = scorecard.infant_rows(rows, {"s1_12m_more": ("12-month-olds reach more", "P 3")}, real=evidence)[0]
    assert sc["pipeline_verdict"] == "replicated"
    assert sc["verdict"] == ("replicated" if evidence else "untestable")
    assert (sc["value"] is None) is (not evidence)


def test_the_label_check_catches_fractions_under_percent_and_raw_names():
    import pandas as pd

    from replication.publish.labelcheck import raw_names, table_problems

    bad = pd.DataFrame({"Reach probability (%)": [0.917, 0.5], "steps chosen correctly (%)": [0.864, 0.2],
                        "group": ["walker_with_help", "non-walkers"], "flag": ["False", "yes"]})
    problems = " | ".join(table_problems(bad, "caption naming protocol.success_tolerance_cm"))
    for what in ("'Reach probability (%)'", "'steps chosen correctly (%)'", "walker_with_help", "'False'",
                 "protocol.success_tolerance_cm"):
        assert what in problems, what
    good = pd.DataFrame({"reach (%)": [91.7, 50.0], "MC SE (%)": [0.3, 0.7], "none (%)": [0.0, 0.0],
                         "group": ["walkers with help", "`walker_with_help` in the file"]})
    assert table_problems(good, "Study 1 at 30 cm (9-month-olds); data/infants/claims.json") == []
    assert raw_names("s1_12m_more and reach.hidden_units; `code_id`, study1_reconstructed_not_authors_data.csv, "
                     "Fig. 4a, e.g. a, ca1a8c6948d40063, non-walker") == ["reach.hidden_units", "s1_12m_more"]


#: A success tolerance typed as a literal: "< 1 cm", "<= 1 cm", "within 1 cm", "less than 1 cm", "(1 cm rule)",
#: "reward of a 1 cm reach".
TYPED_TOLERANCE = r"(<|<=|≤|within|than|of a) 1 cm|1 cm rule"


def _strings(path):
    """Every string constant of a module but its docstrings, the literal parts of its f-strings included."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef)) and n.body
            and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    return [n.value for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docs]


def test_no_report_types_the_success_tolerance_or_the_papers_border():
    """The chapters' tables and labels name the run's tolerance (``protocol.success_tolerance_cm``)
    and the paper's border (``replication.core.paper``) from where they are kept, never as typed text."""
    import re
    from pathlib import Path

    pkg = Path(report.__file__).resolve().parent.parent
    files = sorted((pkg / "report").glob("*.py")) + [pkg.parent / "study" / "sensitivity.py", pkg.parent / "study" / "scorecard.py", pkg / "sentences.py"]
    typed = [(f.name, s) for f in files for s in _strings(f)
             if re.search(TYPED_TOLERANCE, s) or re.search(r"(~|≈ ?|paper's )21 cm|near 21 cm", s)]
    assert typed == []


def test_a_variant_tolerance_is_the_one_every_report_table_names():
    """On a variant with ``protocol.success_tolerance_cm = 0.75`` the deviations table, the readings
    table and the claims' short labels name 0.75 cm; a "1 cm" left is the paper's own words (its
    column), the sideways jitter or the sweep of input units as wide as the reach outputs."""
    import re

    from replication.study import sensitivity

    cfg = override(ReplicationConfig(), **{"protocol.success_tolerance_cm": 0.75})
    t = deviations.deviations_table(_Ctx(cfg)).set_index("choice")
    assert t.loc["Decision rule", "default here"] == "max-Q > reward of a 0.75 cm reach"
    assert t.loc["Success tolerance", "default here"].startswith("< 0.75 cm")
    one_cm = [(ch, col) for ch, row in t.iterrows() for col, v in row.items() if re.search(r"(?<![\d.])1 cm", str(v))]
    assert {ch for ch, col in one_cm if col != "what the paper says"} == {"Ball's sideways position", "Input units"}

    labels = sensitivity.claim_labels(0.75)
    assert labels["exp2_walking_enabled"] == "walk+reach < 0.75 cm" and not any("1 cm" in v for v in labels.values())
    row = {"choice": "defaults", "value": "-", "overrides": {}, "verdicts": {c: "replicated" for c in labels},
           "exp1_border_true_cm": 22.0, "exp2_reach_percent": {"13": 90.0}, "walking_enabled_success_percent": [100.0],
           "walking_enabled_success_le_percent": [100.0], "walking_enabled_error_cm": [0.2],
           "steps_correct_percent": [100.0], "exp1_reach_percent": [90.0]}
    table = sensitivity.readings_table({"claims": list(labels), "claim_labels": labels, "rows": [row]}, tolerance_cm=0.75)
    headers = " | ".join(table.columns)
    assert "enabled success < 0.75 cm" in headers and "enabled success <= 0.75 cm" in headers
    assert not re.search(r"(?<![\d.])1 cm", headers)


def test_every_chapter_calls_the_report_module_named_after_it():
    """Each chapter's first cell calls ``report.<chapter>.page``, a module of that name with ``page(ctx)``."""
    import re
    from pathlib import Path

    book = Path(__file__).resolve().parent.parent / "book"
    calls = [(m.group(1), md.stem) for md in book.glob("*.md")
             for m in re.finditer(r"report\.(\w+)\.page\(book\.context\(\)\)", md.read_text(encoding="utf-8"))]
    assert len(calls) == len({c for c, _ in calls}), calls  # no module called by two pages
    assert dict(calls) == {c: c for c in report.CHAPTERS}
    assert all(callable(getattr(report, c).page) for c in report.CHAPTERS)


def test_the_border_table_lists_every_border_with_its_source():
    from replication.publish.report.tables import border_rows

    res = {"exp1": {"border_true_cm": {"mean": 22.7},
                    "border_at_resolution": {"low_true_cm": [21.3, 21.3, None], "high_true_cm": [23.4, 23.4, None],
                                             "unit_index": [4, 4, -1]}},
           "exp2_walking_blocked": {"border_true_cm": {"mean": 140.0}},
           "meta": {"config": {"coding": {"high_cm": 142.0}}, "body": {"success_border_cm": 22.84}},
           "success_tolerance_cm": 1.0}
    res["exp1"]["border_at_resolution"]["low_true_cm"][2] = float("nan")
    res["exp1"]["border_at_resolution"]["high_true_cm"][2] = float("nan")
    rows = list(border_rows(res, {"reach_border_cm": 21.9}, {"success_border_cm": 22.69}, 21.0, 42.0).values())
    values = [r["value (cm)"] for r in rows]
    assert values == ["≈ 21", 21.9, 22.69, 22.84, 22.7, "21.30–23.40", 140.0, "42"]
    assert "everything is reachable" in rows[6]["what it measures"]
    assert "claim, not a result" in rows[0]["source"] and "OPEN" in rows[7]["source"]


def test_each_page_reads_its_border_by_name_and_the_two_success_borders_are_told_apart():
    import re

    from replication.publish.report.tables import border_rows as borders

    res = {"exp1": {"border_true_cm": {"mean": 22.7},
                    "border_at_resolution": {"low_true_cm": [21.3], "high_true_cm": [23.4], "unit_index": [4]}},
           "exp2_walking_blocked": {"border_true_cm": {"mean": 30.0}},
           "meta": {"config": {"coding": {"high_cm": 142.0}}, "body": {"success_border_cm": 22.84}},
           "success_tolerance_cm": 1.0}
    b = borders(res, {"reach_border_cm": 21.9}, {"success_border_cm": 22.69}, 21.0, 42.0)
    assert b["arm_success"]["value (cm)"] == 22.69 and b["training_success"]["value (cm)"] == 22.84
    assert "kinematic" in b["arm_success"]["what it measures"]
    assert "measured reach commands" in b["training_success"]["what it measures"]
    assert b["arm_success"]["border"] != b["training_success"]["border"]
    # The success borders are named with the run's tolerance (a variant's 0.75 cm, not the paper's 1 cm).
    assert "(1 cm rule)" in b["arm_success"]["border"] and "within 1 cm" in b["training_success"]["what it measures"]
    b = borders({**res, "success_tolerance_cm": 0.75}, {"reach_border_cm": 21.9}, {"success_border_cm": 22.69}, 21.0, 42.0)
    assert [r for r in b.values() if re.search(r"(?<![\d.])1 cm", str(r))] == []
    assert "(0.75 cm rule)" in b["arm_success"]["border"] and "within 0.75 cm" in b["training_success"]["what it measures"]
    with pytest.raises(ValueError, match="success_tolerance_cm"):
        borders({k: v for k, v in res.items() if k != "success_tolerance_cm"}, {"reach_border_cm": 21.9},
                {"success_border_cm": 22.69}, 21.0, 42.0)


def test_a_border_no_seed_learned_is_shown_as_none_learned_not_a_crash():
    """Short or quick training may learn no border (null in the results file): the border figures
    say so instead of raising (the chapters failed in quick mode)."""
    from replication.publish.report.tables import NO_BORDER, border_rows as borders

    res = {"exp1": {"border_true_cm": {"mean": None},
                    "border_at_resolution": {"low_true_cm": [None], "high_true_cm": [None], "unit_index": [-1]}},
           "exp2_walking_blocked": {"border_true_cm": {"mean": None}},
           "meta": {"config": {"coding": {"high_cm": 142.0}}, "body": {"success_border_cm": 22.84}},
           "success_tolerance_cm": 1.0}
    b = borders(res, {"reach_border_cm": 21.9}, {"success_border_cm": 22.69}, 21.0, 42.0)
    assert b["exp1_true"]["value (cm)"] == NO_BORDER and b["exp2_blocked"]["value (cm)"] == NO_BORDER
    assert "everything is reachable" not in b["exp2_blocked"]["what it measures"]


def test_the_reports_read_a_results_fragment_through_the_view():
    """A report's table and sentence build from a fragment (absent keys None) read through the view,
    the same from the dictionary and from its view; a block the fragment lacks is no silent None."""
    from replication.publish import sentences

    frag = {"distances_cm": [13.0, 26.0],
            "exp1": {"reach_percent": {"mean": [90.123, 10.0], "ci95_low": [80.0, 5.0], "ci95_high": [95.0, 20.0]}},
            "presentations": {"hand_error_cm_reaching_for_ball": [[0.2, 0.4], [3.0, 5.0]],
                              "success_reaching_for_ball_percent": [100.0, 0.0]},
            "exp2_walking_enabled": {"reach_target_cm": {"mean": [14.0, 26.0]}, "reach_error_cm": {"mean": [0.7, 0.1]},
                                     "steps_chosen": {"mean": [0.0, 1.0]}},
            "meta": {"config": ReplicationConfig().to_dict()}}  # 62 units over 13-142 cm, reach commands 1 cm apart
    view = Results.from_dict(frag, partial=True)
    t = tables.per_distance_table(view, "exp1")
    assert t.equals(tables.per_distance_table(frag, "exp1")) and list(t["mean"]) == [90.12, 10.0]
    text = sentences.hand_error_sources_sentence(view)
    assert text == sentences.hand_error_sources_sentence(frag)
    assert "At 13 cm, where the robot does not walk" in text and "2.08 cm wide" in text
    with pytest.raises(AttributeError):
        tables.per_distance_table(view, "exp1_walking")  # a mistyped block
    with pytest.raises(ViewError):
        Results.from_dict({**frag, "exp1": {"reach_percents": {}}}, partial=True)  # a mistyped key



#: Where a "1 cm" on a page is not this run's success tolerance: the paper's own words (its claim,
#: a quoted sentence, "the paper's < 1 cm"), the sideways jitter of the ball, input units as wide
#: as the reach outputs, a bin width.
ONE_CM_ALLOWED = re.compile(r"what the paper says|paper's|claim|'the error of|sideways|jitter|lateral|"
                            r"input unit|cm units|bin", re.I)


@pytest.mark.slow
def test_every_chapters_tables_name_a_variant_tolerance(robot_cache, monkeypatch):
    """On a quick run of ``protocol.success_tolerance_cm = 0.75`` every chapter's tables, captions
    and facts (but the two infant chapters') name 0.75 cm where they name the tolerance: a "1 cm" is left only where it is not
    the tolerance (:data:`ONE_CM_ALLOWED`, the cell's row or column saying what it is)."""
    from replication.publish.context import Context

    monkeypatch.setenv("REPLICATION_CACHE", str(robot_cache))
    cfg = override(ReplicationConfig(), **{"protocol.success_tolerance_cm": 0.75})
    ctx = Context(quick=True, n_seeds=2, cache_dir=robot_cache, cfg=cfg)
    one_cm = re.compile(r"(?<![\d.])1(?:\.0)? cm")
    found, named = [], 0
    # The infant chapters' tables come from the infant data alone (and cost a minute to compute).
    for name in [c for c in CHAPTER_REPORTS if c not in ("statistics", "infants")]:
        page = getattr(report, name).page(ctx)
        for key, t in page.tables.items():
            texts = [("caption", getattr(t, "caption", "") or "")]
            if hasattr(t, "frame"):
                frame = t.frame.reset_index()
                texts += [(f"column {c}", str(c)) for c in frame.columns]
                texts += [(f"{row.iloc[0]} / {c}", f"{row.iloc[0]} {c}: {v}") for _, row in frame.iterrows()
                          for c, v in row.items()]
            else:
                texts.append(("text", t.markdown))
            for where, s in texts:
                named += "0.75 cm" in s
                if one_cm.search(s) and not ONE_CM_ALLOWED.search(s):
                    found.append(f"{name}.{key} {where}: {s[:120]}")
        for key, v in page.facts.items():
            if isinstance(v, str):
                named += "0.75 cm" in v
                if one_cm.search(v) and not ONE_CM_ALLOWED.search(v):
                    found.append(f"{name} fact {key}: {v[:120]}")
    assert named > 0, "no table or fact names the variant's 0.75 cm tolerance"
    assert found == [], "\n".join(found)
