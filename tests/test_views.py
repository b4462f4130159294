"""The typed results view: it reads every key of a real results file and gives it back unchanged,
its keys are the schema's (a key the schema grows and the view ignores fails here, as does one the
view reads and the schema lacks), it is read-only, and summaries are taken at a distance by value."""
import dataclasses
import json

import numpy as np
import pytest

from replication.study import results, views



@pytest.fixture(scope="module")
def golden_dir():
    from pathlib import Path

    return Path(__file__).resolve().parent / "data" / "views_golden"


@pytest.fixture(scope="module")
def path(tmp_path_factory, tiny_run):
    """A real results file: the pipeline's (the session's short run), written and read back as the
    command line does."""
    p = tmp_path_factory.mktemp("r") / "results.json"
    p.write_text(json.dumps(tiny_run, indent=2, sort_keys=True, allow_nan=False))
    return p


def _schema_keys(node=None, defs=None, prefix="") -> dict:
    """Every key of the schema, dotted, with whether it is required (summaries: their four keys)."""
    if node is None:
        s = results.schema()
        return _schema_keys(s, s["$defs"])
    out = {}
    required = set(node.get("required", ()))
    for k, sub in node.get("properties", {}).items():
        path = prefix + k
        out[path] = k in required
        if "$ref" in sub:
            ref = defs[sub["$ref"].rsplit("/", 1)[1]]
            out.update({f"{path}.{kk}": kk in ref["required"] for kk in ref["properties"]})
        else:
            out.update(_schema_keys(sub, defs, path + "."))
    return out


def test_the_view_round_trips_every_key_of_a_real_results_file(path):
    raw = results.load_results(path)
    view = views.load(path)
    assert json.dumps(view.to_dict(), sort_keys=True) == json.dumps(raw, sort_keys=True)
    assert json.loads(view.config.to_json()) == raw["meta"]["config"]  # the config, typed, is the one recorded


def test_the_views_keys_are_the_schemas_keys():
    assert views.key_paths(views.Results) == _schema_keys()


def test_a_key_the_view_does_not_read_or_a_missing_one_is_an_error_naming_it(path):
    raw = results.load_results(path)
    grown = json.loads(json.dumps(raw))
    grown["exp1"]["border_new_cm"] = 1.0
    with pytest.raises(views.ViewError, match="exp1.border_new_cm"):
        views.Results.from_dict(grown)
    short = json.loads(json.dumps(raw))
    del short["exp2_walking_enabled"]["margin"]["rule_percent"]
    with pytest.raises(views.ViewError, match="exp2_walking_enabled.margin.rule_percent: missing"):
        views.Results.from_dict(short)
    fragment = views.as_results({"distances_cm": [13.0, 26.0], "exp1": {"reach_percent": {"mean": [90.0, None]}}})
    assert fragment.partial and fragment.meta is None and np.isnan(fragment.exp1.reach_percent.at(26).mean)


def test_summaries_are_taken_at_a_distance_by_value(path):
    raw = results.load_results(path)
    res = views.Results.from_dict(raw)
    d = res.distances_cm[3]
    at = res.exp1.reach_percent.at(d)
    assert float(at.mean) == raw["exp1"]["reach_percent"]["mean"][3]
    assert [float(x) for x in at.ci] == [raw["exp1"]["reach_percent"][k][3] for k in ("ci95_low", "ci95_high")]
    assert at.per_seed.tolist() == [s[3] for s in raw["exp1"]["reach_percent"]["per_seed"]]
    assert res.at(d).role == res.roles[3] and res.at(d).exp2_blocked_reach_percent.mean == \
        res.exp2_walking_blocked.reach_percent.mean[3]
    assert res.at(d).steps_needed == int(raw["exp2_walking_enabled"]["steps_needed"][3])
    assert res.distances_with_role("far") == tuple(x for x, r in zip(raw["distances_cm"], raw["distance_roles"])
                                                   if r == "far")
    with pytest.raises(views.ViewError, match="no test distance 99 cm"):
        res.exp1.reach_percent.at(99.0)
    with pytest.raises(views.ViewError, match="not per distance"):
        res.exp1.border_true_cm.at(d)


def test_the_view_is_read_only(path):
    res = views.load(path)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.reach_threshold = 0.0
    with pytest.raises(ValueError, match="read-only"):
        res.exp1.reach_percent.mean[0] = 0.0


