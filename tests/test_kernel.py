"""The compiled kernel (engine "fast") against the numpy reference, and readings trained as rows.

What "identical" means here.  Both engines consume the same uniforms and compute the hand
errors, rewards and updates with the same IEEE operations in the same order.  Four things differ
in their last bits: the hidden layer's exp (scipy's expit calls the C library's exp; the kernel
its own vectorised one, with fused multiply-adds, within about an ulp), so the hidden activities;
the Q-values (numpy's batched matmul goes through BLAS, which blocks and fuses the 20-term sums;
the kernel sums them in order: a few ulp of the sum of |w y| apart); the softmax's arguments
(q / tau in numpy, q * (1 / tau) in the kernel: ~|q / tau| 1e-16 apart, up to ~1e-14 near the
temperature floor); and the softmax's exp (numpy's -- the C library's on a machine without
AVX-512 -- vs the kernel's).  A sampled action changes only if the uniform lands within ~1e-14
of a cumulative probability edge, so the tests assert:

* every learning curve (per-chunk mean reach reward, reach error, walk reward, walk hits)
  identical to the bit, with chunks of 100 steps;
* the weights within 1e-9 of the weights' scale (max(1, max |weight|)) at many recorded steps
  and at the end.  One differing decision would move a weight by lr (r - z) y ~ 1e-2 at once,
  so this also says that every decision was the same.  Rounding differences alone stay near
  1e-15 for the paper's readings (the median over this file's comparisons: 4e-16 of scale);
  they grow with the rewards: Eq. 3 as printed (rewards up to (rho - 27)^2 here) shared with
  the walking net drives weights to ~40 and the differences to ~1e-12 of that scale (the worst
  in this file: 8e-13 with the kernel's own hidden-layer exp, 3e-12 with the C library's before
  it).

Within the fast engine everything is bit for bit: a reading trained in a batch with other,
different readings equals the same reading trained alone.
"""
import dataclasses

import numpy as np
import pytest

from replication.core.config import ReplicationConfig, override
from replication.model.bodies import AnalyticBody, MeasuredBody
from replication.model.network import QNetwork
from replication.model.training import (TrainingJob, batch_groups, fast_engine_refuses, train,
                                        train_batch)
from replication.core.rng import seed_rngs

BASE = override(ReplicationConfig(), **{"training.chunk_steps": 100,
                                        "reach.temperature_decay_steps": 1500,
                                        "walk.temperature_decay_steps": 300,
                                        "reach.learning_rate_decay_steps": 700,
                                        "walk.learning_rate_decay_steps": 100})
TOL = 1e-9


def measured_body(step_cm=4.0, jitter=0.1, seed=3):
    """A synthetic measured body: 62 commands 13-74 cm, palm stops at ~22 cm, 0-3 steps."""
    rng = np.random.default_rng(seed)
    targets = np.arange(13.0, 75.0)
    palm = np.stack([np.stack([np.minimum(targets, 22.0) + step_cm * n, jitter * rng.standard_normal(62),
                               -3 + jitter * rng.standard_normal(62)], axis=1) for n in range(4)])
    true = np.linspace(13, 142, 40)
    return MeasuredBody(true, true * (1.03 + 0.02 * rng.standard_normal(40)), targets, palm, 3.0,
                        step_cm * np.arange(4.0))


BODIES = {"analytic": AnalyticBody(BASE.body), "measured": measured_body()}
VARIANTS = {
    "defaults": {},
    "binned, as printed": {"training.reach_error": "binned", "reach.reward_reading": "as_printed"},
    "post-walk, shared reward": {"training.exp2_reach_input": "post_walk",
                                 "training.walk_reward": "shared_reach_reward",
                                 "walk.reward_reading": "as_described", "walk.reward_radius": 2.0},
    "small nets, high floor": {"reach.hidden_units": 5, "walk.hidden_units": 7,
                               "reach.temperature_floor_fraction": 0.1, "reach.learning_rate0": 0.1},
}


