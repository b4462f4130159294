"""Test trials: the shared test presentations (analytic or simulated), and Exp. 2 with walking
enabled: the networks' greedy commands for each presentation and their outcome, a cell of the
walk-then-reach table measured in PyBullet (the training body)."""
from __future__ import annotations

import dataclasses
import inspect
from pathlib import Path

import numpy as np

from ..core.cache import cached_json
from ..core.config import ReplicationConfig
from ..model.bodies import AnalyticBody, steps_needed
from ..model.encoding import encode, outside_range
from .protocol import greedy_actions
from ..robot.command_outcomes import command_palms, hand_error_cm
from ..robot.training_data import measure_presentations
from ..core.roles import ALL_CASES_PERCENT


def analytic_presentations(cfg: ReplicationConfig, source: AnalyticBody, rng) -> dict:
    """Test presentations for the analytic body: estimates and reach outcomes per (distance, trial)."""
    d = np.asarray(cfg.protocol.distances_cm, float)
    T = cfg.protocol.trials_per_distance
    u = rng.random((len(d), T, 2))
    dd = np.broadcast_to(d[:, None], (len(d), T))
    est = source.estimate(dd, u[..., 0])
    err = source.reach_error(dd, dd, u[..., 1])
    return {"true_cm": dd.copy(), "estimate_cm": est, "hand_error_cm": err,
            "success": err < cfg.protocol.success_tolerance_cm, "source": source.label}


def presentation_offsets(jitter_cm: float, u) -> np.ndarray:
    """The test balls' sideways offsets (cm) from uniforms ``u``: each ball stands at one of the
    walk-then-reach table's lateral grid offsets (:func:`replication.robot.command_outcomes.lateral_grid`
    of ``jitter_cm``), uniformly (:func:`~replication.model.bodies.offsets_on_grid`) -- the training
    balls' distribution, so that the training body answers every presentation from a measured palm,
    not an interpolated one ("one body"; 0 without jitter)."""
    from ..model.bodies import offsets_on_grid
    from ..robot.command_outcomes import lateral_grid

    return offsets_on_grid(lateral_grid(jitter_cm), u)


def robot_presentations(cfg: ReplicationConfig, rng, cache_dir: Path | None = None,
                        progress: bool = False, *, source=None, execute: bool = True) -> dict:
    """Simulate each test presentation once: ball placed, camera estimate, reach for the ball.

    The ball stands sideways at :func:`presentation_offsets` (one uniform per presentation, within
    ``robot.lateral_jitter_cm``), ``robot.ball_below_shoulder_cm`` below the shoulder.  The
    camera estimate is :func:`~replication.robot.training_data.measure_presentations`' (the camera
    of the robot trials the training estimates come from: one body for the estimates).  The reach
    for the ball -- Experiment 1's "reach succeeds" -- is the reaching skill aimed at the ball's own
    centre by the robot the networks are trained on, the free NAO standing on its feet: the
    command (0 steps, ``d`` cm ahead, at the ball's offset) executed fresh in PyBullet
    (:func:`execute_presentations`: ``d`` is no table target), not the bolted
    robot's kinematic reach (whose palm differs by up to ~0.02 cm, near the border the width of the
    success margin; ``fixed_base_hand_error_cm`` keeps it for comparison).
    Only the raw measurements are cached; ``success`` is derived after loading from the current
    ``protocol.success_tolerance_cm``.

    ``execute=False`` (``RunSpec.execute_reach_for_ball``: the sensitivity and multiverse
    readings, whose reach for the ball no page or verdict reads) takes the reach for the ball from
    the training body ``source`` instead: its palm table's standing row, interpolated between its
    targets, no PyBullet (labelled in ``source``).
    """
    d = np.asarray(cfg.protocol.distances_cm, float)
    T = cfg.protocol.trials_per_distance
    lateral = presentation_offsets(cfg.robot.lateral_jitter_cm, rng.random((len(d), T)))
    below = float(cfg.robot.ball_below_shoulder_cm)

    def compute():
        return measure_presentations(d.tolist(), lateral.tolist(), progress, ball_below_cm=below)

    raw = cached_json("presentations", [d.tolist(), lateral.tolist(), below], compute, cache_dir)
    dd = np.broadcast_to(d[:, None], (len(d), T)).copy()
    standing = np.zeros((len(d), T), np.int64)
    if execute:
        ex = execute_presentations(cfg, standing, dd, lateral, cache_dir, progress)
        palm, below, label = ex["palm_cm"], ex["below_cm"], PRESENTATIONS_SOURCE
    else:
        if source is None or not hasattr(source, "palm"):
            raise ValueError("robot_presentations(execute=False) needs the training body (source=) to "
                             "predict the reach for the ball")
        palm, below, label = source.palm(dd, standing, lateral), source.below_cm, PRESENTATIONS_SOURCE_PREDICTED
    err = hand_error_cm(palm, dd, below, lateral)
    return {"estimate_cm": np.array(raw["estimate_cm"], float), "hand_error_cm": err,
            "palm_ahead_cm": palm[..., 0], "fixed_base_hand_error_cm": np.array(raw["hand_error_cm"], float),
            "true_cm": dd, "lateral_cm": lateral, "success": err < cfg.protocol.success_tolerance_cm,
            "source": label}


