"""Training loops for Experiment 1 (reaching alone) and Experiment 2 (walking and reaching).

One training step (paper §3-4):

1. a ball is placed at a true distance d ~ U(low, high) (training distribution: OPEN), and, for
   a body with a lateral jitter, at one of its lateral grid's offsets within +-jitter (uniformly);
2. the robot estimates its depth by familiar size; the estimate activates one input unit;
3. each network picks an action by softmax (Eq. 2) over its Q-values (Eq. 1 and the output layer);
4. the body executes it; Eq. (3) rewards the outcome; Eqs. (4)-(5) update the chosen output.

Engines: :func:`_train_numpy` is the reference loop, vectorised over seeds; the compiled kernel
(:mod:`.kernel`) runs the same steps per row, for the seeds of many readings at once
(:func:`train_batch`).  :func:`train` picks the kernel where it supports the job.
"""

# Notes:
# Experiment 2 ("the networks estimate the necessary number of steps for walking and the remaining
# distance for reaching"): the walking network picks n steps, the robot walks them, then the reach
# network picks the reach distance and is rewarded by the hand error at the ball's new distance.
# The reach network's input is the estimate taken before walking (``exp2_reach_input =
# "pre_walk"``, paper: "estimate the distance of an object before it gets close enough to reach")
# or after it (``"post_walk"``).  The walking network is rewarded for the steps actually needed
# (``walk_reward = "steps_needed"``) or by the reach reward it led to.
#
# Randomness: every seed has its own Generator, from which each chunk of ``chunk_steps`` steps
# draws all its uniforms at once.  A seed's draws therefore do not depend on which other seeds are
# trained beside it, and batched training reproduces single-seed training bit for bit.
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

import numpy as np

from ..core.config import InputCoding, NetworkConfig, ReplicationConfig
from .encoding import encode, outside_range
from .network import QNetwork
from .policy import learning_rate, sample_actions, temperature
from .reward import reward
from .bodies import steps_needed
from .body_interface import Body, IndexedBody
from .steps import _N_DRAWS, TrainingLog, lateral_offsets  # noqa: F401 (callers read them here too)


def _reach_error_bins(err_cm, net: NetworkConfig, mode: str) -> np.ndarray:
    err = np.asarray(err_cm) / net.action_bin
    return np.rint(err) if mode == "binned" else err


ENGINES = ("auto", "fast", "numpy")


@dataclass
class TrainingJob:
    """One reading's training run: what :func:`train` takes, as one object (a batch row group).

    ``reach`` (and ``walk``: Experiment 2) are trained in place, one row per seed, from ``rngs``
    (one Generator per seed).  ``on_chunk``, ``record_at`` and ``on_record`` are as in
    :func:`train`.
    """

    cfg: ReplicationConfig
    source: Body
    reach: QNetwork
    rngs: Sequence[np.random.Generator]
    steps: int
    distance_range: tuple[float, float]
    walk: QNetwork | None = None
    reach_t0: int = 0
    on_chunk: Callable | None = None
    record_at: Iterable[int] = ()
    on_record: Callable | None = None

    def __post_init__(self):
        if len(self.rngs) != self.reach.n_seeds:
            raise ValueError(f"got {len(self.rngs)} generators for {self.reach.n_seeds} seeds: "
                             "pass one per seed")
        if self.walk is not None and self.walk.n_seeds != self.reach.n_seeds:
            raise ValueError(f"walk network has {self.walk.n_seeds} seeds, reach network "
                             f"{self.reach.n_seeds}: give both the same seeds")
        if int(self.steps) < 0:
            raise ValueError(f"steps = {self.steps}: give a number of steps >= 0")

    def shape_key(self) -> tuple:
        """Jobs with equal keys train together in the kernel (rows of one array)."""
        r = self.reach
        w = self.walk
        return (int(self.steps), int(self.cfg.training.chunk_steps), r.v.shape[1:], r.w.shape[1:],
                None if w is None else (w.v.shape[1:], w.w.shape[1:]))


def batch_groups(jobs: Sequence[TrainingJob]) -> list[list[int]]:
    """Indices of ``jobs`` grouped by :meth:`TrainingJob.shape_key` (first appearance order):
    each group shares array shapes, step count and chunk size, and trains as one batch of rows."""
    groups: dict = {}
    for i, job in enumerate(jobs):
        groups.setdefault(job.shape_key(), []).append(i)
    return list(groups.values())


