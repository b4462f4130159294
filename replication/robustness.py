"""Robustness of every verdict: the whole pipeline over a declared factorial design of open choices.

The sensitivity analysis (:mod:`replication.sensitivity`) changes one choice at a time; a verdict
can still hang on a combination.  Here the choices that the one-at-a-time sweep and the issue
tracker found to move Experiment 2's verdicts are crossed in a full two-level factorial
(:data:`FACTORS`, 2^6 = 64 readings), each reading measured exactly like the base run (same body,
same protocol, same rules) with :data:`DESIGN_SEEDS` seeds -- except that the walking-enabled
outcome is the training body's prediction, not executed in PyBullet (``RunSpec.execute_walking``:
executing every reading's commands would cost minutes; every executed run reports how far the
two agree, ``exp2_walking_enabled.agreement``).  For every claim the design reports

* ``share_same_verdict``: the share of readings whose verdict equals the headline verdict;
* ``flip_share[field]``: over the 32 pairs of readings that differ in that one field only, the
  share whose verdicts differ -- a full factorial has such pairs for every field;
* ``flipped_by``: the fields with a non-zero flip share, largest first.

The design is declared here, before it is run; :func:`outside_design` lists the one-at-a-time
choices that moved a verdict but are not factors, so a reader sees what the design leaves out.
"""
from __future__ import annotations

import itertools

from .views import RobustnessDesign, SensitivityTable, as_design, as_table

#: (dotted config field, alternative level, why it is a factor).  The default level is the
#: configuration's own value; every reading sets each field to its default or its alternative.
FACTORS = (
    ("protocol.distance_anchor", "printed", "the paper's design on this body vs its printed distances"),
    ("training.exp2_distance_high_cm", 60.0, "Exp. 2 room: what 3 steps reach vs a wider room"),
    ("training.exp2_restart_reach_schedule", False, "Exp. 2 restarts the reach schedules or continues them"),
    ("training.exp2_reach_from_exp1", False, "Exp. 2 from Exp. 1's weights or fresh ones"),
    ("protocol.success_tolerance_cm", 0.75, "what counts as within reach (the steps a ball needs)"),
    ("body.estimate_calibration", 0.03, "a +3 % camera bias moves a ball across an input-unit edge"),
)
DESIGN_SEEDS = 10  # seeds per reading (the headline run has 20)
QUICK_DESIGN_SEEDS = 3


def design(factors=FACTORS) -> list[dict]:
    """Every reading of the full factorial: ``{field: value}`` for the fields at their alternative
    (the all-defaults reading is ``{}``), in a fixed order (the first factor varies slowest)."""
    out = []
    for levels in itertools.product((0, 1), repeat=len(factors)):
        out.append({f: alt for (f, alt, _why), lev in zip(factors, levels) if lev})
    return out


def _levels(reading: dict, factors) -> tuple:
    return tuple(int(f in reading) for f, _alt, _why in factors)


def summarise(readings: list[dict], verdicts: list[dict], headline: dict, factors=FACTORS) -> dict:
    """Per claim: share of readings with the headline verdict, flip share per factor, flipped_by.

    ``readings`` are the design's override dicts, ``verdicts`` each reading's ``{claim: verdict}``,
    ``headline`` the verdicts of the headline run.
    """
    by_levels = {_levels(r, factors): v for r, v in zip(readings, verdicts)}
    if len(by_levels) != 2 ** len(factors):
        raise ValueError(f"summarise needs the full factorial ({2 ** len(factors)} readings), got "
                         f"{len(by_levels)} distinct ones")
    out = {}
    for claim, base in headline.items():
        same = [v[claim] == base for v in verdicts]
        flip = {}
        for i, (field, _alt, _why) in enumerate(factors):
            pairs = [(lv, lv[:i] + (1,) + lv[i + 1:]) for lv in by_levels if lv[i] == 0]
            flip[field] = sum(by_levels[a][claim] != by_levels[b][claim] for a, b in pairs) / len(pairs)
        out[claim] = {"share_same_verdict": sum(same) / len(same), "readings": len(same),
                      "flipped_by": [f for f, s in sorted(flip.items(), key=lambda kv: -kv[1]) if s > 0],
                      "flip_share": flip, "headline_verdict": base,
                      "verdicts_seen": sorted({v[claim] for v in verdicts})}
    return out


def robustness(base_cfg, spec, headline: dict, *, cache_dir=None, progress: bool = False,
               scheduler=None, factors=FACTORS) -> dict:
    """Run the design (batched, or on a dask cluster with ``scheduler``) and summarise it.

    ``spec`` is the headline run's :class:`~replication.experiments.RunSpec`; the design uses its
    first :data:`DESIGN_SEEDS` seeds (:data:`QUICK_DESIGN_SEEDS` in quick mode)."""
    import dataclasses

    from .config import override
    from .readings import run_many
    from .scorecard import robot_rows

    n = QUICK_DESIGN_SEEDS if spec.fast_training else DESIGN_SEEDS
    dspec = dataclasses.replace(spec, seeds=tuple(spec.seeds[:n]) if len(spec.seeds) >= n
                                else tuple(range(n)), execute_walking=False)
    readings = design(factors)
    runs = run_many([override(base_cfg, **r) for r in readings], dspec, cache_dir=cache_dir,
                    progress=progress, scheduler=scheduler)
    verdicts = [{row["id"]: row["verdict"] for row in robot_rows(res)} for res in runs]
    return {"factors": [{"field": f, "default": _default(base_cfg, f), "alternative": alt, "why": why}
                        for f, alt, why in factors],
            "seeds": list(dspec.seeds), "readings": [{"overrides": r, "verdicts": v}
                                                     for r, v in zip(readings, verdicts)],
            "claims": summarise(readings, verdicts, headline, factors)}


def _default(cfg, dotted: str):
    section, name = dotted.split(".", 1)
    return getattr(getattr(cfg, section), name)


def outside_design(sensitivity_table: SensitivityTable | dict, factors=FACTORS) -> list[dict]:
    """One-at-a-time readings that moved a verdict but change no factor of the design."""
    fields = {f for f, _alt, _why in factors}
    t = as_table(sensitivity_table)
    out = []
    for r in t.changes:
        moved = t.moved(r)
        if moved and not set(r.overrides) & fields:
            out.append({"choice": r.choice, "value": r.value, "claims moved": moved})
    return out


def robustness_entry(summary: RobustnessDesign | dict, claim: str) -> dict | None:
    """The ``robustness`` object of a scorecard row (``None`` for claims the design does not judge)."""
    design = as_design(summary)
    s = design.claims.get(claim)
    if s is None:
        return None
    return {"share_same_verdict": s.share_same_verdict, "readings": s.readings,
            "flipped_by": list(s.flipped_by), "flip_share": dict(s.flip_share),
            "seeds_per_reading": len(design.seeds)}
