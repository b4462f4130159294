"""One body for the walking-enabled test: the balls the networks are trained on and tested with
stand at the offsets the palm table measured, and a command's outcome is its table cell -- which
is what executing the command afresh in PyBullet does, checked at the border distance, where
success is decided by thousandths of a centimetre."""
import numpy as np
import pytest

from replication.study import presentations
from replication.core.config import ReplicationConfig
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


def _fresh_palm(n_steps: int, step_cm: float, target_cm: float, lateral_cm: float) -> list:
    """One command in a world of its own: settle, walk, arms' motors aimed at the rest pose (as
    the table's jobs aim them before each reach), reach once -- no snapshot, no restore, no other
    reach before it (the table's jobs restore a walked snapshot before each of theirs)."""
    from replication.robot import body
    from replication.robot import walk as walk_mod
    from replication.robot.sim import World

    with World(fixed_base=False) as w:
        walk_mod.settle_standing(w)
        sh0 = w.shoulder_position("L")
        walk_mod.walk(w, n_steps, step_cm / 100)
        w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
        return command_outcomes._palm_after_reach(w, target_cm, lateral_cm, sh0)


@pytest.mark.slow
def test_a_command_executed_afresh_is_its_table_cell_at_the_border():
    """The walking-enabled outcome is read from the walk-then-reach table; that is sound only if
    the table's cell is what the command does when executed on its own.  Two independent
    executions: the table (one walk per step count, the walked state restored before each of its
    reaches) and each command alone in a fresh world.  At the border distance the stretched arm's
    best errors lie within ~0.01 cm of the tolerance, so any difference flips trials: they must be
    equal to the bit, after a walk too."""
    targets = (22.0, 23.0)
    grid = command_outcomes.lateral_grid(1.0)
    table = command_outcomes.measure_walk_then_reach(1, 4.0, targets, grid, workers=1)
    palms = table["palm_rel_initial_shoulder_cm"]
    data = {"trials": {"true_cm": list(np.linspace(13, 40, 8)), "estimate_cm": list(np.linspace(13, 40, 8))}}
    source = trials.measured_body(data, {**table, "lateral_jitter_cm": 1.0}, TOL)
    d = source.success_border_cm
    near_tol = 0
    for n, k, j in ((0, 0, 0), (0, 1, 2), (1, 1, 1)):
        fresh = _fresh_palm(n, 4.0, targets[k], grid[j])
        assert fresh == palms[n][k][j], (n, targets[k], grid[j])
        err = command_outcomes.hand_error_cm(np.array(fresh), d, table["ball_below_shoulder_cm"], grid[j])
        near_tol += int(abs(float(err) - TOL) < 0.05)
    assert near_tol > 0  # the check is at the knife edge it is meant for


def test_the_best_hand_error_is_the_smallest_over_every_measured_command():
    """``best_hand_error`` (the Exp. 2 page's "where the ball's placement decides") is the minimum
    over every step count and measured target of the cell's hand error, at each grid offset."""
    grid = np.array([-1.0, 0.0, 1.0])
    body = _body(grid, 1.0)
    d = np.array([19.5, 20.4, 22.0])
    (best,) = presentations.best_hand_error(body, d, grid.tolist())  # one step count: standing
    assert best.shape == (3, 3)
    for i, x in enumerate(d):
        for j, y in enumerate(grid):
            cells = [float(np.linalg.norm(np.array(body.palm_cm[0, k, j]) - [x, y, -BELOW])) for k in range(2)]
            assert best[i, j] == pytest.approx(min(cells), abs=1e-12)
    # the palms follow the ball sideways: a ball 1 cm past the farthest target misses by 1 cm
    assert best[2].tolist() == pytest.approx([1.0, 1.0, 1.0])


def test_the_best_hand_error_keeps_each_step_count_and_offset_apart():
    """Two step counts (the second walks 4 cm) and palms that follow the ball sideways only part
    of the way: a wrong step row or a wrong offset column changes the answer."""
    grid = np.array([-1.0, 0.0, 1.0])
    targets = np.array([20.0, 21.0])
    palm = np.array([[[[t + 4.0 * n, 0.8 * y, -BELOW] for y in grid] for t in targets] for n in range(2)])
    est = np.linspace(13, 40, 8)
    body = MeasuredBody(est, est, targets, palm, BELOW, np.array([0.0, 4.0]), lateral_cm=grid, lateral_jitter_cm=1.0)
    d = np.array([21.0, 24.5])
    best = presentations.best_hand_error(body, d, grid.tolist())
    assert best.shape == (2, 2, 3)
    for n in range(2):
        for i, x in enumerate(d):
            for j, y in enumerate(grid):
                want = min(float(np.linalg.norm(palm[n, k, j] - [x, y, -BELOW])) for k in range(2))
                assert best[n, i, j] == pytest.approx(want, abs=1e-12), (n, x, y)
    assert best[0, 0].tolist() == pytest.approx([0.2, 0.0, 0.2])  # standing, the offset's miss
    assert best[1, 1, 1] == pytest.approx(0.5)  # after the walk the palms stand at 24 and 25 cm
