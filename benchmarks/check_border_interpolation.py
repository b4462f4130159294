"""Why the training body does not interpolate the palm between lateral grid offsets.

Not a test (about 20 s of CPU).  Usage:
    .venv/bin/python benchmarks/check_border_interpolation.py [--jitter 1.0] [--points 17]

At the border test distance (the training body's success border: the farthest ball on the line
some reach command hits within the tolerance) the best hand errors lie within a few hundredths of
a centimetre of the tolerance, so success there is decided by thousandths of a centimetre.  This
script executes, standing, the reach commands from 1 cm short of the arm's farthest palm to 4 cm
past it at ``--points`` sideways offsets over +-jitter, and for lateral grids of 2, 3, 5 and 9 of
those offsets compares the hand error the palm interpolated linearly between grid offsets gives
with the executed one, for a ball at the border at every offset off the grid: the mean and the
largest difference, and the share of (command, offset) pairs whose success it flips.  It also
prints the executed palm's roughness along the offsets (the spread of its second differences),
which no grid resolves.  A continuous jitter needs that interpolation; the package instead places
training and test balls at the grid's own offsets (``replication.model.bodies.offsets_on_grid``).
"""
import argparse

import numpy as np

from replication.core.config import ReplicationConfig
from replication.robot import command_outcomes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jitter", type=float, default=1.0)
    ap.add_argument("--points", type=int, default=17, help="executed offsets (16 must divide by L - 1)")
    a = ap.parse_args()
    cfg = ReplicationConfig()
    tol = cfg.protocol.success_tolerance_cm
    ys = np.array(command_outcomes.lateral_grid(a.jitter, a.points))
    below = cfg.robot.ball_below_shoulder_cm
    probe = command_outcomes.measure_walk_then_reach_rows([0], cfg.body.step_length_cm, [30.0], [0.0], workers=1,
                                                          ball_below_cm=below)
    border_palm = probe[0]["palms"][0][0][0]
    first = float(np.floor(border_palm))
    targets = [first + i for i in range(6)]
    row = command_outcomes.measure_walk_then_reach_rows([0], cfg.body.step_length_cm, targets, ys.tolist(),
                                                        workers=1, ball_below_cm=below)[0]
    P = np.array(row["palms"])  # (K, Y, 3)
    centre = len(ys) // 2
    grid = np.arange(0.0, 40.0, 0.01)

    def err(palm, y, d):
        return np.sqrt((palm[..., 0] - d) ** 2 + (palm[..., 1] - y) ** 2 + (palm[..., 2] + below) ** 2)

    best = err(P[:, centre][:, None, :], 0.0, grid[None, :]).min(axis=0)
    d = float(grid[np.nonzero(best < tol)[0][-1]])
    ex = err(P, ys[None, :], d)  # (K, Y)
    print(f"standing, targets {targets[0]:g}-{targets[-1]:g} cm, {len(ys)} offsets over +-{a.jitter:g} cm; "
          f"border (success border on the line) {d:.2f} cm")
    print(f"executed hand errors at the border: {100 * np.mean(np.abs(ex - tol) < 0.01):.0f} % within 0.01 cm "
          f"of the {tol:g} cm tolerance")
    second = P[:, 2:, 0] - 2 * P[:, 1:-1, 0] + P[:, :-2, 0]
    print(f"executed palm (ahead) roughness along the offsets: second differences sd {second.std():.4f} cm "
          f"(offsets {ys[1] - ys[0]:g} cm apart)")
    for L in (2, 3, 5, 9):
        if (len(ys) - 1) % (L - 1):
            continue
        gi = np.arange(0, len(ys), (len(ys) - 1) // (L - 1))
        off = np.setdiff1d(np.arange(len(ys)), gi)
        j = np.clip(np.searchsorted(ys[gi], ys[off]) - 1, 0, L - 2)
        f = ((ys[off] - ys[gi][j]) / (ys[gi][j + 1] - ys[gi][j]))[None, :, None]
        lin = (1 - f) * P[:, gi[j]] + f * P[:, gi[j + 1]]
        diff = err(lin, ys[off][None, :], d) - ex[:, off]
        flips = np.mean((err(lin, ys[off][None, :], d) < tol) != (ex[:, off] < tol))
        print(f"  {L} grid offsets: interpolated - executed hand error mean {diff.mean():+.4f} cm, "
              f"largest {np.abs(diff).max():.4f} cm; success flipped for {100 * flips:.0f} % of "
              f"(command, offset) pairs off the grid")


if __name__ == "__main__":
    main()
