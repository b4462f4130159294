"""Every verdict rule, table-driven: each branch and its boundaries (replicated / partially /
not replicated / untestable), the roles that find the distances, and the reach-rate intervals."""
import re

import numpy as np
import pytest

from replication.study import results as rs
from replication.core import roles
from replication.study import scorecard as sc

D = [13.0, 15.0, 21.0, 23.0, 26.0]
CODING = {"low_cm": 13.0, "high_cm": 142.0, "n_units": 62, "out_of_range": "edge"}  # unit 2.0806 cm
STEPS = [250 * i for i in range(1, 41)] + [12_000 + 2_000 * i for i in range(20)]  # as the runs record


def _summ(mean, lo=None, hi=None):
    mean = list(map(float, mean))
    return {"mean": mean, "ci95_low": lo if lo is not None else [m - 5 for m in mean],
            "ci95_high": hi if hi is not None else [m + 5 for m in mean], "per_seed": [mean]}


def _res(e1=(90, 90, 90, 10, 10), e2=(90, 90, 90, 90, 90), e2_lo=None, e1_hi=None, border_lo=None,
         border_hi=None, success=(100,) * 5, bound=(0.5,) * 5, curves=None, steps=None, d=D, coding=CODING,
         scale=1.0, body_border=21.0):
    border_lo = [20.0] * 10 if border_lo is None else border_lo
    border_hi = [b + 2.0 for b in border_lo] if border_hi is None else border_hi
    steps = steps or STEPS
    curves = curves or [[22.0] * len(steps)] * 3
    return {"distances_cm": list(map(float, d)), "distance_roles": roles.distance_roles(d),
            "success_tolerance_cm": 1.0, "estimate_scale": scale, "meta": {"config": {"coding": coding}},
            "distance_anchor": {"anchor": "printed", "printed_cm": list(map(float, d)),
                                "success_border_cm": body_border},
            "exp1": {"reach_percent": _summ(e1, hi=e1_hi),
                     "border_at_resolution": {"unit_index": [4] * len(border_lo), "low_true_cm": border_lo,
                                              "high_true_cm": border_hi}},
            "exp2_walking_blocked": {"reach_percent": _summ(e2, lo=e2_lo)},
            "exp2_walking_enabled": {"success_percent": _summ(success), "resolution_bound_cm": list(bound)},
            "training": {"exp1_border_steps": steps,
                         "exp1_border_cm": {"per_seed": curves, "mean": None, "ci95_low": None, "ci95_high": None}}}


# --- roles ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("d,border,expect", [
    (roles.PAPER_DISTANCES_CM, 21.0, ["near", "near", "border", "far", "far"]),  # the paper's design
    ([22.7 - 8, 22.7 - 6, 22.7, 22.7 + 2, 22.7 + 5], 22.7, ["near", "near", "border", "far", "far"]),
    ([13, 21], 21.0, ["near", "border"]),
    ([19, 20.95, 21.05, 40], 21.0, ["near", "border", "border", "far"]),  # border to 1 mm
])
def test_roles_come_from_the_offset_to_the_border_distance(d, border, expect):
    assert roles.distance_roles(d, border) == expect


def test_results_carry_the_design_roles_of_the_runs_protocol():
    from replication.core.config import ReplicationConfig, override

    assert roles.design_distance_roles(ReplicationConfig()) == ["near", "near", "border", "far", "far"]
    moved = override(ReplicationConfig(), **{"protocol.distances_cm": (14.7, 16.7, 22.7, 24.7, 27.7)})
    assert roles.design_distance_roles(moved, border_cm=22.7) == ["near", "near", "border", "far", "far"]
    assert roles.design_distance_roles(moved)[2] == "far"  # read in the paper's frame, 22.7 cm is past 21


def test_rules_read_the_results_roles_and_fall_back_to_the_paper_frame():
    r = _res(d=[30, 40, 50, 60, 70])  # all "far" in the paper's frame ...
    assert sc.exp1_pattern_claim(r)["verdict"] == sc.UNTESTABLE
    r["distance_roles"] = ["near", "near", "border", "far", "far"]  # ... unless the results say otherwise
    assert sc.exp1_pattern_claim(r)["verdict"] == sc.REPLICATED
    r["distance_roles"] = ["near"]  # a list that does not fit the distances is not trusted
    assert sc.roles(r) == ["far"] * 5


