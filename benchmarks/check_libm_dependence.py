"""Does the simulated robot's measurement depend on the machine?  One walk-then-reach job (a free
robot settles, walks 2 steps, reaches 9 commands) measured three times in fresh processes: twice
as this machine runs it (the control: they must agree to the bit), and once with the C library's
FMA/AVX2 code paths switched off
(``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA``, glibc >= 2.33), as on a CPU without them.

Bullet calls the C library's maths functions (sin, cos, exp, ...), and glibc picks their
implementation by the CPU's features at start-up; the variants agree to the last bit or two, and
a multi-body simulation carries those differences forward.  This prints the largest difference in
the palm points and the walk's advance.  Not a test: the result is a property of the machine and
its C library (on 2026-12-22's AMD EPYC with glibc 2.36: identical control runs, and palm points
up to 5e-4 cm apart without FMA/AVX2, the scale on which border trials are decided; whether a
trial flips was not measured).

Usage: .venv/bin/python benchmarks/check_libm_dependence.py
"""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

JOB = """
import json
from replication.robot.command_outcomes import _walk_then_reach_job
cmds = [(float(t), y) for t in (15, 22, 30) for y in (-1.0, 0.0, 1.0)]
print(json.dumps(_walk_then_reach_job(2, 4.0, cmds)))
"""


def measure(extra_env: dict) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT), **extra_env}
    out = subprocess.run([sys.executable, "-c", JOB], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    here = measure({})
    again = measure({"PYTHONHASHSEED": "1"})  # the control: a second run as the machine runs it
    other = measure({"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"})
    if again != here:
        print("two runs as this machine runs them differ: the measurement is not repeatable here, so the "
              "comparison below says nothing about the C library")
    palm = max(abs(a - b) for pa, pb in zip(here["palms"], other["palms"]) for a, b in zip(pa, pb))
    print(f"walk advance (cm)      : {here['advance_cm']!r} here, {other['advance_cm']!r} without FMA/AVX2")
    print(f"largest palm difference: {palm:.3g} cm over {len(here['palms'])} reach commands")
    print("identical" if here == other else "the measurement depends on the C library's CPU-specific code paths")


if __name__ == "__main__":
    main()
