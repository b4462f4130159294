"""The scorecard in words (replication.publish.sentences): each claim's sentence carries its numbers with
units, a "partially" names the part that held, and the wording follows the numbers."""
from replication.publish import sentences
from replication.study.scorecard import CLAIMS


def _row(cid, value, verdict, ci95=None):
    return {"id": cid, "claim": CLAIMS[cid][0], "source": CLAIMS[cid][1], "value": value, "ci95": ci95,
            "verdict": verdict, "rule": "r"}


def test_border_partially_says_the_share_held_short_of_the_rule():
    v = {"modal border unit (true cm)": [20.1, 22.2], "share of seeds near the reference": 0.6,
         "reference border (cm)": 22.84, "body border (cm)": 22.84, "input unit (true cm)": 2.08}
    text = sentences.finding(_row("border", v, "partially"))
    assert "20.1–22.2 cm" in text and "60%" in text and "2.08 cm" in text and "80%" in text
    assert "measured border (22.84 cm)" in text


def test_pattern_partially_names_the_part_that_held():
    v = {"near (13, 15 cm)": [90.0, 85.0], "far (23, 26 cm)": [60.0, 20.0]}
    text = sentences.finding(_row("exp1_pattern", v, "partially"))
    assert "90 % and 85 % at 13 and 15 cm" in text
    assert "the near part held" in text and "far part did not" in text
    v = {"near (13, 15 cm)": [50.0, 85.0], "far (23, 26 cm)": [10.0, 20.0]}
    assert "the far part held" in sentences.finding(_row("exp1_pattern", v, "partially"))
    assert "held" not in sentences.finding(_row("exp1_pattern", v, "replicated"))


def test_became_reachable_partially_names_the_distances():
    v = {"23 cm": {"Exp. 1": 10.0, "Exp. 1 CI": [5, 20], "Exp. 2": 90.0, "Exp. 2 CI": [80, 95]},
         "26 cm": {"Exp. 1": 10.0, "Exp. 1 CI": [5, 20], "Exp. 2": 55.0, "Exp. 2 CI": [40, 70]}}
    text = sentences.finding(_row("exp2_became_reachable", v, "partially"))
    assert "23 cm: 10 % before walking, 90 % after" in text
    assert "held at 23 cm" in text and "not at 26 cm" in text


def test_near_space_kept_each_branch():
    base = {"reached in Exp. 1 (cm)": [13, 15], "given up in Exp. 2 (cm)": [], "uncertain (cm)": []}
    assert "still reached" in sentences.finding(_row("exp2_near_space_kept", base, "replicated"))
    lost = {**base, "given up in Exp. 2 (cm)": [15]}
    assert "15 cm fell below 50 %" in sentences.finding(_row("exp2_near_space_kept", lost, "not replicated"))
    shaky = {**base, "uncertain (cm)": [15]}
    assert "interval reaches below" in sentences.finding(_row("exp2_near_space_kept", shaky, "partially"))
    none = {**base, "reached in Exp. 1 (cm)": []}
    assert "No distance" in sentences.finding(_row("exp2_near_space_kept", none, "not replicated"))


def test_walking_enabled_partially_names_where_it_held():
    v = {"success % per distance": [100.0, 100.0, 100.0, 87.5, 100.0], "distances": [13, 15, 21, 23, 26],
         "distances where it holds": [13, 15, 21, 26], "worst case over each input unit's balls (cm)": None}
    text = sentences.finding(_row("exp2_walking_enabled", v, "partially"))
    assert "87.5 % at 23 cm" in text and "held (≥ 95 %) at 13, 15, 21 and 26 cm" in text and "not at 23 cm" in text


def test_training_length_with_and_without_a_median():
    v = {"median settle step": 30000.0, "share of seeds settled by 25,000": 0.4, "seeds never settled": 2,
         "seeds": 20, "of": 50000}
    text = sentences.finding(_row("training_length", v, "replicated", [20000.0, 40000.0]))
    assert "30,000 steps" in text and "20,000–40,000" in text and "2 of 20 seeds never settle" in text
    v["median settle step"] = None
    assert "did not settle" in sentences.finding(_row("training_length", v, "not replicated", [None, None]))


def test_untestable_says_why():
    row = {"id": "exp1_infant_match", "verdict": "untestable", "value": None,
           "rule": "needs the infants' per-distance reach rates, which are unpublished"}
    assert sentences.finding(row).startswith("not testable: needs the infants'")


def test_sentences_chosen_by_value_never_say_zero_point_zero():
    text = sentences.steps_sentence([13, 15, 21, 23, 26], [100, 100, 100, 0.0, 100])
    assert "never at 23 cm" in text and "0.0" not in text and "always at 13, 15, 21 and 26 cm" in text
    assert "every (seed, trial) cell" in sentences.steps_sentence([13, 15], [100, 100])


def test_every_open_choice_has_a_human_label():
    from replication.core.config import open_choices

    for c in open_choices():
        assert sentences.choice_label(c["field"]) != c["field"], c["field"]
    assert sentences.value_label(True) == "yes" and sentences.value_label("as_printed") == "as printed"


def test_the_placement_sentence_names_where_no_command_succeeds():
    d, roles, grid = [14.84, 22.84, 24.84], ["near", "border", "far"], [-1.0, 0.0, 1.0]
    standing = [[0.2, 0.1, 0.2], [1.032, 1.0005, 1.02], [2.5, 2.4, 2.5]]
    one_step = [[0.2, 0.1, 0.2], [0.33, 0.32, 0.32], [0.9, 0.9, 1.1]]
    two_steps = [[0.2, 0.1, 0.2], [0.33, 0.32, 0.32], [0.3, 0.3, 0.3]]
    text = sentences.placement_sentence(d, roles, [standing, one_step, two_steps], grid, 1.0)
    assert text.startswith("at the border distance (22.84 cm) no reach from where the robot stands succeeds")
    assert "1.0320 / 1.0005 / 1.0200 cm at the sideways offsets -1 / +0 / +1 cm" in text
    assert "after 1 step some reach succeeds at every offset: there a trial succeeds only if" in text
    assert "standing, no reach gets within 1 cm at 22.84 cm (offsets -1, +0, +1 cm) and 24.84 cm" in text
    assert "14.84 cm (" not in text
    # some offsets fail standing: counted; a step is needed where one helps
    part = sentences.placement_sentence(d, roles, [[[0.1] * 3, [1.0, 0.5, 0.5], [0.1] * 3], [[0.1] * 3] * 3], grid, 1.0)
    assert "fails at 1 of the 3 offsets" in part and "22.84 cm (offset -1 cm)" in part  # 1.0 is no success
    assert "at those offsets a trial succeeds only if the walking network chooses to step" in part
    # every presentation winnable standing: said so, no step sentence
    ok = sentences.placement_sentence(d, roles, [[[0.1] * 3] * 3, [[0.1] * 3] * 3], grid, 1.0)
    assert "succeeds at every offset (the best" in ok and "step" not in ok.split(";")[0].split("(")[1]
    assert ok.endswith("some reach gets within 1 cm at every test distance and offset")
    assert "no sideways offsets" in sentences.placement_sentence(d, roles, None, [], 1.0)


