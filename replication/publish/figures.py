"""One function per figure of the book.  Each returns a matplotlib Figure.

The chapters and ``python -m replication figure <id>`` call the same functions, so the book and
the reproduced files cannot disagree.  Figures that draw reconstructed infant data say so in their
title.  The module is over 300 lines because it holds one short function per figure of the book
(about 20); splitting it by chapter would scatter the shared style.  The figures of a run read
it through the typed results view (:mod:`replication.study.views`; the view or a results dictionary
is accepted), the sensitivity grid the table's view.
"""
from __future__ import annotations

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..core.config import ReplicationConfig  # noqa: E402
from ..infants.data import is_reconstructed, unreachable_beyond_cm  # noqa: E402
from ..study.views import Condition, Results, SensitivityTable, Summary, as_condition, as_results, as_table  # noqa: E402

# One style for every figure: images at 200 dpi (about twice their displayed width on the page),
# text no smaller than 9 pt at the displayed size, and the colour-blind-safe Okabe-Ito palette.
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
MIN_FONT_PT = 9
#: Figures laid out for a phone (``phone=True`` in the registry) are this wide, with text of at
#: least :data:`PHONE_FONT_PT`: a phone shows a figure about 327 CSS px wide, where 10 pt of a
#: 5.4 in figure is 8.4 px (``replication.publish.figcheck`` fails text under 8 px).  Side-by-side panels
#: are stacked instead, and long labels wrapped (their words unchanged: the data file reads them).
PHONE_WIDTH_IN = 5.4
PHONE_FONT_PT = 10
plt.rcParams.update({"figure.dpi": 100, "savefig.dpi": 200, "font.size": 11, "axes.titlesize": 11,
                     "axes.labelsize": 11, "xtick.labelsize": 10, "ytick.labelsize": 10,
                     "legend.fontsize": 10, "axes.spines.top": False, "axes.spines.right": False,
                     "axes.prop_cycle": matplotlib.cycler(color=OKABE_ITO)})

ROBOT_C, INFANT_C, EXP2_C, SINGLE_C = OKABE_ITO[0], "#7f7f7f", OKABE_ITO[1], OKABE_ITO[2]
#: The infant studies' walking groups, in the order the figures draw them.
INFANT_GROUPS = ("non_walker", "walker_with_help", "independent_walker")
#: Training-step ticks of the trajectory's symlog axes, and their labels.
STEP_TICKS = ((0, 1_000, 10_000, 50_000), ("0", "1k", "10k", "50k"))


def _band(ax, x, summ: Summary, color, label, marker="o", **line):
    m, (lo, hi) = np.array(summ.mean, float), (np.array(c, float) for c in summ.ci)
    ax.plot(x, m, marker=marker, color=color, label=label, **line)
    ax.fill_between(x, lo, hi, color=color, alpha=0.2, lw=0)


def _title_lines(text: str, width: int = 58) -> str:
    """A title wrapped to lines of at most ``width`` characters (a long provenance line would run
    off the canvas)."""
    import textwrap

    return "\n".join(textwrap.fill(part, width) for part in str(text).split("\n"))


def _far_bands(ax, x, roles, level, label):
    """The paper's claim that the far distances are reached: a light box above ``level`` % at each
    far distance, behind the curves (one legend entry)."""
    first = True
    for xi, r in zip(x, roles):
        if r == "far":
            ax.add_patch(matplotlib.patches.Rectangle((xi - 0.6, level), 1.2, 100 - level, color=OKABE_ITO[6],
                                                      alpha=0.3, lw=0, zorder=0, label=label if first else None))
            first = False


def _rule_bands(ax, x, roles, high, low, width):
    """The paper's stated pattern as the rule's bands: near distances at or above ``high`` %, far
    ones at or below ``low`` % (light boxes behind the curves)."""
    first = True
    for xi, r in zip(x, roles):
        if r not in ("near", "far"):
            continue
        y0, y1 = (high, 100) if r == "near" else (0, low)
        ax.add_patch(matplotlib.patches.Rectangle((xi - width / 2, y0), width, y1 - y0, color=OKABE_ITO[6],
                                                  alpha=0.3, lw=0, zorder=0,
                                                  label=f"paper's pattern: near >= {high:g} %, far <= {low:g} %"
                                                  if first else None))
        first = False


def _distance_axis(ax, tests, *others, step: float = 5.0):
    """A distance axis that every curve stays within: labelled ticks every ``step`` cm over the
    range of the test distances and of ``others`` (e.g. the infants' scaled distances), and the
    test distances as long unlabelled ticks (their labels, a cm or two apart, would touch)."""
    xs = np.concatenate([np.asarray(tests, float), *(np.asarray(o, float) for o in others if o is not None)])
    xs = xs[np.isfinite(xs)]
    lo, hi = np.floor(xs.min() / step) * step, np.ceil(xs.max() / step) * step
    ax.set_xticks(np.arange(lo, hi + step / 2, step))
    ax.set_xticks(np.asarray(tests, float), minor=True)
    ax.tick_params(axis="x", which="minor", length=7, width=1.2, color="0.35")
    ax.set_xlim(lo - 0.5, hi + 0.5)
    ax.set_xlabel("distance ahead of the shoulder (cm)")


