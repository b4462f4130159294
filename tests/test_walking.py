"""Walking enabled, executed as presented: each presentation's commands walked and reached in
PyBullet at its own sideways offset, beside the training body's prediction; the margins; the
lateral grid of the training body."""
import dataclasses

import numpy as np
import pytest

from replication.study import presentations
from replication.core.config import ReplicationConfig
from replication.robot import command_outcomes
from replication.robot import training_data as trials

CFG = ReplicationConfig()
TOL = CFG.protocol.success_tolerance_cm
BELOW = 3.0


class FixedNet:
    """A stand-in network whose greedy action is the same for every input (q_map only)."""

    def __init__(self, n_inputs: int, n_actions: int, action: int, n_seeds: int = 1):
        q = np.zeros((n_seeds, n_inputs, n_actions))
        q[..., action] = 1.0
        self._q = q

    def q_map(self):
        return self._q


@dataclasses.dataclass
class Nets:
    walk: FixedNet
    reach_exp2: FixedNet


def test_lateral_grid_spans_the_jitter():
    assert command_outcomes.lateral_grid(1.0) == [-1.0, 0.0, 1.0]
    assert command_outcomes.lateral_grid(0.0) == [0.0]
    assert command_outcomes.lateral_grid(2.0, 5) == [-2.0, -1.0, 0.0, 1.0, 2.0]
    with pytest.raises(ValueError, match="jitter"):
        command_outcomes.lateral_grid(-1.0)
    with pytest.raises(ValueError, match="increasing"):
        command_outcomes.measure_walk_then_reach(0, 4.0, (20.0,), (1.0, -1.0))


def test_interpolating_the_lateral_grid():
    grid = np.array([-1.0, 0.0, 1.0])
    palms = np.arange(2 * 1 * 3 * 3, dtype=float).reshape(2, 1, 3, 3)
    mid = trials.interpolate_lateral(grid, palms, 0.5)
    assert np.allclose(mid, 0.5 * (palms[:, :, 1] + palms[:, :, 2]))
    assert np.allclose(trials.interpolate_lateral(grid, palms, -1.0), palms[:, :, 0])
    with pytest.raises(ValueError, match="outside"):
        trials.interpolate_lateral(grid, palms, 1.5)


def _palms(e_along, off=0.0, d=20.0, y=0.0):
    e = np.asarray(e_along, float)
    return np.stack([d + e, np.full_like(e, y + off), np.full_like(e, -BELOW)], axis=-1)


@pytest.mark.parametrize("errors,off,farther,nearer", [
    ([0.5] * 20, 0.0, 0.5, 1.5),            # all succeed: a 0.5 cm overshoot or 1.5 cm undershoot fails them
    ([0.99] * 20, 0.0, 0.01, 1.99),          # the knife edge: 0.01 cm
    ([1.2] * 20, 0.0, None, 0.2),            # all fail: 0.2 cm nearer makes them succeed
    ([0.0] * 20, 0.6, 0.8, 0.8),             # off the line by 0.6 cm: along-line room sqrt(1 - 0.36)
    ([0.0] * 20, 1.0, None, None),           # off the line by the tolerance: nothing flips it
    ([0.5] * 19 + [5.0], 0.0, 0.5, 1.5),     # 95 % succeed: still the "all cases" status
    ([0.5] * 18 + [5.0] * 2, 0.0, None, None),  # 90 %: no uniform shift brings the two misses in
])
def test_overshoot_margin(errors, off, farther, nearer):
    m = presentations.overshoot_margin(_palms(errors, off), 20.0, 0.0, BELOW, TOL, 95.0)
    for got, want in ((m["farther"], farther), (m["nearer"], nearer)):
        assert (got is None) if want is None else got == pytest.approx(want, abs=1e-6)