def test_a_mistyped_name_is_an_error_naming_the_views_fields(path):
    """A reader that mistypes a key fails with :class:`views.NoSuchField` (a ``ViewError``) listing
    the fields, at every level of the view; ``getattr`` with a default and ``hasattr`` still work."""
    res = views.load(path)
    with pytest.raises(views.ViewError, match=r"Results has no field 'exp1_reach'.*exp1, exp2_walking_blocked"):
        res.exp1_reach
    with pytest.raises(views.NoSuchField, match=r"Condition has no field 'border'.*border_true_cm"):
        res.exp1.border
    with pytest.raises(views.NoSuchField, match=r"Summary has no field 'mean_'"):
        res.exp1.reach_percent.mean_
    with pytest.raises(views.NoSuchField, match=r"AtDistance has no field"):
        res.at(float(res.distances_cm[0])).reach
    assert getattr(res, "nope", "default") == "default" and not hasattr(res.exp1, "nope")
    assert hasattr(res, "exp1") and res.exp1 is res.exp1


def test_the_sensitivity_rows_view_reads_every_headline_number(path):
    from replication.study.sensitivity import headline

    row_fields = {f.name for f in dataclasses.fields(views.SensitivityRow)}
    assert set(headline(views.load(path))) == row_fields - {"choice", "value", "overrides", "verdicts"}
    with pytest.raises(views.ViewError, match="rows\\[\\].extra"):
        views.as_table({"claims": [], "rows": [{"choice": "defaults", "extra": 1}]})


@pytest.mark.parametrize("entry", ["view", "dictionary"])
def test_the_readers_give_what_the_dictionary_code_gave_before_the_view(golden_dir, entry):
    """The scorecard rows, the headline and the variant row of a results file, read through the
    view, equal what the dictionary-reading code of commit d8f85ec (before ``views``) computed from
    the same file (``tests/data/views_golden``: both files written then).  This can fail: a view
    field read from the wrong key (a swapped interval, a wrong condition) changes a row.  Each reader
    is given the view and, as the book's callers may, the results dictionary: both entry points are
    compared with the old code's outputs, not with each other."""
    import json

    from replication.study import scorecard, sensitivity

    golden = json.loads((golden_dir / "golden.json").read_text())

    def plain(o):
        return json.loads(json.dumps(o, default=lambda x: x.tolist() if hasattr(x, "tolist") else str(x)))

    path = golden_dir / "results.json"
    view = views.load(path) if entry == "view" else results.load_results(path)
    rows = plain(scorecard.scorecard(view))
    # The border rule changed after the golden was written (it compares with this body's measured
    # border, the 21 cm as the printed reading: CHANGELOG, rule history); its own table-driven tests
    # cover it. Its printed reading is the old rule, and must give the golden's verdict.
    assert [r["id"] for r in rows] == [r["id"] for r in golden["scorecard"]]
    old_border = next(r for r in golden["scorecard"] if r["id"] == "border")
    assert scorecard.border_claim(view, reference="printed")["verdict"] == old_border["verdict"]
    assert [r for r in rows if r["id"] != "border"] == [r for r in golden["scorecard"] if r["id"] != "border"]
    assert plain(sensitivity.headline(view)) == golden["headline"]
    assert plain(sensitivity.variant_row(view)) == golden["variant_row"]


def test_a_figure_drawn_from_the_dictionary_plots_the_dictionarys_numbers(path):
    """A figure given the results dictionary plots that dictionary's numbers (read here by key,
    without the view), and draws the same picture from the view."""
    from replication.publish import figures
    from replication.publish.reproduce import render_png

    raw, view = results.load_results(path), views.load(path)
    fig = figures.fig4b(raw)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    expected = {"Exp. 1: before walking": raw["exp1"]["reach_percent"]["mean"],
                "Exp. 2: after walking, walking blocked": raw["exp2_walking_blocked"]["reach_percent"]["mean"],
                "Exp. 2, one 10-trial run": raw["exp2_walking_blocked"]["single_run_percent"]}
    for label, y in expected.items():
        assert list(lines[label].get_xdata()) == raw["distances_cm"], label
        assert list(lines[label].get_ydata()) == y, label
    assert render_png(fig) == render_png(figures.fig4b(view))
