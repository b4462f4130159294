"""One body for the walking-enabled test: the balls the networks are trained on and tested with
stand at the offsets the palm table measured, so that what the training body predicts for a
command is what executing it in PyBullet does -- checked at the border distance, where success is
decided by thousandths of a centimetre (the executed-vs-predicted agreement failed there while the
jitter was continuous and the palm interpolated between grid offsets)."""
import numpy as np
import pytest

from replication import presentations
from replication.config import ReplicationConfig
from replication.model.bodies import MeasuredBody, offsets_on_grid
from replication.model.steps import lateral_offsets
from replication.robot import command_outcomes
from replication.robot import training_data as trials

CFG = ReplicationConfig()
TOL = CFG.protocol.success_tolerance_cm
BELOW = 3.0


def _body(grid, jitter):
    targets = np.array([20.0, 21.0])
    palm = np.array([[[[t, y, -BELOW] for y in grid] for t in targets]])
    est = np.linspace(13, 40, 8)
    return MeasuredBody(est, est, targets, palm, BELOW, np.zeros(1), lateral_cm=grid, lateral_jitter_cm=jitter)


def test_offsets_on_grid_draws_each_grid_offset_alike():
    grid = [-1.0, 0.0, 1.0]
    u = np.array([0.0, 0.3333, 1 / 3, 0.5, 0.6667, 0.9999999])
    assert offsets_on_grid(grid, u).tolist() == [-1.0, -1.0, 0.0, 0.0, 1.0, 1.0]
    y = offsets_on_grid(grid, np.random.default_rng(0).random(30000))
    counts = np.array([np.sum(y == g) for g in grid])
    assert counts.sum() == 30000 and np.all(np.abs(counts / 30000 - 1 / 3) < 0.01)
    assert offsets_on_grid([0.0], np.array([0.2, 0.9])).tolist() == [0.0, 0.0]


def test_training_and_test_balls_stand_at_the_tables_offsets():
    u = np.random.default_rng(1).random(1000)
    body = _body(command_outcomes.lateral_grid(1.0), 1.0)
    assert body.jitter_offsets_cm.tolist() == [-1.0, 0.0, 1.0]
    train = lateral_offsets(body, u)
    test = presentations.presentation_offsets(1.0, u)
    assert np.array_equal(train, test)  # the same draw, one distribution for training and test
    assert set(np.unique(train).tolist()) == {-1.0, 0.0, 1.0}
    # there, the body's palm is the measured one: no interpolation between grid offsets
    pos, f = body.lateral_weights(train)
    assert np.all((f == 0.0) | (f == 1.0))
    assert presentations.presentation_offsets(0.0, u).tolist() == [0.0] * 1000
    # a grid wider than the jitter: only the offsets within it are drawn
    wide = _body(np.array([-2.0, -1.0, 0.0, 1.0, 2.0]), 1.0)
    assert set(np.unique(lateral_offsets(wide, u)).tolist()) == {-1.0, 0.0, 1.0}
    with pytest.raises(ValueError, match="fewer than 2 offsets"):
        _body(np.array([-2.0, 0.0, 2.0]), 1.5)


class _FixedNet:
    def __init__(self, n_inputs, n_actions, action):
        self._q = np.zeros((1, n_inputs, n_actions))
        self._q[..., action] = 1.0

    def q_map(self):
        return self._q


class _Nets:
    def __init__(self, walk, reach_exp2):
        self.walk, self.reach_exp2 = walk, reach_exp2


@pytest.mark.slow
def test_the_training_body_predicts_each_executed_presentation_at_the_border(cache_dir):
    """Two independent things: the training body's hand error for a command (the palm table,
    measured once per step count on the lateral grid) and the command walked and reached afresh in
    PyBullet at the presentation's own offset.  At the border distance the stretched arm's best
    errors lie within ~0.01 cm of the tolerance, so any difference between them (an interpolation
    of the palm between offsets: up to ~0.01 cm there) flips trials; they must be equal."""
    import dataclasses

    targets = (22.0, 23.0, 24.0)
    grid = command_outcomes.lateral_grid(1.0)
    table = command_outcomes.measure_walk_then_reach(0, 4.0, targets, grid, workers=1)
    data = {"trials": {"true_cm": list(np.linspace(13, 40, 8)), "estimate_cm": list(np.linspace(13, 40, 8))}}
    source = trials.measured_body(data, {**table, "lateral_jitter_cm": 1.0}, TOL)
    d = source.success_border_cm
    lateral = presentations.presentation_offsets(1.0, np.random.default_rng(0).random((1, 6)))
    assert len(set(lateral.ravel().tolist())) > 1
    cfg = dataclasses.replace(CFG, protocol=dataclasses.replace(CFG.protocol, distances_cm=(d,),
                                                                   trials_per_distance=6))
    pres = {"estimate_cm": np.full((1, 6), d), "lateral_cm": lateral}
    near_tol = 0
    for t in targets:
        k = int(round((t - cfg.reach.action_offset) / cfg.reach.action_bin))
        nets = _Nets(_FixedNet(cfg.coding.n_units, cfg.walk.n_actions, 0),
                     _FixedNet(cfg.coding.n_units, cfg.reach.n_actions, k))
        out = presentations.walking_enabled_test(cfg, nets, source, pres, table, cache_dir)
        assert np.all(out["target_cm"] == t) and np.all(out["steps"] == 0)
        ex, pr = out["hand_error_cm"], out["predicted_hand_error_cm"]
        np.testing.assert_allclose(pr, ex, rtol=0, atol=1e-9)
        assert np.array_equal(out["success"], out["predicted_success"])
        near_tol += int(np.sum(np.abs(ex - TOL) < 0.05))
    assert near_tol > 0  # the test is at the knife edge it is meant for