def test_a_protocol_without_a_role_is_untestable_never_a_traceback():
    r = _res(d=[13, 21], e1=(90, 90), e2=(90, 90), success=(100, 100), bound=(0.5, 0.5))
    v = sc.verdicts(r)
    assert v["exp1_pattern"] == v["exp2_became_reachable"] == sc.UNTESTABLE
    assert v["exp2_near_space_kept"] == sc.REPLICATED and v["exp2_walking_enabled"] == sc.REPLICATED
    assert "untestable under this protocol" in sc.exp1_pattern_claim(r)["rule"]
    assert "near, border" in sc.became_reachable_claim(r)["rule"]
    one = _res(d=[26], e1=(10,), e2=(90,), success=(0,), bound=(2.0,))
    assert sc.verdicts(one)["exp1_pattern"] == sc.UNTESTABLE


# --- border --------------------------------------------------------------------------------------
@pytest.mark.parametrize("lows,verdict", [
    ([20.0] * 10, sc.REPLICATED),                      # unit 20-22, centre 21
    ([20.0] * 8 + [30.0] * 2, sc.REPLICATED),          # 80 %: boundary of "most"
    ([20.0] * 7 + [30.0] * 3, sc.PARTIAL),             # 70 %
    ([20.0] * 5 + [30.0] * 5, sc.PARTIAL),             # 50 %: boundary of "half"
    ([20.0] * 4 + [30.0] * 6, sc.NOT),
    ([22.09] * 10, sc.NOT),                            # centre 23.09: just past 21 + 2.0806
    ([22.07] * 10, sc.REPLICATED),                     # centre 23.07: just inside
    ([17.91] * 10, sc.NOT),                            # centre 18.91: just before 21 - 2.0806
    ([17.93] * 10, sc.REPLICATED),                     # centre 18.93: just inside
    ([float("nan")] * 10, sc.NOT),                     # no border at all
])
def test_border_rule(lows, verdict):
    assert sc.border_claim(_res(border_lo=lows))["verdict"] == verdict


def test_border_tolerance_is_the_runs_input_unit_as_a_true_distance():
    fine = {**CODING, "high_cm": 75.0}  # 1-cm units: a border centred 22.35 cm is no longer "about 21"
    assert sc.border_claim(_res(border_lo=[21.3] * 10, border_hi=[23.4] * 10))["verdict"] == sc.REPLICATED
    assert sc.border_claim(_res(border_lo=[21.3] * 10, border_hi=[23.4] * 10, coding=fine))["verdict"] == sc.NOT
    assert sc.input_unit_cm(_res(scale=1.04)) == pytest.approx(129 / 62 / 1.04)
    assert sc.input_unit_cm(_res(scale=1.04), true_distance=False) == pytest.approx(129 / 62)
    rule = sc.border_claim(_res())["rule"]
    assert "2.08 cm" in rule and "units spanning 19.2-23.4 cm" in rule  # says what it accepts


def test_border_is_judged_against_this_bodys_measured_border_and_the_printed_21_cm_beside_it():
    # A learned unit 22-24 cm (centre 23): within one unit (2.08 cm) of a body border at 22.84 cm,
    # and of 21 cm too; a unit 23.5-25.5 cm (centre 24.5) is near the body's border only.
    near_both = sc.border_claim(_res(border_lo=[22.0] * 10, body_border=22.84))
    assert near_both["verdict"] == sc.REPLICATED
    assert near_both["value"]["printed reading: verdict"] == sc.REPLICATED
    body_only = sc.border_claim(_res(border_lo=[23.5] * 10, body_border=22.84))
    assert body_only["verdict"] == sc.REPLICATED and "22.84 cm" in body_only["rule"]
    assert body_only["value"]["printed reading: verdict"] == sc.NOT
    assert sc.border_claim(_res(border_lo=[23.5] * 10, body_border=22.84), reference="printed")["verdict"] == sc.NOT
    # ... and a body whose border is 21 cm does not accept the 23.5-25.5 cm unit.
    assert sc.border_claim(_res(border_lo=[23.5] * 10, body_border=21.0))["verdict"] == sc.NOT


