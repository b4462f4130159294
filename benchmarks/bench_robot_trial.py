"""Time of one simulated robot trial: render + familiar-size estimate + reach, and of walking.

Not a test.  Usage: .venv/bin/python benchmarks/bench_robot_trial.py [--trials 20]
"""
import argparse
import time

import numpy as np

from replication.robot import body, perception, reach, walk
from replication.robot.sim import World


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=20)
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    d = rng.uniform(13, 40, a.trials)
    with World(fixed_base=True) as w:
        t_est = t_reach = 0.0
        for di in d:
            w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
            w.place_ball(di / 100)
            t0 = time.perf_counter()
            perception.estimate_depth(w)
            t1 = time.perf_counter()
            reach.reach(w, w.ball.position)
            t2 = time.perf_counter()
            t_est += t1 - t0
            t_reach += t2 - t1
    with World(fixed_base=False) as w:
        walk.settle_standing(w)
        t0 = time.perf_counter()
        r = walk.walk(w, 3)
        t_walk = time.perf_counter() - t0
    n = a.trials
    print(f"estimate (render + segment + size): {1000 * t_est / n:7.1f} ms/trial")
    print(f"reach (IK + 1.5 s simulated)      : {1000 * t_reach / n:7.1f} ms/trial")
    print(f"one trial                         : {1000 * (t_est + t_reach) / n:7.1f} ms")
    print(f"walk 3 steps (physics)            : {t_walk:7.2f} s  ({r.achieved_step_cm:.2f} cm/step)")


if __name__ == "__main__":
    main()
