"""Wall time of training a sweep's readings: batched (all readings as rows of one kernel run per
shape) vs one training run per reading.

The readings are the defaults plus every override of ``replication.study.sensitivity.default_sweeps()``
on the analytic body (the simulated robot's tables would first need PyBullet); readings whose
training is the same (they differ only in the test protocol) are trained once, as the pipeline's
memo does.  Each reading trains Exp. 1 and then Exp. 2 as ``experiments._train_both`` does.
Not a test: speed is measured here, never asserted.

Usage: .venv/bin/python benchmarks/bench_sweep.py [--seeds 20] [--quick] [--numpy]
"""
import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from replication.core.config import ReplicationConfig, override  # noqa: E402
from replication.study.experiments import _train_both, quick_config, train_both_batch, training_key  # noqa: E402
from replication.model.bodies import AnalyticBody  # noqa: E402
from replication.model.training import TrainingJob, batch_groups  # noqa: E402
from replication.model.network import QNetwork  # noqa: E402
from replication.study.sensitivity import default_sweeps  # noqa: E402


def readings(quick: bool, seeds) -> list:
    base = ReplicationConfig()
    out, keys = [], set()
    for ov in [{}] + [ov for _, ovs in default_sweeps() for ov in ovs]:
        cfg = override(base, **ov)
        if quick:
            cfg = quick_config(cfg)
        src = AnalyticBody(cfg.body, cfg.protocol.success_tolerance_cm, int(cfg.walk.action_values().max()))
        key = training_key(cfg, src, seeds)
        if key not in keys:
            keys.add(key)
            out.append((cfg, src, seeds))
    return out


def n_shapes(items) -> int:
    """How many kernel batches the readings' Exp. 1 runs make (groups of equal array shapes)."""
    from replication.core.rng import seed_rngs

    jobs = [TrainingJob(cfg, src, QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init")),
                        seed_rngs(seeds, "exp1"), cfg.training.reach_steps,
                        (cfg.training.distance_low_cm, cfg.training.distance_high_cm))
            for cfg, src, seeds in items]
    return len(batch_groups(jobs))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--quick", action="store_true", help="quick mode: 10x fewer steps")
    ap.add_argument("--numpy", action="store_true", help="also time one numpy run per reading (minutes)")
    a = ap.parse_args()
    seeds = list(range(a.seeds))
    items = readings(a.quick, seeds)
    n_readings = 1 + sum(len(ovs) for _, ovs in default_sweeps())
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}  (cores: {os.cpu_count()})")
    print(f"{n_readings} readings, {len(items)} distinct trainings, {n_shapes(items)} Exp. 1 shape groups, "
          f"{a.seeds} seeds, {'quick' if a.quick else 'full'} steps")
    tiny = override(items[0][0], **{"training.reach_steps": 10, "training.exp2_steps": 10})
    train_both_batch([(tiny, items[0][1], seeds[:1])])  # load (or compile) the kernel first
    t0 = time.perf_counter()
    train_both_batch(items)
    batched = time.perf_counter() - t0
    print(f"batched (fast)            : {batched:8.2f} s")
    t0 = time.perf_counter()
    for it in items:
        _train_both(*it)
    each = time.perf_counter() - t0
    print(f"one run per reading (fast): {each:8.2f} s")
    print(f"ratio one-per-reading/batched : {each / batched:.1f} x")
    if a.numpy:
        t0 = time.perf_counter()
        for it in items:
            train_both_batch([it], engine="numpy")
        nump = time.perf_counter() - t0
        print(f"one run per reading (numpy): {nump:8.2f} s  (ratio numpy/batched {nump / batched:.1f} x)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