#: What produced the simulated test presentations (``results.json`` ``presentations.source``).
PRESENTATIONS_SOURCE = ("simulated NAO: camera estimate from the robot trials' stance; the reach for the "
                        "ball by the free robot standing (the training body), executed in PyBullet")
#: The same, for a reading that executes nothing at test (``RunSpec.execute_reach_for_ball = False``).
PRESENTATIONS_SOURCE_PREDICTED = ("simulated NAO: camera estimate from the robot trials' stance; the reach for "
                                  "the ball as the training body predicts it (its palm table's standing row), "
                                  "not executed")


#: Where the walking-enabled outcome comes from (``results.json`` ``exp2_walking_enabled.outcome_source``).
OUTCOME_SOURCE = ("the walk-then-reach table: every command the networks issue is one of its cells, the free "
                  "robot walked from its start pose and reached in PyBullet at the ball's sideways offset")

#: The estimate-bias search for a distance's margin: relative biases (%) tried in each direction.
BIAS_SEARCH_PERCENT = tuple(np.round(np.arange(0.05, 10.0001, 0.05), 4).tolist())


def choose_commands(cfg: ReplicationConfig, trained, source, estimates_cm: np.ndarray):
    """The greedy walk and reach commands per seed and presentation: ``(steps, target_cm)``, each
    (S, D, T).  The reach target is the reach network's output (the remaining distance); with
    ``training.exp2_reach_input == "post_walk"`` its input is the post-walk estimate (the
    remaining distance scaled by the presentation's relative error)."""
    d = np.asarray(cfg.protocol.distances_cm, float)
    units0 = encode(estimates_cm, cfg.coding)  # (D, T)
    n = greedy_actions(trained.walk, units0)  # (S, D, T) in walk-action units
    steps = cfg.walk.action_offset + cfg.walk.action_bin * n
    if cfg.training.exp2_reach_input == "post_walk":
        remaining = d[None, :, None] - source.walk(steps)
        rel = estimates_cm / d[:, None]
        units_r = encode(remaining * rel[None], cfg.coding, what="post-walk depth estimate")
        q = trained.reach_exp2.q_map()  # (S, n_in, K)
        S = q.shape[0]
        k = q[np.arange(S)[:, None], units_r.reshape(S, -1)].argmax(axis=-1).reshape(units_r.shape)
    else:
        k = greedy_actions(trained.reach_exp2, units0)
    return steps, cfg.reach.action_offset + cfg.reach.action_bin * k


