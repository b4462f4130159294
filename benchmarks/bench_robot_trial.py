"""Time of one simulated robot trial (render + familiar-size estimate + reach), on both reach paths.

Not a test.  Usage: .venv/bin/python benchmarks/bench_robot_trial.py [--trials 20]

Prints the default path (kinematic reach on the fixed base, as the training trials run it) beside
the dynamic one (1.5 s of torque-limited position control), the largest palm difference between
the two, and a 3-step walk (always dynamic).
"""
import argparse
import time

import numpy as np

from replication.robot import body, perception, reach, walk
from replication.robot.sim import World


def _trials(w, distances, dynamics):
    t_est = t_reach = 0.0
    palms = []
    for d in distances:
        w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
        w.place_ball(d / 100)
        t0 = time.perf_counter()
        perception.estimate_depth(w)
        t1 = time.perf_counter()
        r = reach.reach(w, w.ball.position, dynamics=dynamics)
        t2 = time.perf_counter()
        t_est += t1 - t0
        t_reach += t2 - t1
        palms.append(r.palm)
    n = len(distances)
    return 1000 * t_est / n, 1000 * t_reach / n, np.array(palms)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=20)
    a = ap.parse_args()
    d = np.random.default_rng(0).uniform(13, 40, a.trials)  # the reached part of the range
    with World(fixed_base=True) as w:
        est_k, reach_k, palm_k = _trials(w, d, dynamics=False)
    with World(fixed_base=True) as w:
        est_d, reach_d, palm_d = _trials(w, d, dynamics=True)
    with World(fixed_base=False) as w:
        walk.settle_standing(w)
        t0 = time.perf_counter()
        r = walk.walk(w, 3)
        t_walk = time.perf_counter() - t0
    diff = 100 * np.abs(np.linalg.norm(palm_k - palm_d, axis=1)).max()
    print(f"{a.trials} trials at 13-40 cm            kinematic (default)   dynamic    ratio")
    print(f"estimate (render + segment + size): {est_k:9.1f} ms      {est_d:9.1f} ms")
    print(f"reach                             : {reach_k:9.1f} ms      {reach_d:9.1f} ms  {reach_d / reach_k:6.1f}x")
    print(f"one trial : {est_k + reach_k:.1f} ms (default path; dynamic path {est_d + reach_d:.1f} ms, "
          f"{(est_d + reach_d) / (est_k + reach_k):.1f}x)")
    print(f"largest palm difference kinematic vs dynamic: {diff:.4f} cm")
    print(f"walk 3 steps (physics)            : {t_walk:7.2f} s  ({r.achieved_step_cm:.2f} cm/step)")


if __name__ == "__main__":
    main()
