"""How accurate the training body's lateral grid is, and what the walk-then-reach table costs.

Not a test (minutes of CPU).  Usage:
    .venv/bin/python benchmarks/check_lateral_grid.py [--steps 3] [--jitter 1.0] [--out table.json]

Measures the walk-then-reach table on a grid twice as fine as the package's
(``command_outcomes.LATERAL_GRID_POINTS`` points over +-jitter, plus the midpoints), then compares
the palm the package's grid interpolates linearly at each midpoint with the palm executed there:
the largest difference per step count, split into reach targets up to 5 cm past the arm (where
the palm follows the target smoothly) and beyond (where the IK's stretched pose is erratic from
one 1-cm target to the next even on the shoulder line), and the largest jump of the executed
palm between successive targets on the line.  Also prints the wall time per table point, from
which the package grid's table time follows.

Since training balls and test presentations stand at the grid's own offsets
(``replication.model.bodies.offsets_on_grid``) the package does not interpolate between them; this
measures what a continuous jitter would cost (at the border distance even a 0.005 cm
interpolation error flips trials: ``benchmarks/check_border_interpolation.py``).
"""
import argparse
import json
import time

import numpy as np

from replication.core.config import ReplicationConfig
from replication.robot import command_outcomes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--jitter", type=float, default=1.0)
    ap.add_argument("--out", default=None, help="also write the fine table (JSON)")
    a = ap.parse_args()
    cfg = ReplicationConfig()
    coarse = command_outcomes.lateral_grid(a.jitter)
    fine = command_outcomes.lateral_grid(a.jitter, 2 * len(coarse) - 1)
    targets = cfg.reach.action_values()
    t0 = time.perf_counter()
    tab = command_outcomes.measure_walk_then_reach(a.steps, cfg.body.step_length_cm, targets, fine)
    wall = time.perf_counter() - t0
    if a.out:
        json.dump(tab, open(a.out, "w"))
    P = np.array(tab["palm_rel_initial_shoulder_cm"])  # (n, K, fine, 3)
    mids = range(1, len(fine), 2)
    diff = np.stack([np.linalg.norm(0.5 * (P[:, :, m - 1] + P[:, :, m + 1]) - P[:, :, m], axis=-1)
                     for m in mids], axis=-1).max(axis=-1)  # (n, K)
    border = max(p[0] for p in P[0, :, len(fine) // 2])  # farthest palm standing, on the line
    near = targets <= border + 5.0
    on_line = P[:, :, len(fine) // 2]
    jump = np.linalg.norm(np.diff(on_line, axis=1), axis=-1)
    print(f"grid {coarse} cm (package) checked at the midpoints of {fine}")
    print(f"targets {targets[0]:g}-{targets[-1]:g} cm; arm's farthest palm standing {border:.2f} cm")
    for n in range(P.shape[0]):
        print(f"  {n} steps: max |interpolated - executed| {diff[n, near].max():.4f} cm for targets <= "
              f"{border + 5:.1f} cm, {diff[n, ~near].max():.3f} cm beyond; largest palm jump between "
              f"successive targets on the line beyond: {jump[n, ~near[1:]].max():.2f} cm")
    pts = P.shape[0] * P.shape[1] * P.shape[2]
    per = wall / pts
    print(f"table: {pts} walk-then-reach points in {wall:.1f} s wall ({per * 1000:.0f} ms a point); "
          f"the package's {len(coarse)}-point grid: about {per * pts * len(coarse) / len(fine):.0f} s")


if __name__ == "__main__":
    main()
