"""Time and peak memory of the infant pipeline on a large lab file (issue 26).

Writes a seeded Study 2 file of ``N`` infants x 5 design distances x 3 trials (default 66,667
infants: 1,000,005 rows) and runs, each in a fresh process:

1. the linear steps: loading and validating the file, and the per-infant table;
2. ``python -m replication infants analyse FILE`` end to end (the command a lab runs): above
   ``replication.infants.patterns.PATTERN_ABOVE`` infants its Monte-Carlo tests draw by pattern
   (linear in the data, chunks of at most 200 MB), so the whole analysis is bounded.

Prints ``STEP: wall W s (CPU C s), peak RSS M MB (ratio to the limits of issue 26: time T, memory R)``
and the analysis's verdict lines; the limits are 2 min and 4 GB.  The machine's load average is
printed too: on a loaded machine the wall times are upper bounds (the CPU time is the process's
own).  Exit status 1 if a step fails or exceeds a limit in CPU time or memory (the wall time is
reported against the limit, not enforced: it depends on the machine's load).
Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_infant_large.py [N infants]``

Measured 2026-12-15 (issue 26 item 4; a loaded machine, load average 15 on 2 cores, so the wall
times are upper bounds): linear steps 20.9 s CPU (210 s wall), 1,845 MB; ``infants analyse`` end
to end 24.6 s CPU (222 s wall), 1,856 MB peak RSS -- the memory is the loaded file's, the
Monte-Carlo tests by pattern add a few seconds of CPU.
"""
import os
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


def _run(argv, env, tmp):
    """Run ``argv``; (exit status, wall s, CPU s, peak RSS MB, stdout, stderr) of that process alone."""
    out, err = Path(tmp) / "out.txt", Path(tmp) / "err.txt"
    t0 = time.perf_counter()
    with open(out, "w") as fo, open(err, "w") as fe:
        proc = subprocess.Popen(argv, stdout=fo, stderr=fe, env=env)
        _pid, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    return (os.waitstatus_to_exitcode(status), wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024,
            out.read_text(), err.read_text())


LINEAR = """
import sys, time
from replication.infants.data import load_path
from replication.infants.claims_analysis import per_infant
t0 = time.perf_counter(); s = load_path(sys.argv[1]); t1 = time.perf_counter(); p = per_infant(s[2])
print(f"load {t1 - t0:.1f} s, per-infant step {time.perf_counter() - t1:.1f} s, {len(s[2]):,} rows, "
      f"{len(p['infant_id']):,} infants")
"""


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 66_667
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    bad = False
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "large.csv"
        rows = write_file(f, n)
        print(f"file: {rows:,} rows, {n:,} infants, {f.stat().st_size / 1e6:.0f} MB")
        for name, argv in (("linear steps", [sys.executable, "-c", LINEAR, str(f)]),
                           ("infants analyse", [sys.executable, "-m", "replication", "infants", "analyse", str(f)])):
            rc, wall, cpu, peak, out, err = _run(argv, env, tmp)
            print(f"{name}: exit {rc}, wall {wall:.1f} s (CPU {cpu:.1f} s), peak RSS {peak:.0f} MB (ratio to the limits: time "
                  f"{wall / LIMIT_S:.2f}, memory {peak / LIMIT_MB:.2f}); load average {os.getloadavg()[0]:.1f} "
                  f"on {os.cpu_count()} cores")
            lines = out.strip().splitlines() or [""]
            shown = [x for x in lines if x[:3] in ("s1_", "s2_") or "infants," in x] if name != "linear steps" else lines[-1:]
            for x in shown:
                print("  " + x[:300])
            if err.strip():
                print("  stderr: " + err.strip().splitlines()[-1][:400])
            bad |= rc != 0 or cpu > LIMIT_S or peak > LIMIT_MB or "Traceback" in err
    return int(bad)


if __name__ == "__main__":
    sys.exit(main())
