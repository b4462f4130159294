"""Experiments 1 and 2 (paper §4.2-4.4): the pipeline that trains, tests and builds the results.

Data flow::

    robot trials (simulated NAO)  -> trial source -> train Exp. 1 (reach net, 50,000 steps)
                                                   -> train Exp. 2 (walk + reach nets)
    test presentations (simulated NAO: ball -> camera -> familiar-size estimate -> reach)
        -> each seed's networks decide -> reach rates per distance (Fig. 4a, 4b)
        -> walking enabled: walk the chosen steps, reach the remaining distance -> success, error

Every seed has its own Generators, one per purpose (weights, Exp. 1, Exp. 2, test decisions), so a
seed's results do not depend on which other seeds run beside it.  The test presentations (where
the ball stands, what the camera makes of it, where the reaching palm ends) are simulated once per
presentation and shared by all seeds, as one robot set-up is shared by all trained networks.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ..core.config import ReplicationConfig
from ..model.bodies import AnalyticBody
from ..model.encoding import encode
from ..model.network import QNetwork
from ..model.training import TrainingJob, train_batch
from .protocol import (border_of_reachable_space, decide_to_reach, estimate_scale,
                       expected_reach_percent, reach_threshold)
from .results import build_results, summary
from ..core.rng import STREAMS, seed_rngs
from ..core.settings import DEFAULT_SEEDS, QUICK_ROBOT_TRIALS, QUICK_SEEDS
from .presentations import analytic_presentations, robot_presentations, walking_enabled_test


@dataclass(frozen=True)
class RunSpec:
    """What to run: how many seeds, which body, which robot data."""

    seeds: tuple = tuple(range(DEFAULT_SEEDS))
    body: str = "robot"  # "robot" (simulated NAO) or "analytic" (the fast stand-in)
    robot_data_seed: int = 2012
    fast_training: bool = False  # quick mode: :func:`quick_config` (labelled in outputs)
    # The presentations' reach for the ball (Exp. 1's "reach succeeds", at the ball's own distance,
    # which no table cell holds): executed fresh on the standing free robot in PyBullet (True), or
    # read from the training body's standing row, interpolated between its targets (False: the
    # sensitivity and multiverse readings, whose every page and verdict reads something else).
    # The walking-enabled outcome is the walk-then-reach table's in every run (its commands are
    # the table's cells).
    execute_reach_for_ball: bool = True

    def __post_init__(self):
        if len(self.seeds) < 1:
            raise ValueError("RunSpec.seeds is empty: give at least one seed")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"RunSpec.seeds has duplicates: {self.seeds}")
        if self.body not in ("robot", "analytic"):
            raise ValueError(f"RunSpec.body = {self.body!r}: use 'robot' or 'analytic'")


def run_spec(n_seeds: int | None = None, quick: bool = False) -> RunSpec:
    """The headline run's spec: ``n_seeds`` seeds (default :data:`~replication.core.settings.DEFAULT_SEEDS`,
    or :data:`~replication.core.settings.QUICK_SEEDS` in quick mode); the quick run (the smoke run) has
    fewer robot trials and 10x shorter training."""
    if quick:
        return RunSpec(seeds=tuple(range(n_seeds or QUICK_SEEDS)), fast_training=True)
    return RunSpec(seeds=tuple(range(n_seeds or DEFAULT_SEEDS)))


# ---------------------------------------------------------------------------------------
# training
@dataclass
class Trained:
    reach_exp1: QNetwork
    reach_exp2: QNetwork
    walk: QNetwork
    log_exp1: dict
    log_exp2: dict
    border_steps_exp1: np.ndarray  # the steps at which the Exp. 1 border was recorded
    max_q_records_exp1: np.ndarray  # (S, n_records, n_inputs): max_k Q at each recorded step
    snapshots_exp2: dict = field(default_factory=dict)  # step -> (reach copy, walk copy)
    saturated: dict = field(default_factory=dict)


def border_record_steps(total: int, dense_until: int = 10_000, dense_every: int = 250,
                        every: int = 2_000) -> list[int]:
    """When the Exp. 1 border is recorded: every 250 steps for the first 10,000, then every 2,000."""
    dense = range(dense_every, min(dense_until, total) + 1, dense_every)
    sparse = range(every, total + 1, every)
    return sorted({*dense, *(t for t in sparse if t > dense_until), total})


def trajectory_steps(total: int) -> list[int]:
    """Exp. 2 training times at which the developmental trajectory is sampled (0 = before walking)."""
    base = [0, 250, 500, 1_000, 2_000, 3_000, 5_000, 7_500, 10_000, 15_000, 20_000, 30_000, 40_000, 50_000]
    return sorted({t for t in base if t <= total} | {total})


_TRAINED: dict = {}  # in-process memo: runs that differ only in the test protocol share training


def training_key(cfg: ReplicationConfig, source, seeds) -> str:
    """Everything training depends on: the config without the test protocol (but with the success
    tolerance, which sets the steps a distance needs), the seeds, the body, the code."""
    from ..core.io import code_version_hash, content_hash

    d = cfg.to_dict()
    d["protocol"] = {"success_tolerance_cm": cfg.protocol.success_tolerance_cm}
    return content_hash(d, list(seeds), source.describe(), code_version_hash())


def train_both(cfg: ReplicationConfig, source, seeds, progress: bool = False) -> Trained:
    """Experiment 1's training, then Experiment 2's from Exp. 1's reach weights.

    Memoised in-process by :func:`training_key` (the latest two), so a sweep over decision rules or
    noise mechanisms trains once; the returned networks are never modified afterwards.
    """
    key = training_key(cfg, source, seeds)
    if key not in _TRAINED:
        while len(_TRAINED) >= 2:
            _TRAINED.pop(next(iter(_TRAINED)))
        _TRAINED[key] = _train_both(cfg, source, seeds, progress)
    return _TRAINED[key]


def _train_both(cfg: ReplicationConfig, source, seeds, progress: bool = False) -> Trained:
    """One reading's training: :func:`train_both_batch` with one item."""
    return train_both_batch([(cfg, source, seeds)], progress=progress)[0]


