"""The robot chapter's figures, rendered in PyBullet: the robot and the ball at each test distance,
the depth estimate's error, the reach envelope, the gait, and the robot at the end of a reach."""
from __future__ import annotations

import numpy as np

import matplotlib.pyplot as plt

from ...core.config import ReplicationConfig
from ._style import PHONE_FONT_PT, PHONE_WIDTH_IN, styled


#: The outside view's field of view and clip planes, as :meth:`replication.robot.sim.World.external_image`
#: renders it (a test checks the projection against the rendered ball).
_EXTERNAL_FOV_DEG, _EXTERNAL_NEAR_M, _EXTERNAL_FAR_M = 40, 0.01, 10


def external_pixel(world, point, target, distance, yaw, pitch, width, height) -> tuple[float, float]:
    """Where the world point ``point`` (m) lands, as (column, row) pixels, in the image
    ``world.external_image(target, distance, yaw, pitch, width, height)`` renders."""
    p = world.p
    view = np.array(p.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2)).reshape(4, 4).T
    proj = np.array(p.computeProjectionMatrixFOV(fov=_EXTERNAL_FOV_DEG, aspect=width / height,
                                                 nearVal=_EXTERNAL_NEAR_M, farVal=_EXTERNAL_FAR_M)).reshape(4, 4).T
    clip = proj @ view @ np.r_[np.asarray(point, float), 1.0]
    ndc = clip[:3] / clip[3]
    return float((ndc[0] + 1) / 2 * width), float((1 - ndc[1]) / 2 * height)


@styled
def fig_robot_views(distances_cm=None, ball_below_cm: float | None = None):
    """The robot and the ball at each test distance, from the side (one fixed camera, so the ball
    moves away across the panels, with the shoulder marked and the distance drawn from it) and from
    its own camera (``distances_cm``: the run's test distances; default: the config's;
    ``ball_below_cm``: the run's ``robot.ball_below_shoulder_cm``; default: the config's)."""
    from ...robot import perception
    from ...robot.sim import World

    if distances_cm is None:
        distances_cm = ReplicationConfig().protocol.distances_cm
    n = len(distances_cm)
    # one row per distance (outside view | own camera): readable on a phone; the axes are made
    # in the order of the former 2 x n grid (all outside views, then all camera views)
    fig = plt.figure(figsize=(PHONE_WIDTH_IN, 2.75 * n))
    grid = fig.add_gridspec(n, 2)
    axes = np.array([[fig.add_subplot(grid[i, col]) for i in range(n)] for col in range(2)])
    size = 320
    with World(fixed_base=True, ball_below_cm=ball_below_cm) as w:
        sh = w.shoulder_position("L")
        view = dict(target=sh + np.array([0.13, 0, -0.07]), distance=0.5, yaw=0, pitch=-5, width=size, height=size)
        for i, d in enumerate(distances_cm):
            ball = w.place_ball(d / 100)
            est = perception.estimate_depth(w)
            rgb, _ = w.camera_image(est.camera, *perception.IMAGE_SIZE)
            ext = w.external_image(**view)
            axes[0, i].imshow(ext)
            (sx, sy), (bx, by) = (external_pixel(w, q, **view) for q in (sh, ball.position))
            axes[0, i].axvline(sx, color="k", ls="--", lw=0.8)
            axes[0, i].annotate("", xy=(bx, by), xytext=(sx, by),
                                arrowprops=dict(arrowstyle="<->", color="k", lw=1, shrinkA=0, shrinkB=0))
            axes[0, i].text((sx + bx) / 2, by + 0.09 * size, f"{d:g} cm", ha="center", va="top",
                            fontsize=PHONE_FONT_PT,
                            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
            axes[0, i].set_xlim(0, size)
            axes[0, i].set_ylim(size, 0)
            axes[0, i].set_title(f"ball at {d:g} cm", fontsize=10)
            axes[1, i].imshow(rgb)
            cam = "top" if est.camera == "CameraTop" else "bottom"
            axes[1, i].set_title(f"{cam} camera\nestimate {est.estimate_cm:.1f} cm", fontsize=10)
            for ax in axes[:, i]:
                ax.set_xticks([])
                ax.set_yticks([])
    axes[0, 0].text(sx + 4, 0.06 * size, "shoulder", ha="left", va="top", fontsize=PHONE_FONT_PT)
    fig.tight_layout()
    return fig


@styled
def fig_depth_error(robot_data: dict):
    t = robot_data["trials"]
    d = np.asarray(t["true_cm"])
    e = np.asarray(t["estimate_cm"])
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 6.4))  # stacked: readable on a phone
    axes[0].plot(d, e, ".", ms=4, gid="one trial")
    from ...robot.training_data import RobotDataConfig

    measured = RobotDataConfig(**robot_data["config"])
    span = [measured.distance_low_cm, measured.distance_high_cm]  # the trials' range
    axes[0].plot(span, span, "k--", lw=0.8, gid="estimate = true distance")
    axes[0].set_xlabel("true distance (cm)")
    axes[0].set_ylabel("familiar-size estimate (cm)")
    axes[1].plot(d, 100 * (e / d - 1), ".", ms=4, gid="one trial")
    axes[1].axhline(0, color="k", lw=0.8, gid="no error")
    axes[1].set_xlabel("true distance (cm)")
    axes[1].set_ylabel("relative error (%)")
    fig.tight_layout()
    return fig


