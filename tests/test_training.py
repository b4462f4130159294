"""Training loops: batched == alone (bit for bit), a plain per-step oracle, determinism, learning."""
import numpy as np
import pytest

from replication.core.config import ReplicationConfig, override
from replication.study.protocol import border_of_reachable_space
from replication.core.rng import seed_rngs
from replication.model.network import QNetwork
from replication.model.training import train
from replication.model.bodies import AnalyticBody, steps_needed

from replication.model.oracle import plain_loop_exp1

CFG = override(ReplicationConfig(), **{"training.chunk_steps": 500})
SRC = AnalyticBody(CFG.body)


def _train(seeds, steps, walk=False, engine="auto"):
    reach = QNetwork.initialise(CFG.reach, 62, seed_rngs(seeds, "reach_init"))
    w = QNetwork.initialise(CFG.walk, 62, seed_rngs(seeds, "walk_init")) if walk else None
    rng = seed_rngs(seeds, "exp2" if walk else "exp1")
    rngs_range = (13.0, 33.0) if walk else (13.0, 142.0)
    train(CFG, SRC, reach, rng, steps=steps, walk=w, distance_range=rngs_range, engine=engine)
    return reach, w


@pytest.mark.parametrize("engine", ["numpy", "fast"])
@pytest.mark.parametrize("walk", [False, True])
def test_batched_training_equals_training_each_seed_alone(walk, engine):
    seeds = [3, 1, 4, 15, 9]
    batch, bw = _train(seeds, 1500, walk, engine)
    for i, s in enumerate(seeds):
        alone, aw = _train([s], 1500, walk, engine)
        assert np.array_equal(batch.v[i], alone.v[0]) and np.array_equal(batch.w[i], alone.w[0])
        if walk:
            assert np.array_equal(bw.v[i], aw.v[0]) and np.array_equal(bw.w[i], aw.w[0])


def test_same_seed_same_bits():
    a, _ = _train([7, 8], 800)
    b, _ = _train([7, 8], 800)
    assert a.v.tobytes() == b.v.tobytes() and a.w.tobytes() == b.w.tobytes()


