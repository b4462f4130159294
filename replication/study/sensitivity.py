"""Sensitivity: the whole pipeline rerun with one open choice changed at a time.

Every row is measured exactly like the base row: the same seeds, the same simulated body (its
walk-then-reach measurements for the row's step length, from which the walking-enabled outcome
is read), and the same verdict rules (:mod:`replication.study.scorecard`).  The functions read a
run through the typed results view and a table through its view (:mod:`replication.study.views`); they
accept the views or the dictionaries.
"""
from __future__ import annotations

from ..core.paper import INPUT_RANGE_CM, INPUT_UNITS, REACH_ACTION_CM, REACH_ACTIONS, TRAINING_STEPS, WALKING_REACH_ERROR_CM
from .scorecard import CLAIMS, verdicts
from .views import Results, SensitivityTable, as_results, as_table, plain


def claim_labels(tolerance_cm: float = WALKING_REACH_ERROR_CM) -> dict:
    """Claim id -> short label, the walking-enabled claim's under the run's success tolerance
    (``protocol.success_tolerance_cm``, cm; default the paper's)."""
    return {"border": "border at the body's reach", "exp1_pattern": "Exp. 1 near/far",
            "exp2_became_reachable": "far became reachable",
            "exp2_near_space_kept": "near space kept",
            "exp2_walking_enabled": f"walk+reach < {tolerance_cm:g} cm",
            "training_length": f"needs ~{TRAINING_STEPS / 1000:g}k steps"}


#: The short labels under the paper's success tolerance (a run's: :func:`claim_labels`).
CLAIM_LABELS = claim_labels()
assert set(CLAIM_LABELS) <= set(CLAIMS)

#: The input coding whose units are as wide as the reach outputs (the paper's units from its
#: nearest distance, each one reach action wide), and the joint sweep's name for it.
ACTION_WIDE_UNITS_HIGH_CM = INPUT_RANGE_CM[0] + INPUT_UNITS * REACH_ACTION_CM
ACTION_WIDE_UNITS = f"input units {REACH_ACTION_CM:g} cm ({INPUT_RANGE_CM[0]:g}-{ACTION_WIDE_UNITS_HIGH_CM:g} cm)"


#: Sweeps that change several fields together, each with its reason (the one-field sweeps come
#: from the plausible values declared in the config, :func:`replication.core.config.open_choices`).
JOINT_SWEEPS = [
    ("hidden units H (both nets)", "one layer size for both networks",
     [{"reach.hidden_units": h, "walk.hidden_units": h} for h in (5, 50)]),
    ("temperature floor (both nets)", "both networks equally greedy at the end",
     [{"reach.temperature_floor_fraction": f, "walk.temperature_floor_fraction": f} for f in (0.02, 0.1)]),
    (ACTION_WIDE_UNITS, f"Eq. 1's {INPUT_UNITS} inputs at the {REACH_ACTION_CM:g} cm of the {REACH_ACTIONS} reach outputs",
     [{"coding.high_cm": ACTION_WIDE_UNITS_HIGH_CM, "training.distance_high_cm": ACTION_WIDE_UNITS_HIGH_CM}]),
    ("walk.learning_rate_decay_steps", "beyond the paper's 200: the walk net's rate as the reach net's",
     [{"walk.learning_rate_decay_steps": 50_000}]),
]


def default_sweeps() -> list[tuple[str, list[dict]]]:
    """(choice, [overrides, ...]) for every open choice the sensitivity analysis sweeps.

    One row per declared plausible value of every OPEN field other than its default (declared in
    :mod:`replication.core.config` before any sweep is run), then :data:`JOINT_SWEEPS`.  Each
    overrides dict maps dotted config fields to values and is one rerun of the pipeline.
    """
    from ..core.config import open_choices

    out = []
    for c in open_choices():
        alt = [v for v in c["plausible"] if v != c["default"]]
        if alt:
            out.append((c["field"], [{c["field"]: v} for v in alt]))
    out += [(label, ovs) for label, _why, ovs in JOINT_SWEEPS]
    return out


def _describe(overrides: dict) -> str:
    if len(overrides) == 1:
        return str(next(iter(overrides.values())))
    vals = {str(v) for v in overrides.values()}
    keys = {k.split(".", 1)[1] for k in overrides}
    if len(vals) == 1 and len(keys) == 1:  # the same field of both networks
        return next(iter(vals))
    return ", ".join(f"{k}={v}" for k, v in overrides.items())