def test_border_without_the_bodys_border_is_untestable_and_a_bad_reference_is_refused():
    r = _res()
    del r["distance_anchor"]
    assert sc.border_claim(r)["verdict"] == sc.UNTESTABLE
    assert sc.border_claim(r, reference="printed")["verdict"] == sc.REPLICATED
    with pytest.raises(ValueError, match="reference = 'paper'"):
        sc.border_claim(_res(), reference="paper")


# --- Exp. 1 pattern, infants --------------------------------------------------------------------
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
    ([1, 2, 3], sc.UNTESTABLE),  # another number of distances: untestable under this protocol, no error
])
def test_infant_match_rule_can_fail_on_real_data(infant, verdict):
    assert sc.exp1_infant_match_claim(_res(), infant)["verdict"] == verdict


# --- Exp. 2 ---------------------------------------------------------------------------------------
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


def test_became_reachable_judges_the_far_distances_of_any_protocol():
    r = _res(d=[14.7, 16.7, 22.7, 24.7, 27.7], e2=(90, 90, 90, 90, 40), e2_lo=[85, 85, 85, 85, 35])
    r["distance_roles"] = roles.distance_roles(r["distances_cm"], 22.7)  # the border anchor
    row = sc.became_reachable_claim(r)
    assert row["verdict"] == sc.PARTIAL and set(row["value"]) == {"24.7 cm", "27.7 cm"}


@pytest.mark.parametrize("kw,verdict", [
    ({}, sc.REPLICATED),
    ({"e2": (90, 90, 31, 90, 90), "e2_lo": [85, 85, 26, 85, 85]}, sc.NOT),      # 21 cm given up
    ({"e2": (90, 90, 52, 90, 90), "e2_lo": [85, 85, 45, 85, 85]}, sc.PARTIAL),  # above, CI touches 50
    ({"e1": (10, 10, 10, 10, 10)}, sc.NOT),                                      # nothing reached before
])
def test_near_space_kept_rule(kw, verdict):
    assert sc.near_space_kept_claim(_res(**kw))["verdict"] == verdict


@pytest.mark.parametrize("success,verdict", [
    ((100,) * 5, sc.REPLICATED),
    ((95,) * 5, sc.REPLICATED),                      # boundary of "all cases"
    ((94.9, 100, 100, 100, 100), sc.PARTIAL),        # 4 of 5 distances
    ((0, 100, 100, 0, 100), sc.PARTIAL),             # 3 of 5: "in most cases" (the 0.2.0 data)
    ((0, 100, 100, 0, 80), sc.NOT),                  # 2 of 5
    ((0,) * 5, sc.NOT),
])
def test_walking_enabled_rule(success, verdict):
    # the resolution bound is reported, not used: bounds over 1 cm do not change the verdict
    for bound in ((0.5,) * 5, (1.2, 1.4, 0.5, 0.6, 0.7), (2.0,) * 5):
        assert sc.walking_enabled_claim(_res(success=success, bound=bound))["verdict"] == verdict


def test_walking_enabled_half_of_an_even_protocol_is_not_most():
    r = _res(d=[13, 15, 23, 26], success=(100, 100, 0, 0), bound=(0.5,) * 4)
    assert sc.walking_enabled_claim(r)["verdict"] == sc.NOT


# --- training length ------------------------------------------------------------------------------
def _settling_at(t, steps=STEPS, start=40.0, end=22.0):
    return [start if s < t else end for s in steps]


@pytest.mark.parametrize("settles,verdict", [
    ([30_000] * 3, sc.REPLICATED), ([25_000] * 3, sc.REPLICATED),   # boundary: 25,000
    ([24_000] * 3, sc.PARTIAL), ([2_000] * 3, sc.PARTIAL),
    ([2_000, 30_000, 30_000], sc.REPLICATED),                        # the median decides, not the mean
    ([2_000, 2_000, 30_000], sc.PARTIAL),
    ([30_000, 46_000, 48_000], sc.NOT),                              # median only in the last 10 %
    ([2_000, 46_000, 48_000], sc.NOT),
])
def test_training_length_rule_per_seed(settles, verdict):
    row = sc.training_length_claim(_res(curves=[_settling_at(t) for t in settles]))
    assert row["verdict"] == verdict


