"""The test protocol, the results file, the verdict rules."""
import json

import numpy as np
import pytest

from replication.core.config import ReplicationConfig, override
from replication.study.experiments import RunSpec, run
from replication.study.protocol import decide_to_reach
from replication.study.results import mean_ci
from replication.core.rng import seed_rngs
from replication.model.network import QNetwork

FAST = override(ReplicationConfig(), **{"training.reach_steps": 3000, "training.exp2_steps": 2000,
                                        "reach.temperature_decay_steps": 3000,
                                        "walk.temperature_decay_steps": 1000})


def test_results_file_has_every_documented_field(tiny_run):
    r = tiny_run  # the session's short real run (conftest: 2 seeds, analytic body), read only
    n = len(r["meta"]["seeds"])
    # The border anchor: the paper's offsets from its 21 cm border, at this body's success border.
    border = r["distance_anchor"]["success_border_cm"]
    assert r["distance_anchor"]["anchor"] == "border"
    assert r["distances_cm"] == [round(border + o, 2) for o in (-8, -6, 0, 2, 5)]
    assert r["distance_roles"] == ["near", "near", "border", "far", "far"]
    for cond in ("exp1", "exp2_walking_blocked"):
        rp = r[cond]["reach_percent"]
        assert np.array(rp["per_seed"]).shape == (n, 5)
        assert len(rp["mean"]) == len(rp["ci95_low"]) == 5
        assert len(r[cond]["border_estimate_cm"]["per_seed"]) == n
        assert len(r[cond]["border_at_resolution"]["unit_index"]) == n
        assert len(r[cond]["border_true_cm"]["per_seed"]) == n
        assert len(r[cond]["single_run_percent"]) == 5
    w = r["exp2_walking_enabled"]
    assert len(w["success_percent"]["mean"]) == 5 and "max_reach_error_cm" in w
    for k in ("steps_correct_percent", "success_le_tolerance_percent"):
        assert set(w[k]) == {"per_seed", "mean", "ci95_low", "ci95_high"}
    assert len(w["resolution_bound_cm"]) == 5
    assert r["trajectory"]["exp2_steps"][0] == 0
    assert r["meta"]["seeds"] == [0, 1] and "numpy" in r["meta"]["versions"]
    assert r["meta"]["config"]["protocol"]["noise_fraction"] == 0.2
    json.dumps(r, allow_nan=False)  # strict JSON: no NaN


def test_same_seeds_same_results(tmp_path):
    a = run(FAST, RunSpec(seeds=(5, 6), body="analytic"), cache_dir=tmp_path / "a")
    b = run(FAST, RunSpec(seeds=(5, 6), body="analytic"), cache_dir=tmp_path / "b")
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_a_seeds_results_do_not_depend_on_its_neighbours(tmp_path):
    a = run(FAST, RunSpec(seeds=(5, 6), body="analytic"), cache_dir=tmp_path / "a")
    b = run(FAST, RunSpec(seeds=(6,), body="analytic"), cache_dir=tmp_path / "b")
    assert a["exp1"]["reach_percent"]["per_seed"][1] == b["exp1"]["reach_percent"]["per_seed"][0]


def _net_with_constant_q(q_value, seeds=(0, 1)):
    cfg = ReplicationConfig()
    net = QNetwork.initialise(cfg.reach, 62, seed_rngs(seeds, "reach_init"))
    net.w[:] = 0
    net.w[:, :, 0] = 2 * q_value  # y = sigmoid(0) = 0.5 when v = 0
    net.v[:] = 0
    return cfg, net


def test_decision_rule_and_noise_mechanisms():
    est = np.full((5, 1000), 20.0)
    cfg, hi = _net_with_constant_q(16.0)
    d = decide_to_reach(cfg, hi, est, seed_rngs([0, 1], "test_exp1"))
    assert d["intended"].all()
    assert d["reach"].mean() == pytest.approx(0.9, abs=0.02)  # 20 % coin: 10 % flipped to no
    _, lo = _net_with_constant_q(0.0)
    d = decide_to_reach(cfg, lo, est, seed_rngs([0, 1], "test_exp1"))
    assert d["reach"].mean() == pytest.approx(0.1, abs=0.02)
    flip = override(cfg, **{"protocol.noise_mechanism": "flip"})
    d = decide_to_reach(flip, lo, est, seed_rngs([0, 1], "test_exp1"))
    assert d["reach"].mean() == pytest.approx(0.2, abs=0.02)
    none = override(cfg, **{"protocol.noise_mechanism": "none"})
    assert not decide_to_reach(none, lo, est, seed_rngs([0, 1], "test_exp1"))["reach"].any()


def test_mean_ci_matches_a_t_interval():
    x = np.array([[1.0], [2.0], [3.0], [4.0]])
    m, lo, hi = mean_ci(x)
    assert m[0] == 2.5 and lo[0] == pytest.approx(2.5 - 3.182446 * np.std(x, ddof=1) / 2, rel=1e-5)




def test_camera_miscalibration_applies_to_training_and_test_alike():
    from replication.model.bodies import MeasuredBody  # noqa: F401
    from replication.robot.training_data import measured_body

    data = {"trials": {"true_cm": list(np.linspace(13, 142, 10)), "estimate_cm": list(np.linspace(13, 142, 10))}}
    table = {"targets_cm": [13.0, 14.0], "palm_rel_initial_shoulder_cm": [[[13, 0, -3], [14, 0, -3]]],
             "ball_below_shoulder_cm": 3.0, "advance_cm": [0.0]}
    uncalibrated = measured_body(data, table, 1.0, 0.0)
    body = measured_body(data, table, 1.0, 0.03)
    assert body.estimate_ratio == pytest.approx(1.03 * uncalibrated.estimate_ratio)  # training
    # Test: the robot's test estimates reach the networks times the same 1.03 (the presentations
    # and the decisions are stood in for; the run stops at the first decision).
    import types

    from replication.study import experiments

    est = np.array([[13.0, 14.0], [20.0, 21.0]])
    seen = []

    class Stop(Exception):
        pass

    def decide(cfg, reach, estimates, rngs):
        seen.append(np.array(estimates))
        raise Stop

    source = types.SimpleNamespace(success_border_cm=21.0)
    for calibration in (0.0, 0.03):
        cfg = override(ReplicationConfig(), **{"body.estimate_calibration": calibration})
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(experiments, "robot_presentations", lambda *a, **k: {"estimate_cm": est.copy()})
            mp.setattr(experiments, "decide_to_reach", decide)
            with pytest.raises(Stop):
                experiments.evaluate(cfg, RunSpec(body="robot"), source, None, None,
                                     types.SimpleNamespace(reach_exp1=None))
    assert np.array_equal(seen[0], est) and np.allclose(seen[1], 1.03 * est, rtol=1e-15)
    with pytest.raises(Exception, match="estimate_calibration"):
        override(ReplicationConfig(), **{"body.estimate_calibration": 0.7})
