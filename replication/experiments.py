"""Experiments 1 and 2 (paper §4.2-4.4): training, the test protocol, and the results file.

Data flow::

    robot trials (simulated NAO)  -> trial source -> train Exp. 1 (reach net, 50,000 steps)
                                                   -> train Exp. 2 (walk + reach nets)
    test presentations (simulated NAO: ball -> camera -> familiar-size estimate -> reach)
        -> each seed's networks decide -> reach rates per distance (Fig. 4a, 4b)
        -> walking enabled: walk the chosen steps, reach the remaining distance -> success, error

Every seed has its own Generators, one per purpose (weights, Exp. 1, Exp. 2, test decisions), so a
seed's results do not depend on which other seeds run beside it.  The test presentations (where
the ball stands, what the camera makes of it, where the reaching palm ends) are simulated once per
presentation and shared by all seeds, as one robot set-up is shared by all trained networks.
"""
from __future__ import annotations

import math
import platform
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from scipy import stats

from . import __version__
from .config import ReplicationConfig
from .model.encoding import encode, outside_range, unit_centres
from .model.network import QNetwork
from .model.training import train
from .model.trials import AnalyticBody, steps_needed

STREAMS = {"reach_init": 11, "walk_init": 12, "exp1": 21, "exp2": 22, "test_exp1": 31,
           "test_exp2": 32, "presentations": 41}


def seed_rngs(seeds, stream: str) -> list[np.random.Generator]:
    """One Generator per seed for one purpose: ``default_rng([seed, stream code])``."""
    code = STREAMS[stream]
    return [np.random.default_rng([int(s), code]) for s in seeds]


@dataclass(frozen=True)
class RunSpec:
    """What to run: how many seeds, which body, which robot data."""

    seeds: tuple = tuple(range(20))
    body: str = "robot"  # "robot" (simulated NAO) or "analytic" (the fast stand-in)
    robot_data_seed: int = 2012
    robot_trials: int = 160
    presentation_jitter_cm: float = 1.0  # lateral placement jitter of the test ball (seeded)
    fast_training: bool = False  # quick mode: 10x fewer training steps (labelled in outputs)
    # Walking-enabled test executed in PyBullet (True) or answered by the trial source's
    # measured border and step length (False: used for wide sensitivity sweeps, labelled).
    walking_enabled_in_simulator: bool = True

    def __post_init__(self):
        if len(self.seeds) < 1:
            raise ValueError("RunSpec.seeds is empty: give at least one seed")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"RunSpec.seeds has duplicates: {self.seeds}")
        if self.body not in ("robot", "analytic"):
            raise ValueError(f"RunSpec.body = {self.body!r}: use 'robot' or 'analytic'")


# ---------------------------------------------------------------------------------------
# statistics helpers
def mean_ci(x: np.ndarray, axis: int = 0, level: float = 0.95):
    """Mean and a t-based confidence interval across ``axis`` (seeds); NaNs ignored."""
    import warnings

    x = np.asarray(x, float)
    n = np.sum(np.isfinite(x), axis=axis)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns give NaN, reported as null
        m = np.nanmean(x, axis=axis)
        sd = np.nanstd(x, axis=axis, ddof=1) if x.shape[axis] > 1 else np.zeros_like(m)
    with np.errstate(invalid="ignore", divide="ignore"):
        half = stats.t.ppf(0.5 + level / 2, np.maximum(n - 1, 1)) * sd / np.sqrt(n)
    half = np.where(n > 1, half, np.nan)
    return m, m - half, m + half


def summary(x: np.ndarray) -> dict:
    """Per-seed values along axis 0 with their mean and 95 % CI, as JSON-ready lists."""
    m, lo, hi = mean_ci(x, axis=0)
    return {"per_seed": _json(x), "mean": _json(m), "ci95_low": _json(lo), "ci95_high": _json(hi)}


def _json(a):
    """Array -> nested lists, rounded to 1e-6, NaN -> None (JSON has no NaN)."""
    a = np.asarray(a)
    if a.dtype == bool:
        return a.tolist()
    return _nan_to_none(a.astype(float).round(6).tolist())