def test_predicted_error_uses_the_offset_for_a_measured_body():
    table = {"targets_cm": [20.0, 21.0], "lateral_cm": [-1.0, 0.0, 1.0], "advance_cm": [0.0],
             "ball_below_shoulder_cm": BELOW, "lateral_jitter_cm": 1.0,
             "palm_rel_initial_shoulder_cm": [[[[t, y, -BELOW] for y in (-1.0, 0.0, 1.0)] for t in (20.0, 21.0)]]}
    data = {"trials": {"true_cm": list(np.linspace(13, 40, 8)), "estimate_cm": list(np.linspace(13, 40, 8))}}
    body = trials.measured_body(data, table, TOL)
    on_line = presentations.predicted_error(body, np.array([20.0]), 20.0, np.array([0]), 0.0)
    assert on_line == pytest.approx([0.0], abs=1e-9)
    if "lateral_cm" in {f.name for f in dataclasses.fields(type(body))}:
        # a body with a lateral axis: the palm follows the ball sideways
        assert presentations.predicted_error(body, np.array([20.0]), 20.0, np.array([0]), 0.5) == pytest.approx([0.0], abs=1e-9)
    else:
        # a body on the shoulder line only: the offset is a miss
        assert presentations.predicted_error(body, np.array([20.0]), 20.0, np.array([0]), 0.5) == pytest.approx([0.5])


@pytest.mark.slow
def test_moving_a_presentation_sideways_changes_its_outcome():
    """The walking-enabled trial's outcome is the table's cell at the presentation's own offset: the same
    command for a ball moved 1 cm sideways ends elsewhere, so a ball placed between the two
    trials' success borders is hit on the line and missed beside it (or the other way round)."""
    target, lateral = 23.0, (0.0, 1.0)
    ex = command_outcomes.execute_commands(4.0, [(0, target, y) for y in lateral], workers=1)
    palm = np.array(ex["palm_rel_initial_shoulder_cm"])
    off = np.hypot(palm[:, 1] - np.array(lateral), palm[:, 2] + ex["ball_below_shoulder_cm"])
    border = palm[:, 0] + np.sqrt(TOL ** 2 - off ** 2)  # farthest ball each palm hits within TOL
    assert abs(border[0] - border[1]) > 1e-3  # the offset moves the executed palm
    d = float(border.mean())  # between the two borders

    cfg = dataclasses.replace(CFG, protocol=dataclasses.replace(CFG.protocol, distances_cm=(d,),
                                                                   trials_per_distance=2))
    k = int(round((target - cfg.reach.action_offset) / cfg.reach.action_bin))
    nets = Nets(FixedNet(cfg.coding.n_units, cfg.walk.n_actions, 0),
                FixedNet(cfg.coding.n_units, cfg.reach.n_actions, k))
    table = command_outcomes.measure_walk_then_reach(0, 4.0, (22.0, 23.0), (-1.0, 0.0, 1.0), workers=1)
    data = {"trials": {"true_cm": list(np.linspace(13, 40, 8)), "estimate_cm": list(np.linspace(13, 40, 8))}}
    source = trials.measured_body(data, {**table, "lateral_jitter_cm": 1.0}, TOL)

    def run(lat):
        pres = {"estimate_cm": np.array([[d, d]]), "lateral_cm": np.array([lat])}
        return presentations.walking_enabled_test(cfg, nets, source, pres, table)

    moved = run([0.0, 1.0])  # the second presentation moved 1 cm sideways
    same = run([0.0, 0.0])
    assert moved["distinct_commands"] == 2 and same["distinct_commands"] == 1
    assert moved["target_cm"][0, 0, 1] == target and moved["steps"][0, 0, 1] == 0
    e_on, e_side = moved["hand_error_cm"][0, 0]
    assert e_on == pytest.approx(same["hand_error_cm"][0, 0, 1])
    assert abs(e_side - e_on) > 1e-3
    assert moved["success"][0, 0, 0] != moved["success"][0, 0, 1]
    assert bool(same["success"][0, 0, 0]) == bool(same["success"][0, 0, 1])
    # the error is the fresh simulation's at that offset (the table's cell), not an interpolation
    fresh = command_outcomes.hand_error_cm(palm[1], d, ex["ball_below_shoulder_cm"], 1.0)
    assert e_side == pytest.approx(float(fresh), abs=1e-9)
    # success is derived from the errors at the run's tolerance
    assert np.array_equal(moved["success"], moved["hand_error_cm"] < TOL)
    assert np.array_equal(moved["success_le"], moved["hand_error_cm"] <= TOL)