def headline(results: Results | dict) -> dict:
    """The numbers a readings table shows for one run (the fields of
    :class:`replication.study.views.SensitivityRow` after its choice, value, overrides and verdicts)."""
    res = as_results(results)
    blocked = plain(res.exp2_walking_blocked.reach_percent.mean)
    w = res.exp2_walking_enabled
    return {"exp1_border_true_cm": plain(res.exp1.border_true_cm.mean),
            "exp2_reach_percent": dict(zip(map(lambda x: f"{x:g}", res.distances_cm), blocked)),
            "walking_enabled_success_percent": plain(w.success_percent.mean),
            "walking_enabled_success_le_percent": plain(w.success_le_tolerance_percent.mean),
            "walking_enabled_error_cm": plain(w.reach_error_cm.mean),
            "steps_correct_percent": plain(w.steps_correct_percent.mean),
            "exp1_reach_percent": plain(res.exp1.reach_percent.mean)}


def sensitivity(base_cfg, spec, sweeps=None, cache_dir=None, progress: bool = False,
                scheduler=None) -> dict:
    """Verdicts and headline numbers for the defaults and for each swept choice (all readings
    computed together by :func:`replication.study.readings.run_many`: batched training, or a dask
    cluster with ``scheduler``)."""
    import dataclasses

    from ..core.config import override
    from .readings import run_many

    sweeps = default_sweeps() if sweeps is None else sweeps
    items = [("defaults", {})] + [(lab, ov) for lab, ovs in sweeps for ov in ovs]
    # Every row, the defaults' too, takes the presentations' reach for the ball from the training
    # body, as the multiverse does (no verdict reads it; executing it costs PyBullet time).
    swept = dataclasses.replace(spec, execute_reach_for_ball=False)
    runs = run_many([override(base_cfg, **ov) for _lab, ov in items], swept, cache_dir=cache_dir,
                    progress=progress, scheduler=scheduler)
    rows = [{"choice": label, "value": "-" if not ov else _describe(ov), "overrides": ov,
             "verdicts": verdicts(res), **headline(res)} for (label, ov), res in zip(items, runs)]
    labels = claim_labels(base_cfg.protocol.success_tolerance_cm)
    return {"claims": list(labels), "claim_labels": labels, "rows": rows}


def moved_verdicts(table: SensitivityTable | dict) -> dict:
    """{claim id: [(choice, value, verdict), ...]} -- the rows whose verdict differs from the defaults'."""
    t = as_table(table)
    return {c: [(r.choice, r.value, r.verdicts[c]) for r in t.changes if t.moved(r, [c])] for c in t.claims}


def variant_row(results: Results | dict) -> dict:
    """Headline numbers of one run, for the model chapter's tables (borders as true distances)."""
    res = as_results(results)
    tr = res.training
    return {"Exp. 1 border (cm)": plain(res.exp1.border_true_cm.mean),
            "Exp. 1 final reward": plain(tr.exp1_reward.mean[-1]),
            "Exp. 2 border (cm)": plain(res.exp2_walking_blocked.border_true_cm.mean),
            "walk hit rate, end of Exp. 2": plain(tr.exp2_walk_hit.mean[-1])}


WALK_LEARNS_HIT_RATE = 0.5  # chance is one in four (4 walk actions)


def walk_net_learns(results: Results | dict) -> bool:
    """The walking network learns if, at the end of Exp. 2's training, it picks the number of steps
    the distance needs on more than half of the training trials (chance: one in four)."""
    return bool(as_results(results).training.exp2_walk_hit.mean[-1] > WALK_LEARNS_HIT_RATE)


EXP2_READINGS = ("defaults", "body.estimate_calibration", "training.exp2_reach_input", "walk.reward_reading",
                 "training.exp2_distance_high_cm", "training.exp2_reach_from_exp1",
                 "training.exp2_restart_reach_schedule", "training.walk_reward",
                 "temperature floor (both nets)", "walk.learning_rate_decay_steps", "walk.hidden_units",
                 ACTION_WIDE_UNITS)


