"""The test protocol, pure numpy: decision rule and noise, greedy actions, the border of
reachable space (interpolated, and at the model's resolution), and the resolution bound.

Paper §4.2-4.4.  Nothing here touches the simulator; presentations and executed trials come
from :mod:`replication.study.presentations`.
"""
from __future__ import annotations

import numpy as np

from ..core.config import InputCoding, ReplicationConfig
from ..core.io import json_array as _json
from ..model.encoding import encode, unit_centres, unit_edges
from ..model.network import QNetwork
from ..model.reward import reward


def reach_threshold(cfg: ReplicationConfig) -> float:
    """The Q-value above which the robot reaches (rule ``max_q_threshold``): ``threshold_fraction``
    x the largest reward, or by default Eq. (3)'s reward for a reach that misses by the success
    tolerance (``success_tolerance_cm`` in action bins)."""
    p = cfg.protocol
    if p.threshold_fraction is not None:
        return p.threshold_fraction * cfg.reach.max_reward
    return float(reward(p.success_tolerance_cm / cfg.reach.action_bin, cfg.reach.reward_radius,
                        cfg.reach.reward_reading))


def border_of_reachable_space(cfg: ReplicationConfig, reach: QNetwork) -> np.ndarray:
    """Per seed: the farthest distance (cm) at which max_k Q(x, k) is still above the threshold.

    The outermost crossing of the decision threshold by max-Q, interpolated linearly between the
    input units' centres: beyond it every distance is predicted unreachable.  NaN where no unit
    is above threshold; the input range's top where the farthest unit still is.
    """
    return border_from_max_q(cfg, reach.q_map().max(axis=-1))


def border_from_max_q(cfg: ReplicationConfig, q: np.ndarray) -> np.ndarray:
    """:func:`border_of_reachable_space` from max_k Q per seed and input unit, (S, n_inputs)."""
    c = unit_centres(cfg.coding)
    thr = reach_threshold(cfg)
    out = np.full(q.shape[0], np.nan)
    for s in range(q.shape[0]):
        above = np.nonzero(q[s] > thr)[0]
        if above.size == 0:
            continue
        j = above[-1]
        if j == q.shape[1] - 1:
            out[s] = cfg.coding.high_cm
            continue
        f = (q[s, j] - thr) / (q[s, j] - q[s, j + 1])
        out[s] = c[j] + f * (c[j + 1] - c[j])
    return out


def estimate_scale(source) -> float:
    """Mean ratio estimate / true distance of the body's familiar-size estimates.

    The border is found in the network's input space (depth estimates); dividing by this ratio
    expresses it as a true distance, comparable with the arm's physical reach.
    """
    return float(source.estimate_ratio)


def border_units(cfg: ReplicationConfig, reach: QNetwork) -> np.ndarray:
    """Per seed: the index of the farthest input unit whose max-Q is above the threshold (-1: none).

    This is the border at the model's own resolution: the network knows nothing finer than which
    input unit is active, so the border lies somewhere inside this unit's receptive field.
    """
    q = reach.q_map().max(axis=-1)
    above = q > reach_threshold(cfg)
    last = q.shape[1] - 1 - np.argmax(above[:, ::-1], axis=1)
    return np.where(above.any(axis=1), last, -1)


def border_at_resolution(cfg: ReplicationConfig, reach: QNetwork, scale: float) -> dict:
    """The border as the model represents it: per seed the crossing unit's receptive field (as a
    true distance), and how far max-Q at that unit and the next stands from the threshold."""
    j = border_units(cfg, reach)
    e = unit_edges(cfg.coding)
    q = reach.q_map().max(axis=-1)
    S = len(j)
    lo = np.where(j >= 0, e[np.maximum(j, 0)], np.nan) / scale
    hi = np.where(j >= 0, e[np.maximum(j, 0) + 1], np.nan) / scale
    inside = np.where(j >= 0, q[np.arange(S), np.maximum(j, 0)] - reach_threshold(cfg), np.nan)
    nxt = np.minimum(j + 1, q.shape[1] - 1)
    outside = np.where((j >= 0) & (j < q.shape[1] - 1), q[np.arange(S), nxt] - reach_threshold(cfg), np.nan)
    return {"unit_index": j.tolist(), "low_true_cm": _json(lo), "high_true_cm": _json(hi),
            "unit_width_true_cm": cfg.coding.unit_width_cm / scale,
            "margin_inside": _json(inside), "margin_outside": _json(outside),
            "everything_reachable": (j == q.shape[1] - 1).tolist()}


def expected_reach_percent(cfg: ReplicationConfig, intended: np.ndarray) -> np.ndarray:
    """The reach rate the test protocol gives on average, for intended decisions (0/1 or shares):
    the 20 % noise replaces a decision by a fair coin (``coin``) or its opposite (``flip``)."""
    f = cfg.protocol.noise_fraction
    m = cfg.protocol.noise_mechanism
    i = np.asarray(intended, float)
    if m == "coin":
        return 100 * ((1 - f) * i + f * 0.5)
    if m == "flip":
        return 100 * ((1 - f) * i + f * (1 - i))
    return 100 * i