def test_training_length_is_per_seed_not_a_mean_curve():
    # two seeds with borders far apart, each settled from 2,000 steps on, one dropping out (NaN)
    # early: the NaN-ignoring mean curve jumps when it drops out, each seed's own curve does not
    a = [30.0] * len(STEPS)
    b = [float("nan") if s < 20_000 else 50.0 for s in STEPS]
    c = [30.0] * len(STEPS)
    row = sc.training_length_claim(_res(curves=[a, b, c]))
    assert row["value"]["median settle step"] == 250 and row["verdict"] == sc.PARTIAL
    assert row["value"]["share of seeds settled by 25,000"] == 1.0


def test_training_length_tolerance_is_one_input_unit():
    wobble = [22.0 + (2.0 if i % 2 else 0.0) for i in range(len(STEPS))]  # < 2.08 cm: stable
    assert sc.training_length_claim(_res(curves=[wobble] * 3))["value"]["median settle step"] == 250
    fine = {**CODING, "high_cm": 75.0}  # 1-cm units: the same wobble never settles
    assert sc.training_length_claim(_res(curves=[wobble] * 3, coding=fine))["verdict"] == sc.NOT


def test_training_length_never_settles():
    steps = [1000 * i for i in range(1, 51)]
    curve = [22.0 + (10.0 if i % 2 else 0.0) for i in range(50)]
    assert sc.training_length_claim(_res(steps=steps, curves=[curve] * 3))["verdict"] == sc.NOT
    nan_end = [22.0] * 49 + [float("nan")]
    assert sc.training_length_claim(_res(steps=steps, curves=[nan_end] * 3))["verdict"] == sc.NOT


@pytest.mark.parametrize("n,ranks", [(20, (6, 15)), (10, (2, 9)), (5, (1, 5)), (1, (1, 1))])
def test_median_ci_is_the_order_statistic_interval(n, ranks):
    x = np.arange(1, n + 1) * 1000.0
    m, lo, hi = sc.median_ci(x)
    assert m == np.median(x) and (lo, hi) == (ranks[0] * 1000.0, ranks[1] * 1000.0)


# --- intervals of reach rates -----------------------------------------------------------------------
@pytest.mark.parametrize("per_seed,trials,expect", [
    ([[0.0]] * 1, 10, (0.0, 0.0, 0.2775)),     # Wilson 0/10
    ([[0.5]] * 1, 10, (0.5, 0.2366, 0.7634)),  # Wilson 5/10
    ([[0.5]] * 20, 10, (0.5, 0.4314, 0.5686)),  # identical seeds: 100/200, trials independent
    ([[1.0]] * 20, 10, (1.0, 0.9812, 1.0)),    # all reached: not zero-width, not over 100 %
])
def test_cluster_wilson_matches_the_wilson_interval_without_clustering(per_seed, trials, expect):
    p, lo, hi = rs.cluster_wilson(np.array(per_seed), trials)
    assert (float(p[0]), float(lo[0]), float(hi[0])) == pytest.approx(expect, abs=1e-4)


def test_cluster_wilson_widens_with_between_seed_differences_and_stays_in_0_1():
    same = rs.cluster_wilson(np.array([[0.5]] * 20), 10)
    split = rs.cluster_wilson(np.array([[0.0]] * 10 + [[1.0]] * 10), 10)  # ICC 1: n = 20 seeds
    assert split[2] - split[1] > same[2] - same[1]
    assert (split[1][0], split[2][0]) == pytest.approx((0.2993, 0.7007), abs=1e-4)  # Wilson 10/20
    rng = np.random.default_rng(0)
    for _ in range(200):
        S, T = rng.integers(1, 30), rng.integers(1, 20)
        hits = rng.random((S, 3, T)) < rng.random((S, 3, 1))
        out = rs.percent_summary(hits)
        lo, hi, m = map(np.array, (out["ci95_low"], out["ci95_high"], out["mean"]))
        assert np.all((0 <= lo) & (lo < hi) & (hi <= 100) & (lo <= m) & (m <= hi))


