"""How thin the reach border is: the success border under the success tolerance (the run's
``protocol.success_tolerance_cm``, passed in by every caller), the best error any arm
pose achieves at a distance, and how both move with the ball's height below the shoulder.

The ball's height is an open choice (the paper shows a ball on a stand, at about chest height).
These are robot-only measurements on the fixed-base NAO (kinematic reach, validated against the
dynamic one), cheap enough to run in the robot chapter: nothing here is random.
"""
from __future__ import annotations

import numpy as np

from . import body, reach as reach_mod
from .sim import World

#: The ball heights below the shoulder (cm) the robot chapter sweeps.
BALL_HEIGHTS_CM = (0.0, 1.5, 3.0, 4.5, 6.0)

#: The grid on which the kinematic reach is checked against the dynamic one (cm ahead, cm lateral).
PATH_CHECK_DISTANCES_CM = (13.0, 17.0, 21.0, 22.5, 23.0, 26.0, 34.0)
PATH_CHECK_LATERAL_CM = (-1.0, 0.0, 1.0)


def _rest(w: World) -> None:
    w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})


def kinematic_hand_error_cm(w: World, distance_cm: float) -> float:
    """The palm's error (cm) when the robot reaches (kinematically: the best pose, set directly)
    for a ball ``distance_cm`` ahead of the shoulder (at the world's ball height)."""
    _rest(w)
    return reach_mod.reach(w, w.ball_point(distance_cm), dynamics=False).hand_error_cm


def compare_reach_paths(distances_cm=PATH_CHECK_DISTANCES_CM, lateral_cm=PATH_CHECK_LATERAL_CM,
                        ball_below_cm: float | None = None) -> list[dict]:
    """For each ball on the grid, the kinematic and the dynamic reach from the same state on the
    fixed base: the palm difference (cm), both hand errors and whether self-contact agrees
    (whether success agrees depends on the tolerance: :func:`with_same_success`)."""
    rows = []
    with World(fixed_base=True, ball_below_cm=ball_below_cm) as w:
        for lat in lateral_cm:
            for d in distances_cm:
                _rest(w)
                w.place_ball(d / 100, lateral_m=lat / 100)
                state = w.snapshot()
                kin = reach_mod.reach(w, w.ball.position, dynamics=False)
                w.restore(state)
                _rest(w)
                dyn = reach_mod.reach(w, w.ball.position, dynamics=True)
                rows.append({"distance_cm": d, "lateral_cm": lat,
                             "palm_difference_cm": 100 * float(np.linalg.norm(kin.palm - dyn.palm)),
                             "kinematic_error_cm": float(kin.hand_error_cm),
                             "dynamic_error_cm": float(dyn.hand_error_cm),
                             "same_contact": kin.self_contact == dyn.self_contact})
    return rows


def with_same_success(rows: list[dict], tolerance_cm: float) -> list[dict]:
    """The path-check rows with ``same_success``: both reaches succeed, or both fail, at
    ``tolerance_cm`` (the run's ``protocol.success_tolerance_cm``)."""
    return [{**r, "same_success": (r["kinematic_error_cm"] < tolerance_cm) == (r["dynamic_error_cm"] < tolerance_cm)}
            for r in rows]


def success_border_cm(w: World, tolerance_cm: float, lo_cm: float = 18.0, hi_cm: float = 30.0,
                      resolution_cm: float = 0.01) -> float:
    """The farthest distance at which the robot's reach still succeeds (error < ``tolerance_cm``),
    by bisection between a distance that succeeds and one that fails."""
    if not kinematic_hand_error_cm(w, lo_cm) < tolerance_cm:
        raise ValueError(f"a ball at {lo_cm} cm is already missed by {tolerance_cm} cm or more: "
                         "give a smaller lo_cm")
    if kinematic_hand_error_cm(w, hi_cm) < tolerance_cm:
        raise ValueError(f"a ball at {hi_cm} cm is still reached within {tolerance_cm} cm: "
                         "give a larger hi_cm")
    lo, hi = lo_cm, hi_cm
    while hi - lo > resolution_cm:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if kinematic_hand_error_cm(w, mid) < tolerance_cm else (lo, mid)
    return lo


def reach_margins(below_cm=BALL_HEIGHTS_CM, at_cm: float = 23.0, *, tolerance_cm: float) -> list[dict]:
    """One row per ball height: the success border, the robot's error at ``at_cm`` (its reach
    takes the best pose, :func:`.arm.best_pose`), and the geometric border (palm ahead of the
    shoulder for a far target)."""
    rows = []
    with World(fixed_base=True) as w:
        for b in below_cm:
            w.ball_below_m = b / 100
            _rest(w)
            far = reach_mod.reach(w, w.ball_point(40.0), dynamics=False)
            rows.append({"ball_below_shoulder_cm": float(b),
                         "success_border_cm": success_border_cm(w, tolerance_cm),
                         "error_at_cm": float(at_cm),
                         "robot_error_cm": kinematic_hand_error_cm(w, at_cm),
                         "geometric_border_cm": far.horizontal_reach_cm})
    return rows


def cached_reach_margins(cache_dir=None, *, tolerance_cm: float, ball_below_cm: float) -> list[dict]:
    """:func:`reach_margins` at :data:`BALL_HEIGHTS_CM` and the run's own ball height
    ``ball_below_cm`` (``robot.ball_below_shoulder_cm``), at the run's ``tolerance_cm``, computed
    once and cached on disk (the robot and Experiment 1 chapters share it)."""
    from ..core.cache import cached_json

    tol = float(tolerance_cm)
    heights = sorted({*map(float, BALL_HEIGHTS_CM), float(ball_below_cm)})
    return cached_json("reach-margins", [heights, tol],
                       lambda: reach_margins(heights, tolerance_cm=tol), cache_dir)


def cached_reach_paths(cache_dir=None, *, tolerance_cm: float, ball_below_cm: float) -> list[dict]:
    """:func:`compare_reach_paths` on the check grid at the run's ball height ``ball_below_cm``,
    cached on disk (errors only), with ``same_success`` derived at the run's ``tolerance_cm`` after loading."""
    from ..core.cache import cached_json

    below = float(ball_below_cm)
    rows = cached_json("reach-paths", [list(PATH_CHECK_DISTANCES_CM), list(PATH_CHECK_LATERAL_CM), below],
                       lambda: compare_reach_paths(ball_below_cm=below), cache_dir)
    return with_same_success(rows, tolerance_cm)
