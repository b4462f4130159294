"""A robot measurement is made once: however many runs and readings ask for it in one process
(the book's chapters share one cache on disk the same way), each simulated measurement -- a
walk-then-reach row, an executed command, the robot trials, the presentations' camera -- is
computed once and read from the cache after (:data:`replication.core.cache.ROBOT_MEASURED` counts
them), and a reading that executes nothing at test (``RunSpec.execute_reach_for_ball = False``: the
sensitivity and multiverse readings) reaches for no ball in PyBullet.

PyBullet's reaches and the presentations' camera are replaced by fakes (the trace is what is
tested, not the physics); the robot trials are the real ones (seconds, kinematic)."""
import dataclasses

import numpy as np
import pytest

from replication.core import cache

from replication.study import presentations
from replication.core.config import ReplicationConfig, override
from replication.study.experiments import run, run_spec
from replication.robot import command_outcomes

pytestmark = pytest.mark.slow  # the robot trials run in PyBullet


def _fake_job(n, step_length_cm, commands, ball_below_cm):
    """The free robot walks ``n`` steps (90 % of each commanded) and its palm ends at the command,
    at most 22.3 cm ahead of the walked shoulder, at the ball's offset and height."""
    advance = 0.9 * n * step_length_cm
    return {"advance_cm": advance, "drift_cm": 0.0, "fell": False,
            "palms": [[advance + min(float(t), 22.3), float(y), -ball_below_cm] for t, y in commands]}


def _fake_presentations(d, lat, progress=False, ball_below_cm=None):
    return {"estimate_cm": [[x * 1.002] * len(lat[0]) for x in d], "hand_error_cm": [[0.0] * len(lat[0]) for _ in d],
            "palm_ahead_cm": [[x] * len(lat[0]) for x in d]}


def test_a_robot_measurement_is_made_once_and_a_prediction_reading_reaches_for_no_ball(cache_dir, monkeypatch):
    reached = []  # (what, step count, command) of every PyBullet reach the runs asked for
    real_run_jobs = command_outcomes._run_jobs

    def run_jobs(jobs, step_length_cm, workers, progress, desc, ball_below_cm):
        reached.extend((desc, n, tuple(c)) for _key, n, cmds in jobs for c in cmds)
        return real_run_jobs(jobs, step_length_cm, 1, progress, desc, ball_below_cm)  # one process: the fakes' calls stay here

    monkeypatch.setattr(command_outcomes, "_walk_then_reach_job", _fake_job)
    monkeypatch.setattr(command_outcomes, "_run_jobs", run_jobs)
    monkeypatch.setattr(presentations, "measure_presentations", _fake_presentations)
    monkeypatch.setattr(cache, "ROBOT_MEASURED", type(cache.ROBOT_MEASURED)())
    executed = []  # the step count of every command executed at test, whatever it is labelled
    real_palms = presentations.command_palms
    monkeypatch.setattr(presentations, "command_palms", lambda step, cmds, progress=False, **kw: (
        executed.extend(int(n) for n, _t, _y in cmds) or real_palms(step, cmds, progress, **kw)))
    cfg, spec = ReplicationConfig(), run_spec(n_seeds=2, quick=True)
    predicted = dataclasses.replace(spec, execute_reach_for_ball=False)

    def executed_commands():
        return {k for k in cache.ROBOT_MEASURED if k[0] == "walk-reach-command"}

    first = run(cfg, spec, cache_dir=cache_dir)
    n_first = len(reached)
    assert n_first and cache.ROBOT_MEASURED and max(cache.ROBOT_MEASURED.values()) == 1
    assert first["presentations"]["source"] == presentations.PRESENTATIONS_SOURCE
    assert run(cfg, spec, cache_dir=cache_dir) == first and len(reached) == n_first  # all read back
    # A reading with another border (other test distances) that executes nothing at test: new
    # camera presentations, no reach in PyBullet, the reach for the ball from the training body.
    before = executed_commands()
    other = run(override(cfg, **{"protocol.success_tolerance_cm": 0.75}), predicted, cache_dir=cache_dir)
    assert other["distances_cm"] != first["distances_cm"]
    assert len(reached) == n_first and executed_commands() == before
    assert other["presentations"]["source"] == presentations.PRESENTATIONS_SOURCE_PREDICTED
    # An executed reading with other distances executes only the commands not executed before.
    printed = run(override(cfg, **{"protocol.distance_anchor": "printed"}), spec, cache_dir=cache_dir)
    assert printed["distances_cm"] != first["distances_cm"] and len(reached) > n_first
    assert max(cache.ROBOT_MEASURED.values()) == 1
    # the walking-enabled commands are the table's cells: the only commands executed at test are
    # the presentations' standing reaches for the ball (no walk is executed again)
    assert executed and all(n == 0 for n in executed)
    for what in {w for w, _n, _c in reached}:
        mine = [(n, c) for w, n, c in reached if w == what]
        assert len(mine) == len(set(mine)), f"{what}: a command reached twice"