def _legend_below(fig, axes, ncol: int = 1, fontsize: float = 10, **tight):
    """One legend for ``axes`` under the whole figure (entries of the same label once), and the
    axes laid out above it: no entry can cover data, and the text keeps the figure's width."""
    seen, handles, labels = set(), [], []
    for ax in np.atleast_1d(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in seen:
                seen.add(lab)
                handles.append(h)
                labels.append(lab)
    leg = fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=fontsize, frameon=False,
                     bbox_to_anchor=(0.5, 0.0))
    fig.canvas.draw()
    share = leg.get_window_extent(fig.canvas.get_renderer()).height / fig.bbox.height
    fig.tight_layout(rect=(0, share + 0.01, 1, 1), **tight)
    return leg


# --- infants ------------------------------------------------------------------------------
def fig1_far_reach_by_walking_group(s2: dict):
    """Mean % reaches to far distances by walking group (per-infant dots, 95 % CI) in the layout of
    Paper Fig. 1: on reconstructed data an illustration (the data were generated to follow the
    paper's claims), titled so; on a lab's file, the figure re-drawn from its data."""
    from scipy import stats

    groups = INFANT_GROUPS
    labels = ("non-walkers", "walkers with help", "independent walkers")
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for i, g in enumerate(groups):
        r = np.asarray(s2["per_infant"][g], float)
        m = r.mean()
        half = stats.t.ppf(0.975, len(r) - 1) * r.std(ddof=1) / np.sqrt(len(r))
        ax.bar(i, m, color=("#bbbbbb", OKABE_ITO[5], OKABE_ITO[0])[i], width=0.6, gid="mean over infants")
        ax.errorbar(i, m, yerr=half, color="k", capsize=4, gid="mean over infants, 95 % CI (t)")
        jitter = np.linspace(-0.15, 0.15, len(r))
        ax.scatter(i + jitter, r, s=10, color="k", alpha=0.6, zorder=3, gid="one infant")
    ax.set_xticks(range(3), labels)
    ax.set_ylabel("% reaches to far distances")
    ax.set_ylim(0, 105)
    ax.set_title(_title_lines(fig1_title(s2["provenance"]), 60), fontsize=10)
    fig.tight_layout()
    return fig


def fig1_title(provenance: str) -> str:
    """Fig. 1's title by its data: an illustration on reconstructed data, else the lab's data named."""
    from ..infants.data import is_reconstructed

    if is_reconstructed(provenance):
        return ("Illustration on reconstructed data (not the authors'): far reaching by walking group, "
                "in the layout of Paper Fig. 1")
    return f"Far reaching by walking group (Paper Fig. 1 re-drawn)\n{provenance}"


def fig_infant_age_curves(s1: dict):
    """Reach rate by distance for 9- and 12-month-olds (Study 1)."""
    curve = s1["curve"]
    fig, ax = plt.subplots(figsize=(5.2, 4.2))
    for g, c in (("9m", OKABE_ITO[4]), ("12m", OKABE_ITO[0])):
        ax.plot(curve.index, curve[g], marker="o", color=c, label={"9m": "9 months", "12m": "12 months"}[g])
    ax.axvspan(unreachable_beyond_cm(), 72, color="0.9", zorder=0,
               label=f"beyond reach (assumed {unreachable_beyond_cm():g} cm)")
    ax.set_xlabel("ball distance (cm)")
    ax.set_ylabel("% trials with a reach")
    ax.set_ylim(-3, 103)
    ax.set_title(_title_lines(f"Study 1: reaching by age and distance\n{s1['provenance']}", 60), fontsize=10)
    # below the axes: over the grey span, the span's own grey swatch would vanish
    _legend_below(fig, ax, ncol=2)
    return fig


def fig_power(pw: dict):
    """Power of the primary test (permutation, per-infant far-reach rates) against the true
    difference, at the designs' real group sizes."""
    c = pw["curve"]
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, 4.8))
    for key, colour in (("Study 1, 8 vs 8", ROBOT_C), ("Study 2, 8 vs 16", EXP2_C)):
        ax.plot(c["diff_pp"], c[key], marker="o", color=colour, label=key)
    ax.axhline(0.8, color="k", lw=0.8, ls="--", label="80 % power")
    ax.axhline(0.05, color="grey", lw=0.8, ls=":", label="alpha = 0.05")
    ax.axvline(20, color="grey", lw=0.8, ls="-.", label="smallest effect of interest")
    ax.set_xlabel("true difference in far-reach rate\n(percentage points)")
    ax.set_ylabel("power of the permutation test")
    ax.set_ylim(0, 1)
    ax.set_title(_title_lines(f"base rate {c['base_rate']:g}, infant SD {c['infant_sd']:g}; {c['n_sims']} simulated "
                              "studies per point", 44), fontsize=PHONE_FONT_PT)
    _legend_below(fig, ax, ncol=2)  # below the axes: inside, it would cover a curve or a line
    return fig


