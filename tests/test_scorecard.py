"""Every verdict rule, table-driven: each branch and its boundaries (replicated / partially /
not replicated / untestable)."""
import pytest

from replication import scorecard as sc

D = [13.0, 15.0, 21.0, 23.0, 26.0]


def _summ(mean, lo=None, hi=None):
    mean = list(map(float, mean))
    return {"mean": mean, "ci95_low": lo if lo is not None else [m - 5 for m in mean],
            "ci95_high": hi if hi is not None else [m + 5 for m in mean], "per_seed": [mean]}


def _res(e1=(90, 90, 90, 10, 10), e2=(90, 90, 90, 90, 90), e2_lo=None, e1_hi=None, border_lo=None,
         border_hi=None, success=(100,) * 5, bound=(0.5,) * 5, border_curve=None, steps=None):
    border_lo = [20.0] * 10 if border_lo is None else border_lo
    border_hi = [b + 2.0 for b in border_lo] if border_hi is None else border_hi
    steps = steps or [250 * i for i in range(1, 41)] + [12_000 + 2_000 * i for i in range(20)]
    curve = border_curve or [22.0] * len(steps)
    return {"distances_cm": D, "success_tolerance_cm": 1.0,
            "exp1": {"reach_percent": _summ(e1, hi=e1_hi),
                     "border_at_resolution": {"unit_index": [4] * len(border_lo), "low_true_cm": border_lo,
                                              "high_true_cm": border_hi}},
            "exp2_walking_blocked": {"reach_percent": _summ(e2, lo=e2_lo)},
            "exp2_walking_enabled": {"success_percent": _summ(success), "resolution_bound_cm": list(bound)},
            "training": {"exp1_border_steps": steps, "exp1_border_cm": _summ(curve)}}


@pytest.mark.parametrize("lows,verdict", [
    ([20.0] * 10, sc.REPLICATED),                      # overlaps 21 +- 2.08 everywhere
    ([20.0] * 8 + [30.0] * 2, sc.REPLICATED),          # 80 %: boundary of "most"
    ([20.0] * 7 + [30.0] * 3, sc.PARTIAL),             # 70 %
    ([20.0] * 5 + [30.0] * 5, sc.PARTIAL),             # 50 %: boundary of "half"
    ([20.0] * 4 + [30.0] * 6, sc.NOT),
    ([23.09] * 10, sc.NOT),                            # unit starts just past 21 + 2.08
    ([23.07] * 10, sc.REPLICATED),                     # ... and just inside
])
def test_border_rule(lows, verdict):
    assert sc.border_claim(_res(border_lo=lows))["verdict"] == verdict


@pytest.mark.parametrize("e1,verdict", [
    ((90, 90, 90, 10, 10), sc.REPLICATED), ((70, 70, 90, 30, 30), sc.REPLICATED),
    ((69.9, 90, 90, 10, 10), sc.PARTIAL), ((90, 90, 90, 30.1, 10), sc.PARTIAL),
    ((50, 50, 50, 50, 50), sc.NOT),
])
def test_exp1_pattern_rule(e1, verdict):
    assert sc.exp1_pattern_claim(_res(e1=e1))["verdict"] == verdict


@pytest.mark.parametrize("infant,verdict", [
    (None, sc.UNTESTABLE), ([90, 90, 90, 10, 10], sc.REPLICATED), ([70, 90, 90, 10, 10], sc.REPLICATED),
    ([69, 90, 90, 10, 10], sc.PARTIAL), ([55, 90, 90, 10, 10], sc.PARTIAL), ([54, 90, 90, 10, 10], sc.NOT),
])
def test_infant_match_rule_can_fail_on_real_data(infant, verdict):
    assert sc.exp1_infant_match_claim(_res(), infant)["verdict"] == verdict
    with pytest.raises(ValueError, match="match them by order"):
        sc.exp1_infant_match_claim(_res(), [1, 2, 3])


@pytest.mark.parametrize("kw,verdict", [
    ({}, sc.REPLICATED),
    ({"e2": (90, 90, 90, 90, 40), "e2_lo": [85, 85, 85, 85, 35]}, sc.PARTIAL),
    ({"e2": (90, 90, 90, 60, 60), "e2_lo": [85, 85, 85, 50, 51]}, sc.PARTIAL),   # 50 is not clear of 50
    ({"e2": (90, 90, 90, 60, 60), "e2_lo": [85, 85, 85, 49, 49]}, sc.NOT),       # raised, not reachable
    ({"e1": (90, 90, 90, 45, 45), "e1_hi": [95, 95, 95, 50, 49]}, sc.PARTIAL),   # Exp. 1 not clearly below
    ({"e2": (90, 90, 90, 10, 10)}, sc.NOT),
])
def test_became_reachable_rule(kw, verdict):
    assert sc.became_reachable_claim(_res(**kw))["verdict"] == verdict


