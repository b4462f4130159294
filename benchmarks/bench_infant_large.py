"""Time and peak memory of ``python -m replication infants analyse`` on a large lab file.

Writes a seeded Study 2 file of ``N`` infants x 5 design distances x 3 trials (default 66,667
infants: 1,000,005 rows) to a temporary folder, runs the command in a fresh process and prints
``rows R infants I: wall W s, peak RSS M MB`` and the ratios to the limits of issue 26
(2 min, 4 GB).  The numbers are the machine's at the time: on a loaded machine they are upper
bounds.  Exit status 1 if a limit is exceeded or the command fails.
Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_infant_large.py [N infants]``
"""
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
LIMIT_S, LIMIT_MB = 120.0, 4096.0
HEADER = ("infant_id,study,age_group,walking_group,distance_cm,trial_index,reached,contact,leaned,"
          "communicated,age_days,walking_experience_weeks,excluded,exclusion_reason,coder_id\n")


def write_file(path: Path, n_infants: int, seed: int = 20261215) -> int:
    rng = np.random.default_rng(seed)
    groups = np.array(["non_walker", "walker_with_help", "independent_walker"])
    dists = (30, 37, 47, 60, 70)
    g = groups[np.arange(n_infants) % 3]
    u = 0.8 * rng.standard_normal(n_infants)
    rows = 0
    with open(path, "w") as fh:
        fh.write(HEADER)
        for i in range(n_infants):
            lines = []
            for d in dists:
                p = 1 / (1 + np.exp(-(2.0 - 0.12 * (d - 42) + u[i])))
                for t in range(3):
                    r = int(rng.random() < p)
                    lines.append(f"inf{i:06d},2,12m,{g[i]},{d},{t},{r},{r},0,,,,0,,1\n")
            fh.write("".join(lines))
            rows += len(lines)
    return rows


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 66_667
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "large.csv"
        rows = write_file(f, n)
        env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(f)],
                           capture_output=True, text=True, env=env)
        wall = time.perf_counter() - t0
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(r.stdout[-3000:])
    if r.returncode:
        print(r.stderr[-3000:], file=sys.stderr)
    print(f"rows {rows} infants {n}: wall {wall:.1f} s, peak RSS {peak_mb:.0f} MB; "
          f"ratio to the limits: time {wall / LIMIT_S:.2f}, memory {peak_mb / LIMIT_MB:.2f} "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    return int(r.returncode != 0 or wall > LIMIT_S or peak_mb > LIMIT_MB)


if __name__ == "__main__":
    sys.exit(main())