# --- model --------------------------------------------------------------------------------
def fig_reward_readings(cfg: ReplicationConfig | None = None):
    """Eq. (3) under each reading, rho = 4 (reach) and rho = 0 (walk)."""
    from ..model.reward import reward

    d = np.arange(0, 9)
    fig, axes = plt.subplots(1, 2, figsize=(PHONE_WIDTH_IN, 3.6), sharey=True)
    for ax, rho in zip(axes, (4.0, 0.0)):
        for reading, ls in (("as_printed", "-"), ("as_described", "--"), ("exact_hit", ":")):
            ax.plot(d, reward(d, rho, reading), ls, marker="o", label=reading)
        ax.set_title(f"rho = {rho:g}")
        ax.set_xlabel("|k - k_t| (bins)")
    axes[0].set_ylabel("reward")
    _legend_below(fig, axes, ncol=3)
    return fig


def fig_learning_curves(results: Results | dict):
    """Exp. 1 training: mean reward and the border of reachable space, across seeds (95 % CI)."""
    res = as_results(results)
    tr = res.training
    x = np.asarray(tr.exp1_steps)
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 6.8))  # stacked: readable on a phone
    _band(axes[0], x, tr.exp1_reward, ROBOT_C, "reward per step", marker="")
    axes[0].set_xlabel("training step")
    axes[0].set_ylabel("mean reward (Eq. 3)")
    axes[0].set_title("reward", fontsize=11)
    bx = np.asarray(tr.exp1_border_steps, float)
    _band(axes[1], bx, tr.exp1_border_cm, ROBOT_C, "border", marker=".")
    mean = np.array(tr.exp1_border_cm.mean, float)
    if not np.isfinite(mean).any():
        axes[1].text(0.5, 0.5, "no seed has a border in this run\n(no input above the decision threshold)",
                     transform=axes[1].transAxes, ha="center", va="center", fontsize=10, color="0.3")
    elif not np.isfinite(mean[0]):
        first = bx[np.flatnonzero(np.isfinite(mean))[0]]
        axes[1].axvspan(0, first, color="0.9", lw=0, zorder=0, gid="no border yet")
        axes[1].text(first / 2, 12, f"no border yet\n(before step {first:,.0f})", ha="center",
                     va="bottom", fontsize=10, color="0.3")
    axes[1].set_xlabel("training step")
    axes[1].set_ylabel("border (depth estimate, cm)")
    axes[1].set_ylim(10, 45)
    axes[1].set_title("border of reachable space", fontsize=11)
    thousands = matplotlib.ticker.FuncFormatter(lambda v, _: "0" if abs(v) < 0.5 else f"{v / 1000:g}k")
    for ax in axes:
        ax.set_xlim(0, max(float(x[-1]), float(bx[-1])) * 1.02)
        ax.xaxis.set_major_formatter(thousands)
    fig.suptitle(_title_lines(f"Exp. 1 training: {res.n_seeds} seeds, mean and 95 % CI (t interval over seeds)",
                              48), fontsize=PHONE_FONT_PT)
    fig.tight_layout()
    return fig


def fig_q_map(cfg: ReplicationConfig, condition: Condition | dict, threshold: float):
    """Q-value map (input distance x reach action) for the first seed, and max-Q against distance
    across seeds with the decision threshold and the border's spread (``condition``: ``res.exp1`` or
    ``res.exp2_walking_blocked`` of the results view, or that block's dictionary)."""
    from ..model.encoding import unit_centres

    cond = as_condition(condition)
    q = np.asarray(cond.q_map_first_seed, float)
    mq = np.asarray(cond.max_q_per_seed, float)
    c = unit_centres(cfg.coding)
    a = cfg.reach.action_values()
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 8.4))  # stacked: readable on a phone
    im = axes[0].imshow(q.T, origin="lower", aspect="auto", cmap="viridis",
                        extent=(cfg.coding.low_cm, cfg.coding.high_cm, a[0] - 0.5, a[-1] + 0.5))
    fig.colorbar(im, ax=axes[0], label="Q (predicted reward)")
    axes[0].set_xlabel("depth estimate (cm) -> input unit")
    axes[0].set_ylabel("reach action (cm)")
    axes[0].set_xlim(cfg.coding.low_cm, min(80, cfg.coding.high_cm))
    m, lo, hi = np.mean(mq, 0), np.percentile(mq, 2.5, 0), np.percentile(mq, 97.5, 0)
    axes[1].plot(c, m, color=ROBOT_C, label="max-Q, mean over seeds")
    axes[1].fill_between(c, lo, hi, color=ROBOT_C, alpha=0.2, lw=0, label="2.5-97.5 % of seeds")
    axes[1].axhline(threshold, color="k", ls="--", lw=0.8, label="decision threshold")
    b = np.asarray(cond.border_estimate_cm.per_seed, float)
    b = b[~np.isnan(b)]  # the seeds with a border
    if b.size:
        axes[1].axvspan(np.percentile(b, 2.5), np.percentile(b, 97.5), color="orange", alpha=0.3,
                        label="border (95 % of seeds)")
    axes[1].set_xlim(cfg.coding.low_cm, min(60, cfg.coding.high_cm))
    axes[1].set_xlabel("depth estimate (cm)")
    axes[1].set_ylabel("max_k Q")
    # below the panels: inside, its entries would cover the border's band or the curve
    _legend_below(fig, axes[1], ncol=2)
    return fig


