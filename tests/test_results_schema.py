"""The results contract: every results file the suite makes validates; a wrong key fails; every
module imports alone (no import cycles hidden by late imports)."""
import copy
import importlib
import json
import pkgutil
import subprocess
import sys

import pytest

import replication
from replication.study import results

@pytest.fixture(scope="module")
def res(tiny_run):
    return copy.deepcopy(tiny_run)  # the session's short run (conftest), this module's own copy


def test_results_validate_and_a_wrong_key_fails(res, tmp_path):
    results.validate(res)
    bad = copy.deepcopy(res)
    bad["exp1"]["border_cm"] = bad["exp1"].pop("border_estimate_cm")  # the old name
    with pytest.raises(results.ResultsError, match="exp1"):
        results.validate(bad)
    bad = copy.deepcopy(res)
    bad["exp2_walking_enabled"]["success_percent"]["mean"] = None
    bad["exp2_walking_enabled"]["success_percent"].pop("ci95_low")
    with pytest.raises(results.ResultsError, match="success_percent"):
        results.validate(bad)
    p = tmp_path / "results.json"
    p.write_text(json.dumps(res))
    assert results.load_results(p)["schema"] == results.SCHEMA_ID
    p.write_text("{")
    with pytest.raises(results.ResultsError, match=str(p)):
        results.load_results(p)


def test_key_table_documents_every_top_level_key(res):
    keys = {r["key"] for r in results.key_table()}
    assert set(res) <= keys and "exp2_walking_enabled.best_hand_error_cm" in keys
    assert all(r["description"] for r in results.key_table())


def _modules():
    return sorted(m.name for m in pkgutil.walk_packages(replication.__path__, "replication."))


@pytest.mark.slow
@pytest.mark.parametrize("name", _modules())
def test_every_module_imports_alone(name):
    r = subprocess.run([sys.executable, "-c", f"import {name}"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


# Modules allowed to run past LONG_LINES, each with its reason.  A listed module that is no longer
# long, or no longer exists, fails (the list cannot rot).
LONG_LINES = 330
LONG_MODULES = {
    "replication.core.config": "one table of about 55 documented fields with their checks",
    "replication.infants.claims_analysis": "one function per pre-declared claim, with the size guard",
    "replication.infants.inference": "each test keeps its exact, Monte-Carlo and by-pattern paths",
    "replication.model.bodies": "both bodies answer the same questions, with the measured table's "
                                "validation and the per-step lookups",
    "replication.model.kernel": "one compiled unit: the helpers are inlined into run_rows's loop",
    "replication.publish.sentences": "the reader's names of every open choice beside the summary",
    "replication.robot.body": "the published NAO tables beside the body built from them",
    "replication.study.presentations": "the walking-enabled test's two margins recompute its commands",
    "replication.study.scorecard": "each of the seven rules keeps its reason and role lookup",
    "replication.study.views.results": "one frozen dataclass per block of the schema, each field documented",
}
MAX_DOC_LINES = 15
# Module docstrings allowed over MAX_DOC_LINES (none; a listed module that is short again fails).
LONG_DOCSTRINGS: set[str] = set()


def _lines(name):
    import inspect

    return inspect.getsource(importlib.import_module(name)).count("\n")


def test_a_module_over_330_lines_is_listed_with_its_reason_and_a_listed_one_is_long():
    names = set(_modules())
    long = {n for n in names if _lines(n) > LONG_LINES}
    unlisted = long - set(LONG_MODULES)
    assert not unlisted, f"long and not listed: {sorted(unlisted)}"
    stale = set(LONG_MODULES) - long
    assert not stale, f"listed but no longer over {LONG_LINES} lines (or gone): {sorted(stale)}"


def _doc_lines(name):
    return len((importlib.import_module(name).__doc__ or "").strip().splitlines())


def test_every_module_docstring_is_at_most_15_lines():
    names = set(_modules())
    long = {n for n in names if _doc_lines(n) > MAX_DOC_LINES}
    assert not long - LONG_DOCSTRINGS, f"docstrings over {MAX_DOC_LINES} lines: {sorted(long - LONG_DOCSTRINGS)}"
    assert not (LONG_DOCSTRINGS & names) - long, f"short again, unlist: {sorted((LONG_DOCSTRINGS & names) - long)}"


def test_figures_text_is_at_least_9_pt_at_the_displayed_size(res):
    """The book's content column is ~7.7 in wide (740 px at 96 dpi): a wider figure is scaled down."""
    import matplotlib.text

    from replication.publish import figures

    table = {"claims": ["border"], "claim_labels": {"border": "border"},
             "rows": [{"choice": "defaults", "value": "-", "verdicts": {"border": "replicated"}}]}
    from replication.publish import explorer

    row = {"exp1_reach_percent": [90.0, 80.0, 70.0, 60.0, 10.0],
           "exp2_reach_percent": {"13": 90.0, "15": 85.0, "21": 90.0, "23": 90.0, "26": 90.0}}
    for fig in (figures.fig_reward_readings(), figures.fig_learning_curves(res), figures.fig4b(res),
                figures.fig_walking_enabled(res), figures.fig_sensitivity(table),
                explorer.panels(dict(row), row)):
        scale = min(1.0, 7.7 / fig.get_figwidth())
        sizes = [t.get_fontsize() for t in fig.findobj(matplotlib.text.Text) if t.get_text().strip()]
        assert sizes and min(sizes) * scale >= figures.MIN_FONT_PT, (fig.get_suptitle(), min(sizes), scale)
        assert fig.get_figwidth() <= 8.0


@pytest.mark.slow  # ~2 s: the fast loop stays within its minute; CI runs it
def test_the_explorer_has_a_select_box_per_choice_and_a_view_per_row():
    from replication.publish import explorer

    def row(choice, value, verdict, exp1):
        return {"choice": choice, "value": value, "verdicts": {"border": verdict, "exp1_pattern": "partially"},
                "exp1_border_true_cm": 22.0, "exp1_reach_percent": exp1,
                "exp2_reach_percent": {"13": 90.0, "23": 50.0}}

    table = {"claims": ["border", "exp1_pattern"], "claim_labels": {"border": "border", "exp1_pattern": "pattern"},
             "rows": [row("defaults", "-", "replicated", [90.0, 10.0]),
                      row("step length (cm)", "3.0", "replicated", [90.0, 20.0]),
                      row("step length (cm)", "5.0", "not replicated", [90.0, 30.0]),
                      row("decision rule", "softmax", "replicated", [80.0, 10.0])]}
    data = explorer.explorer_data(table)
    assert data["choices"] == {"step length (cm)": ["3.0", "5.0"], "decision rule": ["softmax"]}
    assert set(data["views"]) == {"defaults", "step length (cm) = 3.0", "step length (cm) = 5.0",
                                  "decision rule = softmax"}
    moved = data["views"]["step length (cm) = 5.0"]["verdicts"]
    assert moved[0] == {"claim": "border", "verdict": "not replicated", "moved": True}
    assert not moved[1]["moved"]
    assert all(v["image"].startswith("data:image/png;base64,") for v in data["views"].values())
    page = explorer.explorer_html(table)
    assert page.count("<select") == 2 and "</script>" in page and "http" not in page.split("<script>")[1]
