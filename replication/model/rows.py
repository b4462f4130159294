"""Readings as rows: the compiled kernel's driver (engine ``"fast"`` of :func:`.training.train_batch`).

Packs the seeds of several :class:`~.training.TrainingJob` s (readings of one shape) into rows,
does each chunk's vectorisable work in numpy exactly as the numpy engine does it (every seed's
uniforms from its own Generator, distances, first estimates and their units, lateral offsets,
steps needed, the analytic body's hand noise, post-walk units for every walk action), runs
:func:`.kernel.run_rows` between the steps at which some job records, writes the weights back
into each job's networks and calls its hooks, and collects each job's learning curves.
"""

# Notes:
# The chunk's work is done in blocks of :func:`block_steps` steps (a few MB of buffers for all
# rows, two sets reused), the first ones short.  While the kernel trains a block, the calling
# thread prepares the next one and then joins the training: each of the threads
# (``numba.get_num_threads()`` of them: this one and a pool's) claims the rows one at a time in
# the kernel as it comes free (an atomic counter), so a thread slowed by the preparation or by
# other processes trains fewer rows, and no thread spins, or waits for the GIL, while there is
# work.  A seed's uniforms for consecutive blocks are the numbers its Generator gives for the
# whole chunk, and rows are independent, so neither the blocks nor which thread trains a row
# change a result (the learning curves are still per chunk).
from __future__ import annotations

import threading

import numba
import numpy as np

from .kernel import (BODY_ANALYTIC, BODY_MEASURED, F_ARM, F_BELOW, F_BIN, F_TAU0, I_BINNED, I_BODY,
                     I_BODY_KIND, I_NLAT, I_POST_WALK, I_READING, I_T0, I_WALK_REWARD, I_WREADING,
                     N_FPAR, N_IPAR, READINGS, W_OFFSET, W_TAU0, run_rows)


def _job_tables(job, bodies: list) -> tuple:
    """The per-job rows of ``fpar``/``ipar``/``reach_val``/``walk_*`` (see :func:`run_rows`)."""
    from .bodies import AnalyticBody

    cfg, src = job.cfg, job.source
    rnet, wnet, tr = cfg.reach, cfg.walk, cfg.training
    f = np.zeros(N_FPAR)
    i = np.zeros(N_IPAR, np.int64)
    f[F_TAU0:F_BIN + 1] = (rnet.softmax_temperature0, rnet.temperature_decay_steps, rnet.temperature_floor,
                           rnet.learning_rate0, rnet.learning_rate_decay_steps, rnet.reward_radius,
                           rnet.action_bin)
    f[W_TAU0:W_OFFSET + 1] = (wnet.softmax_temperature0, wnet.temperature_decay_steps, wnet.temperature_floor,
                              wnet.learning_rate0, wnet.learning_rate_decay_steps, wnet.reward_radius,
                              wnet.action_bin, wnet.action_offset)
    i[I_READING] = READINGS[rnet.reward_reading]
    i[I_WREADING] = READINGS[wnet.reward_reading]
    i[I_BINNED] = tr.reach_error == "binned"
    i[I_POST_WALK] = job.walk is not None and tr.exp2_reach_input == "post_walk"
    i[I_WALK_REWARD] = 0 if tr.walk_reward == "steps_needed" else 1
    i[I_T0] = job.reach_t0
    i[I_NLAT] = 1
    walk_steps = wnet.action_values() if job.walk is not None else np.zeros(1)
    if type(src) is AnalyticBody:
        i[I_BODY_KIND] = BODY_ANALYTIC
        f[F_ARM] = src.body.arm_reach_cm
        walk_idx = np.zeros(len(walk_steps), np.int64)
    else:
        i[I_BODY_KIND] = BODY_MEASURED
        i[I_NLAT] = len(src.lateral_cm)
        f[F_BELOW] = src.below_cm
        ids = [id(b) for b in bodies]
        if id(src) not in ids:
            bodies.append(src)
            ids.append(id(src))
        i[I_BODY] = ids.index(id(src))
        walk_idx = walk_steps.astype(np.int64)
    walk_cm = src.walk(walk_steps) if job.walk is not None else np.zeros(1)
    return f, i, rnet.action_values(), walk_steps, np.asarray(walk_cm, float), walk_idx


