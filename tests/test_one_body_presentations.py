"""One body for Experiment 1's reach for the ball: the test presentation's "reach succeeds" is the
reaching skill of the robot the networks are trained on -- the free NAO standing on its feet, whose
standing row of the walk-then-reach table is the training reward's palm -- not the bolted robot's
kinematic reach (``robot.training_data.measure_presentations``, kept for the camera estimate and
as ``fixed_base_hand_error_cm``).  Near the border the two robots' palms differ by about the width
of the success margin (hundredths of a millimetre decide success there)."""
import dataclasses

import numpy as np
import pytest

from replication.study import presentations
from replication.core.config import ReplicationConfig
from replication.robot import command_outcomes
from replication.robot import training_data as trials

CFG = ReplicationConfig()
TOL = CFG.protocol.success_tolerance_cm


def _cfg(distances, trials_per_distance):
    return dataclasses.replace(CFG, protocol=dataclasses.replace(CFG.protocol, distances_cm=tuple(distances),
                                                                    trials_per_distance=trials_per_distance))


def test_the_reach_for_the_ball_is_the_standing_robots_command_not_the_fixed_base(cache_dir, monkeypatch):
    """Wiring: the hand error comes from the (0 steps, ball distance, ball offset) command executed
    on the free robot (``command_palms``), the camera estimate and the fixed-base error from the
    presentation measurement; success is derived from the free robot's error."""
    calls = []

    def fake_measure(d, lat, progress=False, ball_below_cm=None):
        return {"estimate_cm": [[x + 0.5] * len(lat[0]) for x in d], "hand_error_cm": [[0.0] * len(lat[0]) for _ in d],
                "palm_ahead_cm": [[x] * len(lat[0]) for x in d]}

    def fake_palms(step_cm, cmds, progress=False, ball_below_cm=None):
        calls.extend(cmds)
        # the standing robot stops 0.9 or 1.1 cm short of the ball (by its offset's sign)
        return [{"palm_rel_initial_shoulder_cm": [t - (0.9 if y >= 0 else 1.1), y, -3.0], "advance_cm": 0.0,
                 "fell": False, "ball_below_shoulder_cm": 3.0} for _n, t, y in cmds]

    monkeypatch.setattr(presentations, "measure_presentations", fake_measure)
    monkeypatch.setattr(presentations, "command_palms", fake_palms)
    pres = presentations.robot_presentations(_cfg((14.84, 22.84), 6), np.random.default_rng(0), cache_dir)
    lat = pres["lateral_cm"]
    assert {n for n, _t, _y in calls} == {0}  # standing: no step
    assert sorted({(t, y) for _n, t, y in calls}) == sorted({(d, y) for d, row in zip((14.84, 22.84), lat) for y in row})
    np.testing.assert_allclose(pres["hand_error_cm"], np.where(lat >= 0, 0.9, 1.1), atol=1e-12)
    assert np.array_equal(pres["success"], lat >= 0)
    assert np.all(pres["fixed_base_hand_error_cm"] == 0.0)  # the bolted robot's, only kept
    assert np.array_equal(pres["estimate_cm"], pres["true_cm"] + 0.5)
    assert "free robot standing" in pres["source"]