def predicted_error(source, target_cm, d_cm, steps, lateral_cm) -> np.ndarray:
    """What the training body says the hand error of each command is, for a ball ``d_cm`` ahead
    and ``lateral_cm`` sideways.  A body with a lateral axis is asked at the offset; a measured
    body without one gives its palm on the shoulder line, compared with the ball at its offset;
    the analytic stand-in's error model is one-dimensional (no offset)."""
    params = inspect.signature(source.reach_error).parameters
    if "lateral" in params or "lateral_cm" in params or len(params) >= 5:
        return source.reach_error(target_cm, d_cm, 0.5, steps, lateral_cm)
    if hasattr(source, "palm") and hasattr(source, "below_cm"):
        t = np.broadcast_to(target_cm, np.broadcast_shapes(np.shape(target_cm), np.shape(steps)))
        return hand_error_cm(source.palm(t, np.broadcast_to(steps, t.shape)), d_cm, source.below_cm, lateral_cm)
    return source.reach_error(target_cm, d_cm, 0.5, steps)


class _NotCached(Exception):
    pass


def _not_cached():
    raise _NotCached


def execute_presentations(cfg: ReplicationConfig, steps, target_cm, lateral_cm, cache_dir=None,
                          progress: bool = False) -> dict:
    """Walk and reach each distinct ``(steps, target, lateral offset)`` command in PyBullet
    (:func:`replication.robot.command_outcomes.execute_commands`), deduplicated over seeds and
    trials.  Each command's raw palm is cached on its own (by content hash of the step length and
    the command), so runs that share presentations (other seeds, other readings that execute
    their reach for the ball) execute only the commands not seen before; the misses run together, grouped by step count
    (the results do not depend on the grouping: a test checks it).  Returns the palm per command
    (S, D, T, 3) relative to the shoulder before walking and the ball height.  A command whose
    robot fell is an error: its palm is no reach."""
    shape = np.shape(steps)
    lat = np.broadcast_to(lateral_cm, shape)
    keys = np.stack([np.asarray(steps, float), np.asarray(target_cm, float), lat], axis=-1).reshape(-1, 3)
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    cmds = [[int(n), float(t), float(y)] for n, t, y in uniq]
    step_cm = float(cfg.body.step_length_cm)
    below = float(cfg.robot.ball_below_shoulder_cm)
    kind = "walk-reach-command"

    def lookup(c):
        try:
            return cached_json(kind, [step_cm, c, below], _not_cached, cache_dir)
        except _NotCached:
            return None

    found = [lookup(c) for c in cmds]
    missing = [i for i, v in enumerate(found) if v is None]
    if missing:
        ran = command_palms(step_cm, [cmds[i] for i in missing], progress, ball_below_cm=below)
        for i, value in zip(missing, ran):
            found[i] = cached_json(kind, [step_cm, cmds[i], below], lambda v=value: v, cache_dir)
    fell = [cmds[i] for i, v in enumerate(found) if v["fell"]]
    if fell:
        raise ValueError(f"the simulated robot fell executing {len(fell)} presentation command(s), first "
                         f"[steps, target cm, lateral cm] = {fell[0]}: its palm is no reach; check the "
                         "robot's body (replication.robot.body) and reach (replication.robot.reach)")
    palms = np.array([v["palm_rel_initial_shoulder_cm"] for v in found], float)
    palms = palms[np.asarray(inv).ravel()].reshape(*shape, 3)
    below = {float(v["ball_below_shoulder_cm"]) for v in found}
    if len(below) != 1:
        raise ValueError(f"cached executed commands disagree on the ball height: {sorted(below)} cm")
    return {"palm_cm": palms, "below_cm": below.pop()}


def _rule_status(success: np.ndarray, rule_percent: float) -> bool:
    return bool(100.0 * np.mean(success) >= rule_percent)