def test_verdicts_never_raise_on_odd_but_valid_results():
    odd = [_res(border_lo=[float("nan")] * 3, curves=[[float("nan")] * len(STEPS)] * 3),
           _res(d=[40.0], e1=(50,), e2=(50,), success=(50,), bound=(1.0,)),
           _res(curves=[_settling_at(2_000)])]
    for r in odd:
        assert set(sc.verdicts(r).values()) <= set(sc.VERDICTS)


def test_rows_carry_id_claim_value_ci_verdict_rule():
    rows = sc.scorecard(_res())
    assert [r["id"] for r in rows] == list(sc.CLAIMS)
    for r in rows:
        assert set(r) >= {"id", "claim", "value", "ci95", "verdict", "rule"}
        assert r["verdict"] in sc.VERDICTS


def test_sensitivity_helpers_are_rules_with_both_branches():
    from replication.study import sensitivity

    table = {"claims": ["border"], "rows": [{"choice": "defaults", "value": "-", "verdicts": {"border": "replicated"}},
                                            {"choice": "H", "value": 5, "verdicts": {"border": "replicated"}},
                                            {"choice": "H", "value": 50, "verdicts": {"border": "partially"}}]}
    assert sensitivity.moved_verdicts(table) == {"border": [("H", 50, "partially")]}
    hit = lambda h: {"training": {"exp2_walk_hit": {"mean": [0.2, h]}}}  # noqa: E731
    assert sensitivity.walk_net_learns(hit(0.51)) and not sensitivity.walk_net_learns(hit(0.5))


def test_the_sensitivity_summary_sentence_is_worded_by_value():
    from replication.study.sensitivity import border_range_sentence, summary_sentence

    def table(*verdicts, borders=None):
        rows = [{"choice": "defaults" if i == 0 else "H", "value": "-" if i == 0 else i,
                 "verdicts": {"a": va, "b": vb}, "exp1_border_true_cm": (borders or [22.04] * len(verdicts))[i]}
                for i, (va, vb) in enumerate(verdicts)]
        return {"claims": ["a", "b"], "claim_labels": {"a": "A", "b": "B"}, "rows": rows}

    ok = ("replicated", "replicated")
    assert summary_sentence(table(ok, ok, ok)) == "Of 2 one-at-a-time changes of an open choice, none moves a verdict"
    s = summary_sentence(table(ok, ("partially", "replicated"), ok))
    assert s == "Of 2 one-at-a-time changes of an open choice, 1 moves at least one verdict; B holds under every change"
    s = summary_sentence(table(ok, ("partially", "replicated"), ("replicated", "partially")))
    assert s.endswith("every one moves at least one verdict; no claim holds under every change")
    assert summary_sentence(table(ok, ("partially", "replicated")), claims=["b"]).endswith(
        "none moves a verdict of these claims")
    assert border_range_sentence(table(ok, ok)) == "the Exp. 1 border (true distance) is 22.0 cm under every choice"
    assert border_range_sentence(table(ok, ok, ok, borders=[22.04, 21.96, 23.1])) == (
        "the Exp. 1 border (true distance) ranges from 22.0 to 23.1 cm over the choices (defaults: 22.0 cm)")
    # a run whose network found no border (a quick run's short training) is counted, never read as 0
    assert border_range_sentence(table(ok, ok, ok, borders=[22.04, None, 23.1])) == (
        "the Exp. 1 border (true distance) ranges from 22.0 to 23.1 cm over the choices (defaults: 22.0 cm) "
        "(no border in 1 of 3 runs)")
    assert border_range_sentence(table(ok, ok, borders=[None, 22.04])) == (
        "the Exp. 1 border (true distance) is 22.0 cm wherever found (no border in 1 of 2 runs)")
    assert border_range_sentence(table(ok, ok, ok, borders=[None, 23.1, 22.0])).endswith(
        "(defaults: none found) (no border in 1 of 3 runs)")
    assert border_range_sentence(table(ok, ok, borders=[None, None])) == (
        "the Exp. 1 border (true distance) is found in none of the 2 runs")