# --- robot --------------------------------------------------------------------------------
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


def fig_robot_views(distances_cm=(13, 15, 21, 23, 26)):
    """The robot and the ball at each test distance, from the side (one fixed camera, so the ball
    moves away across the panels, with the shoulder marked and the distance drawn from it) and from
    its own camera."""
    from ..robot import perception
    from ..robot.sim import World

    n = len(distances_cm)
    # one row per distance (outside view | own camera): readable on a phone; the axes are made
    # in the order of the former 2 x n grid (all outside views, then all camera views)
    fig = plt.figure(figsize=(PHONE_WIDTH_IN, 2.75 * n))
    grid = fig.add_gridspec(n, 2)
    axes = np.array([[fig.add_subplot(grid[i, col]) for i in range(n)] for col in range(2)])
    size = 320
    with World(fixed_base=True) as w:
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


def fig_depth_error(robot_data: dict):
    t = robot_data["trials"]
    d = np.asarray(t["true_cm"])
    e = np.asarray(t["estimate_cm"])
    fig, axes = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 6.4))  # stacked: readable on a phone
    axes[0].plot(d, e, ".", ms=4, gid="one trial")
    axes[0].plot([13, 142], [13, 142], "k--", lw=0.8, gid="estimate = true distance")
    axes[0].set_xlabel("true distance (cm)")
    axes[0].set_ylabel("familiar-size estimate (cm)")
    axes[1].plot(d, 100 * (e / d - 1), ".", ms=4, gid="one trial")
    axes[1].axhline(0, color="k", lw=0.8, gid="no error")
    axes[1].set_xlabel("true distance (cm)")
    axes[1].set_ylabel("relative error (%)")
    fig.tight_layout()
    return fig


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
    axes[1].plot([13, 34], [13, 34], "k--", lw=0.8, gid="palm at the ball")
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


def fig_walking_strip(n_steps: int = 2, frames: int | None = None, step_length_cm: float | None = None):
    """Snapshots of the simulated gait (physics, free base) from one fixed side camera: the start,
    then during and after each step (``frames`` evenly spaced phases instead, if given). Each
    panel marks where the torso is (solid) and, once it has moved, where it started (dashed), and
    says how far it has advanced.  ``step_length_cm``: the run's ``body.step_length_cm`` (default:
    the config's default)."""
    from ..robot import walk as walk_mod
    from ..robot.sim import World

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


# --- experiments ----------------------------------------------------------------------------
def infant_curve_on_robot_scale(s2: dict, robot_border_cm: float, infant_boundary_cm: float):
    """12-month non-walkers' reach % per distance, distances scaled by reach border ratio."""
    curve = s2["curve_non_walkers"]
    x = np.asarray(curve.index, float) * robot_border_cm / infant_boundary_cm
    return x, np.asarray(curve.values, float)


def fig4a(results: Results | dict, infant_x=None, infant_y=None, infant_label: str = ""):
    """Fig. 4a: Exp. 1 reach attempts per distance: single run, seeds' mean + CI, infants."""
    res = as_results(results)
    d = np.asarray(res.distances_cm)
    e1 = res.exp1
    fig, ax = plt.subplots(figsize=(5.4, 5.6))  # 5.4 in, text >= 10 pt: readable on a phone
    from ..study.scorecard import HIGH_RATE, LOW_RATE

    _rule_bands(ax, d, res.roles, HIGH_RATE, LOW_RATE, width=1.2)
    _band(ax, d, e1.reach_percent, ROBOT_C, f"robot, {res.n_seeds} seeds (mean, 95 % CI)")
    ax.plot(d, e1.single_run_percent, "s--", color=SINGLE_C, ms=4,
            label=f"robot, one 10-trial run (seed {e1.single_run_seed})")
    if infant_x is not None:
        ax.plot(infant_x, infant_y, "^-", color=INFANT_C, label=infant_label.replace(" (", "\n("))
    _distance_axis(ax, d, infant_x)
    ax.set_xlabel("distance ahead of the shoulder (cm);\nlong ticks at the test distances")
    ax.set_ylabel("% reach attempts")
    ax.set_ylim(-3, 103)
    _legend_below(fig, ax, fontsize=11)
    return fig


def fig4b(results: Results | dict):
    """Fig. 4b: Exp. 2 with walking blocked beside Exp. 1."""
    res = as_results(results)
    d = np.asarray(res.distances_cm)
    fig, ax = plt.subplots(figsize=(5.4, 5.4))  # 5.4 in, text >= 10 pt: readable on a phone
    from ..study.scorecard import DECISION_LEVEL

    _far_bands(ax, d, res.roles, DECISION_LEVEL, f"paper's claim: far distances reached (> {DECISION_LEVEL:g} %)")
    _band(ax, d, res.exp1.reach_percent, ROBOT_C, "Exp. 1: before walking")
    _band(ax, d, res.exp2_walking_blocked.reach_percent, EXP2_C, "Exp. 2: after walking, walking blocked")
    ax.plot(d, res.exp2_walking_blocked.single_run_percent, "s--", color=EXP2_C, ms=4,
            alpha=0.6, label="Exp. 2, one 10-trial run")
    _distance_axis(ax, d)
    ax.set_xlabel("distance ahead of the shoulder (cm);\nlong ticks at the test distances")
    ax.set_ylabel("% reach attempts")
    ax.set_ylim(-3, 103)
    _legend_below(fig, ax, fontsize=11)
    return fig