def fast_engine_refuses(job: TrainingJob) -> str | None:
    """Why the compiled kernel cannot train ``job`` (``None``: it can).

    The kernel knows the two bodies used in practice: :class:`~.bodies.AnalyticBody` and
    :class:`~.bodies.MeasuredBody` whose measured commands are the reach actions (outcomes looked
    up by index), with whole walk actions inside the measured step counts.  Subclasses of
    either, other bodies, interpolated commands, and post-walk reach input under the
    ``coding.out_of_range = "error"`` rule (which must fail at the offending step) are refused.
    """
    from .bodies import AnalyticBody, MeasuredBody

    cfg, src = job.cfg, job.source
    if type(src) is AnalyticBody:
        pass
    elif type(src) is MeasuredBody:
        if not src.commands_match(cfg.reach.action_values()):
            return "the measured body's commands are not the reach actions (interpolated commands)"
        if job.walk is not None:
            steps = cfg.walk.action_values()
            if np.any(steps != np.rint(steps)) or steps.min() < 0 or steps.max() > src.n_steps_max:
                return (f"walk actions {steps.tolist()} are not whole step counts within the "
                        f"measured 0-{src.n_steps_max}")
    else:
        return f"the body {type(src).__name__} is not one the kernel knows"
    if (job.walk is not None and cfg.training.exp2_reach_input == "post_walk"
            and cfg.coding.out_of_range == "error"):
        return "post-walk reach input under coding.out_of_range = 'error'"
    return None


