"""Throughput of Exp. 1 training: the plain per-step loop (replication/model/oracle.py), the numpy trainer
(engine "numpy") and the compiled kernel (engine "fast"), at 20, 100 and 2,000 rows (seeds).

Prints seed*steps per second for each, the ratio fast/numpy at 100 rows, and the wall time of
the fast kernel for 100 seeds x 50,000 steps (the paper's Exp. 1).  Not a test: speed is measured
here, never asserted.  Both engines do the same work (same rows, steps, config and seeds).  Each
timing is the best of ``--repeat`` runs (wall time; the CPU seconds shown are those of that run;
runs of more than 1e6 seed*steps are timed once).  The machine's load average is printed before
and after, and for each run the cores it kept busy (its CPU seconds per wall second): other
processes on the 2 cores change the numbers, and the fast kernel uses every core it gets.  On a loaded machine the CPU line (CPU seconds per
seed*step of each engine) is the steadier comparison; the acceptance line is the wall ratio.

Usage: .venv/bin/python benchmarks/bench_training.py [--rows 20 100 2000] [--steps 5000]
       [--plain-steps 5000] [--full-steps 50000] [--threads N] [--repeat 3]
"""
import argparse
import os
import time

from replication.core.config import ReplicationConfig
from replication.core.rng import seed_rngs
from replication.model.network import QNetwork
from replication.model.oracle import plain_loop_exp1
from replication.model.training import train
from replication.model.bodies import AnalyticBody


def timed_train(cfg, src, rows, steps, engine, repeat=1):
    """Best wall time of ``repeat`` runs; ``timed_train.cpu``/``.cores``: that run's CPU seconds
    and CPU seconds per wall second (the cores it got)."""
    best = None
    for _ in range(max(1, repeat)):
        seeds = list(range(rows))
        net = QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init"))
        t0, c0 = time.perf_counter(), time.process_time()
        train(cfg, src, net, seed_rngs(seeds, "exp1"), steps=steps, distance_range=(13, 142), engine=engine)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        if best is None or dt < best[0]:
            best = (dt, cpu)
    timed_train.cpu = best[1]
    timed_train.cores = best[1] / best[0]
    return best[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, nargs="+", default=[20, 100, 2000])
    ap.add_argument("--steps", type=int, default=5_000, help="steps per row for the rows sweep")
    ap.add_argument("--plain-steps", type=int, default=5_000, help="steps timed for the plain loop")
    ap.add_argument("--full-steps", type=int, default=50_000, help="steps of the 100-row fast run")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per timing (the best is shown)")
    a = ap.parse_args()
    if a.threads:
        import numba

        numba.set_num_threads(a.threads)
    cfg = ReplicationConfig()
    src = AnalyticBody(cfg.body)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}  "
          f"(cores: {os.cpu_count()})")
    t0 = time.perf_counter()
    timed_train(cfg, src, 2, 10, "fast")
    print(f"fast kernel load/compile : {time.perf_counter() - t0:8.2f} s (first call; cached after)")
    t0 = time.perf_counter()
    plain_loop_exp1(cfg, src, 0, a.plain_steps)
    plain = a.plain_steps / (time.perf_counter() - t0)
    print(f"plain loop               : {plain:12,.0f} seed*steps/s")
    rate, cpu = {}, {}
    for rows in a.rows:
        for engine in ("numpy", "fast"):
            n_rep = a.repeat if rows * a.steps <= 1_000_000 else 1  # the long runs once
            dt = timed_train(cfg, src, rows, a.steps, engine, n_rep)
            rate[engine, rows] = rows * a.steps / dt
            cpu[engine, rows] = timed_train.cpu / (rows * a.steps)
            print(f"{engine:5s} {rows:5d} rows        : {rate[engine, rows]:12,.0f} seed*steps/s  "
                  f"({rows} x {a.steps} steps in {dt:.3f} s, {timed_train.cpu:.3f} CPU s "
                  f"= {cpu[engine, rows] * 1e9:.0f} CPU ns per seed*step; {rate[engine, rows] / plain:.0f}x plain; "
                  f"{timed_train.cores:.2f} cores busy; best of {n_rep})")
    if ("fast", 100) in rate and ("numpy", 100) in rate:
        print(f"ratio fast/numpy : {rate['fast', 100] / rate['numpy', 100]:.1f} x  (100 rows, {a.steps} steps, "
              f"wall, best of {a.repeat})")
        print(f"CPU ratio numpy/fast : {cpu['numpy', 100] / cpu['fast', 100]:.1f} x  (CPU seconds per seed*step)")
    dt = timed_train(cfg, src, 100, a.full_steps, "fast", min(a.repeat, 2))
    print(f"fast 100 x {a.full_steps} steps   : {dt:8.2f} s  ({100 * a.full_steps / dt:,.0f} seed*steps/s; "
          f"{timed_train.cpu:.2f} CPU s; {timed_train.cores:.2f} cores busy)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