def make_job(cfg, source, seeds, steps, walk, *, t0=0, rng_stream=None, record_every=None,
             dist=None):
    reach = QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init"))
    w = QNetwork.initialise(cfg.walk, cfg.coding.n_units, seed_rngs(seeds, "walk_init")) if walk else None
    tr = cfg.training
    if dist is None:
        dist = ((tr.exp2_distance_low_cm, tr.exp2_distance_high_cm) if walk
                else (tr.distance_low_cm, tr.distance_high_cm))
    snaps = {}
    rec = range(record_every, steps + 1, record_every) if record_every else ()
    job = TrainingJob(cfg, source, reach, seed_rngs(seeds, rng_stream or ("exp2" if walk else "exp1")),
                      steps, dist, w, t0, record_at=rec,
                      on_record=lambda r, ww, t: snaps.__setitem__(
                          t, (r.copy(), ww.copy() if ww is not None else None)))
    return job, snaps


def nets(job):
    return [job.reach] + ([job.walk] if job.walk is not None else [])


def assert_logs_equal(a, b):
    a, b = a.as_arrays(), b.as_arrays()
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def assert_nets_close(a, b, tol=TOL):
    for x, y in zip(a, b):
        scale = max(1.0, np.abs(x.v).max(), np.abs(x.w).max())
        assert np.abs(x.v - y.v).max() <= tol * scale and np.abs(x.w - y.w).max() <= tol * scale


def assert_nets_equal(a, b):
    for x, y in zip(a, b):
        assert x.v.tobytes() == y.v.tobytes() and x.w.tobytes() == y.w.tobytes()


def _engine_cases():
    """Every experiment x body x variant; the fast loop runs the 8 that cover every pair of the
    three factors (exp1 alternates the bodies over the variants, exp2 the other way round), the
    other 8 are marked slow (the full suite runs all 16)."""
    cases = []
    for walk, exp in ((False, "exp1"), (True, "exp2")):
        for i, variant in enumerate(VARIANTS):
            for j, body in enumerate(BODIES):
                fast = (i + j + walk) % 2 == 0
                cases.append(pytest.param(walk, body, variant, id=f"{exp}-{body}-{variant}",
                                          marks=() if fast else pytest.mark.slow))
    return cases


@pytest.mark.parametrize("walk, body, variant", _engine_cases())
def test_fast_engine_agrees_with_the_numpy_reference(walk, body, variant):
    cfg = override(BASE, **VARIANTS[variant])
    src = BODIES[body]
    steps = 2000
    runs = {}
    for engine in ("numpy", "fast"):
        job, snaps = make_job(cfg, src, [2, 7, 11], steps, walk, t0=300 if walk else 0,
                              record_every=250)
        log = train(job.cfg, job.source, job.reach, job.rngs, steps=steps, walk=job.walk,
                    distance_range=job.distance_range, reach_t0=job.reach_t0,
                    record_at=job.record_at, on_record=job.on_record, engine=engine)
        runs[engine] = (job, snaps, log)
    (jn, sn, ln), (jf, sf, lf) = runs["numpy"], runs["fast"]
    assert fast_engine_refuses(jf) is None
    assert_logs_equal(ln, lf)
    assert sorted(sn) == sorted(sf) == list(range(250, steps + 1, 250))
    for t in sn:
        assert_nets_close([x for x in sn[t] if x is not None], [x for x in sf[t] if x is not None])
    assert_nets_close(nets(jn), nets(jf))


def _readings(walk):
    """Different readings of one shape: schedules, rewards, ranges, bodies, reach_t0, inputs."""
    m2 = measured_body(step_cm=3.5, jitter=0.2, seed=9)
    return [
        (BASE, BODIES["analytic"], {}),
        (override(BASE, **{"reach.temperature_floor_fraction": 0.02, "walk.temperature_floor_fraction": 0.02,
                           "reach.softmax_temperature0": 5.0}), BODIES["measured"], {"t0": 500}),
        (override(BASE, **{"reach.learning_rate0": 0.1, "reach.learning_rate_decay_steps": 300,
                           "walk.learning_rate_decay_steps": 50, "training.reach_error": "binned"}),
         m2, {}),
        (override(BASE, **{"reach.reward_reading": "as_printed", "walk.reward_reading": "as_described",
                           "walk.reward_radius": 1.5, "training.walk_reward": "shared_reach_reward",
                           "training.exp2_reach_input": "post_walk",
                           "reach.reward_radius": 3.0}), BODIES["analytic"], {"dist": (15.0, 40.0)}),
        (override(BASE, **{"body.arm_reach_cm": 25.0, "body.hand_error_sd_cm": 0.5,
                           "body.estimate_rel_sd": 0.05}),
         AnalyticBody(override(BASE, **{"body.arm_reach_cm": 25.0, "body.hand_error_sd_cm": 0.5,
                                        "body.estimate_rel_sd": 0.05}).body), {"seeds": [4]}),
    ]