def _palm_tables(bodies: list, n_actions: int) -> np.ndarray:
    """The measured bodies' palm tables stacked (B, n_steps, K, L, 3), zero-padded to the largest
    step count and lateral grid (padding is never read: indices stay inside each body's own)."""
    if not bodies:
        return np.zeros((1, 1, n_actions, 1, 3))
    n = max(b.palm_cm.shape[0] for b in bodies)
    L = max(b.palm_cm.shape[2] for b in bodies)
    palm = np.zeros((len(bodies), n, n_actions, L, 3))
    for b, body in enumerate(bodies):
        palm[b, :body.palm_cm.shape[0], :, :body.palm_cm.shape[2]] = body.palm_cm
    return palm


def _prepare_chunk(job, C: int, sl, u: np.ndarray, arrays: dict, walk_cm_j: np.ndarray) -> tuple:
    """The numpy engine's per-chunk work for one job: its seeds' uniforms drawn into ``u[sl]``
    (each Generator fills its own (C, draws) block, as ``g.random((C, draws))`` does), and the
    distances, first estimates' units, steps needed, hand noise and post-walk units in rows ``sl``."""
    from .bodies import AnalyticBody, _normal, steps_needed
    from .encoding import encode, outside_range
    from .steps import lateral_offsets

    cfg, src = job.cfg, job.source
    coding = cfg.coding
    lo, hi = job.distance_range
    for i, g in zip(range(sl.start, sl.stop), job.rngs):
        g.random(out=u[i])
    uj = u[sl]
    d = lo + (hi - lo) * uj[:, :, 0]
    est0 = src.estimate(d, uj[:, :, 1])
    arrays["unit0"][sl, :C] = encode(est0, coding, what="training depth estimate")
    arrays["dist"][sl, :C] = d
    y = lateral_offsets(src, uj[:, :, 6])
    if type(src) is AnalyticBody:
        arrays["noise"][sl, :C] = src.body.hand_error_sd_cm * _normal(uj[:, :, 3])
    else:
        arrays["lat_y"][sl, :C] = y
        arrays["lat_pos"][sl, :C], arrays["lat_f"][sl, :C] = src.lateral_weights(y)
    if job.walk is not None:
        arrays["needed"][sl, :C] = steps_needed(d, src, y)
        if cfg.training.exp2_reach_input == "post_walk":
            for a, w_cm in enumerate(walk_cm_j):
                arrays["unit_post"][sl, :C, a] = encode(src.estimate(d - w_cm, uj[:, :, 5]), coding,
                                                        what="post-walk depth estimate")
    return int(outside_range(est0, coding).sum()), est0.size


# Bytes of block buffers to aim at (two sets are kept): small enough to stay in the cache's outer
# levels, large enough that the per-block Python work (a few numpy calls per job, one Generator
# call per seed) stays a small share.
_BLOCK_BYTES = 4 << 20
_MIN_BLOCK = 128
_FIRST_BLOCK = 32  # steps of the first block (then doubling up to block_steps)