def fig_key(results: Results | dict, infant_x=None, infant_y=None, infant_label: str = ""):
    """The landing page's key figure: paper Fig. 4a and 4b reproduced side by side, compact --
    Exp. 1 (before walking) with the reconstructed infant curve and the rule's bands for the
    paper's near/far pattern; Exp. 2 (walking blocked) beside Exp. 1 with the band for the paper's
    claim that the far distances are then reached. Means over seeds with their 95 % intervals.
    5.6 in wide with 10 pt text and one legend below both panels: readable on a phone."""
    from ..study.scorecard import DECISION_LEVEL, HIGH_RATE, LOW_RATE

    res = as_results(results)
    d = np.asarray(res.distances_cm)
    fig, axes = plt.subplots(1, 2, figsize=(5.6, 5.8), sharey=True)
    exp1 = f"Exp. 1, robot ({res.n_seeds} seeds)"
    ax = axes[0]
    _rule_bands(ax, d, res.roles, HIGH_RATE, LOW_RATE, width=1.2)
    _band(ax, d, res.exp1.reach_percent, ROBOT_C, exp1)
    if infant_x is not None:
        ax.plot(infant_x, infant_y, "^-", color=INFANT_C, label=_title_lines(infant_label, 46))
    ax.set_title("Exp. 1, before walking\n(paper Fig. 4a)", fontsize=10)
    ax = axes[1]
    _far_bands(ax, d, res.roles, DECISION_LEVEL, f"paper: far reached (> {DECISION_LEVEL:g} %)")
    _band(ax, d, res.exp1.reach_percent, ROBOT_C, exp1)
    _band(ax, d, res.exp2_walking_blocked.reach_percent, EXP2_C, "Exp. 2, walking blocked")
    ax.set_title("Exp. 2, after learning to walk\n(paper Fig. 4b)", fontsize=10)
    for ax in axes:
        _distance_axis(ax, d, infant_x)
        ax.set_xlabel("distance (cm); long ticks\nat the test distances", fontsize=10)
        ax.set_ylim(-3, 103)
        ax.tick_params(labelsize=10)
    axes[0].set_ylabel("% reach attempts")
    _legend_below(fig, axes, ncol=1, fontsize=10)
    return fig