@pytest.mark.parametrize("kw,verdict", [
    ({}, sc.REPLICATED),
    ({"e2": (90, 90, 31, 90, 90), "e2_lo": [85, 85, 26, 85, 85]}, sc.NOT),      # 21 cm given up
    ({"e2": (90, 90, 52, 90, 90), "e2_lo": [85, 85, 45, 85, 85]}, sc.PARTIAL),  # above, CI touches 50
    ({"e1": (10, 10, 10, 10, 10)}, sc.NOT),                                      # nothing reached before
])
def test_near_space_kept_rule(kw, verdict):
    assert sc.near_space_kept_claim(_res(**kw))["verdict"] == verdict


@pytest.mark.parametrize("success,bound,verdict", [
    ((100,) * 5, (0.5,) * 5, sc.REPLICATED),
    ((95,) * 5, (0.5,) * 5, sc.REPLICATED),                         # boundary of "all cases"
    ((0, 0, 100, 100, 100), (1.2, 1.4, 0.5, 0.6, 0.7), sc.PARTIAL),  # fails only where impossible
    ((0, 0, 100, 0, 100), (1.2, 1.4, 0.5, 0.6, 0.7), sc.NOT),        # fails where possible
    ((0,) * 5, (2.0,) * 5, sc.NOT),                                  # nowhere possible
    ((94.9, 100, 100, 100, 100), (0.5,) * 5, sc.NOT),
])
def test_walking_enabled_rule(success, bound, verdict):
    assert sc.walking_enabled_claim(_res(success=success, bound=bound))["verdict"] == verdict


def _curve_settling_at(steps, t):
    return [40.0 if s < t else 22.0 for s in steps]


@pytest.mark.parametrize("settle,verdict", [(30_000, sc.REPLICATED), (25_000, sc.REPLICATED),
                                            (24_000, sc.PARTIAL), (2_000, sc.PARTIAL)])
def test_training_length_rule(settle, verdict):
    steps = [250 * i for i in range(1, 41)] + [12_000 + 2_000 * i for i in range(20)]
    r = _res(steps=steps, border_curve=_curve_settling_at(steps, settle))
    assert sc.training_length_claim(r)["verdict"] == verdict


def test_training_length_never_settles():
    steps = [1000 * i for i in range(1, 51)]
    curve = [22.0 + (10.0 if i % 2 else 0.0) for i in range(50)]
    assert sc.training_length_claim(_res(steps=steps, border_curve=curve))["verdict"] == sc.NOT


def test_rows_carry_id_claim_value_ci_verdict_rule():
    rows = sc.scorecard(_res())
    assert [r["id"] for r in rows] == list(sc.CLAIMS)
    for r in rows:
        assert set(r) >= {"id", "claim", "value", "ci95", "verdict", "rule"}
        assert r["verdict"] in sc.VERDICTS


def test_sensitivity_helpers_are_rules_with_both_branches():
    from replication import sensitivity

    table = {"claims": ["border"], "rows": [{"choice": "defaults", "value": "-", "verdicts": {"border": "replicated"}},
                                            {"choice": "H", "value": 5, "verdicts": {"border": "replicated"}},
                                            {"choice": "H", "value": 50, "verdicts": {"border": "partially"}}]}
    assert sensitivity.moved_verdicts(table) == {"border": [("H", 50, "partially")]}
    hit = lambda h: {"training": {"exp2_walk_hit": {"mean": [0.2, h]}}}  # noqa: E731
    assert sensitivity.walk_net_learns(hit(0.51)) and not sensitivity.walk_net_learns(hit(0.5))


def test_the_border_table_lists_every_border_with_its_source():
    from replication.protocol import border_table

    res = {"exp1": {"border_true_cm": {"mean": 22.7},
                    "border_at_resolution": {"low_true_cm": [21.3, 21.3, None], "high_true_cm": [23.4, 23.4, None],
                                             "unit_index": [4, 4, -1]}},
           "exp2_walking_blocked": {"border_true_cm": {"mean": 140.0}},
           "meta": {"config": {"coding": {"high_cm": 142.0}}}}
    res["exp1"]["border_at_resolution"]["low_true_cm"][2] = float("nan")
    res["exp1"]["border_at_resolution"]["high_true_cm"][2] = float("nan")
    rows = border_table(res, {"reach_border_cm": 21.9}, {"success_border_cm": 22.69}, 21.0, 42.0)
    values = [r["value (cm)"] for r in rows]
    assert values == ["≈ 21", 21.9, 22.69, 22.7, "21.30–23.40", 140.0, "42"]
    assert "everything is reachable" in rows[5]["what it measures"]
    assert "claim, not a result" in rows[0]["source"] and "OPEN" in rows[6]["source"]