def overshoot_margin(palm_cm, d_cm: float, lateral_cm, below_cm: float, tol: float,
                     rule_percent: float) -> dict:
    """How far the palm would have to land farther (``farther``, cm > 0) or nearer (``nearer``,
    cm > 0) along the ball line, the same shift for every trial of one distance, before the
    distance's success (pooled over seeds and trials) crosses ``rule_percent`` -- the walking-
    enabled rule's "all cases" threshold -- in either direction.  ``None``: no shift does it (the
    sideways and vertical error alone exceed the tolerance, or the status cannot change).

    For a trial with along-line error ``e`` and off-line error ``r``, the shift ``s`` succeeds iff
    ``|e + s| < sqrt(tol^2 - r^2)``; the distance's status changes only at those interval ends, so
    the margin is the nearest end at which it does (exact, no grid)."""
    palm = np.asarray(palm_cm, float).reshape(-1, 3)
    y = np.broadcast_to(np.asarray(lateral_cm, float), np.shape(palm_cm)[:-1]).ravel()
    e = palm[:, 0] - d_cm
    r2 = (palm[:, 1] - y) ** 2 + (palm[:, 2] + below_cm) ** 2
    can = r2 < tol ** 2
    h = np.sqrt(np.where(can, tol ** 2 - r2, 0.0))

    def ok(shift):
        return can & (np.abs(e + shift) < h)

    base = _rule_status(ok(0.0), rule_percent)
    ends = np.concatenate([(-e - h)[can], (-e + h)[can]])
    out = {}
    for name, sign in (("farther", 1.0), ("nearer", -1.0)):
        cand = np.sort(sign * ends[sign * ends > 0])
        out[name] = None
        for c in cand:
            if _rule_status(ok(sign * (c + 1e-9)), rule_percent) != base:
                out[name] = float(c)
                break
    return out


def estimate_bias_margin(cfg: ReplicationConfig, trained, source, estimates_cm, lateral_cm,
                         rule_percent: float) -> dict:
    """How large a relative bias of every test estimate (``over``: estimates too far, ``under``:
    too near; in %) flips each distance's walking-enabled status (success >= ``rule_percent``) as
    the training body predicts it for the commands the networks then choose (a search over
    :data:`BIAS_SEARCH_PERCENT`; ``None``: no flip within it, or the distance's biased estimates
    leave the input range first).  This is the test-time part of ``body.estimate_calibration``."""
    d = np.asarray(cfg.protocol.distances_cm, float)
    tol = cfg.protocol.success_tolerance_cm
    est = np.asarray(estimates_cm, float)
    # Out-of-range estimates are masked below (per distance), so they may be encoded at the edge.
    cfg_edge = dataclasses.replace(cfg, coding=dataclasses.replace(cfg.coding, out_of_range="edge"))

    def status(bias_pct):  # (B,) -> (B, D) status, (B, D) estimates within the input range
        b = np.asarray(bias_pct, float)[:, None, None]
        e = est[None] * (1 + b / 100)  # (B, D, T)
        steps, tgt = choose_commands(cfg_edge, trained, source, e)  # (S, B, D, T)
        err = predicted_error(source, tgt, d[None, :, None], steps, np.asarray(lateral_cm, float)[None])
        st = 100.0 * (err < tol).mean(axis=(0, 3)) >= rule_percent
        return st, ~outside_range(e, cfg.coding).any(axis=-1)

    base = status([0.0])[0][0]
    out = {}
    for name, sign in (("over", 1.0), ("under", -1.0)):
        grid = np.asarray(BIAS_SEARCH_PERCENT, float)
        st, ok = status(sign * grid)
        found = []
        for i in range(len(d)):
            valid = np.cumprod(ok[:, i]).astype(bool)  # up to the first bias leaving the range
            flip = np.nonzero(valid & (st[:, i] != base[i]))[0]
            found.append(float(grid[flip[0]]) if flip.size else None)
        out[name] = found
    return out


def best_hand_error(source, d_cm, lateral_cm) -> np.ndarray:
    """The smallest hand error (cm) any reach command of the measured body achieves after each
    step count for a ball ``d_cm`` ahead at each sideways offset ``lateral_cm`` of its grid:
    (n_steps, D, L), exact at the table's cells (no interpolation)."""
    d = np.asarray(d_cm, float)
    t = np.asarray(source.targets_cm, float)
    tt = np.broadcast_to(t[None, :], (len(d), len(t)))
    best = np.empty((len(source.advance_cm), len(d), len(lateral_cm)))
    for n in range(len(source.advance_cm)):
        for j, y in enumerate(lateral_cm):
            best[n, :, j] = source.reach_error(tt, d[:, None], None, np.full(tt.shape, n), float(y)).min(axis=1)
    return best