#: The verdict columns of :func:`readings_table`: (column, claim id).
READINGS_VERDICTS = (("became reachable", "exp2_became_reachable"), ("near space kept", "exp2_near_space_kept"),
                     ("walking enabled", "exp2_walking_enabled"))


def _mean(values, decimals: int) -> float:
    return round(float(sum(values) / len(values)), decimals)


def readings_table(table: SensitivityTable | dict, *, tolerance_cm: float, choices=EXP2_READINGS,
                   label=lambda c, v: f"{c}: {v}"):
    """The Exp. 2 readings table: one row per reading, measured exactly like the defaults;
    ``tolerance_cm`` is the success tolerance the rows were measured under (the base config's
    ``protocol.success_tolerance_cm``: the headers name it); ``label(choice, value)`` names a
    reading (default: as the sensitivity rows store it)."""
    import pandas as pd

    rows = []
    for r in as_table(table).rows:
        if r.choice not in choices:
            continue
        rows.append({"reading": r.choice if r.is_defaults else label(r.choice, r.value),
                     **{f"blocked {d} cm (%)": round(v, 1) for d, v in r.exp2_reach_percent.items()},
                     f"enabled success < {tolerance_cm:g} cm (% mean)": _mean(r.walking_enabled_success_percent, 1),
                     f"enabled success <= {tolerance_cm:g} cm (% mean)": _mean(r.walking_enabled_success_le_percent, 1),
                     "mean error (cm)": _mean(r.walking_enabled_error_cm, 2),
                     "steps correct (% mean)": _mean(r.steps_correct_percent, 1),
                     **{column: r.verdicts[claim] for column, claim in READINGS_VERDICTS}})
    return pd.DataFrame(rows)


def _count(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def summary_sentence(table: SensitivityTable | dict, claims=None) -> str:
    """One computed sentence on the sensitivity runs ``table`` (the rows :func:`sensitivity`
    returns), for the pages that point to the full presentation instead of repeating it: how many
    one-at-a-time changes were rerun, how many move a verdict of ``claims`` (default: every claim),
    and which of those claims no change moves. Worded by value (no "0 of ...")."""
    t = as_table(table)
    claims = list(t.claims if claims is None else claims)
    labels = CLAIM_LABELS if t.claim_labels is None else t.claim_labels
    moved = moved_verdicts(t)
    changes = t.changes
    movers = [r for r in changes if t.moved(r, claims)]
    steady = [labels.get(c, c) for c in claims if not moved[c]]
    head = f"Of {_count(len(changes), 'one-at-a-time change', 'one-at-a-time changes')} of an open choice, "
    if not movers:
        head += "none moves a verdict" + ("" if claims == list(t.claims) else " of these claims")
    elif len(movers) == len(changes):
        head += "every one moves at least one verdict"
    else:
        head += f"{len(movers)} move{'s' if len(movers) == 1 else ''} at least one verdict"
    if movers and steady:
        head += "; " + (steady[0] if len(steady) == 1 else ", ".join(steady[:-1]) + " and " + steady[-1]) + \
                (" holds" if len(steady) == 1 else " hold") + " under every change"
    elif movers:
        head += "; no claim holds under every change"
    return head


def border_range_sentence(table: SensitivityTable | dict) -> str:
    """The Exp. 1 border (true distance, rounded to 0.1 cm as in the full sensitivity table) over the
    sensitivity runs: its range and the defaults' value, as one sentence; runs whose network found
    no border (a short or failed training) are counted, not read as a distance."""
    rows = as_table(table).rows
    b = [None if r.exp1_border_true_cm is None else round(float(r.exp1_border_true_cm), 1) for r in rows]
    found = [x for x in b if x is not None]
    none = "" if len(found) == len(b) else f" (no border in {len(b) - len(found)} of {len(b)} runs)"
    if not found:
        return f"the Exp. 1 border (true distance) is found in none of the {len(b)} runs"
    defaults = "none found" if b[0] is None else f"{b[0]:.1f} cm"
    if min(found) == max(found):
        if none:
            return f"the Exp. 1 border (true distance) is {found[0]:.1f} cm wherever found{none}"
        return f"the Exp. 1 border (true distance) is {b[0]:.1f} cm under every choice"
    return (f"the Exp. 1 border (true distance) ranges from {min(found):.1f} to {max(found):.1f} cm over the "
            f"choices (defaults: {defaults}){none}")
