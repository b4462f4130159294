"""The results file: its JSON helpers, its builder, and its loader, validated against the schema
``replication/study/schemas/results.schema.json`` (``reachable-by-walking-results/3``).

Every float is rounded to 1e-6 and NaN is written as null (JSON has no NaN); the schema says so
and describes every key (the book's reproducing page is generated from it).
"""
from __future__ import annotations

import functools
import json
import platform
from pathlib import Path

import numpy as np
from scipy import stats

from ..core.cache import register_validator
from ..core.declaration import record as declaration_record
from ..core.io import json_array as _json
from ..core.roles import design_distance_roles

SCHEMA_ID = "reachable-by-walking-results/3"
SCHEMA_PATH = Path(__file__).resolve().parent / "schemas" / "results.schema.json"
from ..core.strictjson import strict_json_loads  # noqa: E402,F401 (the loader of everything read back)


class ResultsError(ValueError):
    """A results file that does not follow the schema (the message names file and key)."""


def schema() -> dict:
    return json.loads(SCHEMA_PATH.read_text())


def validate(results: dict, where: str = "results") -> dict:
    """Raise :class:`ResultsError` naming the offending key if ``results`` breaks the schema.

    A fast exact check (:mod:`replication.core.schemacheck`) passes a valid file; ``jsonschema``
    looks at any other and names its first problem."""
    import jsonschema

    text = SCHEMA_PATH.read_text()
    if _fast_check(text)(results):
        return results
    v = jsonschema.Draft202012Validator(json.loads(text))
    errors = sorted(v.iter_errors(results), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        key = "/".join(map(str, e.absolute_path)) or "(top level)"
        raise ResultsError(f"{where}: key {key}: {e.message} ({len(errors)} problem(s); schema {SCHEMA_ID})")
    return results


register_validator("results", validate)  # every cached run read back is checked against the schema


@functools.lru_cache(maxsize=2)
def _fast_check(schema_text: str):
    """The schema (as the file's text) compiled by :func:`replication.core.schemacheck.compile_check`
    (or, if it uses a keyword that is not compiled, a check that always hands over to ``jsonschema``)."""
    from ..core.schemacheck import Unsupported, compile_check

    try:
        return compile_check(json.loads(schema_text))
    except Unsupported:
        return lambda results: False


MAX_RESULTS_BYTES = 500_000_000


def load_results(path) -> dict:
    """A results file, validated; errors name the file and the key."""
    p = Path(path)
    try:
        if not p.is_file():
            raise OSError(f"{p} is not a regular file")
        if p.stat().st_size > MAX_RESULTS_BYTES:
            raise ValueError(f"larger than {MAX_RESULTS_BYTES:,} bytes")
        data = strict_json_loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ResultsError(f"{p}: not a readable JSON results file ({type(exc).__name__}: {exc})") from None
    if not isinstance(data, dict):
        raise ResultsError(f"{p}: key (top level): not a JSON object (schema {SCHEMA_ID})")
    return validate(data, str(p))


def key_table() -> list[dict]:
    """Every key of the results file with its type and description (from the schema)."""
    s = schema()
    rows = []

    def walk(node, prefix):
        if "$ref" in node:
            desc = node.get("description", "")
            node = {**s["$defs"]["summary"], "description": desc}
            rows.append({"key": prefix, "type": "summary: per_seed, mean, ci95_low, ci95_high",
                         "description": desc})
            return
        t = node.get("type", "const" if "const" in node else "")
        rows.append({"key": prefix, "type": t if isinstance(t, str) else " or ".join(t),
                     "description": node.get("description", "")})
        for k, sub in node.get("properties", {}).items():
            walk(sub, f"{prefix}.{k}" if prefix else k)

    for k, sub in s["properties"].items():
        walk(sub, k)
    return rows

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


def cluster_wilson(per_seed: np.ndarray, trials: int, level: float = 0.95):
    """Pooled proportion and its Wilson interval over seeds x trials, for trials clustered in seeds.

    ``per_seed``: each seed's proportion of successes over its ``trials`` trials, (S, ...).  The
    trials of one seed share a network, so they are not independent: the one-way ANOVA estimate
    of the intra-seed correlation (ICC, clipped to [0, 1]) gives the design effect
    ``1 + (trials - 1) ICC``, and the Wilson score interval is taken with the pooled n divided by
    it (n = seeds when seeds differ completely, n = seeds x trials when they do not differ).  The
    interval lies inside [0, 1] and has positive width for any n; with one seed only the trials'
    variation is counted.
    """
    p_s = np.asarray(per_seed, float)
    S, T = p_s.shape[0], int(trials)
    p = p_s.mean(axis=0)
    icc = np.zeros_like(p)
    if S > 1 and T > 1:
        msb = T * ((p_s - p) ** 2).sum(axis=0) / (S - 1)
        msw = T * (p_s * (1 - p_s)).sum(axis=0) / (S * (T - 1))
        den = msb + (T - 1) * msw
        with np.errstate(invalid="ignore", divide="ignore"):
            icc = np.clip(np.where(den > 0, (msb - msw) / np.where(den > 0, den, 1.0), 0.0), 0.0, 1.0)
    n = S * T / (1 + (T - 1) * icc)
    z = stats.norm.ppf(0.5 + level / 2)
    centre = (p + z ** 2 / (2 * n)) / (1 + z ** 2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z ** 2 / (4 * n ** 2)) / (1 + z ** 2 / n)
    return p, np.clip(centre - half, 0.0, 1.0), np.clip(centre + half, 0.0, 1.0)


def percent_summary(hits: np.ndarray) -> dict:
    """A trial-level percentage, (S, D, T) of 0/1: per-seed %, the pooled % and its 95 % interval
    over seeds x trials (:func:`cluster_wilson`), with the keys of :func:`summary`."""
    h = np.asarray(hits, float)
    per_seed = h.mean(axis=-1)
    p, lo, hi = cluster_wilson(per_seed, h.shape[-1])
    return {"per_seed": _json(100 * per_seed), "mean": _json(100 * p), "ci95_low": _json(100 * lo),
            "ci95_high": _json(100 * hi)}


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


def _percentiles(err: np.ndarray, q: float) -> list:
    """Per distance (axis 1 of (S, D, T)), the ``q``-th percentile over seeds and trials."""
    e = np.moveaxis(np.asarray(err, float), 1, 0).reshape(err.shape[1], -1)
    return _json(np.percentile(e, q, axis=1))


def _walking_enabled(cfg, source, walking: dict, pct, d, resolution_bound_cm) -> dict:
    """The ``exp2_walking_enabled`` block: each presentation's commands and their outcome, a cell
    of the walk-then-reach table (:func:`replication.study.presentations.walking_enabled_test`)."""
    ok = walking["success"]
    om = walking["overshoot_margin_cm"]
    bm = walking["estimate_bias_margin_percent"]
    best = walking["best_hand_error_cm"]
    return {
        "success_percent": pct(ok),
        "success_le_tolerance_percent": pct(walking["success_le"]),
        "steps_correct_percent": pct(walking["steps_correct"]),
        "reach_error_cm": summary(walking["hand_error_cm"].mean(axis=-1)),
        "reach_error_median_cm": _percentiles(walking["hand_error_cm"], 50),
        "reach_error_p90_cm": _percentiles(walking["hand_error_cm"], 90),
        "max_reach_error_cm": float(np.max(walking["hand_error_cm"])),
        "hand_error_cm_per_trial": _json(walking["hand_error_cm"]),
        "lateral_cm": _json(walking["lateral_cm"]),
        "best_hand_error_cm": None if best is None else _json(best),
        "margin": {"rule_percent": walking["rule_percent"],
                   "overshoot_cm": {k: _json([m[k] if m[k] is not None else np.nan for m in om])
                                    for k in ("farther", "nearer")},
                   "estimate_bias_percent": {k: _json([np.nan if v is None else v for v in bm[k]])
                                             for k in ("over", "under")}},
        "steps_chosen": summary(walking["steps"].mean(axis=-1)),
        "steps_needed": _json(walking["steps_needed"]),
        "reach_target_cm": summary(walking["target_cm"].mean(axis=-1)),
        "resolution_bound_cm": resolution_bound_cm(cfg, source, d),
        "outcome_source": walking["outcome_source"],
        "distinct_commands": int(walking["distinct_commands"]),
        "walk_fell": bool(walking["walk_fell"]),
        "training_body_lateral_cm": walking["body_lateral_cm"],
    }


def build_results(cfg, spec, source, robot_data, trained, pres, dec1, dec2, walking, trajectory,
                  given_cfg=None) -> dict:
    """The results dictionary (the content of ``results.json``), validated against the schema.

    ``cfg`` carries the distances the robot was tested at; ``given_cfg`` (default ``cfg``) is the
    configuration as the user gave it (recorded in ``meta.config``)."""
    from dataclasses import asdict

    from .. import __version__
    from ..model.encoding import outside_range
    from .protocol import (border_at_resolution, border_from_max_q, border_of_reachable_space,
                           estimate_scale, reach_threshold, resolution_bound_cm)

    seeds = list(spec.seeds)
    est = pres["estimate_cm"]
    q1, q2 = trained.reach_exp1.q_map(), trained.reach_exp2.q_map()
    if not (np.all(np.isfinite(q1)) and np.all(np.isfinite(q2)) and np.all(np.isfinite(trained.walk.q_map()))):
        from ..core.config import ConfigError

        raise ConfigError("training diverged (Q values overflowed to inf/NaN): lower reach.learning_rate0 / "
                          "walk.learning_rate0 or the initial weight ranges; no verdict is published")
    scale = estimate_scale(source)
    b1 = border_of_reachable_space(cfg, trained.reach_exp1)
    b2 = border_of_reachable_space(cfg, trained.reach_exp2)
    def _condition(dec):
        rate = 100.0 * dec["reach"].mean(axis=-1)  # (S, D) percent
        intended = 100.0 * dec["intended"].mean(axis=-1)
        return {"reach_percent": percent_summary(dec["reach"]), "intended_reach_percent": summary(intended),
                "single_run_percent": _json(rate[0]), "single_run_seed": int(seeds[0]),
                "max_q": summary(dec["max_q"].mean(axis=-1))}

    def pct(mask):  # trial-level percentages: intervals over seeds x trials, inside 0-100 %
        return percent_summary(mask)

    log1, log2 = trained.log_exp1, trained.log_exp2
    d = np.asarray(cfg.protocol.distances_cm, float)
    results = {
        "schema": SCHEMA_ID,
        "distances_cm": list(map(float, cfg.protocol.distances_cm)),
        "distance_anchor": {"anchor": (given_cfg or cfg).protocol.distance_anchor,
                            "printed_cm": list(map(float, (given_cfg or cfg).protocol.distances_cm)),
                            "success_border_cm": float(source.success_border_cm)},
        # Roles from the design as given (the paper's frame): the border anchor moves every
        # distance by one amount, so each keeps its offset's role.
        "distance_roles": design_distance_roles(given_cfg or cfg),
        "trials_per_distance": cfg.protocol.trials_per_distance,
        "reach_threshold": reach_threshold(cfg),
        "success_tolerance_cm": cfg.protocol.success_tolerance_cm,
        "estimate_scale": scale,
        "exp1": {**_condition(dec1), "border_estimate_cm": summary(b1), "border_true_cm": summary(b1 / scale),
                 "border_at_resolution": border_at_resolution(cfg, trained.reach_exp1, scale),
                 "q_map_first_seed": _json(q1[0]), "max_q_per_seed": _json(q1.max(-1))},
        "exp2_walking_blocked": {**_condition(dec2), "border_estimate_cm": summary(b2),
                                 "border_true_cm": summary(b2 / scale),
                                 "border_at_resolution": border_at_resolution(cfg, trained.reach_exp2, scale),
                                 "q_map_first_seed": _json(q2[0]), "max_q_per_seed": _json(q2.max(-1))},
        "walk_net_greedy_steps_per_seed": _json(trained.walk.q_map().argmax(-1)),
        "exp2_walking_enabled": _walking_enabled(cfg, source, walking, pct, d, resolution_bound_cm),
        "trajectory": trajectory,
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
            "exp1_border_steps": _json(trained.border_steps_exp1),
            "exp1_border_cm": summary(np.stack([border_from_max_q(cfg, trained.max_q_records_exp1[:, i])
                                                for i in range(trained.max_q_records_exp1.shape[1])], axis=1)),
            "exp2_steps": _json(log2["steps"]),
            "exp2_reach_reward": summary(log2["reach_reward"]),
            "exp2_walk_hit": summary(log2["walk_hit"]),
            "saturated_estimates": trained.saturated,
        },
        "meta": {
            "package_version": __version__,
            "seeds": seeds,
            "run_spec": asdict(spec),
            "config": (given_cfg or cfg).to_dict(),
            "body": source.describe(),
            "robot_data": None if robot_data is None else {
                k: robot_data[k] for k in ("reach_border_cm", "largest_successful_probe_cm", "walk",
                                           "border_probes", "seed")},
            "versions": versions(),
            "open_choices": declaration_record(),
        },
    }
    return validate(results)