def train_both_batch(items, progress: bool = False, engine: str = "auto") -> list[Trained]:
    """:func:`_train_both` for many readings at once: ``items`` is a list of ``(cfg, source,
    seeds)``; returns one :class:`Trained` per item, in order, each equal to ``_train_both(cfg,
    source, seeds)`` (bit for bit under the same engine).

    All readings' Exp. 1 runs train as rows of batched kernel calls
    (:func:`~.model.training.train_batch`, grouped by array shape), then all Exp. 2 runs; each
    records its own Exp. 1 borders and Exp. 2 snapshots.
    """
    items = list(items)
    jobs1, state = [], []
    for cfg, source, seeds in items:
        tr = cfg.training
        reach = QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init"))
        walk = QNetwork.initialise(cfg.walk, cfg.coding.n_units, seed_rngs(seeds, "walk_init"))
        steps1 = border_record_steps(tr.reach_steps)
        max_q: list = []
        jobs1.append(TrainingJob(cfg, source, reach, seed_rngs(seeds, "exp1"), tr.reach_steps,
                                 (tr.distance_low_cm, tr.distance_high_cm), record_at=steps1,
                                 on_record=lambda net, _w, t, m=max_q: m.append(net.q_map().max(axis=-1))))
        state.append({"walk": walk, "steps1": steps1, "max_q": max_q})
    logs1 = train_batch(jobs1, engine=engine, progress=progress, desc="Exp. 1 training")
    jobs2 = []
    for (cfg, source, seeds), job1, st in zip(items, jobs1, state):
        tr = cfg.training
        st["reach1"] = job1.reach.copy()
        reach = job1.reach
        if not tr.exp2_reach_from_exp1:
            reach = QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init"))
        t0 = 0 if tr.exp2_restart_reach_schedule else tr.reach_steps
        snaps = {0: (reach.copy(), st["walk"].copy())}
        st["snaps"] = snaps
        jobs2.append(TrainingJob(cfg, source, reach, seed_rngs(seeds, "exp2"), tr.exp2_steps,
                                 (tr.exp2_distance_low_cm, tr.exp2_distance_high_cm), st["walk"], t0,
                                 record_at=trajectory_steps(tr.exp2_steps),
                                 on_record=lambda r, w, t, s=snaps: s.__setitem__(t, (r.copy(), w.copy()))))
    logs2 = train_batch(jobs2, engine=engine, progress=progress, desc="Exp. 2 training")
    return [Trained(st["reach1"], job2.reach, st["walk"], log1.as_arrays(), log2.as_arrays(),
                    np.asarray(st["steps1"]), np.stack(st["max_q"], axis=1), st["snaps"],
                    {"exp1": [log1.n_saturated_estimates, log1.n_estimates],
                     "exp2": [log2.n_saturated_estimates, log2.n_estimates]})
            for st, job2, log1, log2 in zip(state, jobs2, logs1, logs2)]


