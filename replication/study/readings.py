"""Many readings at once: every reading of a sweep or of the multiverse in one run.

A *reading* is one configuration measured exactly like the base run (:func:`.experiments.run`).
:func:`run_many` looks every reading up in the results cache (the key :func:`.experiments.load_or_run`
uses), trains the missing ones as rows of one batch per array shape
(:func:`.experiments.train_both_many`), and tests each; with a dask.distributed ``scheduler`` the
work is split into units of one shape and body and run on the cluster's workers.  A reading's
results are the same whichever way, and whatever is computed beside it: every seed has its own
Generators per purpose (tested, :mod:`tests.test_readings`).
"""
from __future__ import annotations

from dataclasses import asdict

from ..core.config import ReplicationConfig
from .experiments import RunSpec, build_source, evaluate, run_config, train_both_batch, training_key


def training_group(cfg: ReplicationConfig) -> tuple:
    """Readings with equal keys here have equal array shapes and step counts: they train as rows
    of one batch (:func:`.experiments.train_both_batch`)."""
    return (cfg.coding.n_units, cfg.reach.hidden_units, cfg.reach.n_actions, cfg.walk.hidden_units,
            cfg.walk.n_actions, cfg.training.reach_steps, cfg.training.exp2_steps,
            cfg.training.chunk_steps)


def train_both_many(readings, seeds, progress: bool = False) -> list:
    """:func:`.experiments.train_both` for many ``(cfg, source)`` readings: readings that share a
    training (:func:`.experiments.training_key`: they differ only in the test protocol) train
    once, all the others as rows of batched runs.  A reading's networks do not depend on which
    other readings train beside it."""
    keys = [training_key(cfg, src, seeds) for cfg, src in readings]
    first = {}
    for k, (cfg, src) in zip(keys, readings):
        first.setdefault(k, (cfg, src, list(seeds)))
    trained = dict(zip(first, train_both_batch(list(first.values()), progress=progress)))
    return [trained[k] for k in keys]


def _run_batch(cfgs, spec: RunSpec, cache_dir=None, progress: bool = False) -> list[dict]:
    """Results for each config, computed in this process with one batched training."""
    cfgs = [run_config(c, spec) for c in cfgs]
    built = [build_source(c, spec, cache_dir, progress) for c in cfgs]
    trained = train_both_many([(c, b[0]) for c, b in zip(cfgs, built)], list(spec.seeds), progress)
    return [evaluate(c, spec, src, data, table, tr, cache_dir=cache_dir, progress=progress)
            for c, (src, data, table), tr in zip(cfgs, built, trained)]


def _work_units(cfgs, spec: RunSpec, n_units: int) -> list[list[int]]:
    """Indices of ``cfgs`` split into about ``n_units`` parts, each within one training group (so
    every part still trains as a batch) and with readings of one body together."""
    groups: dict = {}
    for i, c in enumerate(cfgs):
        c = run_config(c, spec)
        groups.setdefault((training_group(c), c.body.step_length_cm, repr(c.robot)), []).append(i)
    per = max(1, -(-len(cfgs) // max(1, n_units)))
    return [g[j:j + per] for g in groups.values() for j in range(0, len(g), per)]


def run_many(cfgs, spec: RunSpec | None = None, *, cache_dir=None, progress: bool = False,
             scheduler=None, workers: int | None = None) -> list[dict]:
    """Results for every config (one reading each), each cached exactly as :func:`load_or_run`
    caches it.  Readings not cached are computed in batched trainings per shape, here -- split
    over up to ``workers`` processes (default: the machine's cores, at most 2;
    :func:`_run_here`) -- or, with ``scheduler`` (a dask.distributed address such as
    ``tcp://127.0.0.1:8786``, or a ``distributed.Client``), on a cluster's workers.  A reading's
    results are the same whichever way, and whatever else is computed beside it (seeded per seed
    and purpose; tested)."""
    from ..core.cache import cached_json_many

    spec = spec or RunSpec()
    cfgs = list(cfgs)

    def compute(missing):
        todo = [cfgs[i] for i in missing]
        if scheduler is None:
            return _run_here(todo, spec, cache_dir, progress, workers)
        return _run_on_cluster(todo, spec, cache_dir, scheduler, progress)

    return cached_json_many("results", [[c.to_dict(), asdict(spec)] for c in cfgs], compute, cache_dir)


def _warm_sources(cfgs, spec: RunSpec, cache_dir, progress: bool) -> None:
    """Make, here and once, every robot measurement the readings need (the robot trials, the
    walk-then-reach tables, the test presentations at each reading's distances), so that processes
    sharing ``cache_dir`` only read them: none is made twice, or by two processes at once."""
    from .experiments import test_presentations

    if spec.body != "robot":
        return
    seen = set()
    for c in cfgs:
        c = run_config(c, spec)
        # what the body and the presentations depend on (a config's sections are frozen dataclasses)
        key = (repr(c.body), repr(c.robot), repr(c.protocol), tuple(c.walk.action_values().tolist()),
               tuple(c.reach.action_values().tolist()))
        if key not in seen:
            seen.add(key)
            source, _data, _table = build_source(c, spec, cache_dir, progress)
            test_presentations(c, spec, source, cache_dir, progress)


def _run_here(cfgs, spec: RunSpec, cache_dir=None, progress: bool = False, workers: int | None = None) -> list[dict]:
    """:func:`_run_batch` in this machine's processes: the readings split into work units of one
    training group and body (:func:`_work_units`), spread over up to ``workers`` processes
    (:func:`replication.robot.command_outcomes.run_in_processes`; one process inside a dask worker
    or a pool's worker); the results are those of one batch (a reading does not depend on what
    trains beside it)."""
    from ..robot.command_outcomes import default_workers, run_in_processes

    n = default_workers(workers)
    units = _work_units(cfgs, spec, n) if n > 1 and len(cfgs) > 1 else []
    if len(units) <= 1:
        return _run_batch(cfgs, spec, cache_dir, progress)
    _warm_sources(cfgs, spec, cache_dir, progress)
    # Largest units first: the processes finish close together.
    units = sorted(units, key=len, reverse=True)
    done = run_in_processes(_run_batch, [([cfgs[i] for i in u], spec, cache_dir, False) for u in units],
                            n, progress, "readings")
    out: list = [None] * len(cfgs)
    for u, res in zip(units, done):
        for i, r in zip(u, res):
            out[i] = r
    return out


def _run_on_cluster(cfgs, spec: RunSpec, cache_dir, scheduler, progress: bool = False) -> list[dict]:
    """:func:`_run_batch` on a dask.distributed cluster, one task per work unit."""
    from distributed import Client

    own = not isinstance(scheduler, Client)
    client = Client(scheduler, timeout="20s") if own else scheduler
    try:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        units = _work_units(cfgs, spec, 2 * n_workers)
        futures = [client.submit(_run_batch, [cfgs[i] for i in u], spec, cache_dir, False, pure=False)
                   for u in units]
        if progress:
            from distributed import as_completed
            from tqdm.auto import tqdm

            for _ in tqdm(as_completed(futures), total=len(futures), desc="readings on the cluster", leave=False):
                pass
        out: list = [None] * len(cfgs)
        for u, res in zip(units, client.gather(futures)):
            for i, r in zip(u, res):
                out[i] = r
        return out
    finally:
        if own:
            client.close()