def block_steps(R: int, chunk: int, n_walk: int) -> int:
    """Steps per block of the chunk for ``R`` rows: the kernel is fed blocks of a chunk's steps
    (the random draws and learning curves still follow the chunks: splitting a chunk's draws into
    blocks draws the same numbers)."""
    from .steps import _N_DRAWS

    per_step = 8 * (_N_DRAWS + 7 + n_walk) * max(R, 1)  # bytes of one step's buffers, all rows
    return int(max(1, min(chunk, max(_MIN_BLOCK, _BLOCK_BYTES // per_step))))


def train_rows(jobs, *, progress: bool = False, desc: str = "training") -> list:
    """Train ``jobs`` (equal :meth:`~.training.TrainingJob.shape_key`, each supported by the
    kernel) as rows of one batch; return their :class:`~.training.TrainingLog` s."""
    from .steps import _N_DRAWS, TrainingLog

    if len({j.shape_key() for j in jobs}) != 1:
        raise ValueError("train_rows needs jobs of one shape: group them with training.batch_groups")
    first = jobs[0]
    steps, chunk = int(first.steps), int(first.cfg.training.chunk_steps)
    has_walk = first.walk is not None
    sizes = [j.reach.n_seeds for j in jobs]
    offs = np.concatenate([[0], np.cumsum(sizes)])
    slices = [slice(int(offs[a]), int(offs[a + 1])) for a in range(len(jobs))]
    R = int(offs[-1])
    bodies: list = []
    tabs = [_job_tables(j, bodies) for j in jobs]
    fpar = np.stack([t[0] for t in tabs])
    ipar = np.stack([t[1] for t in tabs])
    reach_val = np.stack([t[2] for t in tabs])
    walk_steps = np.stack([t[3] for t in tabs])
    walk_cm = np.stack([t[4] for t in tabs])
    walk_idx = np.stack([t[5] for t in tabs])
    palm = _palm_tables(bodies, first.reach.w.shape[2])
    row_job = np.repeat(np.arange(len(jobs), dtype=np.int64), sizes)
    # Weights: one job trains in its own arrays; several are packed and written back.
    packed = len(jobs) > 1

    def _pack(get):
        if not packed:
            a = get(first)
            if a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable:
                return a
        return np.ascontiguousarray(np.concatenate([get(j) for j in jobs]), dtype=np.float64)

    rv, rw = _pack(lambda j: j.reach.v), _pack(lambda j: j.reach.w)
    if has_walk:
        wv, ww = _pack(lambda j: j.walk.v), _pack(lambda j: j.walk.w)
    else:
        wv, ww = np.zeros((R, 1, 1)), np.zeros((R, 1, 1))
    own = not packed and rv is first.reach.v and rw is first.reach.w and (
        not has_walk or (wv is first.walk.v and ww is first.walk.w))

    def _write_back(which):
        if own:
            return
        for a in which:
            job, sl = jobs[a], slices[a]
            job.reach.v[...] = rv[sl]
            job.reach.w[...] = rw[sl]
            if has_walk:
                job.walk.v[...] = wv[sl]
                job.walk.w[...] = ww[sl]

    Kw = walk_steps.shape[1]
    block = block_steps(R, chunk, Kw)
    # Two buffer sets, reused for every block: one is filled while the kernel trains from the
    # other.  Reusing them keeps the memory touched per block small and warm (a fresh chunk-sized
    # allocation per chunk costs page faults and cache misses, most at many rows).
    buffers = [({"unit0": np.zeros((R, block), np.int64), "dist": np.zeros((R, block)),
                 "noise": np.zeros((R, block)), "needed": np.zeros((R, block)),
                 "unit_post": np.zeros((R, block, Kw), np.int64), "lat_y": np.zeros((R, block)),
                 "lat_pos": np.zeros((R, block), np.int64), "lat_f": np.zeros((R, block))},
                np.zeros((R, block, _N_DRAWS))) for _ in range(2)]
    # (chunk start, block start, block end) for every block; blocks never cross a chunk's end.  The
    # first blocks are short (their preparation is the only one nothing runs beside), then double.
    blocks, size = [], min(block, _FIRST_BLOCK)
    for c0 in range(0, steps, chunk):
        C = min(chunk, steps - c0)
        b0 = 0
        while b0 < C:
            blocks.append((c0, b0, min(b0 + size, C)))
            b0 = blocks[-1][2]
            size = min(block, 2 * size)

    def _block_data(i):
        """Everything the kernel needs for block ``i``, in buffer set ``i % 2`` (prepared while
        the kernel trains block ``i - 1`` from the other set).  Each seed's Generator fills the
        block's (n, draws) uniforms in order: consecutive blocks draw exactly the numbers one
        ``g.random((C, draws))`` per chunk draws."""
        _, b0, b1 = blocks[i]
        arrays, u = buffers[i % 2]
        n = b1 - b0
        counts = [_prepare_chunk(job, n, slices[a], u[:, :n], arrays, walk_cm[a]) for a, job in enumerate(jobs)]
        return arrays, u, counts

    # Rows are claimed one at a time inside the kernel (an atomic counter per segment), so a
    # thread slowed by the block preparation or by other processes trains fewer rows, and no
    # thread needs the GIL between rows: a pool thread handed rows through Python waits for the
    # GIL (up to the 5 ms switch interval) while this thread prepares the next block.
    n_threads = max(1, min(int(numba.get_num_threads()), R))

    def _train_segment(pool, c_lo, c_hi, tb, data, sums, meanwhile=None):
        """Train every row for the block's steps ``c_lo <= c < c_hi``; run ``meanwhile()`` (the
        next block's preparation) in this thread once the pool's threads are in the kernel (so
        none waits for the GIL to start); then train beside them; return what it returns."""
        arrays = data[0]
        counter = np.zeros(1, np.int64)
        args = (counter, R, c_lo, c_hi, tb, has_walk, row_job, rv, rw, wv, ww, arrays["unit0"],
                arrays["dist"], data[1], arrays["noise"], arrays["needed"], arrays["unit_post"],
                arrays["lat_y"], arrays["lat_pos"], arrays["lat_f"], fpar, ipar, reach_val,
                walk_steps, walk_cm, walk_idx, palm, sums)
        n_help = n_threads - 1 if pool is not None else 0
        started = threading.Semaphore(0)

        def _helper():
            started.release()
            run_rows(*args)

        helpers = [pool.submit(_helper) for _ in range(n_help)]
        try:
            for _ in range(n_help):
                started.acquire()
            out = meanwhile() if meanwhile is not None else None
            run_rows(*args)
        finally:
            for h in helpers:
                h.result()
        return out

    records = [frozenset(int(t) for t in j.record_at) if j.on_record is not None else frozenset()
               for j in jobs]
    logs = [TrainingLog() for _ in jobs]
    todo = range(len(blocks))
    if progress:
        from tqdm.auto import tqdm

        todo = tqdm(todo, desc=desc, unit="block", leave=False)
    from concurrent.futures import ThreadPoolExecutor

    sums = np.zeros((R, 4))
    nxt = _block_data(0) if blocks else None
    with ThreadPoolExecutor(max_workers=max(1, n_threads - 1)) as pool:
        pool = pool if n_threads > 1 else None
        for i in todo:
            data, nxt = nxt, None
            c0, b0, b1 = blocks[i]
            C = min(chunk, steps - c0)
            for log, (n_sat, n_est) in zip(logs, data[2]):
                log.n_saturated_estimates += n_sat
                log.n_estimates += n_est
            tb = c0 + b0  # steps done before the block
            stops = sorted({t - tb for rec in records for t in rec if tb < t <= c0 + b1} | {b1 - b0})
            c_lo = 0
            for c_hi in stops:
                ahead = (lambda: _block_data(i + 1)) if nxt is None and i + 1 < len(blocks) else None
                out = _train_segment(pool, c_lo, c_hi, tb, data, sums, ahead)
                if ahead is not None:
                    nxt = out
                c_lo = c_hi
                t = tb + c_hi
                due = [a for a in range(len(jobs)) if t in records[a]]
                if due:
                    _write_back(due)
                    for a in due:
                        jobs[a].on_record(jobs[a].reach, jobs[a].walk, t)
            if b1 < C:
                continue
            _write_back(range(len(jobs)))
            for a, job in enumerate(jobs):
                log, s = logs[a], sums[slices[a]].T
                log.steps.append(c0 + C)
                if job.on_chunk is not None:
                    job.on_chunk(job.reach, c0 + C)
                log.reach_reward.append(s[0] / C)
                log.reach_error_cm.append(s[1] / C)
                if has_walk:
                    log.walk_reward.append(s[2] / C)
                    log.walk_hit.append(s[3] / C)
            sums = np.zeros((R, 4))
    return logs