def fig_walking_enabled(results: Results | dict):
    """Walking enabled, per distance: success at both tolerances (each command's outcome from the
    walk-then-reach table), the resolution bound and the reach error
    (mean with CI, median and 90th percentile over seeds and trials)."""
    res = as_results(results)
    d = np.asarray(res.distances_cm)
    w = res.exp2_walking_enabled
    tol = res.success_tolerance_cm
    fig, axes = plt.subplots(2, 1, figsize=(5.4, 9.6))  # 5.4 in, text >= 10 pt: readable on a phone
    # the two success lines often coincide: the first is drawn wide underneath so both stay visible
    _band(axes[0], d, w.success_percent, EXP2_C, f"success, error < {tol:g} cm",
          lw=5, ms=10, alpha=0.6)
    _band(axes[0], d, w.success_le_tolerance_percent, ROBOT_C, f"success, error <= {tol:g} cm", marker="s",
          ms=4)
    axes[0].set_title("success per distance", fontsize=11)
    axes[0].set_ylim(-3, 103)
    axes[0].set_ylabel("% successful walk-and-reach")
    axes[0].set_xlabel("distance (cm)")
    axes[0].legend(frameon=False, fontsize=10, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    axes[0].set_xticks(d, [f"{x:g}" for x in d])
    _band(axes[1], d, w.reach_error_cm, EXP2_C, "mean reach error")
    if w.reach_error_median_cm is not None:
        axes[1].plot(d, w.reach_error_median_cm, "_", color="k", ms=12, mew=1.5, label="median")
        axes[1].plot(d, w.reach_error_p90_cm, "^", color="k", ms=5, mfc="none",
                     label="90th percentile")
    axes[1].plot(d, w.resolution_bound_cm, "v--", color="grey", label="resolution bound")
    axes[1].axhline(tol, color="k", ls=":", lw=0.8, label=f"tolerance {tol:g} cm")
    axes[1].set_ylim(0, None)
    axes[1].set_ylabel("reach error (cm)")
    axes[1].set_xlabel("distance (cm)")
    axes[1].legend(frameon=False, fontsize=10, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    axes[1].set_xticks(d, [f"{x:g}" for x in d])
    fig.tight_layout()
    return fig


def fig_trajectory(results: Results | dict, study2: dict):
    """Beyond the paper: walking-blocked reach rates at the border and far distances and the border along Exp. 2's
    training (the model's developmental trajectory), beside the infants' far-reach rates."""
    res = as_results(results)
    tr = res.trajectory
    x = np.asarray(tr.exp2_steps, float)
    d = res.distances_cm
    # the rates across the top, the border and the infants beneath: readable on a phone
    fig = plt.figure(figsize=(PHONE_WIDTH_IN, 8.2))
    grid = fig.add_gridspec(2, 2, width_ratios=[1.15, 1], height_ratios=[1, 1.05])
    axes = [fig.add_subplot(grid[0, :]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])]
    m, (lo, hi) = np.array(tr.reach_percent.mean, float), (np.array(c, float) for c in tr.reach_percent.ci)
    roles = res.distance_roles or ()  # as recorded
    shown = [j for j, r in enumerate(roles) if r in ("border", "far")] or list(range(len(d)))[-3:]
    for j, c in zip(shown, (ROBOT_C, EXP2_C, OKABE_ITO[3], OKABE_ITO[4], OKABE_ITO[5])):
        axes[0].plot(x, m[:, j], "o-", ms=3, color=c, label=f"{d[j]:g} cm")
        axes[0].fill_between(x, lo[:, j], hi[:, j], color=c, alpha=0.2)
    ticks, tick_labels = STEP_TICKS
    axes[0].set_xscale("symlog", linthresh=1000)
    axes[0].set_xticks(ticks, tick_labels)
    axes[0].set_xlabel("Exp. 2 training steps (walking experience)")
    axes[0].set_ylabel("% reach attempts (walking blocked)")
    axes[0].set_ylim(-3, 103)
    # below the panel: inside, it would cover the curves and their bands
    axes[0].legend(frameon=False, fontsize=PHONE_FONT_PT, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=3,
                   handlelength=1.2, columnspacing=0.8)
    b = tr.border_true_cm
    axes[1].plot(x, b.mean, "o-", ms=3, color=ROBOT_C, gid="border, mean over seeds")
    axes[1].fill_between(x, *(np.array(c, float) for c in b.ci), color=ROBOT_C, alpha=0.2)
    axes[1].set_xscale("symlog", linthresh=1000)
    axes[1].set_xticks(ticks, tick_labels)
    axes[1].set_xlabel("Exp. 2 training steps")
    axes[1].set_ylabel("border of reachable space (true cm)")
    groups = [g for g in INFANT_GROUPS if g in study2["far_percent_by_group"]]
    vals = [float(study2["far_percent_by_group"][g]) for g in groups]
    # greys: the infant groups share no colour with the robot's distances
    axes[2].bar(range(len(groups)), vals, color=("#d9d9d9", "#a6a6a6", "#6e6e6e")[:len(groups)],
                gid="infants' far-reach rate")
    names = {"non_walker": "non-\nwalkers", "walker_with_help": "with\nhelp", "independent_walker": "indep.\nwalkers"}
    axes[2].set_xticks(range(len(groups)), [names[g] for g in groups], fontsize=PHONE_FONT_PT)
    axes[2].set_ylabel("% far reaches (infants)")
    axes[2].set_ylim(0, 100)
    if is_reconstructed(study2["provenance"]):
        axes[2].set_title("infants: reconstructed,\nnot the authors' data", fontsize=10, pad=12)
    fig.tight_layout()
    return fig


#: Short, horizontal column labels for the claims in the verdict grids (two lines each).
CLAIM_SHORT = {"border": "border\nat reach", "exp1_pattern": "Exp. 1\nnear/\nfar", "exp1_infant_match": "Exp. 1\n~infants",
               "exp2_became_reachable": "Exp. 2\nfar\nreached", "exp2_near_space_kept": "Exp. 2\nnear\nkept",
               "exp2_walking_enabled": "walking\nenabled", "training_length": "training\nlength"}


#: How many characters a line of the verdict grid's row labels holds (longer labels wrap).
SENSITIVITY_LABEL_CHARS = 32


def fig_sensitivity(table: SensitivityTable | dict):
    """Verdicts (rows: open choices and their values, in words; columns: claims, short labels,
    horizontal) as a coloured grid with the verdict written in each cell."""
    from .summary import choice_label, value_label

    def row_label(r):
        if r.value in ("-", None) or r.choice in ("defaults", "default"):
            return "all defaults"
        name, value = choice_label(r.choice), value_label(r.value)
        if "=" in str(r.value):  # a joint sweep: its name says what it sets
            return name if len(name) <= 60 else name[:59] + "…"
        name = name if len(name) <= 34 else name[:33] + "…"  # the value is cut only past 24 characters
        return f"{name}: {value if len(value) <= 24 else value[:23] + '…'}"

    t = as_table(table)
    claims = list(t.claims)
    rows = t.rows
    colour = {"replicated": 2, "partially": 1, "not replicated": 0, "untestable": 3}
    grid = np.array([[colour.get(r.verdicts[c], 3) for c in claims] for r in rows], float)
    # readable on a phone: row labels wrapped to short lines (their words unchanged), every row as
    # tall as the longest label, the claims' labels on one line each, turned upright
    labels = [_title_lines(row_label(r), SENSITIVITY_LABEL_CHARS) for r in rows]
    lines = max([lab.count("\n") + 1 for lab in labels] + [1])
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, (0.2 * lines + 0.06) * len(rows) + 1.7))
    cmap = matplotlib.colors.ListedColormap([OKABE_ITO[1], OKABE_ITO[6], OKABE_ITO[2], "#dddddd"])
    ax.imshow(grid, cmap=cmap, vmin=0, vmax=3, aspect="auto", gid="verdict")
    # named for the figure's data file (replication.publish.figdata), not drawn: the ticks say what they are
    ax.set_xlabel("claim", visible=False)
    ax.set_ylabel("open choice: value", visible=False)

    ax.set_yticks(range(len(rows)), labels, fontsize=PHONE_FONT_PT)
    ax.set_xticks(range(len(claims)), [CLAIM_SHORT.get(c, t.claim_labels[c][:14]).replace("\n", " ")
                                       for c in claims], fontsize=PHONE_FONT_PT, rotation=90)
    ax.xaxis.tick_top()
    ax.tick_params(length=0)
    for i in range(len(rows)):
        for j in range(len(claims)):
            v = rows[i].verdicts[claims[j]]
            ax.text(j, i, {"replicated": "yes", "partially": "part", "not replicated": "no"}.get(v, "n/a"),
                    ha="center", va="center", fontsize=PHONE_FONT_PT)
    for i in range(1, len(rows)):
        if rows[i].choice != rows[i - 1].choice:
            ax.axhline(i - 0.5, color="white", lw=2, gid="_separator")
    for side in ("top", "right", "left", "bottom"):
        ax.spines[side].set_visible(False)
    fig.tight_layout()
    return fig


