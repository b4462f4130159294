"""How thin the reach border is: the success border under the 1 cm rule, the best error any arm
pose achieves at a distance, and how both move with the ball's height below the shoulder.

The ball's height is an open choice (the paper shows a ball on a stand, at about chest height).
These are robot-only measurements on the fixed-base NAO (kinematic reach, validated against the
dynamic one), cheap enough to run in the robot chapter: nothing here is random.
"""
from __future__ import annotations

import itertools

import numpy as np

from . import body, reach as reach_mod
from .sim import World

#: Starts of the multi-start search for the best achievable pose (degrees, left-side signs):
#: the IK's own start plus a grid over shoulder roll, elbow yaw and elbow roll.
_BEST_STARTS = [reach_mod.IK_START_DEG] + [
    (0.0, sr, ey, er, 0.0) for sr, ey, er in itertools.product((-10.0, 20.0), (-60.0, 60.0), (-5.0, -60.0))]


def _rest(w: World) -> None:
    w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})


def hand_error_cm(w: World, distance_cm: float, start_deg=reach_mod.IK_START_DEG) -> float:
    """The palm's error (cm) when the robot's IK (from ``start_deg``) reaches for a ball
    ``distance_cm`` ahead of the shoulder (at the world's ball height)."""
    _rest(w)
    target = w.ball_point(distance_cm)
    q = reach_mod.solve_ik(w, target, start_deg=start_deg)
    w.set_joints(q)
    return 100 * float(np.linalg.norm(w.link_position("LPalm") - target))


def best_error_cm(w: World, distance_cm: float) -> float:
    """The smallest palm error (cm) over the multi-start IK search: what the arm could achieve."""
    return min(hand_error_cm(w, distance_cm, s) for s in _BEST_STARTS)


def success_border_cm(w: World, tolerance_cm: float = 1.0, lo_cm: float = 18.0, hi_cm: float = 30.0,
                      resolution_cm: float = 0.01) -> float:
    """The farthest distance at which the robot's reach still succeeds (error < ``tolerance_cm``),
    by bisection between a distance that succeeds and one that fails."""
    if not hand_error_cm(w, lo_cm) < tolerance_cm:
        raise ValueError(f"a ball at {lo_cm} cm is already missed by {tolerance_cm} cm or more: "
                         "give a smaller lo_cm")
    if hand_error_cm(w, hi_cm) < tolerance_cm:
        raise ValueError(f"a ball at {hi_cm} cm is still reached within {tolerance_cm} cm: "
                         "give a larger hi_cm")
    lo, hi = lo_cm, hi_cm
    while hi - lo > resolution_cm:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if hand_error_cm(w, mid) < tolerance_cm else (lo, mid)
    return lo


def reach_margins(below_cm=(0.0, 1.5, 3.0, 4.5, 6.0), at_cm: float = 23.0,
                  tolerance_cm: float = 1.0) -> list[dict]:
    """One row per ball height: the success border, the robot's error and the best achievable
    error at ``at_cm``, and the geometric border (palm ahead of the shoulder for a far target)."""
    rows = []
    with World(fixed_base=True) as w:
        for b in below_cm:
            w.ball_below_m = b / 100
            _rest(w)
            far = reach_mod.reach(w, w.ball_point(40.0), dynamics=False)
            rows.append({"ball_below_shoulder_cm": float(b),
                         "success_border_cm": success_border_cm(w, tolerance_cm),
                         "error_at_cm": float(at_cm),
                         "robot_error_cm": hand_error_cm(w, at_cm),
                         "best_error_cm": best_error_cm(w, at_cm),
                         "geometric_border_cm": far.horizontal_reach_cm})
    return rows
