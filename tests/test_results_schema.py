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


def test_no_module_is_much_over_300_lines_without_a_reason():
    import inspect

    for name in _modules():
        mod = importlib.import_module(name)
        src = inspect.getsource(mod)
        if src.count("\n") > 330:
            assert "over 300 lines" in (mod.__doc__ or ""), f"{name}: {src.count(chr(10))} lines"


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
