"""Seconds per reading of the multiverse: the book's first N sampled readings, run exactly as
``replication.study.multiverse.run`` runs them (batched, in chunks), timed as a whole and split into
training and testing.

The simulated robot's measurements are read from ``--robot-cache`` (a ``.cache`` folder of a
previous build: every walk-then-reach table and presentation the readings need) and copied into
a fresh temporary cache, so that only the readings themselves are timed, never PyBullet; with
``--body analytic`` nothing is simulated.  Not a test: speed is measured here, never asserted.

Usage: .venv/bin/python benchmarks/bench_multiverse.py [--readings 50] [--seeds 10]
       [--robot-cache .cache] [--body robot|analytic]
"""
import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from replication.study import experiments, multiverse as mv  # noqa: E402
from replication.core.cache import ROBOT_KINDS  # noqa: E402
from replication.core.config import ReplicationConfig  # noqa: E402
from replication.study.experiments import run_spec  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--readings", type=int, default=50)
    ap.add_argument("--seeds", type=int, default=mv.SEEDS_PER_READING)
    ap.add_argument("--robot-cache", type=Path, default=ROOT / ".cache")
    ap.add_argument("--body", choices=["robot", "analytic"], default="robot")
    a = ap.parse_args()
    import dataclasses

    spec = dataclasses.replace(run_spec(), body=a.body)
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp)
        if a.body == "robot":
            for kind in ROBOT_KINDS:
                if (a.robot_cache / kind).is_dir():
                    shutil.copytree(a.robot_cache / kind, cache / kind)
        timers = {"training": 0.0, "testing": 0.0}
        train, test = experiments.train_both_batch, experiments.evaluate

        def timed(name, f):
            def g(*args, **kw):
                t = time.perf_counter()
                try:
                    return f(*args, **kw)
                finally:
                    timers[name] += time.perf_counter() - t
            return g

        import replication.study.readings as readings

        readings.train_both_batch = timed("training", train)
        readings.evaluate = timed("testing", test)
        t0 = time.perf_counter()
        mv.run(ReplicationConfig(), spec, n_readings=a.readings, n_seeds=a.seeds, cache_dir=cache)
        wall = time.perf_counter() - t0
    n = a.readings + 1 + len(mv.errata(mv.declaration()))  # the sample, the defaults and the erratum rows
    print(f"machine: {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; body {a.body}; {a.seeds} seeds a reading")
    print(f"{n} readings in {wall:.1f} s: {wall / n:.2f} s a reading "
          f"(training {timers['training'] / n:.2f} s, testing {timers['testing'] / n:.2f} s, "
          f"the rest {(wall - sum(timers.values())) / n:.2f} s)")
    print(f"the book's {mv.READINGS} readings: about {wall / n * (mv.READINGS + n - a.readings):.0f} s at this rate")


if __name__ == "__main__":
    main()