@pytest.mark.parametrize("walk", [False, True], ids=["exp1", "exp2"])
def test_a_reading_in_a_batch_equals_the_reading_alone(walk):
    steps = 1200

    def jobs():
        return [make_job(cfg, src, kw.get("seeds", [1, 5]), steps, walk, t0=kw.get("t0", 0),
                         dist=kw.get("dist"), record_every=300) for cfg, src, kw in _readings(walk)]

    batch = jobs()
    assert len(batch_groups([j for j, _ in batch])) == 1
    logs = train_batch([j for j, _ in batch], engine="fast")
    for i, (job, snaps) in enumerate(batch):
        alone, asnaps = jobs()[i]
        alog = train_batch([alone], engine="fast")[0]
        assert_logs_equal(logs[i], alog)
        assert_nets_equal(nets(job), nets(alone))
        assert sorted(snaps) == sorted(asnaps) == [300, 600, 900, 1200]
        for t in snaps:
            assert_nets_equal([x for x in snaps[t] if x is not None], [x for x in asnaps[t] if x is not None])
        ref, _ = jobs()[i]
        rlog = train_batch([ref], engine="numpy")[0]
        assert_logs_equal(logs[i], rlog)
        assert_nets_close(nets(job), nets(ref))


def test_batches_of_mixed_shapes_are_grouped_and_keep_their_order():
    cfgs = [BASE, override(BASE, **{"reach.hidden_units": 5}), BASE,
            override(BASE, **{"training.chunk_steps": 50})]
    jobs = [make_job(c, BODIES["analytic"], [3], 400, False)[0] for c in cfgs]
    assert batch_groups(jobs) == [[0, 2], [1], [3]]
    logs = train_batch(jobs)
    for c, job, log in zip(cfgs, jobs, logs):
        alone = make_job(c, BODIES["analytic"], [3], 400, False)[0]
        assert_logs_equal(log, train_batch([alone])[0])
        assert_nets_equal(nets(job), nets(alone))


def test_same_seed_same_bits_in_the_fast_engine():
    a = make_job(BASE, BODIES["measured"], [7, 8], 700, True)[0]
    b = make_job(BASE, BODIES["measured"], [7, 8], 700, True)[0]
    train_batch([a], engine="fast")
    train_batch([b], engine="fast")
    assert_nets_equal(nets(a), nets(b))


def test_on_chunk_sees_the_weights_of_its_own_reading():
    seen = {}
    jobs = []
    for name, src in BODIES.items():
        job = make_job(BASE, src, [1, 2], 300, False)[0]
        job.on_chunk = lambda net, t, name=name: seen.setdefault(name, []).append((t, net.v.copy()))
        jobs.append(job)
    train_batch(jobs, engine="fast")
    for name, src in BODIES.items():
        alone = make_job(BASE, src, [1, 2], 300, False)[0]
        mine = []
        alone.on_chunk = lambda net, t: mine.append((t, net.v.copy()))
        train_batch([alone], engine="fast")
        assert [t for t, _ in seen[name]] == [t for t, _ in mine] == [100, 200, 300]
        assert all(np.array_equal(x, y) for (_, x), (_, y) in zip(seen[name], mine))


class SlowMeasured(MeasuredBody):
    """A subclass (it might answer differently): the kernel must not assume it is a MeasuredBody."""