# ---------------------------------------------------------------------------------------
# the whole pipeline
def robot_data(cfg: ReplicationConfig, spec: RunSpec, cache_dir=None, progress=False) -> dict:
    """The simulated robot's training data for the run ``(cfg, spec)`` (``cfg`` as run:
    :func:`run_config`; cached by content hash, errors only), with success derived at its
    ``protocol.success_tolerance_cm``."""
    from ..robot.training_data import RobotDataConfig, load_or_collect

    return load_or_collect(RobotDataConfig.for_run(cfg), spec.robot_data_seed, cache_dir, progress=progress,
                           success_tolerance_cm=cfg.protocol.success_tolerance_cm)


def walk_table(cfg: ReplicationConfig, cache_dir=None, progress=False) -> dict:
    """The free robot's walk-then-reach measurements for every walk and reach command, on the
    lateral grid spanning the test presentations' sideways jitter (one body)."""
    from ..robot.training_data import walk_then_reach

    steps = cfg.walk.action_values()
    if np.any(steps != np.rint(steps)) or steps.min() < 0:
        raise ValueError(f"walk actions {steps.tolist()} must be whole, non-negative step counts")
    return walk_then_reach(cfg.body.step_length_cm, int(steps.max()), cfg.reach.action_values(),
                           cache_dir, progress, lateral_jitter_cm=cfg.robot.lateral_jitter_cm,
                           ball_below_cm=cfg.robot.ball_below_shoulder_cm)


def build_source(cfg: ReplicationConfig, spec: RunSpec, cache_dir=None, progress=False):
    """The training body and, for the simulated robot, its data and walk-then-reach table."""
    tol = cfg.protocol.success_tolerance_cm
    if spec.body == "analytic":
        n_max = int(cfg.walk.action_values().max())
        return AnalyticBody(cfg.body, tol, n_max), None, None
    from ..robot.training_data import measured_body

    data = robot_data(cfg, spec, cache_dir, progress)
    table = walk_table(cfg, cache_dir, progress)
    return measured_body(data, table, tol, cfg.body.estimate_calibration), data, table


