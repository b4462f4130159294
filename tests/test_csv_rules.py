"""The rules of an infant trials file its Table Schema cannot say
(:mod:`replication.infants.csv_rules`), each on one row that breaks it and nothing else."""
import math

import pytest

from replication.infants import csv_rules as rules
from replication.infants.checks import InfantDataError

DESIGN = {1: {20.0, 40.0}, 2: {30.0}}
ABSENT = {"excluded": 0, "coder_id": "A"}
REQUIRED = ["study", "infant_id", "distance_cm"]


def _v(**kw):
    v = {"study": 1, "infant_id": "i1", "age_group": "9m", "walking_group": "crawler",
         "distance_cm": 20, "trial_index": 0, "reached": 1, "contact": 1, "leaned": 0,
         "excluded": None, "exclusion_reason": None, "coder_id": None}
    v.update(kw)
    return v


def test_a_good_row_becomes_a_trial_with_the_absent_defaults():
    t = rules.trial(3, _v(), "f.csv", DESIGN, ABSENT, {})
    assert t.key == (1, "i1", 20.0, 0, "A") and t.excluded == 0 and t.coder == "A"
    assert t.behaviours == {"reached": 1, "contact": 1, "leaned": 0}
    assert t.optional["communicated"] == -1 and math.isnan(t.optional["age_days"])


@pytest.mark.parametrize("change, column", [
    ({"study": 2, "distance_cm": 30}, "age_group"),  # Study 2 infants are 12-month-olds
    ({"distance_cm": 30}, "distance_cm"),  # not in Study 1's design
    ({"reached": 0}, "contact"),  # contact without a reach
    ({"excluded": 1}, "exclusion_reason"),
    ({"infant_id": " i1"}, "infant_id"),
    ({"infant_id": "#i1"}, "infant_id"),
    ({"infant_id": "i\u200b1"}, "infant_id"),  # an invisible character
])
def test_a_row_breaking_one_rule_names_the_file_row_and_column(change, column):
    with pytest.raises(InfantDataError, match=rf"^f\.csv, row 7, column '{column}'"):
        rules.trial(7, _v(**change), "f.csv", DESIGN, ABSENT, {})


def test_an_infants_groups_stay_constant_across_rows():
    seen = {}
    rules.trial(2, _v(), "f.csv", DESIGN, ABSENT, seen)
    rules.trial(3, _v(trial_index=1), "f.csv", DESIGN, ABSENT, seen)
    rules.trial(4, _v(infant_id="i2", walking_group="walker"), "f.csv", DESIGN, ABSENT, seen)
    with pytest.raises(InfantDataError, match="infant i1 of Study 1 .* at row 2"):
        rules.trial(5, _v(walking_group="walker"), "f.csv", DESIGN, ABSENT, seen)


@pytest.mark.parametrize("lines, match", [
    (["# note", "study;infant_id;distance_cm"], "separated by semicolons"),
    (["study\tinfant_id\tdistance_cm"], "separated by tabs"),
    (["study,infant_id,study,distance_cm"], r"duplicate column name\(s\) \['study'\]"),
    (["study,distance_cm"], r"missing column\(s\) \['infant_id'\]"),
    (["# only a comment"], "no header row"),
])
def test_a_bad_header_is_refused(lines, match):
    with pytest.raises(InfantDataError, match=match):
        rules.header_of(lines, "f.csv", REQUIRED)


def test_the_header_follows_the_leading_comments_only():
    comments, header, hrow = rules.header_of(["# a", "#b", " study , infant_id,distance_cm", "# data"],
                                             "f.csv", REQUIRED)
    assert comments == ["a", "b"] and header == REQUIRED and hrow == 3


def test_the_analysed_coder_and_the_second_coder_split_and_agree_by_kappa():
    names = ["reached", "contact", "leaned", "communicated", "age_days", "walking_experience_weeks",
             "excluded", "exclusion_reason", "coder_id", "infant_id", "study", "age_group",
             "walking_group", "distance_cm", "trial_index"]
    a_reached, b_reached = [1, 1, 0, 0], [1, 0, 0, 0]
    trials = []
    for i, (ra, rb) in enumerate(zip(a_reached, b_reached)):
        trials.append(rules.trial(2 * i, _v(trial_index=i, reached=ra, contact=0, coder_id="A"),
                                  "f.csv", DESIGN, ABSENT, {}))
        trials.append(rules.trial(2 * i + 1, _v(trial_index=i, reached=rb, contact=0, coder_id="B"),
                                  "f.csv", DESIGN, ABSENT, {}))
    trials.append(rules.trial(99, _v(trial_index=9, excluded=1, exclusion_reason="fussy", coder_id="A"),
                              "f.csv", DESIGN, ABSENT, {}))
    cols, second, n_excluded = rules.analysed_columns(trials, "A", names, [])
    assert cols["reached"] == a_reached and n_excluded == 1 and len(second) == 4
    rel = rules.reliability(cols, second)
    # observed agreement 3/4, chance agreement 1/2 * 1/4 + 1/2 * 3/4 = 1/2: kappa = (3/4 - 1/2) / (1/2)
    assert rel["n_double_coded"] == 4 and rel["kappa_reached"] == pytest.approx(0.5)
    assert math.isnan(rel["kappa_contact"])  # both coders always 0: kappa undefined