def test_unsupported_jobs_fall_back_to_numpy_or_are_refused():
    b = BODIES["measured"]
    slow = SlowMeasured(b.true_cm, b.estimate_cm, b.targets_cm, b.palm_cm, b.below_cm, b.advance_cm)
    job = make_job(BASE, slow, [1], 300, True)[0]
    assert "SlowMeasured" in fast_engine_refuses(job)
    with pytest.raises(ValueError, match="engine='fast' cannot train"):
        train_batch([job], engine="fast")
    ref = make_job(BASE, slow, [1], 300, True)[0]
    assert_logs_equal(train_batch([job])[0], train_batch([ref], engine="numpy")[0])
    assert_nets_equal(nets(job), nets(ref))  # auto: the numpy loop itself, bit for bit
    err = override(BASE, **{"coding.out_of_range": "error", "training.exp2_reach_input": "post_walk"})
    assert "out_of_range" in fast_engine_refuses(make_job(err, BODIES["analytic"], [1], 10, True)[0])
    many = override(BASE, **{"walk.n_actions": 6})
    assert "whole step counts" in fast_engine_refuses(make_job(many, b, [1], 10, True)[0])
    with pytest.raises(ValueError, match="engine"):
        train_batch([make_job(BASE, b, [1], 10, False)[0]], engine="gpu")


def test_train_defaults_to_the_fast_engine_where_it_can():
    a = make_job(BASE, BODIES["analytic"], [5], 500, True)[0]
    b = make_job(BASE, BODIES["analytic"], [5], 500, True)[0]
    train(a.cfg, a.source, a.reach, a.rngs, steps=500, walk=a.walk, distance_range=a.distance_range)
    train_batch([b], engine="fast")
    assert_nets_equal(nets(a), nets(b))


# ---------------------------------------------------------------------------------------------
# the lateral axis of the measured body
def lateral_body(jitter=2.0, seed=5):
    """A measured body with palm points for balls at lateral offsets -2, 0, 2 cm: the palm follows
    the ball sideways imperfectly (0.8 of the offset), so lateral balls are reached worse."""
    base = measured_body(seed=seed)
    lat = np.array([-2.0, 0.0, 2.0])
    palm = np.repeat(base.palm_cm, 3, axis=2)  # (n, K, 3 offsets, 3)
    palm[:, :, :, 1] += 0.8 * lat[None, None, :]
    return MeasuredBody(base.true_cm, base.estimate_cm, base.targets_cm, palm, base.below_cm,
                        base.advance_cm, lateral_cm=lat, lateral_jitter_cm=jitter)


def test_a_single_lateral_offset_is_todays_table():
    b = BODIES["measured"]
    b4 = MeasuredBody(b.true_cm, b.estimate_cm, b.targets_cm, b.palm_cm.reshape(4, 62, 1, 3), b.below_cm,
                      b.advance_cm, lateral_cm=[0.0])
    assert b.palm_cm.shape == (4, 62, 1, 3)
    for walk in (False, True):
        jobs = [make_job(BASE, body, [1, 2], 600, walk)[0] for body in (b, b4)]
        for engine in ("numpy", "fast"):
            for job in jobs:
                job.reach = QNetwork.initialise(BASE.reach, 62, seed_rngs([1, 2], "reach_init"))
                job.rngs = seed_rngs([1, 2], "exp2" if walk else "exp1")
                if walk:
                    job.walk = QNetwork.initialise(BASE.walk, 62, seed_rngs([1, 2], "walk_init"))
            logs = train_batch(jobs[:1], engine=engine) + train_batch(jobs[1:], engine=engine)
            assert_logs_equal(*logs)
            assert_nets_equal(nets(jobs[0]), nets(jobs[1]))


