"""Running the multiverse: every sampled reading measured exactly like the headline run (the same
body, protocol and rules, its first seeds), batched as rows in chunks that are cached as they
finish; and ``multiverse.csv``'s rows."""
from __future__ import annotations

import math

import numpy as np

from ...core.config import ConfigError, ReplicationConfig, override
from .space import SAMPLER_SEED, configs, declaration, errata, sample
from .stats import CLAIMS, summarise

#: Readings and seeds per reading of the book's multiverse (Monte-Carlo SE of a share <= 2.5
#: points at 400 readings), and of quick mode (a smoke run).
READINGS, SEEDS_PER_READING = 400, 10
QUICK_READINGS, QUICK_SEEDS_PER_READING = 24, 3
CHUNK = 50  # readings trained as one batch and cached together: a killed run loses at most one chunk


def reading_spec(spec, n_seeds: int):
    """The headline run's spec with its first ``n_seeds`` seeds, the walking-enabled outcome from
    the training body (as every sensitivity reading; executing 400 readings' commands would cost
    tens of minutes)."""
    import dataclasses

    seeds = tuple(spec.seeds[:n_seeds]) if len(spec.seeds) >= n_seeds else tuple(range(n_seeds))
    return dataclasses.replace(spec, seeds=seeds, execute_reach_for_ball=False)


def key_values(results) -> dict:
    """The numbers one reading contributes to the multiverse table beside its verdicts."""
    from ..views import as_results, plain

    res = as_results(results)
    far = res.distances_with_role("far")
    blocked = [float(res.at(d).exp2_blocked_reach_percent.mean) for d in far]
    before = [float(res.at(d).exp1_reach_percent.mean) for d in far]
    succ = [np.nan if v is None else float(v) for v in plain(res.exp2_walking_enabled.success_percent.mean)]
    border = plain(res.exp1.border_true_cm.mean)
    body = None if res.distance_anchor is None else res.distance_anchor.success_border_cm
    return {"exp1_border_true_cm": _round(border, 3), "body_border_cm": _round(body, 3),
            "border_offset_cm": _round(None if border is None or body is None else border - body, 3),
            "exp1_far_reach_percent": _round(float(np.mean(before)) if before else None, 2),
            "exp2_far_reach_percent": _round(float(np.mean(blocked)) if blocked else None, 2),
            "walking_enabled_success_percent": _round(float(np.nanmean(succ)) if np.isfinite(succ).any() else None, 2)}


def _round(x, nd):
    if x is None or not math.isfinite(float(x)):
        return None
    return round(float(x), nd)


def _reading_row(res) -> dict:
    from ..scorecard import verdicts

    v = verdicts(res)
    return {"verdicts": {c: v[c] for c in CLAIMS}, "values": key_values(res)}


def run(base_cfg: ReplicationConfig, spec, *, n_readings: int = READINGS, n_seeds: int = SEEDS_PER_READING,
        seed: int = SAMPLER_SEED, cache_dir=None, progress: bool = False, scheduler=None) -> dict:
    """Sample, run and summarise the multiverse (the content of ``multiverse.json``).

    Every reading is :func:`replication.study.readings.run_many`'s (cached per reading like any run);
    readings go in chunks of :data:`CHUNK`, so a run killed midway and started again reuses the
    finished ones.  The primary reading -- the defaults, measured exactly like every reading -- is
    the point of the distribution each claim's ``primary_verdict`` gives."""
    from ..readings import run_many

    decl = declaration()
    readings = sample(decl, n_readings, seed)
    cfgs, dropped = configs(base_cfg, readings)
    rspec = reading_spec(spec, n_seeds)
    todo = [i for i, c in enumerate(cfgs) if c is not None]
    if not todo:
        raise ConfigError(f"every one of the {n_readings} sampled readings was dropped by the stated rule "
                          f"({dropped[0]['reason']}): check the base configuration")
    rows: dict[int, dict] = {}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(todo), desc="multiverse readings", leave=False)
    for j in range(0, len(todo), CHUNK):
        part = todo[j:j + CHUNK]
        for i, res in zip(part, run_many([cfgs[i] for i in part], rspec, cache_dir=cache_dir,
                                         scheduler=scheduler)):
            rows[i] = _reading_row(res)
        if bar is not None:
            bar.update(len(part))
    if bar is not None:
        bar.close()
    errs = errata(decl)
    err_runs = run_many([base_cfg, *(override(base_cfg, **{e["field"]: e["value"]}) for e in errs)], rspec,
                        cache_dir=cache_dir, scheduler=scheduler)
    table = [{"reading": i, "choices": readings[i], **rows[i]} for i in sorted(rows)]
    defaults = _reading_row(err_runs[0])
    out = summarise(decl, table, primary=defaults["verdicts"])
    out.update({"sampler_seed": seed, "readings_requested": n_readings, "dropped": dropped,
                "seeds": list(rspec.seeds), "seeds_per_reading": len(rspec.seeds),
                "fast_training": bool(rspec.fast_training),
                "defaults_reading": defaults,
                "errata": [{**e, **_reading_row(r)} for e, r in zip(errs, err_runs[1:])],
                "table": table})
    return out


def csv_rows(mv: dict) -> list[dict]:
    """``multiverse.csv``: one row per reading -- its number, every sampled choice, every claim's
    verdict and the key values (column names carry their unit)."""
    rows = []
    for r in mv["table"]:
        rows.append({"reading": r["reading"], **{f: _csv_value(r["choices"][f]) for f in mv["sampled_fields"]},
                     **{f"verdict: {c}": r["verdicts"][c] for c in CLAIMS},
                     **{k: ("" if v is None else v) for k, v in r["values"].items()}})
    return rows


def _csv_value(v):
    return "none" if v is None else v  # as `--set FIELD=none` spells it