def _nan_to_none(x):
    if isinstance(x, list):
        return [_nan_to_none(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


# ---------------------------------------------------------------------------------------
# training
def border_of_reachable_space(cfg: ReplicationConfig, reach: QNetwork) -> np.ndarray:
    """Per seed: the farthest distance (cm) at which max_k Q(x, k) is still above the threshold.

    The outermost crossing of the decision threshold by max-Q, interpolated linearly between the
    input units' centres: beyond it every distance is predicted unreachable.  NaN where no unit
    is above threshold; the input range's top where the farthest unit still is.
    """
    q = reach.q_map().max(axis=-1)  # (S, n_inputs)
    c = unit_centres(cfg.coding)
    thr = cfg.reach_threshold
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
    if isinstance(source, AnalyticBody):
        return 1.0 + source.body.estimate_rel_bias
    return float(np.mean(source.estimate_cm / source.true_cm))


@dataclass
class Trained:
    reach_exp1: QNetwork
    reach_exp2: QNetwork
    walk: QNetwork
    log_exp1: dict
    log_exp2: dict
    border_curve_exp1: np.ndarray  # (S, n_chunks)
    saturated: dict = field(default_factory=dict)


def train_both(cfg: ReplicationConfig, source, seeds, progress: bool = False) -> Trained:
    """Experiment 1's training, then Experiment 2's from Exp. 1's reach weights."""
    tr = cfg.training
    reach = QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init"))
    walk = QNetwork.initialise(cfg.walk, cfg.coding.n_units, seed_rngs(seeds, "walk_init"))
    borders = []

    class _Recorder:
        def __call__(self, net, t):
            borders.append(border_of_reachable_space(cfg, net))

    log1 = train(cfg, source, reach, seed_rngs(seeds, "exp1"), steps=tr.reach_steps,
                 distance_range=(tr.distance_low_cm, tr.distance_high_cm), progress=progress,
                 desc="Exp. 1 training", on_chunk=_Recorder())
    reach1 = reach.copy()
    if not tr.exp2_reach_from_exp1:
        reach = QNetwork.initialise(cfg.reach, cfg.coding.n_units, seed_rngs(seeds, "reach_init"))
    t0 = 0 if tr.exp2_restart_reach_schedule else tr.reach_steps
    log2 = train(cfg, source, reach, seed_rngs(seeds, "exp2"), steps=tr.exp2_steps, walk=walk,
                 distance_range=(tr.exp2_distance_low_cm, tr.exp2_distance_high_cm), reach_t0=t0,
                 progress=progress, desc="Exp. 2 training")
    return Trained(reach1, reach, walk, log1.as_arrays(), log2.as_arrays(),
                   np.stack(borders, axis=1),
                   {"exp1": [log1.n_saturated_estimates, log1.n_estimates],
                    "exp2": [log2.n_saturated_estimates, log2.n_estimates]})


# ---------------------------------------------------------------------------------------
# test protocol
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
    thr = cfg.reach_threshold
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


def analytic_presentations(cfg: ReplicationConfig, source: AnalyticBody, rng) -> dict:
    """Test presentations for the analytic body: estimates and reach outcomes per (distance, trial)."""
    d = np.asarray(cfg.protocol.distances_cm, float)
    T = cfg.protocol.trials_per_distance
    u = rng.random((len(d), T, 2))
    dd = np.broadcast_to(d[:, None], (len(d), T))
    est = source.estimate(dd, u[..., 0])
    palm = source.hand_reach(est, u[..., 1])
    err = np.abs(palm - dd)
    return {"true_cm": dd.copy(), "estimate_cm": est, "hand_error_cm": err,
            "success": err < cfg.protocol.success_tolerance_cm, "source": source.label}


def robot_presentations(cfg: ReplicationConfig, rng, jitter_cm: float, cache_dir: Path | None = None,
                        progress: bool = False) -> dict:
    """Simulate each test presentation once: ball placed, camera estimate, reach for the ball."""
    from .io import atomic_write_json, code_version_hash, content_hash
    from .cache import cache_path, default_cache_dir
    import json

    d = np.asarray(cfg.protocol.distances_cm, float)
    T = cfg.protocol.trials_per_distance
    lateral = jitter_cm * (2 * rng.random((len(d), T)) - 1)
    key = content_hash("presentations", d.tolist(), lateral.tolist(), code_version_hash())
    path = cache_path(cache_dir or default_cache_dir(), "presentations", key)
    if path.exists():
        out = json.loads(path.read_text())
        return {k: (np.array(v) if isinstance(v, list) else v) for k, v in out.items()}
    from .robot.sim import World
    from .robot.trials import present_ball

    est = np.zeros((len(d), T))
    err = np.zeros((len(d), T))
    ahead = np.zeros((len(d), T))
    cells = [(i, j) for i in range(len(d)) for j in range(T)]
    if progress:
        from tqdm.auto import tqdm

        cells = tqdm(cells, desc="test presentations", leave=False)
    with World(fixed_base=True) as w:
        for i, j in cells:
            t = present_ball(w, float(d[i]), float(lateral[i, j]))
            est[i, j], err[i, j], ahead[i, j] = t["estimate_cm"], t["hand_error_cm"], t["palm_ahead_cm"]
    out = {"true_cm": np.broadcast_to(d[:, None], (len(d), T)).copy(), "lateral_cm": lateral,
           "estimate_cm": est, "hand_error_cm": err, "palm_ahead_cm": ahead,
           "success": err < cfg.protocol.success_tolerance_cm, "source": "simulated NAO"}
    atomic_write_json(path, {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in out.items()})
    return out


def greedy_actions(net: QNetwork, units: np.ndarray) -> np.ndarray:
    """argmax_k Q(x, k) for each seed and input unit (S, ...)."""
    q = net.q_map()  # (S, n_in, K)
    return q[:, units].argmax(axis=-1)


def walking_enabled_test(cfg: ReplicationConfig, trained: Trained, source, estimates_cm: np.ndarray,
                         simulate: bool, cache_dir: Path | None = None) -> dict:
    """Exp. 2 with walking enabled: walk the greedy number of steps, reach the greedy distance.

    The reach target is the reach network's output (the remaining distance) along the ball line;
    success is the palm within 1 cm of the ball centre.  ``simulate=True`` executes walking and
    reaching in PyBullet (one simulation per distinct (steps, distance, target)); otherwise the
    trial source's analytic body answers.
    """
    d = np.asarray(cfg.protocol.distances_cm, float)
    units0 = encode(estimates_cm, cfg.coding)  # (D, T)
    n = greedy_actions(trained.walk, units0)  # (S, D, T) in walk-action units
    steps = cfg.walk.action_offset + cfg.walk.action_bin * n
    if cfg.training.exp2_reach_input == "post_walk":
        # Post-walk estimate: the remaining distance scaled by the presentation's relative error.
        rel = estimates_cm / d[:, None]
        rem_true = d[None, :, None] - source.walk(steps)
        units_r = encode(rem_true * rel[None], cfg.coding, what="post-walk depth estimate")
        q = trained.reach_exp2.q_map()  # (S, n_in, K)
        S = q.shape[0]
        k = q[np.arange(S)[:, None], units_r.reshape(S, -1)].argmax(axis=-1).reshape(units_r.shape)
    else:
        k = greedy_actions(trained.reach_exp2, units0)
    target_cm = cfg.reach.action_offset + cfg.reach.action_bin * k
    if simulate:
        err, advance = _simulate_walk_and_reach(d, steps.astype(int), target_cm, cache_dir,
                                                cfg.body.step_length_cm)
    else:
        advance = source.walk(steps)
        remaining = d[None, :, None] - advance
        palm = np.minimum(target_cm, source.reach_border_cm)
        err = np.abs(palm - remaining)
    return {"steps": steps, "target_cm": target_cm, "advance_cm": advance, "hand_error_cm": err,
            "success": err < cfg.protocol.success_tolerance_cm,
            "steps_needed": steps_needed(d, source)}


def _simulate_walk_and_reach(d, steps, target_cm, cache_dir, step_cm: float):
    """PyBullet: for each distinct step count walk once, then reach each distinct (d, target)."""
    import json

    from .cache import cache_path, default_cache_dir
    from .io import atomic_write_json, code_version_hash, content_hash

    combos = sorted({(int(s), float(di), float(t)) for s, t, di in _iter_cells(steps, target_cm, d)})
    key = content_hash("walk-reach", combos, step_cm, code_version_hash())
    path = cache_path(cache_dir or default_cache_dir(), "walk-reach", key)
    if path.exists():
        table = {tuple(k): v for k, v in json.loads(path.read_text())}
    else:
        table = _run_walk_reach(combos, step_cm)
        atomic_write_json(path, [[list(k), v] for k, v in table.items()])
    err = np.zeros(steps.shape)
    adv = np.zeros(steps.shape)
    for idx in np.ndindex(steps.shape):
        e, a = table[(int(steps[idx]), float(d[idx[1]]), float(target_cm[idx]))]
        err[idx], adv[idx] = e, a
    return err, adv


def _iter_cells(steps, target_cm, d):
    for idx in np.ndindex(steps.shape):
        yield steps[idx], target_cm[idx], d[idx[1]]


def _run_walk_reach(combos, step_cm: float):
    from .robot import walk as walk_mod
    from .robot.reach import reach
    from .robot.sim import BALL_BELOW_SHOULDER, World

    table = {}
    by_steps: dict[int, list] = {}
    for s, di, t in combos:
        by_steps.setdefault(s, []).append((di, t))
    with World(fixed_base=False) as w:
        p = w.p
        walk_mod.settle_standing(w)
        start_state = p.saveState(physicsClientId=w.cid)
        sh0 = w.shoulder_position("L")
        for s, cells in sorted(by_steps.items()):
            p.restoreState(start_state, physicsClientId=w.cid)
            wr = walk_mod.walk(w, s, step_cm / 100)
            walked = p.saveState(physicsClientId=w.cid)
            for di, t in cells:
                p.restoreState(walked, physicsClientId=w.cid)
                ball = np.array([sh0[0] + di / 100, sh0[1], sh0[2] - BALL_BELOW_SHOULDER])
                sh = w.shoulder_position("L")
                target = np.array([sh[0] + t / 100, sh[1], sh[2] - BALL_BELOW_SHOULDER])
                r = reach(w, target)
                table[(s, di, t)] = [float(100 * np.linalg.norm(r.palm - ball)), float(wr.advance_cm)]
    return table


# ---------------------------------------------------------------------------------------
# the whole pipeline
def robot_data(spec: RunSpec, cache_dir=None, progress=False) -> dict:
    """The simulated robot's training data for ``spec`` (cached by content hash)."""
    from .cache import default_cache_dir
    from .robot.trials import RobotDataConfig, load_or_collect

    return load_or_collect(RobotDataConfig(n_trials=spec.robot_trials), spec.robot_data_seed,
                           cache_dir or default_cache_dir(), progress=progress)


def build_source(cfg: ReplicationConfig, spec: RunSpec, cache_dir=None, progress=False):
    if spec.body == "analytic":
        return AnalyticBody(cfg.body), None
    from .robot.trials import trial_source

    data = robot_data(spec, cache_dir, progress)
    return trial_source(data, cfg.body.step_length_cm), data


def run(cfg: ReplicationConfig | None = None, spec: RunSpec | None = None, *, cache_dir=None,
        progress: bool = False) -> dict:
    """Train, test, and return the results dictionary (the content of the results file)."""
    import dataclasses

    cfg = cfg or ReplicationConfig()
    spec = spec or RunSpec()
    if spec.fast_training:
        tr = cfg.training
        cfg = dataclasses.replace(cfg, training=dataclasses.replace(
            tr, reach_steps=max(1, tr.reach_steps // 10), exp2_steps=max(1, tr.exp2_steps // 10)),
            reach=dataclasses.replace(cfg.reach, temperature_decay_steps=max(1, cfg.reach.temperature_decay_steps // 10)),
            walk=dataclasses.replace(cfg.walk, temperature_decay_steps=max(1, cfg.walk.temperature_decay_steps // 10)))
    seeds = list(spec.seeds)
    source, robot_data = build_source(cfg, spec, cache_dir, progress)
    trained = train_both(cfg, source, seeds, progress=progress)
    pres_rng = np.random.default_rng([spec.robot_data_seed, STREAMS["presentations"]])
    if spec.body == "robot":
        pres = robot_presentations(cfg, pres_rng, spec.presentation_jitter_cm, cache_dir, progress)
    else:
        pres = analytic_presentations(cfg, source, pres_rng)
    est = pres["estimate_cm"]
    dec1 = decide_to_reach(cfg, trained.reach_exp1, est, seed_rngs(seeds, "test_exp1"))
    dec2 = decide_to_reach(cfg, trained.reach_exp2, est, seed_rngs(seeds, "test_exp2"))
    simulate = spec.body == "robot" and spec.walking_enabled_in_simulator
    walking = walking_enabled_test(cfg, trained, source, est, simulate=simulate, cache_dir=cache_dir)
    q1, q2 = trained.reach_exp1.q_map(), trained.reach_exp2.q_map()
    scale = estimate_scale(source)
    b1 = border_of_reachable_space(cfg, trained.reach_exp1)
    b2 = border_of_reachable_space(cfg, trained.reach_exp2)

    def _condition(dec):
        rate = 100.0 * dec["reach"].mean(axis=-1)  # (S, D) percent
        intended = 100.0 * dec["intended"].mean(axis=-1)
        return {"reach_percent": summary(rate), "intended_reach_percent": summary(intended),
                "single_run_percent": _json(rate[0]), "single_run_seed": int(seeds[0]),
                "max_q": summary(dec["max_q"].mean(axis=-1))}

    succ = 100.0 * walking["success"].mean(axis=-1)
    err = walking["hand_error_cm"].mean(axis=-1)
    log1, log2 = trained.log_exp1, trained.log_exp2
    results = {
        "schema": "reachable-by-walking-results/1",
        "distances_cm": list(map(float, cfg.protocol.distances_cm)),
        "trials_per_distance": cfg.protocol.trials_per_distance,
        "reach_threshold": cfg.reach_threshold,
        "estimate_scale": scale,
        "exp1": {**_condition(dec1), "border_cm": summary(b1), "border_true_cm": summary(b1 / scale),
                 "q_map_first_seed": _json(q1[0]), "max_q_per_seed": _json(q1.max(-1))},
        "exp2_walking_blocked": {**_condition(dec2), "border_cm": summary(b2),
                                 "border_true_cm": summary(b2 / scale),
                                 "q_map_first_seed": _json(q2[0]), "max_q_per_seed": _json(q2.max(-1))},
        "walk_net_greedy_steps_per_seed": _json(trained.walk.q_map().argmax(-1)),
        "exp2_walking_enabled": {
            "success_percent": summary(succ), "reach_error_cm": summary(err),
            "max_reach_error_cm": float(np.max(walking["hand_error_cm"])),
            "steps_chosen": summary(walking["steps"].mean(axis=-1)),
            "steps_needed": _json(walking["steps_needed"]),
            "executed_in": "PyBullet" if simulate else "trial source (measured border, step length)",
        },
        "presentations": {
            "source": pres["source"],
            "estimate_cm": _json(pres["estimate_cm"]),
            "hand_error_cm_reaching_for_ball": _json(pres["hand_error_cm"]),
            "success_reaching_for_ball_percent": _json(100.0 * np.mean(pres["success"], axis=-1)),
            "estimates_outside_input_range": int(outside_range(est, cfg.coding).sum()),
        },
        "training": {
            "exp1_steps": _json(log1["steps"]),
            "exp1_reward": summary(log1["reach_reward"]),
            "exp1_reach_error_cm": summary(log1["reach_error_cm"]),
            "exp1_border_cm": summary(trained.border_curve_exp1),
            "exp2_steps": _json(log2["steps"]),
            "exp2_reach_reward": summary(log2["reach_reward"]),
            "exp2_walk_hit": summary(log2["walk_hit"]),
            "saturated_estimates": trained.saturated,
        },
        "meta": {
            "package_version": __version__,
            "seeds": seeds,
            "run_spec": asdict(spec),
            "config": cfg.to_dict(),
            "body": source.describe(),
            "robot_data": None if robot_data is None else {
                k: robot_data[k] for k in ("reach_border_cm", "largest_successful_probe_cm", "walk",
                                           "border_probes", "seed")},
            "versions": versions(),
        },
    }
    return results


def versions() -> dict:
    import matplotlib
    import scipy
    import statsmodels

    out = {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
           "matplotlib": matplotlib.__version__, "statsmodels": statsmodels.__version__}
    try:
        from importlib.metadata import version

        out["pybullet"] = version("pybullet")
    except Exception:  # noqa: BLE001 - not installed: say so
        out["pybullet"] = None
    return out


def results_cache_key(cfg: ReplicationConfig, spec: RunSpec) -> str:
    from .io import code_version_hash, content_hash

    return content_hash("results", cfg.to_dict(), asdict(spec), code_version_hash())


def load_or_run(cfg: ReplicationConfig | None = None, spec: RunSpec | None = None, *, cache_dir=None,
                progress: bool = False) -> dict:
    """:func:`run`, cached on disk under a content hash of config, spec and package source."""
    import json

    from .cache import cache_path, default_cache_dir
    from .io import atomic_write_json

    cfg = cfg or ReplicationConfig()
    spec = spec or RunSpec()
    path = cache_path(cache_dir or default_cache_dir(), "results", results_cache_key(cfg, spec))
    if path.exists():
        return json.loads(path.read_text())
    res = run(cfg, spec, cache_dir=cache_dir, progress=progress)
    atomic_write_json(path, res)
    return res

