"""The pages say why Exp. 1 and Exp. 2 report different hand errors for the same near balls
(``sentences.hand_error_sources_sentence``): both branches, worded from the results."""
from replication.publish import sentences


def _results(exp1_err, target, err2, steps):
    return {"distances_cm": [14.84, 22.84],
            "presentations": {"hand_error_cm_reaching_for_ball": [[e, e] for e in exp1_err],
                              "success_reaching_for_ball_percent": [100.0 * (e < 1.0) for e in exp1_err]},
            "exp2_walking_enabled": {"reach_target_cm": {"mean": target}, "reach_error_cm": {"mean": err2},
                                     "steps_chosen": {"mean": steps}},
            "meta": {"config": {"coding": {"low_cm": 13.0, "high_cm": 142.0, "n_units": 62},
                                "reach": {"action_bin": 1.0}}}}


def test_a_near_ball_reached_at_the_chosen_command_is_named_with_its_numbers():
    # the standing robot's reach for the ball centre ends ~0.02 cm from it (its dynamics settle)
    s = sentences.hand_error_sources_sentence(_results([0.02, 1.0], [14.0, 23.0], [0.83, 1.01], [0.0, 0.0]))
    assert "aimed at the ball's own centre" in s and "2.08 cm wide" in s and "1 cm apart" in s
    assert "At 14.84 cm, where the robot does not walk" in s  # 22.84: the arm does not reach it
    assert "the chosen target is 14 cm, 0.84 cm from the ball" in s and "(0.02 cm in Experiment 1)" in s
    assert "hence the 0.83 cm hand error" in s and "within 0.01 cm of its target" in s


def test_without_such_a_ball_only_the_two_definitions_are_given():
    # the command hits the ball (no Exp. 2 error), or the robot walks there
    # (Exp. 2's error not above Exp. 1's), or the robot walks there
    for err2, steps in (([0.0, 1.0], [0.0, 0.0]), ([0.024, 1.0], [0.0, 0.0]), ([0.83, 1.0], [1.0, 0.0])):
        s = sentences.hand_error_sources_sentence(_results([0.02, 1.0], [14.84, 23.0], err2, steps))
        assert s.endswith("(2.08 cm wide).") and "At " not in s


def test_two_such_balls_are_named_together():
    r = _results([0.02, 0.01], [14.0, 22.0], [0.83, 0.85], [0.0, 0.0])
    s = sentences.hand_error_sources_sentence(r)
    assert "At 14.84 and 22.84 cm" in s and "the chosen targets are 14 and 22 cm" in s
    assert "0.84 and 0.84 cm from the ball" in s and "hence the 0.83 and 0.85 cm hand error" in s


def test_a_ball_whose_seeds_chose_different_targets_is_not_worded_from_the_mean():
    r = _results([0.02, 1.0], [14.5, 23.0], [0.83, 1.01], [0.0, 0.0])
    r["exp2_walking_enabled"]["reach_target_cm"]["per_seed"] = [[14.0, 23.0], [15.0, 23.0]]
    s = sentences.hand_error_sources_sentence(r)
    assert "At " not in s and s.endswith("(2.08 cm wide).")
    r["exp2_walking_enabled"]["reach_target_cm"]["per_seed"] = [[14.5, 23.0], [14.5, 23.0]]
    assert "the chosen target is 14.5 cm" in sentences.hand_error_sources_sentence(r)