@styled
def fig_reach_envelope(robot_data: dict):
    """Hand error and how far the palm got, against ball distance, around the paper's 21 cm border
    (the robot's measured reach border is drawn); the
    success line at the tolerance the data's successes were derived at
    (:func:`replication.robot.training_data.with_success`, the run's config)."""
    t = robot_data["trials"]
    sel = [i for i, r in enumerate(t["reached"]) if r]
    d = np.asarray(t["true_cm"])[sel]
    err = np.asarray(t["hand_error_cm"], float)[sel]
    ahead = np.asarray(t["palm_ahead_cm"], float)[sel]
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 6.8))  # stacked: readable on a phone
    axes[0].plot(d, err, "o", ms=3, gid="one reach")
    tol = robot_data["success_tolerance_cm"]
    axes[0].axhline(tol, color="k", ls="--", lw=0.8, label=f"success: error < {tol:g} cm")
    axes[0].set_xlabel("ball distance ahead of the shoulder (cm)")
    axes[0].set_ylabel("palm-to-ball error (cm)")
    axes[0].legend(frameon=False)
    axes[1].plot(d, ahead, "o", ms=3, gid="one reach")
    from ...robot.training_data import RobotDataConfig

    measured = RobotDataConfig(**robot_data["config"])
    span = [measured.distance_low_cm, measured.reach_up_to_cm]  # the reaches' range
    axes[1].plot(span, span, "k--", lw=0.8, gid="palm at the ball")
    axes[1].axhline(robot_data["reach_border_cm"], color="orange", lw=1,
                    label=f"reach border {robot_data['reach_border_cm']:.1f} cm")
    axes[1].set_xlabel("ball distance (cm)")
    axes[1].set_ylabel("palm ahead of the shoulder (cm)")
    axes[1].legend(frameon=False)
    fig.tight_layout()
    return fig


def _step_m(step_length_cm: float | None) -> float:
    """A step length in metres (the walk controller's unit): the given one, else the config's default."""
    return (ReplicationConfig().body.step_length_cm if step_length_cm is None else step_length_cm) / 100


