"""Reaches per second and seconds per walk-then-reach table: the fixed 1.5 s reach (what the package
does) beside a reach that stops when the arm has settled (a candidate criterion, in the same run).

Not a test.  Usage:
    .venv/bin/python benchmarks/bench_robot_tables.py [--every 8] [--omega 0.03] [--palm 1.0] [--hold 0.05]

One process, the default table's commands (0-3 steps x every ``--every``-th of the 62 reach targets
x the 3 lateral offsets; ``--every 1`` is the whole table, 744 reaches), each step count walked
once and restored before each reach (as the table's jobs do).  "Seconds per table" is the whole
table's 744 reaches at the measured rate plus the four walks, on one core (the package splits the
table over two processes).  The settle criterion stops a reach once every arm joint is slower than
``--omega`` rad/s and the palm slower than ``--palm`` cm/s for ``--hold`` s (capped at 1.5 s);
the defaults are the loosest of ``check_settle_criterion.py``'s grid (the most time saved).  It also
prints the settle-time distribution and how far each settled palm lies from the 1.5 s palm: the
package does not adopt a criterion, because none within 5e-4 cm of the 1.5 s palm saves time
(``check_settle_criterion.py``).  The machine is shared: print ``uptime`` beside the numbers.
"""
import argparse
import os
import time

import numpy as np

from replication.robot import body, command_outcomes as co, reach as reach_mod, walk as walk_mod
from replication.robot.sim import TIME_STEP, World

TARGETS = [13.0 + k for k in range(62)]
GRID = co.lateral_grid(1.0)
TABLE_REACHES = 4 * len(TARGETS) * len(GRID)


def settled_reach(w, target, omega, palm_cm_s, hold_s, seconds=reach_mod.REACH_SECONDS):
    """The package's reach (same pose, same motors), stepped one step at a time and stopped once
    settled; returns (palm (m), settle time s)."""
    angles = reach_mod.solve_ik(w, target, "L")
    w.set_joints(angles, reset=False)
    idx = [w.joint[f"L{j}"][0] for j in body.ARM_JOINTS]
    hold = max(1, int(round(hold_s / TIME_STEP)))
    n_max = int(round(seconds / TIME_STEP))
    prev = w.link_position("LPalm")
    run = 0
    for k in range(1, n_max + 1):
        w.step()
        palm = w.link_position("LPalm")
        speed = max(abs(w.p.getJointState(w.robot, j, physicsClientId=w.cid)[1]) for j in idx)
        ok = speed < omega and 100 * np.linalg.norm(palm - prev) / TIME_STEP < palm_cm_s
        run = run + 1 if ok else 0
        prev = palm
        if run >= hold:
            return palm, k * TIME_STEP
    return prev, n_max * TIME_STEP


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--every", type=int, default=8, help="every n-th reach target (1: the whole table)")
    ap.add_argument("--omega", type=float, default=0.03, help="arm joint speed threshold, rad/s")
    ap.add_argument("--palm", type=float, default=1.0, help="palm speed threshold, cm/s")
    ap.add_argument("--hold", type=float, default=0.05, help="hold time, s")
    a = ap.parse_args()
    targets = TARGETS[::a.every]
    cmds = [(t, y) for t in targets for y in GRID]
    print(f"load before: {os.popen('uptime').read().strip()}")
    t_walk, t_fixed, t_settle, settle_s, diff_cm, n = 0.0, 0.0, 0.0, [], [], 0
    for steps in range(4):
        with World(fixed_base=False) as w:
            t0 = time.perf_counter()
            walk_mod.settle_standing(w)
            sh0 = w.shoulder_position("L")
            walk_mod.walk(w, steps, 0.04)
            t_walk += time.perf_counter() - t0
            walked = w.snapshot()
            for t, y in cmds:
                co._restore(w, walked)
                target = co.reach_target(w, t, y, sh0)
                t0 = time.perf_counter()
                fixed = reach_mod.reach(w, target).palm
                t_fixed += time.perf_counter() - t0
                co._restore(w, walked)
                t0 = time.perf_counter()
                palm, ts = settled_reach(w, target, a.omega, a.palm, a.hold)
                t_settle += time.perf_counter() - t0
                settle_s.append(ts)
                diff_cm.append(100 * float(np.linalg.norm(palm - fixed)))
                n += 1
    print(f"load after : {os.popen('uptime').read().strip()}")
    print(f"{n} reaches ({len(targets)} targets x {len(GRID)} offsets x 4 step counts), one process")
    for name, secs in (("fixed 1.5 s (the package)", t_fixed),
                       (f"settled (joints < {a.omega:g} rad/s, palm < {a.palm:g} cm/s for {a.hold:g} s)", t_settle)):
        rate = n / secs
        print(f"{name:70s}: {rate:6.2f} reaches/s, {TABLE_REACHES / rate + t_walk:7.1f} s per table "
              f"({TABLE_REACHES} reaches + 4 walks, one core)")
    q = np.quantile(settle_s, (0.0, 0.1, 0.5, 0.9, 1.0))
    print("settle time, s: min %.3f p10 %.3f p50 %.3f p90 %.3f max %.3f; capped at 1.5 s: %d of %d"
          % (*q, sum(s >= reach_mod.REACH_SECONDS - 1e-9 for s in settle_s), n))
    print(f"settled palm vs the 1.5 s palm, cm: p50 {np.median(diff_cm):.2e} max {max(diff_cm):.2e}")


if __name__ == "__main__":
    main()