def fig_reach_snapshots(distances_cm=(15, 21, 26), walk_steps=None, step_length_cm: float | None = None):
    """The robot at the end of a reach for the ball, from the side.

    ``walk_steps``: if given (one per distance), the free-standing robot first walks that many
    steps of ``step_length_cm`` (the run's ``body.step_length_cm``; default: the config's default)
    (Exp. 2, walking enabled; 0 for Exp. 1, which stands), then reaches for the ball where it was
    presented; if not given, the robot is bolted in place (fixed base).
    """
    from ..robot import reach as reach_mod, walk as walk_mod
    from ..robot.sim import World

    n = len(distances_cm)
    fig, axes = plt.subplots(1, n, figsize=(PHONE_WIDTH_IN, 2.6))
    axes = np.atleast_1d(axes)
    for i, d in enumerate(distances_cm):
        with World(fixed_base=walk_steps is None) as w:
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


def fig_far_input_drift(results: Results | dict):
    """The Exp. 2 reach net's max-Q over the whole input range, beside Exp. 1's (true distances).

    Exp. 2 trains only inside its own room (``training.exp2_*_cm``); inputs never presented there
    keep their hidden activity, but the output weights they share with the trained inputs move,
    so their max-Q drifts too -- here upward past the decision threshold.
    """
    from ..model.encoding import unit_centres

    res = as_results(results)
    cfg = res.config
    x = unit_centres(cfg.coding) / res.estimate_scale
    lo, hi = cfg.training.exp2_distance_low_cm, cfg.training.exp2_distance_high_cm
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, 4.8))
    for cond, color, label in ((res.exp1, ROBOT_C, f"Exp. 1 (trained 13-{cfg.training.distance_high_cm:g} cm)"),
                               (res.exp2_walking_blocked, EXP2_C, f"Exp. 2 (trained {lo:g}-{hi:g} cm)")):
        mq = np.asarray(cond.max_q_per_seed, float)
        ax.plot(x, mq.mean(axis=0), color=color, label=label + ", mean of seeds")
        ax.fill_between(x, np.percentile(mq, 2.5, 0), np.percentile(mq, 97.5, 0), color=color,
                        alpha=0.2, lw=0)
    ax.axvspan(lo, hi, color=EXP2_C, alpha=0.08, lw=0, label="Exp. 2 training room")
    ax.axhline(res.reach_threshold, color="k", ls="--", lw=0.8, label="decision threshold")
    ax.set_xlabel("true distance of the input unit's centre (cm)")
    ax.set_ylabel("max_k Q")
    _legend_below(fig, ax)  # below the axes: a phone-sized legend inside would cover the curves
    return fig


VERDICT_COLOURS = {"replicated": OKABE_ITO[2], "partially": OKABE_ITO[6], "not replicated": OKABE_ITO[1],
                   "untestable": "#dddddd"}


