"""The simulated robot's set-up as configuration (``robot.*``): validated, carried into every
robot measurement, and quick mode's fewer trials labelled in the run's config."""
from __future__ import annotations

import pytest

from replication.core.config import ConfigError, ReplicationConfig, override
from replication.robot.training_data import RobotDataConfig
from replication.study.experiments import quick_config, run_config, run_spec


@pytest.mark.parametrize("field, value, fix", [
    ("robot.training_trials", 4, "at least 8 trials"),
    ("robot.lateral_jitter_cm", -1.0, "give 0-10 cm"),
    ("robot.ball_below_shoulder_cm", 7.5, "give 0-6 cm below the shoulder"),
    ("robot.ball_below_shoulder_cm", "low", "give a number"),
])
def test_a_bad_robot_setting_names_the_field_the_value_and_the_fix(field, value, fix):
    with pytest.raises(ConfigError, match=rf"{field} = .*{fix}"):
        override(ReplicationConfig(), **{field: value})


def test_the_run_measures_its_own_trials_jitter_and_ball_height():
    cfg = override(ReplicationConfig(), **{"robot.training_trials": 40, "robot.lateral_jitter_cm": 0.5,
                                           "robot.ball_below_shoulder_cm": 4.5, "coding.high_cm": 75.0,
                                           "training.distance_high_cm": 75.0})
    data = RobotDataConfig.for_run(cfg)
    assert (data.n_trials, data.lateral_jitter_cm, data.ball_below_shoulder_cm) == (40, 0.5, 4.5)
    assert (data.distance_low_cm, data.distance_high_cm) == (13.0, 142.0)  # the body, not the input coding
    assert RobotDataConfig.for_run(ReplicationConfig()) == RobotDataConfig()


def test_quick_mode_measures_at_most_its_trials_and_says_so_in_the_config():
    quick = run_spec(n_seeds=2, quick=True)
    assert run_config(ReplicationConfig(), quick).robot.training_trials == 60
    few = override(ReplicationConfig(), **{"robot.training_trials": 20})
    assert quick_config(few).robot.training_trials == 20  # fewer than quick's: kept
    assert run_config(few, run_spec(n_seeds=2)).robot.training_trials == 20


def test_the_world_places_the_ball_at_the_given_height():
    from replication.robot.sim import DEFAULT_BALL_BELOW_CM, World

    assert DEFAULT_BALL_BELOW_CM == ReplicationConfig().robot.ball_below_shoulder_cm
    for below in (None, 4.5):
        with World(fixed_base=True, ball_below_cm=below) as w:
            drop = w.shoulder_position("L")[2] - w.ball_point(20.0)[2]
            assert drop == pytest.approx((DEFAULT_BALL_BELOW_CM if below is None else below) / 100, abs=1e-12)
            w.place_ball(0.2)
            assert w.ball.position[2] == pytest.approx(w.ball_point(20.0)[2], abs=1e-12)


@pytest.mark.slow
def test_the_presentations_are_measured_at_the_run_s_ball_height():
    """The height reaches the simulator: the same ball measured at two heights gives two reaches."""
    from replication.robot.training_data import measure_presentations

    at = [measure_presentations([22.0], [[0.0]], workers=1, ball_below_cm=b) for b in (0.0, 6.0)]
    assert at[0]["hand_error_cm"] != at[1]["hand_error_cm"]
    assert at[0] == measure_presentations([22.0], [[0.0]], workers=1, ball_below_cm=0.0)