def test_lateral_hand_error_interpolates_the_palm_across_the_grid():
    body = lateral_body()
    k, n, d = np.array([5, 9]), 1, np.array([20.0, 23.0])
    for y in (-2.0, 0.0, 2.0):  # on grid points: the measured palm itself
        l = int(np.flatnonzero(body.lateral_cm == y)[0])
        palm = body.palm_cm[n, k, l]
        want = np.sqrt((palm[:, 0] - d) ** 2 + (palm[:, 1] - y) ** 2 + (palm[:, 2] + body.below_cm) ** 2)
        assert np.array_equal(body.reach_error_at(k, d, n, y), want)
        np.testing.assert_allclose(body.reach_error(body.targets_cm[k], d, None, n, y), want, rtol=1e-12)
    mid = 0.5 * (body.palm_cm[n, k, 1] + body.palm_cm[n, k, 2])  # y = 1: halfway from 0 to 2
    want = np.sqrt((mid[:, 0] - d) ** 2 + (mid[:, 1] - 1.0) ** 2 + (mid[:, 2] + body.below_cm) ** 2)
    np.testing.assert_allclose(body.reach_error_at(k, d, n, 1.0), want, rtol=1e-12)
    # the palm follows the ball 0.8 of the way: 0.2 of the offset remains as error
    assert body.best_error(20.0, 0, 2.0) > body.best_error(20.0, 0, 0.0)
    assert np.all(body.best_error(np.array([20.0, 20.0]), 0, np.array([-1.0, 1.0])) >= body.best_error(20.0, 0, 0.0))
    with pytest.raises(ValueError, match="lateral offset 3.00 cm was not measured"):
        body.reach_error(30.0, 20.0, None, 0, 3.0)
    with pytest.raises(ValueError, match="measure the palm over the jitter's range"):
        lateral_body(jitter=2.5)
    b = BODIES["measured"]
    with pytest.raises(ValueError, match="jitter"):
        MeasuredBody(b.true_cm, b.estimate_cm, b.targets_cm, b.palm_cm, b.below_cm, b.advance_cm,
                     lateral_jitter_cm=1.0)
    assert "lateral_jitter_cm" in body.describe() and "lateral_cm" not in b.describe()


@pytest.mark.parametrize("variant", ["defaults", "post-walk, shared reward"])
@pytest.mark.parametrize("walk", [False, True], ids=["exp1", "exp2"])
def test_lateral_jitter_trains_alike_in_both_engines_and_in_a_batch(walk, variant):
    cfg = override(BASE, **VARIANTS[variant])
    body = lateral_body()
    runs = {}
    for engine in ("numpy", "fast"):
        job, snaps = make_job(cfg, body, [3, 4], 1500, walk, record_every=300)
        runs[engine] = (job, snaps, train_batch([job], engine=engine)[0])
    (jn, sn, ln), (jf, sf, lf) = runs["numpy"], runs["fast"]
    assert_logs_equal(ln, lf)
    for t in sn:
        assert_nets_close([x for x in sn[t] if x is not None], [x for x in sf[t] if x is not None])
    assert_nets_close(nets(jn), nets(jf))
    # in a batch with a reading on the plain measured body and one on the analytic body
    batch = [make_job(cfg, src, [3, 4], 1500, walk)[0] for src in (BODIES["measured"], body, BODIES["analytic"])]
    train_batch(batch, engine="fast")
    assert_nets_equal(nets(batch[1]), nets(jf))
    # the jitter is drawn and used: without it the same seeds train differently
    still = make_job(cfg, dataclasses.replace(body, lateral_jitter_cm=0.0), [3, 4], 1500, walk)[0]
    train_batch([still], engine="fast")
    assert not np.array_equal(still.reach.w, jf.reach.w)


def test_train_both_batch_equals_train_both_reading_by_reading():
    from replication.study.experiments import _train_both, quick_config, train_both_batch

    small = override(quick_config(ReplicationConfig()), **{"training.reach_steps": 600, "training.exp2_steps": 400,
                                                           "training.chunk_steps": 250})
    items = [(small, BODIES["analytic"], [0, 1]),
             (override(small, **{"training.exp2_reach_input": "post_walk",
                                 "training.exp2_restart_reach_schedule": False}), BODIES["measured"], [2]),
             (override(small, **{"reach.hidden_units": 5, "training.exp2_reach_from_exp1": False}),
              BODIES["analytic"], [0, 1]),
             (override(small, **{"walk.learning_rate_decay_steps": 50}), lateral_body(), [3, 4])]
    for (cfg, src, seeds), got in zip(items, train_both_batch(items)):
        want = _train_both(cfg, src, seeds)
        for a, b in ((got.reach_exp1, want.reach_exp1), (got.reach_exp2, want.reach_exp2), (got.walk, want.walk)):
            assert_nets_equal([a], [b])
        for k in want.log_exp1:
            assert np.array_equal(got.log_exp1[k], want.log_exp1[k])
        for k in want.log_exp2:
            assert np.array_equal(got.log_exp2[k], want.log_exp2[k])
        assert np.array_equal(got.border_steps_exp1, want.border_steps_exp1)
        assert np.array_equal(got.max_q_records_exp1, want.max_q_records_exp1)
        assert sorted(got.snapshots_exp2) == sorted(want.snapshots_exp2)
        for t in want.snapshots_exp2:
            assert_nets_equal(got.snapshots_exp2[t], want.snapshots_exp2[t])
        assert got.saturated == want.saturated