def train_batch(jobs: Sequence[TrainingJob], *, engine: str = "auto", progress: bool = False,
                desc: str = "training") -> list[TrainingLog]:
    """Train every job in place; return their logs in the order given.

    Jobs that share array shapes, step count and chunk size (:func:`batch_groups`) train as rows
    of one batch: the compiled kernel trains all their seeds together, block by block, each job
    with its own config (schedules, rewards, error and input modes, walk reward), body, distance
    range and ``reach_t0``.  Each job's result is bit for bit what it gets trained alone
    (every seed draws from its own Generator), and its hooks are called as :func:`train` calls
    them.

    ``engine``: ``"numpy"`` the reference loop (one job after another); ``"fast"`` the compiled
    kernel (:mod:`.kernel`, driven by :mod:`.rows`; a job it cannot train raises ``ValueError`` saying why, see
    :func:`fast_engine_refuses`); ``"auto"`` (default) the kernel for every job it can train and
    the numpy loop for the others.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r}: use one of {', '.join(ENGINES)}")
    jobs = list(jobs)
    logs: list = [None] * len(jobs)
    fast_jobs = []
    for i, job in enumerate(jobs):
        why = None if engine == "numpy" else fast_engine_refuses(job)
        if engine == "fast" and why is not None:
            raise ValueError(f"engine='fast' cannot train this job: {why}; use engine='auto' "
                             "(falls back to the numpy loop) or 'numpy'")
        if engine == "numpy" or why is not None:
            logs[i] = _train_numpy(job.cfg, job.source, job.reach, job.rngs, steps=job.steps,
                                   walk=job.walk, distance_range=job.distance_range,
                                   reach_t0=job.reach_t0, progress=progress, desc=desc,
                                   on_chunk=job.on_chunk, record_at=job.record_at,
                                   on_record=job.on_record)
        else:
            fast_jobs.append(i)
    if fast_jobs:
        from .rows import train_rows

        for group in batch_groups([jobs[i] for i in fast_jobs]):
            idx = [fast_jobs[g] for g in group]
            for i, log in zip(idx, train_rows([jobs[i] for i in idx], progress=progress, desc=desc)):
                logs[i] = log
    return logs


def train(cfg: ReplicationConfig, source: Body, reach: QNetwork, rngs: Sequence[np.random.Generator], *,
          steps: int, walk: QNetwork | None = None, distance_range: tuple[float, float],
          reach_t0: int = 0, progress: bool = False, desc: str = "training",
          on_chunk=None, record_at=(), on_record=None, engine: str = "auto") -> TrainingLog:
    """Train ``reach`` (and ``walk``, if given: Experiment 2) in place for ``steps`` steps.

    ``reach_t0`` is the reach network's schedule time before this call (Exp. 2 can continue
    Exp. 1's schedules instead of restarting them).  ``on_chunk(reach, t)`` is called after each
    chunk (e.g. to record the border of reachable space); ``on_record(reach, walk, t)`` after
    each step ``t`` listed in ``record_at`` (snapshots at chosen times, independent of the chunk
    size, so recording never changes the random draws).  Returns per-chunk learning curves.

    ``engine``: ``"numpy"`` is the reference loop; ``"fast"`` the compiled kernel
    (:mod:`.kernel`, refuses what it does not support); ``"auto"`` (default) the kernel where it
    supports the body and config (:func:`fast_engine_refuses`), else the numpy loop.  The two
    agree in every decision and learning curve; weights to rounding (``tests/test_kernel.py``).
    """
    job = TrainingJob(cfg, source, reach, rngs, steps, distance_range, walk, reach_t0,
                      on_chunk, record_at, on_record)
    return train_batch([job], engine=engine, progress=progress, desc=desc)[0]


def _train_numpy(cfg: ReplicationConfig, source: Body, reach: QNetwork, rngs: Sequence[np.random.Generator], *,
                 steps: int, walk: QNetwork | None = None, distance_range: tuple[float, float],
                 reach_t0: int = 0, progress: bool = False, desc: str = "training",
                 on_chunk=None, record_at=(), on_record=None) -> TrainingLog:
    """The numpy engine (the reference): :func:`train` as a loop over steps, vectorised over seeds.

    Trains ``reach`` (and ``walk``, if given: Experiment 2) in place for ``steps`` steps.

    ``reach_t0`` is the reach network's schedule time before this call (Exp. 2 can continue
    Exp. 1's schedules instead of restarting them).  ``on_chunk(reach, t)`` is called after each
    chunk (e.g. to record the border of reachable space); ``on_record(reach, walk, t)`` after
    each step ``t`` listed in ``record_at`` (snapshots at chosen times, independent of the chunk
    size, so recording never changes the random draws).  Returns per-chunk learning curves.
    """
    if len(rngs) != reach.n_seeds:
        raise ValueError(f"got {len(rngs)} generators for {reach.n_seeds} seeds: pass one per seed")
    coding: InputCoding = cfg.coding
    rnet, wnet, tr = cfg.reach, cfg.walk, cfg.training
    lo, hi = distance_range
    S = reach.n_seeds
    reach_actions = rnet.action_values()
    log = TrainingLog()
    chunks = range(0, steps, tr.chunk_steps)
    if progress:
        from tqdm.auto import tqdm

        chunks = tqdm(chunks, desc=desc, unit="chunk", leave=False)
    record_at = frozenset(int(t) for t in record_at)
    # Measured body whose commands are exactly the reach actions: look outcomes up by index.
    fast = isinstance(source, IndexedBody) and source.commands_match(reach_actions)
    walk_steps = wnet.action_values()
    if fast and walk is not None and not np.all(walk_steps == np.rint(walk_steps)):
        fast = False
    for c0 in chunks:
        C = min(tr.chunk_steps, steps - c0)
        u = np.stack([g.random((C, _N_DRAWS)) for g in rngs])  # (S, C, draws)
        d = lo + (hi - lo) * u[:, :, 0]
        est0 = source.estimate(d, u[:, :, 1])
        unit0 = encode(est0, coding, what="training depth estimate")
        log.n_saturated_estimates += int(outside_range(est0, coding).sum())
        log.n_estimates += est0.size
        y = lateral_offsets(source, u[:, :, 6])
        if walk is not None:
            needed = steps_needed(d, source, y)
        sums = np.zeros((4, S))
        for c in range(C):
            t = c0 + c + 1
            if walk is not None:
                tw_tau, tw_lr = temperature(t, wnet), learning_rate(t, wnet)
                yw = walk.hidden(unit0[:, c])
                zw = walk.q_values(yw)
                n = sample_actions(zw, tw_tau, u[:, c, 4])
                n_steps = wnet.action_offset + wnet.action_bin * n
                if tr.exp2_reach_input == "post_walk":
                    d_now = d[:, c] - source.walk(n_steps)
                    unit_r = encode(source.estimate(d_now, u[:, c, 5]), coding,
                                    what="post-walk depth estimate")
                else:
                    unit_r = unit0[:, c]
            else:
                unit_r = unit0[:, c]
            tr_t = reach_t0 + t
            yr = reach.hidden(unit_r)
            zr = reach.q_values(yr)
            k = sample_actions(zr, temperature(tr_t, rnet), u[:, c, 2])
            if fast:
                err_cm = source.reach_error_at(k, d[:, c], n_steps.astype(np.int64) if walk is not None else 0,
                                               y[:, c])
            else:
                err_cm = source.reach_error(reach_actions[k], d[:, c], u[:, c, 3],
                                            n_steps if walk is not None else 0, y[:, c])
            err = _reach_error_bins(err_cm, rnet, tr.reach_error)
            r = reward(err, rnet.reward_radius, rnet.reward_reading)
            reach.update(unit_r, yr, zr, k, r, learning_rate(tr_t, rnet))
            sums[0] += r
            sums[1] += err_cm
            if walk is not None:
                hit = (n == needed[:, c] - wnet.action_offset)
                if tr.walk_reward == "steps_needed":
                    rw = reward(np.abs(n_steps - needed[:, c]) / wnet.action_bin,
                                wnet.reward_radius, wnet.reward_reading)
                else:
                    rw = r
                walk.update(unit0[:, c], yw, zw, n, rw, tw_lr)
                sums[2] += rw
                sums[3] += hit
            if on_record is not None and t in record_at:
                on_record(reach, walk, t)
        log.steps.append(c0 + C)
        if on_chunk is not None:
            on_chunk(reach, c0 + C)
        log.reach_reward.append(sums[0] / C)
        log.reach_error_cm.append(sums[1] / C)
        if walk is not None:
            log.walk_reward.append(sums[2] / C)
            log.walk_hit.append(sums[3] / C)
    return log
