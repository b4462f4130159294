import pytest

from replication.core.config import ConfigError, ReplicationConfig, override


def test_defaults_are_the_papers_values():
    cfg = ReplicationConfig()
    assert cfg.coding.n_units == 62 and cfg.coding.low_cm == 13 and cfg.coding.high_cm == 142
    assert cfg.reach.n_actions == 62 and cfg.walk.n_actions == 4
    assert cfg.reach.softmax_temperature0 == 10 and cfg.reach.temperature_decay_steps == 50_000
    assert cfg.walk.temperature_decay_steps == 5_000
    assert cfg.reach.learning_rate0 == cfg.walk.learning_rate0 == 0.05
    assert cfg.reach.learning_rate_decay_steps == 50_000 and cfg.walk.learning_rate_decay_steps == 200
    assert cfg.reach.reward_radius == 4 and cfg.walk.reward_radius == 0
    assert cfg.training.reach_steps == 50_000
    assert cfg.protocol.distances_cm == (13, 15, 21, 23, 26) and cfg.protocol.trials_per_distance == 10
    assert cfg.protocol.noise_fraction == 0.2


def test_default_threshold_is_reward_of_a_1cm_reach():
    from replication.study.protocol import reach_threshold

    assert reach_threshold(ReplicationConfig()) == pytest.approx((4 - 1) ** 2)


@pytest.mark.parametrize("field,value,needle", [
    ("reach.hidden_units", 0, "reach.hidden_units = 0"),
    ("reach.reward_reading", "nonsense", "as_printed"),
    ("reach.temperature_floor_fraction", 0.0, "Eq. 2"),
    ("protocol.noise_fraction", 1.5, "protocol.noise_fraction = 1.5"),
    ("coding.out_of_range", "clip", "coding.out_of_range = 'clip'"),
    ("training.exp2_reach_input", "later", "pre_walk"),
])
def test_bad_values_name_the_field_the_value_and_the_fix(field, value, needle):
    with pytest.raises(ConfigError) as e:
        override(ReplicationConfig(), **{field: value})
    assert needle in str(e.value)


def test_inconsistent_ranges_are_refused():
    with pytest.raises(ConfigError, match="inside the input range"):
        override(ReplicationConfig(), **{"coding.high_cm": 75.0})
    ok = override(ReplicationConfig(), **{"coding.high_cm": 75.0, "training.distance_high_cm": 75.0})
    assert ok.coding.unit_width_cm == pytest.approx(1.0)


def test_unknown_fields_are_errors_not_typos():
    with pytest.raises(ConfigError, match="unknown field"):
        override(ReplicationConfig(), **{"reach.hiden_units": 3})
    with pytest.raises(ConfigError, match="unknown config section"):
        override(ReplicationConfig(), **{"rech.hidden_units": 3})


def test_every_config_field_names_the_source_of_its_default():
    import dataclasses

    from replication.core.config import ReplicationConfig

    cfg = ReplicationConfig()
    for sec in dataclasses.fields(cfg):
        for f in dataclasses.fields(getattr(cfg, sec.name)):
            if f.name == "name":
                continue
            src = f.metadata.get("source", "")
            assert src and (src.startswith(("paper", "NAO", "OPEN", "task", "implementation"))), (sec.name, f.name, src)


@pytest.mark.parametrize("field,value,needle", [
    ("training.exp2_reach_from_exp1", "no", "give true or false"),
    ("reach.n_actions", 62.5, "whole number"),
    ("reach.hidden_units", 20.7, "whole number"),
    ("reach.hidden_units", True, "whole number"),
    ("protocol.trials_per_distance", 2.5, "whole number"),
    ("reach.learning_rate0", float("inf"), "finite"),
    ("protocol.distances_cm", (float("inf"),), "finite numbers"),
    ("reach.learning_rate0", "0.05", "give a number"),
    ("protocol.threshold_fraction", "half", "give a number"),
])
def test_wrong_types_are_config_errors_naming_field_value_and_fix(field, value, needle):
    with pytest.raises(ConfigError) as e:
        override(ReplicationConfig(), **{field: value})
    assert field in str(e.value) and needle in str(e.value)