def test_trainings_in_two_threads_equal_trainings_one_after_another():
    from concurrent.futures import ThreadPoolExecutor

    def run(seed):
        job = make_job(BASE, BODIES["measured"], [seed, seed + 1], 800, True)[0]
        train_batch([job], engine="fast")
        return job

    with ThreadPoolExecutor(max_workers=2) as pool:
        together = list(pool.map(run, [1, 5, 9, 13]))
    for seed, job in zip([1, 5, 9, 13], together):
        assert_nets_equal(nets(job), nets(run(seed)))


@pytest.mark.parametrize("body", ["analytic", "lateral"])
def test_blocks_rows_claimed_and_threads_change_no_bit(monkeypatch, body):
    """The driver feeds the kernel blocks of a chunk and several threads claim its rows one at a
    time: neither the block lengths (here 3, 6, 7, 7, ... crossing chunk ends and recording
    steps) nor the number of threads (so which thread trains which row) changes a bit of the
    weights, snapshots or learning curves."""
    import numba

    from replication.model import rows

    cfg = override(BASE, **VARIANTS["post-walk, shared reward"])
    src = lateral_body() if body == "lateral" else BODIES[body]

    def run(block=None, threads=None):
        with monkeypatch.context() as m:
            if block is not None:
                m.setattr(rows, "_MIN_BLOCK", block)
                m.setattr(rows, "_BLOCK_BYTES", 0)
                m.setattr(rows, "_FIRST_BLOCK", 3)
            before = numba.get_num_threads()
            numba.set_num_threads(threads or before)
            try:
                job, snaps = make_job(cfg, src, [2, 7, 11, 13, 17], 450, True, record_every=61)
                log = train_batch([job], engine="fast")[0]
            finally:
                numba.set_num_threads(before)
        return job, snaps, log

    ref_job, ref_snaps, ref_log = run()
    for kw in ({"block": 7}, {"threads": 1}, {"block": 7, "threads": 1}):
        job, snaps, log = run(**kw)
        assert_logs_equal(ref_log, log)
        assert_nets_equal(nets(ref_job), nets(job))
        assert sorted(snaps) == sorted(ref_snaps)
        for t in snaps:
            assert_nets_equal([x for x in ref_snaps[t] if x is not None], [x for x in snaps[t] if x is not None])


def test_kernel_exp_is_within_an_ulp_and_clamps():
    """The kernel's exp (hidden layer and softmax) against extended precision: within 1.02 ulp of
    the exact value over the softmax's range and the hidden layer's, as numpy's and the C
    library's are within about one; clamped to [-708, 708] instead of underflowing or
    overflowing."""
    from numba import njit

    from replication.model.kernel import _exp

    @njit
    def exp_all(x, out):
        for i in range(x.shape[0]):
            out[i] = _exp(x[i])

    rng = np.random.default_rng(0)
    x = np.concatenate([-rng.random(200_000) * 708, -rng.random(100_000), rng.uniform(-30, 30, 100_000),
                        [0.0, -0.0, -708.0, 708.0, -1e-300]])
    got = np.empty_like(x)
    exp_all(x, got)
    exact = np.exp(x.astype(np.longdouble))
    assert np.max(np.abs((got.astype(np.longdouble) - exact) / np.spacing(got))) <= 1.02
    big = np.array([-800.0, -1e300, 800.0, 1e300])
    out = np.empty(4)
    exp_all(big, out)
    assert np.all(np.abs(out / np.repeat([np.exp(-708.0), np.exp(708.0)], 2) - 1) <= 3e-16)
    nan = np.empty(1)
    exp_all(np.array([np.nan]), nan)
    assert np.isnan(nan[0])  # a diverged weight shows as NaN, as the C library's exp gives