def fig_multiverse_shares(mv: dict):
    """Per claim, the share of the multiverse's readings giving each verdict (stacked bars, with the
    replicated share's 95 % interval), and the primary reading's verdict marked beside each bar."""
    claims = list(mv["claims"])
    shares = []  # (text, left, width) of each share written in its segment
    fig, ax = plt.subplots(figsize=(PHONE_WIDTH_IN, 0.62 * len(claims) + 1.9))
    y = np.arange(len(claims))[::-1]
    left = np.zeros(len(claims))
    for o in ("replicated", "partially", "not replicated", "untestable"):
        w = np.array([100 * mv["claims"][c]["shares"]["by_verdict"].get(o, {"share": 0.0})["share"] for c in claims])
        if not w.any():
            continue
        ax.barh(y, w, left=left, color=VERDICT_COLOURS[o], edgecolor="white", label=o, height=0.62)
        for yi, li, wi in zip(y, left, w):
            if wi > 0:
                shares.append((ax.text(li + wi / 2, yi, f"{wi:.0f} %", ha="center", va="center",
                                       fontsize=PHONE_FONT_PT), li, wi))
        left = left + w
    for yi, c in zip(y, claims):
        lo, hi = mv["claims"][c]["shares"]["by_verdict"]["replicated"]["ci95"]
        ax.plot([100 * lo, 100 * hi], [yi + 0.38, yi + 0.38], color="black", lw=1.5)
        prim = mv["claims"][c].get("primary_verdict")
        if prim:
            ax.text(102, yi, f"primary:\n{prim}", va="center", fontsize=PHONE_FONT_PT)
    ax.set_yticks(y, [CLAIM_SHORT.get(c, c) for c in claims], fontsize=PHONE_FONT_PT)
    ax.set_xlim(0, 100)
    ax.set_xlabel("% of the multiverse's readings", fontsize=PHONE_FONT_PT)
    ax.tick_params(labelsize=PHONE_FONT_PT)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    _legend_below(fig, ax, ncol=3)  # tight: the primary verdicts beside the bars stay inside
    # a share is written in its segment only where its text fits (every share is a bar's width,
    # and in the figure's data file)
    renderer = fig.canvas.get_renderer()
    for text, li, wi in shares:
        seg = ax.transData.transform([(li, 0), (li + wi, 0)])[:, 0]
        if text.get_window_extent(renderer).width > (seg[1] - seg[0]) - 4:
            text.remove()
    return fig


#: The choices a specification curve's dot matrix shows: the claim's strongest (logistic model).
SPEC_CURVE_CHOICES = 8


def spec_curve_choices(mv: dict, claim: str, n: int = SPEC_CURVE_CHOICES) -> list[str]:
    """The sampled choices that move ``claim`` most: ranked by the logistic model's likelihood-ratio
    statistic, or (model not estimable) by the spread of their values' replicated shares."""
    model = mv["claims"][claim]["logistic"]
    if model["choices"]:
        return [c["choice"] for c in model["choices"]][:n]
    spread: dict = {}
    for r in mv["claims"][claim]["per_value"]:
        if r["replicated_share"] is not None:
            lo, hi = spread.get(r["choice"], (1.0, 0.0))
            spread[r["choice"]] = (min(lo, r["replicated_share"]), max(hi, r["replicated_share"]))
    ranked = sorted(mv["sampled_fields"], key=lambda f: -(spread.get(f, (0, 0))[1] - spread.get(f, (0, 0))[0]))
    return ranked[:n]


def fig_spec_curve(mv: dict, claim: str, value_key: str, value_label: str):
    """A specification curve (Simonsohn, Simmons & Nelson 2020): the readings sorted by one key
    value (top, coloured by ``claim``'s verdict), and beneath, a mark for each reading's value of
    the choices that move the claim most (:func:`spec_curve_choices`)."""
    from .summary import choice_label, value_label as vlabel

    table = [r for r in mv["table"] if r["values"].get(value_key) is not None]
    table.sort(key=lambda r: r["values"][value_key])
    fields = spec_curve_choices(mv, claim)
    decl = {c["field"]: c for c in mv["declaration"]["choices"]}
    rows = [(f, v) for f in fields for v in decl[f]["retained"]]
    # each choice's row labelled on two lines (the choice, then its value): readable on a phone
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(PHONE_WIDTH_IN, 3.4 + 0.5 * len(rows)), sharex=True,
                                      gridspec_kw={"height_ratios": [2.4, 0.5 * len(rows)]})
    x = np.arange(len(table))
    col = [VERDICT_COLOURS[r["verdicts"][claim]] for r in table]
    top.scatter(x, [r["values"][value_key] for r in table], c=col, s=8)
    top.set_ylabel(value_label, fontsize=PHONE_FONT_PT)
    top.tick_params(labelsize=PHONE_FONT_PT)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], marker="o", ls="", color=cl, label=o) for o, cl in VERDICT_COLOURS.items()
               if any(r["verdicts"][claim] == o for r in table)]
    top.legend(handles=handles, fontsize=PHONE_FONT_PT, loc="lower left", bbox_to_anchor=(0.0, 1.02), frameon=False,
               ncol=2, borderaxespad=0)
    for i, (f, v) in enumerate(rows):
        xs = [j for j, r in enumerate(table) if r["choices"][f] == v]
        bottom.scatter(xs, [i] * len(xs), s=1.5, color="#333333", marker="s")
    bottom.set_yticks(range(len(rows)), [f"{choice_label(f)[:30]}:\n{vlabel(v)[:16]}" for f, v in rows],
                      fontsize=PHONE_FONT_PT)
    bottom.set_ylim(len(rows) - 0.5, -0.5)
    bottom.set_xlabel("readings, sorted by the value above", fontsize=PHONE_FONT_PT)
    bottom.tick_params(axis="x", labelsize=PHONE_FONT_PT)
    for i in range(1, len(rows)):
        if rows[i][0] != rows[i - 1][0]:
            bottom.axhline(i - 0.5, color="#bbbbbb", lw=0.6)
    fig.tight_layout()
    return fig