def decide_to_reach(cfg: ReplicationConfig, reach: QNetwork, estimates_cm: np.ndarray,
                    rngs) -> dict:
    """Each seed's reach / no-reach decisions for the presentations' estimates (D, T).

    Rule ``max_q_threshold``: reach iff max_k Q(x, k) > threshold.  Rule ``softmax_reach_vs_rest``:
    reach with probability sigmoid((max Q - threshold) / decision_temperature).  Then, on a
    ``noise_fraction`` of trials (each trial independently), the decision is replaced by a fair
    coin (``coin``) or inverted (``flip``): the paper's "random variation on 20% of the robot's
    decisions".
    """
    p = cfg.protocol
    D, T = estimates_cm.shape
    units = encode(estimates_cm, cfg.coding, what="test depth estimate")
    qmax = reach.q_map().max(axis=-1)[:, units]  # (S, D, T)
    u = np.stack([g.random((D, T, 3)) for g in rngs])
    thr = reach_threshold(cfg)
    if p.decision_rule == "max_q_threshold":
        intended = qmax > thr
    else:
        prob = 1.0 / (1.0 + np.exp(-(qmax - thr) / p.decision_temperature))
        intended = u[..., 2] < prob
    noisy = (u[..., 0] < p.noise_fraction) if p.noise_mechanism != "none" else np.zeros_like(intended)
    if p.noise_mechanism == "coin":
        decided = np.where(noisy, u[..., 1] < 0.5, intended)
    elif p.noise_mechanism == "flip":
        decided = np.where(noisy, ~intended, intended)
    else:
        decided = intended
    return {"reach": decided, "intended": intended, "noisy": noisy, "max_q": qmax}


def greedy_actions(net: QNetwork, units: np.ndarray) -> np.ndarray:
    """argmax_k Q(x, k) for each seed and input unit (S, ...)."""
    best = net.q_map().argmax(axis=-1)  # (S, n_in): one argmax per unit, then looked up (same ties)
    return best[:, units]


def resolution_bound_cm(cfg: ReplicationConfig, source, distances_cm) -> list:
    """Per test distance, the smallest worst-case hand error any policy of this coding can have.

    The networks see only the active input unit, so every ball whose estimate falls in one unit
    gets one walk command and one reach command.  For the balls that share a unit with a test
    distance (true distances whose mean estimate falls in the same unit), the best single
    (steps, target) pair's worst error is the bound: above the success tolerance, no network can
    meet "< 1 cm" at all of them.
    """
    e = unit_edges(cfg.coding) / source.estimate_ratio  # receptive fields as true distances
    targets = cfg.reach.action_values()
    steps = cfg.walk.action_values()
    out = []
    for d in distances_cm:
        j = int(np.clip(np.searchsorted(e, d, side="right") - 1, 0, cfg.coding.n_units - 1))
        balls = np.linspace(e[j], e[j + 1], 41)
        worst = [source.reach_error(targets[:, None], balls[None, :], 0.5, n).max(axis=1).min()
                 for n in steps]
        out.append(float(min(worst)))
    return out


def distance_placement(runs: dict) -> list[dict]:
    """Where each test distance stands on this body, under each distance anchor.

    ``runs`` maps an anchor name to its results.  Per protocol position: the distance, how far
    it lies past this body's success border (negative: inside), the input unit its true distance
    falls in (as true distances) and whether that is the unit the border itself falls in, and the
    Exp. 1 reach rate -- the numbers that say whether "clearly outside" holds on this robot.
    """
    out = []
    for anchor, r in runs.items():
        coding = InputCoding(**r["meta"]["config"]["coding"])
        e = unit_edges(coding) / r["estimate_scale"]
        border = r["distance_anchor"]["success_border_cm"]

        def unit_of(d):
            return int(np.clip(np.searchsorted(e, d, side="right") - 1, 0, coding.n_units - 1))

        jb = unit_of(border)
        for i, d in enumerate(r["distances_cm"]):
            j = unit_of(d)
            out.append({"anchor": anchor, "position": i + 1,
                        "printed (cm)": r["distance_anchor"]["printed_cm"][i], "tested at (cm)": d,
                        "past the success border (cm)": round(d - border, 2),
                        "input unit (true cm)": f"{e[j]:.2f}–{e[j + 1]:.2f}",
                        "in the border's unit": j == jb,
                        "Exp. 1 reach (% mean)": round(float(r["exp1"]["reach_percent"]["mean"][i]), 1)})
    return out


def far_input_drift(results: dict) -> dict:
    """How far the Exp. 2 reach net's max-Q drifts at inputs Exp. 2 never presented.

    Over the input units whose true distance lies beyond Exp. 2's training room: the mean max-Q
    after Exp. 1 and after Exp. 2, and the share of (seed, unit) pairs above the decision
    threshold after each -- inputs that no training step in Exp. 2 touched, whose Q still moved.
    """
    cfg = results["meta"]["config"]
    x = unit_centres(InputCoding(**cfg["coding"])) / results["estimate_scale"]
    far = x > cfg["training"]["exp2_distance_high_cm"]
    thr = results["reach_threshold"]
    q1 = np.asarray(results["exp1"]["max_q_per_seed"], float)[:, far]
    q2 = np.asarray(results["exp2_walking_blocked"]["max_q_per_seed"], float)[:, far]
    return {"far_from_cm": float(cfg["training"]["exp2_distance_high_cm"]), "n_units": int(far.sum()),
            "mean_max_q_exp1": float(q1.mean()) if q1.size else float("nan"),
            "mean_max_q_exp2": float(q2.mean()) if q2.size else float("nan"),
            "share_above_threshold_exp1": float((q1 > thr).mean()) if q1.size else float("nan"),
            "share_above_threshold_exp2": float((q2 > thr).mean()) if q2.size else float("nan"),
            "threshold": float(thr)}