@styled
def fig_walking_strip(n_steps: int = 2, frames: int | None = None, step_length_cm: float | None = None):
    """Snapshots of the simulated gait (physics, free base) from one fixed side camera: the start,
    then during and after each step (``frames`` evenly spaced phases instead, if given). Each
    panel marks where the torso is (solid) and, once it has moved, where it started (dashed), and
    says how far it has advanced.  ``step_length_cm``: the run's ``body.step_length_cm`` (default:
    the config's default)."""
    from ...robot import walk as walk_mod
    from ...robot.sim import World

    total = walk_mod.n_phases(n_steps)
    per_step = walk_mod.n_phases(1)
    if frames is None:
        at = [0] + [per_step * s + d for s in range(n_steps) for d in (per_step // 2, per_step)]
        names = ("start", *(f"{when} step {s + 1}" for s in range(n_steps) for when in ("during", "after")))
    else:
        at = sorted({int(round(k)) for k in np.linspace(0, total, frames)})
        names = [f"{k / per_step:.2g} of {n_steps} steps" for k in at]
    view = dict(target=np.array([0.05, 0.0, 0.25]), distance=1.1, yaw=0, pitch=-5, width=240, height=300)
    shots = {}

    def snap(w, k):
        if k in at and k not in shots:
            torso = np.asarray(w.link_position("torso"), float)
            shots[k] = (w.external_image(**view), torso, external_pixel(w, torso, **view)[0])

    cols = min(3, len(at))  # rows of three panels: readable on a phone
    rows = -(-len(at) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(PHONE_WIDTH_IN, 2.7 * rows), squeeze=False)
    for ax in axes.flat[len(at):]:
        fig.delaxes(ax)
    axes = axes.flat[:len(at)]
    with World(fixed_base=False) as w:
        walk_mod.settle_standing(w)
        walk_mod.walk(w, n_steps, _step_m(step_length_cm), on_phase=snap)
        snap(w, total)
    x0, px0 = shots[at[0]][1][0], shots[at[0]][2]
    for ax, k, name in zip(np.atleast_1d(axes), at, names):
        img, torso, px = shots[k]
        ax.imshow(img)
        if abs(px - px0) >= 2:  # a line under the other would be hidden
            ax.axvline(px0, color="k", ls="--", lw=0.8)
        ax.axvline(px, color="tab:orange", lw=1.2)
        ax.set_title(f"{name}\ntorso +{100 * (torso[0] - x0):.1f} cm", fontsize=PHONE_FONT_PT)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    return fig


@styled
def fig_reach_snapshots(distances_cm=(15, 21, 26), walk_steps=None, step_length_cm: float | None = None,
                        ball_below_cm: float | None = None):
    """The robot at the end of a reach for the ball, from the side.

    ``walk_steps``: if given (one per distance), the free-standing robot first walks that many
    steps of ``step_length_cm`` (the run's ``body.step_length_cm``; default: the config's default)
    (Exp. 2, walking enabled; 0 for Exp. 1, which stands), then reaches for the ball where it was
    presented; if not given, the robot is bolted in place (fixed base).  ``ball_below_cm``: the
    run's ``robot.ball_below_shoulder_cm`` (default: the config's).
    """
    from ...robot import reach as reach_mod, walk as walk_mod
    from ...robot.sim import World

    n = len(distances_cm)
    fig, axes = plt.subplots(1, n, figsize=(PHONE_WIDTH_IN, 2.6))
    axes = np.atleast_1d(axes)
    for i, d in enumerate(distances_cm):
        with World(fixed_base=walk_steps is None, ball_below_cm=ball_below_cm) as w:
            if walk_steps is not None:
                walk_mod.settle_standing(w)
            sh0 = w.shoulder_position("L")
            w.place_ball(d / 100)
            title = f"{d} cm"
            if walk_steps is not None and walk_steps[i]:
                wr = walk_mod.walk(w, walk_steps[i], _step_m(step_length_cm))
                title += f",\n{walk_steps[i]} step{'s' if walk_steps[i] != 1 else ''} ({wr.advance_cm:.1f} cm)"
            ball = w.ball_point(d, shoulder=sh0)
            r = reach_mod.reach(w, ball)
            img = w.external_image(sh0 + np.array([0.1, 0, -0.12]), distance=0.7, yaw=0, pitch=-10,
                                   width=320, height=280)
            axes[i].imshow(img)
            axes[i].set_title(f"{title}\nerror {r.hand_error_cm:.2f} cm", fontsize=PHONE_FONT_PT)
            axes[i].set_xticks([])
            axes[i].set_yticks([])
    fig.tight_layout()
    return fig