def test_the_training_bodys_reach_for_the_ball_is_its_standing_row(cache_dir, monkeypatch):
    """``execute=False``: the reach for the ball is the training body's palm for the standing
    command (0 steps, the ball's distance, its offset); nothing is executed."""
    monkeypatch.setattr(presentations, "measure_presentations", _fake_presentations)
    monkeypatch.setattr(presentations, "command_palms", lambda *a, **k: pytest.fail("executed in PyBullet"))

    class Body:
        below_cm = 3.0

        def palm(self, target, n_steps, lateral_cm):
            assert np.all(np.asarray(n_steps) == 0)
            t = np.asarray(target, float)
            return np.stack([t - 0.5, np.broadcast_to(lateral_cm, t.shape), np.full(t.shape, -3.0)], axis=-1)

    cfg = override(ReplicationConfig(), **{"protocol.distances_cm": (14.84, 22.84), "protocol.trials_per_distance": 4})
    pres = presentations.robot_presentations(cfg, np.random.default_rng(0), cache_dir, source=Body(),
                                             execute=False)
    np.testing.assert_allclose(pres["hand_error_cm"], 0.5, atol=1e-12)
    assert pres["success"].all() and pres["source"] == presentations.PRESENTATIONS_SOURCE_PREDICTED
    with pytest.raises(ValueError, match="training body"):
        presentations.robot_presentations(cfg, np.random.default_rng(0), cache_dir, execute=False)


def test_readings_split_over_processes_measure_everything_first_in_the_parent(cache_dir, monkeypatch):
    """``run_many`` split over processes measures every robot measurement its readings need in
    the parent before it forks (``readings._warm_sources``): the children only read the cache, so
    no measurement is made twice or by two processes at once.  Checked in one process: after the
    warm-up, the readings' runs measure nothing."""
    from replication.study import readings
    from replication.study.multiverse.run import reading_spec

    monkeypatch.setattr(command_outcomes, "_walk_then_reach_job", _fake_job)
    monkeypatch.setattr(presentations, "measure_presentations", _fake_presentations)
    monkeypatch.setattr(cache, "ROBOT_MEASURED", type(cache.ROBOT_MEASURED)())
    spec = reading_spec(run_spec(n_seeds=2, quick=True), 2)
    base = ReplicationConfig()
    cfgs = [base, override(base, **{"protocol.success_tolerance_cm": 0.75}),
            override(base, **{"body.step_length_cm": 5.0}), override(base, **{"protocol.distance_anchor": "printed"})]
    readings._warm_sources(cfgs, spec, cache_dir, False)
    warmed = dict(cache.ROBOT_MEASURED)
    kinds = {k[0] for k in warmed}
    assert {"walk-then-reach-row", "presentations"} <= kinds and max(warmed.values()) == 1
    readings._run_batch(cfgs, spec, cache_dir)
    assert dict(cache.ROBOT_MEASURED) == warmed  # the readings measured nothing more