@pytest.mark.slow
def test_the_training_body_predicts_the_reach_for_the_ball(cache_dir):
    """Two independent things: the training body's hand error for the reaching skill aimed at the
    ball's centre (its palm table's standing row, measured at 1-cm reach commands on the lateral
    grid and interpolated to the ball's distance) and the test presentation's reach for the ball as
    the results record it.  Inside the arm and at the training body's success border they agree
    within 0.005 cm and in every success.  (The bolted robot's kinematic reach, which the
    presentations used before, is 0.014-0.018 cm off at 14.84 cm and 0.006 cm at the border.)"""
    targets = (14.0, 15.0, 22.0, 23.0)
    grid = command_outcomes.lateral_grid(1.0)
    table = command_outcomes.measure_walk_then_reach(0, 4.0, targets, grid, workers=1)
    data = {"trials": {"true_cm": list(np.linspace(13, 40, 8)), "estimate_cm": list(np.linspace(13, 40, 8))}}
    source = trials.measured_body(data, {**table, "lateral_jitter_cm": 1.0}, TOL)
    border = source.success_border_cm
    assert 22.0 < border < 23.0
    pres = presentations.robot_presentations(_cfg((14.84, border), 6), np.random.default_rng(0), cache_dir)
    lat = pres["lateral_cm"]
    assert len(set(lat[1].tolist())) > 1  # the border's balls stand at more than one offset
    predicted = source.reach_error(pres["true_cm"], pres["true_cm"], None, 0, lat)
    np.testing.assert_allclose(pres["hand_error_cm"], predicted, rtol=0, atol=0.005)
    assert np.array_equal(pres["success"], predicted < TOL)
    assert np.all(pres["success"][0]) and np.any(np.abs(pres["hand_error_cm"][1] - TOL) < 0.05)  # the knife edge
    # and the fixed-base reach it replaced is a different body, by more than the 0.005 cm above
    assert np.max(np.abs(pres["fixed_base_hand_error_cm"] - predicted)) > 0.005


@pytest.mark.parametrize("reach_for_ball_percent", [0.0, 100.0])
def test_no_verdict_reads_the_reach_for_the_ball(reach_for_ball_percent):
    """The Exp. 1 and walking-blocked verdicts read the networks' reach decisions, the walking-
    enabled one the chosen commands' cells of the walk-then-reach table (checked against executing
    them afresh in test_walking_outcome); none reads the presentations' reach for the ball (the one outcome the bolted
    robot gave before): the verdicts are the same whatever it says, and without it."""
    from replication.study import scorecard as sc
    from test_scorecard import _res

    base = _res()
    with_pres = {**base, "presentations": {"success_reaching_for_ball_percent": [reach_for_ball_percent] * 5,
                                           "hand_error_cm_reaching_for_ball": [[5.0 - reach_for_ball_percent / 25]] * 5}}
    assert sc.verdicts(with_pres) == sc.verdicts(base)


@pytest.mark.slow
def test_training_and_test_estimates_come_from_one_camera():
    """The networks train on the robot trials' camera estimates and are tested on the
    presentations': for the same ball (distance and offset) the two are the same measurement (the
    bolted robot's camera in both; the free robot, settled on its feet, estimates the same balls
    0.001-0.008 cm nearer, so a change that moved only one of them would show here)."""
    cfg = trials.RobotDataConfig(n_trials=8, distance_low_cm=14.0, distance_high_cm=40.0, border_probe_cm=(22.0,),
                                 walk_probe_steps=0)
    data = trials.collect(cfg, np.random.default_rng(3))
    t = data["trials"]
    pres = trials.measure_presentations(t["true_cm"], [[y] for y in t["lateral_cm"]])
    np.testing.assert_allclose(np.array(pres["estimate_cm"])[:, 0], t["estimate_cm"], rtol=0, atol=1e-9)


def test_a_presentation_whose_robot_fell_is_an_error_not_a_reach(tmp_path):
    """A cached command whose robot fell has a palm, but no reach: reading it must fail, naming it."""
    from replication.core.cache import cached_json

    cfg = ReplicationConfig()
    step_cm = float(cfg.body.step_length_cm)
    for fell, lateral in ((False, 0.0), (True, 1.0)):
        value = {"palm_rel_initial_shoulder_cm": [20.0, lateral, -5.0], "ball_below_shoulder_cm": 5.0, "fell": fell}
        cached_json("walk-reach-command", [step_cm, [0, 20.0, lateral], cfg.robot.ball_below_shoulder_cm],
                    lambda v=value: v, tmp_path)
    ok = presentations.execute_presentations(cfg, np.zeros(1, np.int64), np.full(1, 20.0), np.zeros(1), tmp_path)
    assert ok["palm_cm"].tolist() == [[20.0, 0.0, -5.0]] and ok["below_cm"] == 5.0
    with pytest.raises(ValueError, match=r"fell executing 1 presentation command.*\[0, 20.0, 1.0\]"):
        presentations.execute_presentations(cfg, np.zeros(2, np.int64), np.full(2, 20.0), np.array([0.0, 1.0]),
                                            tmp_path)