def quick_config(cfg: ReplicationConfig) -> ReplicationConfig:
    """Quick mode: 10x fewer training steps, 10x faster temperature schedules and at most
    :data:`~replication.core.settings.QUICK_ROBOT_TRIALS` robot trials (labelled)."""
    import dataclasses

    tr = cfg.training
    return dataclasses.replace(
        cfg, robot=dataclasses.replace(cfg.robot, training_trials=min(cfg.robot.training_trials,
                                                                                   QUICK_ROBOT_TRIALS)), training=dataclasses.replace(tr, reach_steps=max(1, tr.reach_steps // 10),
                                          exp2_steps=max(1, tr.exp2_steps // 10)),
        reach=dataclasses.replace(cfg.reach, temperature_decay_steps=max(1, cfg.reach.temperature_decay_steps // 10)),
        walk=dataclasses.replace(cfg.walk, temperature_decay_steps=max(1, cfg.walk.temperature_decay_steps // 10)))


def run_config(cfg: ReplicationConfig, spec: RunSpec) -> ReplicationConfig:
    """``cfg`` as the run ``spec`` uses it (:func:`quick_config` in quick mode)."""
    return quick_config(cfg) if spec.fast_training else cfg


def trajectory(cfg: ReplicationConfig, trained: Trained, estimates_cm: np.ndarray, scale: float) -> dict:
    """Beyond the paper: reach rates (walking blocked) and the border along Exp. 2's training.

    At each sampled time the reach network's intended decisions at the test presentations are
    turned into the protocol's expected reach rate (the noise mechanism applied exactly, not
    sampled), so the curve carries no extra random draws.
    """
    units = encode(estimates_cm, cfg.coding)
    steps, rates, borders = [], [], []
    for t in sorted(trained.snapshots_exp2):
        reach, _walk = trained.snapshots_exp2[t]
        qmax = reach.q_map().max(axis=-1)[:, units]  # (S, D, T)
        rates.append(expected_reach_percent(cfg, (qmax > reach_threshold(cfg)).mean(axis=-1)))
        borders.append(border_of_reachable_space(cfg, reach) / scale)
        steps.append(int(t))
    return {"exp2_steps": steps, "reach_percent": summary(np.stack(rates, axis=1)),
            "border_true_cm": summary(np.stack(borders, axis=1)),
            "note": "expected reach rate under the protocol's noise (exact), walking blocked"}


def at_test_distances(cfg: ReplicationConfig, source) -> ReplicationConfig:
    """``cfg`` with ``protocol.distances_cm`` replaced by the distances the robot is tested at
    (:meth:`~replication.core.config.ProtocolConfig.test_distances_cm`: the printed ones, or the paper's
    offsets from its border added to this body's measured success border).  Training does not
    depend on the test distances, so one training serves both anchors."""
    from ..core.config import override

    d = cfg.protocol.test_distances_cm(source.success_border_cm)
    return override(cfg, **{"protocol.distances_cm": d})


def run(cfg: ReplicationConfig | None = None, spec: RunSpec | None = None, *, cache_dir=None,
        progress: bool = False) -> dict:
    """Train, test, and return the results dictionary (the content of the results file)."""
    cfg = cfg or ReplicationConfig()
    spec = spec or RunSpec()
    cfg = run_config(cfg, spec)
    seeds = list(spec.seeds)
    source, robot_data, wtable = build_source(cfg, spec, cache_dir, progress)
    trained = train_both(cfg, source, seeds, progress=progress)
    return evaluate(cfg, spec, source, robot_data, wtable, trained, cache_dir=cache_dir, progress=progress)


def test_presentations(cfg: ReplicationConfig, spec: RunSpec, source, cache_dir=None, progress: bool = False):
    """``cfg`` at the distances the robot is tested at (:func:`at_test_distances`) and the test
    presentations there (seeded by ``spec.robot_data_seed``; the simulated robot's are measured in
    PyBullet and cached)."""
    cfg = at_test_distances(cfg, source)
    pres_rng = np.random.default_rng([spec.robot_data_seed, STREAMS["presentations"]])
    if spec.body == "robot":
        return cfg, robot_presentations(cfg, pres_rng, cache_dir, progress,
                                        source=source, execute=spec.execute_reach_for_ball)
    return cfg, analytic_presentations(cfg, source, pres_rng)


def evaluate(cfg: ReplicationConfig, spec: RunSpec, source, robot_data, wtable, trained: Trained, *,
             cache_dir=None, progress: bool = False) -> dict:
    """Test trained networks under ``cfg``'s protocol and build the results dictionary."""
    given = cfg
    cfg, pres = test_presentations(cfg, spec, source, cache_dir, progress)
    seeds = list(spec.seeds)
    if spec.body == "robot" and cfg.body.estimate_calibration:
        # The same miscalibration at test as in training (one body).
        pres = {**pres, "estimate_cm": pres["estimate_cm"] * (1.0 + cfg.body.estimate_calibration)}
    est = pres["estimate_cm"]
    dec1 = decide_to_reach(cfg, trained.reach_exp1, est, seed_rngs(seeds, "test_exp1"))
    dec2 = decide_to_reach(cfg, trained.reach_exp2, est, seed_rngs(seeds, "test_exp2"))
    walking = walking_enabled_test(cfg, trained, source, pres, wtable)

    traj = trajectory(cfg, trained, est, estimate_scale(source))
    return build_results(cfg, spec, source, robot_data, trained, pres, dec1, dec2, walking, traj,
                         given_cfg=given)


def load_or_run(cfg: ReplicationConfig | None = None, spec: RunSpec | None = None, *, cache_dir=None,
                progress: bool = False) -> dict:
    """:func:`run`, cached on disk under a content hash of config, spec and package source."""
    from ..core.cache import cached_json

    cfg = cfg or ReplicationConfig()
    spec = spec or RunSpec()
    # The same key as replication.study.readings.run_many: a reading computed either way is a cache hit.
    return cached_json("results", [cfg.to_dict(), asdict(spec)],
                       lambda: run(cfg, spec, cache_dir=cache_dir, progress=progress), cache_dir)