@pytest.mark.parametrize("engine", ["numpy", "fast"])
def test_batched_trainer_agrees_with_the_plain_oracle(engine):
    seeds = [0, 5]
    batch, _ = _train(seeds, 2000, engine=engine)
    for i, s in enumerate(seeds):
        v, w = plain_loop_exp1(CFG, SRC, s, 2000)
        np.testing.assert_allclose(batch.v[i], v, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(batch.w[i], w, rtol=1e-9, atol=1e-12)


def test_reach_network_learns_a_border_near_the_arm():
    """Statistical test, seeded: 8 seeds, full 50,000 steps, analytic body (arm 21.7 cm)."""
    seeds = list(range(8))
    reach = QNetwork.initialise(CFG.reach, 62, seed_rngs(seeds, "reach_init"))
    train(CFG, SRC, reach, seed_rngs(seeds, "exp1"), steps=50_000, distance_range=(13, 142))
    b = border_of_reachable_space(CFG, reach)
    assert np.all(np.isfinite(b))
    assert 19.0 < np.mean(b) < 25.0  # within ~one input unit either side of 21.7 cm
    q = reach.q_map().max(-1)
    assert q[:, 0].mean() > 9 and q[:, 10:].max() < 2  # near: high reward predictions; far: none


def test_steps_needed_counts_whole_steps_against_the_success_border():
    # analytic body: arm 21.7 cm, tolerance 1 cm -> success border 22.7 cm; steps of 4 cm
    assert SRC.success_border_cm == pytest.approx(22.7)
    assert steps_needed([20.0, 22.6, 22.8, 26.6, 26.8], SRC).tolist() == [0, 0, 1, 1, 2]


def test_generator_count_must_match_seeds():
    reach = QNetwork.initialise(CFG.reach, 62, seed_rngs([1, 2], "reach_init"))
    with pytest.raises(ValueError, match="one per seed"):
        train(CFG, SRC, reach, seed_rngs([1], "exp1"), steps=10, distance_range=(13, 142))


def test_measured_body_fast_path_is_bit_identical_to_the_general_one():
    """The numpy engine's two measured-body paths (outcomes by index vs interpolated commands)."""
    from replication.model.bodies import MeasuredBody

    rng = np.random.default_rng(3)
    targets = np.arange(13.0, 75.0)
    palm = np.stack([np.stack([np.minimum(targets, 22.0) + 4 * n, 0.1 * rng.standard_normal(62),
                               -3 + 0.1 * rng.standard_normal(62)], axis=1) for n in range(4)])
    true = np.linspace(13, 142, 40)
    body = MeasuredBody(true, true * 1.03, targets, palm, 3.0, np.array([0.0, 4, 8, 12]))

    class Slow(MeasuredBody):
        def commands_match(self, reach_actions_cm):
            return False

    slow = Slow(true, true * 1.03, targets, palm, 3.0, np.array([0.0, 4, 8, 12]))
    for walk in (False, True):
        nets = []
        for b in (body, slow):
            reach = QNetwork.initialise(CFG.reach, 62, seed_rngs([1, 2], "reach_init"))
            w = QNetwork.initialise(CFG.walk, 62, seed_rngs([1, 2], "walk_init")) if walk else None
            train(CFG, b, reach, seed_rngs([1, 2], "exp2"), steps=1200, walk=w,
                  distance_range=(13.0, 33.0), engine="numpy")
            nets.append(reach)
        assert nets[0].v.tobytes() == nets[1].v.tobytes() and nets[0].w.tobytes() == nets[1].w.tobytes()


def test_both_bodies_provide_the_body_protocol_and_only_the_measured_one_the_indexed_fast_path():
    from replication.model.bodies import AnalyticBody, MeasuredBody
    from replication.model.body_interface import Body, IndexedBody

    members = [m for m in vars(Body) if not m.startswith("_")]
    assert {"estimate", "reach_error", "walk", "reach_border_cm"} <= set(members)
    for cls in (AnalyticBody, MeasuredBody):
        assert [m for m in members if not hasattr(cls, m)] == [], cls
    assert issubclass(MeasuredBody, IndexedBody) and not issubclass(AnalyticBody, IndexedBody)


def test_steps_needed_on_the_lateral_grid_is_the_general_rule():
    """The table lookup for balls at grid offsets (training balls and presentations) gives the
    numbers of the general rule (interpolated best errors) it replaces; off the grid the general
    rule answers."""
    from replication.model.bodies import MeasuredBody, offsets_on_grid

    rng = np.random.default_rng(5)
    targets = np.arange(13.0, 75.0)
    lat = np.array([-1.0, 0.0, 1.0])
    palm = np.stack([np.stack([np.stack([np.minimum(targets, 22.0) + 4.0 * n + 0.01 * rng.standard_normal(62),
                                         y + 0.05 * rng.standard_normal(62), -3 + 0.05 * rng.standard_normal(62)],
                                        axis=1) for y in lat], axis=1) for n in range(4)])
    true = np.linspace(13, 142, 40)
    body = MeasuredBody(true, true * 1.02, targets, palm, 3.0, 4.0 * np.arange(4.0), lateral_cm=lat,
                        lateral_jitter_cm=1.0)
    d = rng.uniform(13, 142, (50, 200))
    y = offsets_on_grid(lat, rng.random((50, 200)))
    ok = np.stack([body.best_error(d, n, y) < body.success_tolerance_cm for n in range(4)], -1)
    general = np.where(ok.any(-1), ok.argmax(-1), 3)
    got = steps_needed(d, body, y)
    assert got.dtype == np.int64 and got.shape == d.shape
    np.testing.assert_array_equal(got, general)
    assert set(np.unique(got)) > {0}  # the test covers more than one step count
    assert body.steps_needed_on_grid(d, y + 0.5 * (y < 1)) is None  # off the grid: the general rule
    off = steps_needed(d, body, 0.3)
    assert off.shape == d.shape
    assert steps_needed(20.0, body).shape == ()  # a scalar distance gives a 0-d array, as before
