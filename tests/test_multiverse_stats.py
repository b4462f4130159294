"""The multiverse's summary statistics (:mod:`replication.study.multiverse.stats`) on small tables
whose answers are known by hand or by an independent implementation."""
import math
from statistics import NormalDist

import pytest

from replication.study.multiverse import stats

DECL = {"choices": [{"field": "a", "retained": [1, 2]}, {"field": "fixed", "retained": [0]},
                    {"field": "b", "retained": ["x", "y", "z"]}]}


def _row(choices, **verdicts):
    return {"choices": choices, "verdicts": {c: verdicts.get(c, "not replicated") for c in stats.CLAIMS}}


def test_wilson_interval_matches_statsmodels_and_its_edges():
    from statsmodels.stats.proportion import proportion_confint

    for k, n in ((0, 10), (1, 10), (5, 10), (9, 10), (10, 10), (37, 120)):
        lo, hi = proportion_confint(k, n, alpha=0.05, method="wilson")
        assert stats.wilson(k, n) == pytest.approx([lo, hi], abs=1e-12), (k, n)
    assert stats.wilson(0, 7)[0] == 0.0 and stats.wilson(7, 7)[1] == 1.0
    assert stats.wilson(0, 0) == [None, None]


def test_shares_count_each_verdict_and_omit_an_absent_untestable():
    table = [_row({}, border="replicated"), _row({}, border="replicated"), _row({}, border="partially"),
             _row({})]
    s = stats.shares(table, "border")
    assert s["readings"] == 4
    by = s["by_verdict"]
    assert {o: by[o]["count"] for o in by} == {"replicated": 2, "partially": 1, "not replicated": 1}
    assert by["replicated"]["share"] == 0.5 and by["replicated"]["mc_se"] == pytest.approx(0.25)
    none = stats.shares([_row({})], "border")["by_verdict"]  # a verdict no reading got is still listed
    assert none["replicated"] == {"share": 0.0, "count": 0, "ci95": stats.wilson(0, 1), "mc_se": 0.0}
    table.append(_row({}, border="untestable"))
    assert stats.shares(table, "border")["by_verdict"]["untestable"]["count"] == 1


def test_per_value_and_paper_world_select_by_the_sampled_choices():
    every = {c: "replicated" for c in stats.CLAIMS}
    table = [_row({"a": 1, "b": "x"}, **every), _row({"a": 1, "b": "y"}, **every),
             _row({"a": 2, "b": "z"}, border="replicated"), _row({"a": 2, "b": "x"})]
    pv = stats.per_value(DECL, table, "exp1_pattern")
    assert [(r["choice"], r["value"]) for r in pv] == [("a", 1), ("a", 2), ("b", "x"), ("b", "y"), ("b", "z")]
    assert [r["replicated_share"] for r in pv] == [1.0, 0.0, 0.5, 1.0, 0.0]
    pw = stats.paper_world(DECL, table)
    assert pw["readings"] == 2 and pw["share"] == 0.5
    assert pw["at_least"][str(len(stats.CLAIMS))] == 2 and pw["at_least"]["1"] == 3
    assert pw["enrichment"] == []  # fewer than MIN_WORLD_READINGS readings: not shown


def test_stability_flags_a_first_half_unlike_the_whole_and_passes_a_repeated_one():
    half = [_row({}, border="replicated")] * 20 + [_row({})] * 20
    steady = stats.stability(half + half)
    assert steady["all_within"] and steady["shares"]["border: replicated"]["difference"] == 0.0
    drift = stats.stability([_row({}, border="replicated")] * 40 + [_row({})] * 40)
    cell = drift["shares"]["border: replicated"]
    assert (cell["half"], cell["all"]) == (1.0, 0.5) and not cell["within"] and not drift["all_within"]
    # two-sided 5 %, Bonferroni over 6 claims x 3 verdicts
    assert drift["z"] == pytest.approx(NormalDist().inv_cdf(1 - 0.025 / 18), rel=1e-9)


def test_uniformity_counts_each_value_and_tests_them():
    even = [{"a": a, "b": b} for a in (1, 2) for b in ("x", "y", "z")] * 5
    u = stats.uniformity(DECL, even)
    assert u["a"]["counts"] == [15, 15] and u["b"]["counts"] == [10, 10, 10]
    assert u["a"]["p"] == 1.0 and u["b"]["p"] == 1.0
    lopsided = [{"a": 1, "b": "x"}] * 30 + [{"a": 2, "b": "y"}] * 2
    assert stats.uniformity(DECL, lopsided)["a"]["p"] < 1e-5
    assert set(stats.uniformity(DECL, even)) == {"a", "b"}  # a one-value choice is not sampled
    assert math.isclose(sum(u["b"]["counts"]), len(even))