def walking_enabled_test(cfg: ReplicationConfig, trained, source, pres: dict, walk_table: dict | None) -> dict:
    """Exp. 2 with walking enabled (§4.4): each test presentation -- the same balls (distance and
    sideways offset) and camera estimates as the walking-blocked test -- gets each seed's greedy
    walk and reach commands; the robot walks that many steps and reaches the chosen distance,
    aimed at the ball's offset.

    Every command the networks can issue for a test ball is a cell of the walk-then-reach table
    (``walk_table``: the free robot walked ``n`` steps from its start pose, then reached each target
    at each of the lateral grid's offsets, at which the test balls stand), measured in PyBullet, so
    the outcome is read from that table (:func:`predicted_error`): executing the command again
    gives the cell to the bit (``tests/test_walking_outcome.py``).  Without a simulator it is the
    analytic stand-in's.  Success is derived from the errors at ``protocol.success_tolerance_cm``.

    ``best_hand_error_cm`` (n_steps, D, L) is the smallest hand error any reach achieves after each
    step count for a ball at each test distance and grid offset (:func:`best_hand_error`): where
    the standing row is at or above the tolerance, only a step can make that presentation succeed."""
    d = np.asarray(cfg.protocol.distances_cm, float)
    tol = cfg.protocol.success_tolerance_cm
    est = np.asarray(pres["estimate_cm"], float)
    lateral = np.asarray(pres.get("lateral_cm", np.zeros_like(est)), float)
    steps, target_cm = choose_commands(cfg, trained, source, est)
    err = predicted_error(source, target_cm, d[None, :, None], steps, lateral[None])
    out = {"steps": steps, "target_cm": target_cm, "lateral_cm": lateral, "hand_error_cm": err,
           "steps_needed": steps_needed(d, source), "rule_percent": float(ALL_CASES_PERCENT)}
    cells = np.unique(np.stack(np.broadcast_arrays(steps, target_cm, lateral[None]), axis=-1).reshape(-1, 3), axis=0)
    out["distinct_commands"] = int(len(cells))
    if walk_table is not None:
        out["outcome_source"] = OUTCOME_SOURCE
        grid = [float(y) for y in getattr(source, "lateral_cm", (0.0,))]
        # The outcome is a table cell only if the command is one: a measured target, a grid offset.
        off_table = ~np.isin(target_cm, np.asarray(source.targets_cm, float))
        off_grid = ~np.isin(lateral, grid)
        if off_table.any() or off_grid.any():
            raise ValueError("walking-enabled commands outside the walk-then-reach table (reach targets "
                             f"{sorted(set(np.asarray(target_cm)[off_table].tolist()))[:5]}, offsets "
                             f"{sorted(set(lateral[off_grid].tolist()))[:5]} cm): measure the table for the "
                             "networks' reach actions and the presentations' lateral grid")
        out["body_lateral_cm"] = grid
        fell = np.asarray(walk_table["fell"], bool)
        out["walk_fell"] = bool(np.any(fell[np.unique(np.asarray(steps, np.int64))]))
        palm = source.palm(target_cm, steps, lateral[None])
        out["overshoot_margin_cm"] = [overshoot_margin(palm[:, i], float(d[i]), lateral[i], source.below_cm,
                                                       tol, ALL_CASES_PERCENT) for i in range(len(d))]
        out["best_hand_error_cm"] = best_hand_error(source, d, grid)
    else:
        out["outcome_source"] = "the analytic stand-in's error model for the chosen commands (no simulator)"
        out["body_lateral_cm"] = None
        out["walk_fell"] = False
        out["overshoot_margin_cm"] = [{"farther": None, "nearer": None} for _ in d]
        out["best_hand_error_cm"] = None
    out["estimate_bias_margin_percent"] = estimate_bias_margin(cfg, trained, source, est, lateral,
                                                               ALL_CASES_PERCENT)
    out["success"] = err < tol
    out["success_le"] = err <= tol
    # Correct is what the ball needs where it stands (its sideways offset too), as the walking
    # network's training reward counts it; ``steps_needed`` is the need of a ball on the line.
    out["steps_correct"] = steps == steps_needed(d[:, None], source, lateral)[None]
    return out
