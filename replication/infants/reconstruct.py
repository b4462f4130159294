"""Reconstructed infant data: a stated generative model, seeded, checksummed.

**Reconstructed — not the authors' data.**  No per-trial, per-distance or per-group numbers are
published.  These files exist so that every analysis in the book runs end to end and can be
rerun unchanged on the real data (same schema).  The model's parameters are chosen to satisfy the
*directions* of the published claims (``data/infants/claims.json``) with plain, round values; they
are not fitted or tuned to any figure, because there is none to fit.

Model (per trial)::

    logit P(reach) = a_g + b_g * (distance - boundary) / 10 cm + c_g * [trial_index > 0] + u_i,
    u_i ~ N(0, sigma^2)   (infant-level random effect)
"""

# Notes:
# with ``g`` the age group (Study 1) or walking group (Study 2), ``boundary`` the distance beyond
# which a seated infant cannot touch the ball even leaning (OPEN: 42 cm, between the design's 37 and
# 47 cm).  Contact = reached and distance <= boundary; leaning = reached and distance > 30 cm with
# probability ``p_lean``.
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ..core.io import atomic_write_text, sha256_file
from ..core.paper import INFANTS_PER_GROUP
from .data import DATA_DIR, RECONSTRUCTED_LABEL, reconstructed_path, unreachable_beyond_cm


@dataclass(frozen=True)
class GroupParams:
    intercept: float  # a_g: log-odds of reaching at the boundary, first trial
    slope: float  # b_g: change per 10 cm beyond the boundary
    later_trials: float  # c_g: change on repeated presentations


@dataclass(frozen=True)
class ReconstructionParams:
    seed: int = 20120901
    # OPEN: the seated infant's reachable border (leaning allowed), claims.json's
    boundary_cm: float = field(default_factory=unreachable_beyond_cm)
    distances_cm: tuple = (30.0, 37.0, 47.0, 60.0, 70.0)  # Study 1 design (Study 2 assumed equal)
    trials_per_distance: int = 3  # OPEN: unpublished
    infants_per_group: int = INFANTS_PER_GROUP  # paper §2
    infant_sd: float = 0.8  # OPEN: between-infant SD of the log-odds
    p_lean: float = 0.5
    study1: dict = field(default_factory=lambda: {
        # 9-month-olds: reach where they can touch (aligned), rarely beyond.
        "9m": GroupParams(intercept=0.0, slope=-2.0, later_trials=-0.5),
        # 12-month-olds: keep reaching to unreachable distances, no adjustment.
        "12m": GroupParams(intercept=2.0, slope=-0.5, later_trials=0.0),
    })
    study2: dict = field(default_factory=lambda: {
        # All 12-month-olds; most reach the first time; non-walkers reach less later.
        "non_walker": GroupParams(intercept=1.0, slope=-1.0, later_trials=-1.5),
        "walker_with_help": GroupParams(intercept=2.0, slope=-0.5, later_trials=0.0),
        "independent_walker": GroupParams(intercept=2.0, slope=-0.5, later_trials=0.0),
    })


SIMULATED = ("infant_id", "study", "age_group", "walking_group", "distance_cm", "trial_index",
             "reached", "contact", "leaned")


def _unsimulated_values(fields: list[dict]) -> list[str]:
    """The values written for the schema's columns the model does not simulate: each column's
    value-when-absent from the Table Schema (``excluded`` 0, ``coder_id`` 1), else empty."""
    return [f.get("x-default-when-absent", "") for f in fields if f["name"] not in SIMULATED]


def simulate_group(params: ReconstructionParams, g: GroupParams, n_infants: int, rng,
                   distances=None, trials: int | None = None):
    """Arrays (infant, distance, trial) of reached/contact/leaned for one group."""
    d = np.asarray(distances if distances is not None else params.distances_cm, float)
    T = trials or params.trials_per_distance
    u_i = params.infant_sd * rng.standard_normal(n_infants)
    later = (np.arange(T) > 0).astype(float)
    logit = (g.intercept + g.slope * (d[None, :, None] - params.boundary_cm) / 10.0
             + g.later_trials * later[None, None, :] + u_i[:, None, None])
    p = 1.0 / (1.0 + np.exp(-logit))
    reached = rng.random(p.shape) < p
    contact = reached & (d[None, :, None] <= params.boundary_cm)
    leaned = reached & (d[None, :, None] > 30.0) & (rng.random(p.shape) < params.p_lean)
    return reached, contact, leaned


def _rows(study, groups, params, rng):
    rows = []
    for gname, g in groups.items():
        r, c, l = simulate_group(params, g, params.infants_per_group, rng)
        for i in range(params.infants_per_group):
            iid = f"s{study}-{gname}-{i + 1:02d}"
            age = gname if study == 1 else "12m"
            walking = "unknown" if study == 1 else gname
            for j, dist in enumerate(params.distances_cm):
                for t in range(params.trials_per_distance):
                    rows.append((iid, study, age, walking, f"{dist:g}", t, int(r[i, j, t]),
                                 int(c[i, j, t]), int(l[i, j, t])))
    return rows


def render_csv(study: int, params: ReconstructionParams) -> str:
    """The reconstructed CSV text for one study (deterministic for given params)."""
    rng = np.random.default_rng([params.seed, study])
    groups = params.study1 if study == 1 else params.study2
    head = [f"# {RECONSTRUCTED_LABEL}. Study {study} of Grzyb et al. (reconstruction).",
            "# Generated by replication.infants.reconstruct from a stated generative model whose",
            "# parameters follow the published directions of effect, not any published number.",
            f"# seed={params.seed} boundary_cm={params.boundary_cm} trials_per_distance="
            f"{params.trials_per_distance} infant_sd={params.infant_sd}"]
    from .data import table_schema

    fields = table_schema()["fields"]
    names = [f["name"] for f in fields]
    assert tuple(names[:len(SIMULATED)]) == SIMULATED, "the Table Schema's column order changed"
    rest = _unsimulated_values(fields)
    lines = head + [",".join(names)]
    lines += [",".join([*map(str, row), *rest]) for row in _rows(study, groups, params, rng)]
    return "\n".join(lines) + "\n"


def write_reconstructed(params: ReconstructionParams | None = None, directory=None) -> dict:
    """Write both studies' files and SHA256SUMS; return {file name: sha256}."""
    params = params or ReconstructionParams()
    directory = directory or DATA_DIR
    sums = {}
    for study in (1, 2):
        path = reconstructed_path(study) if directory == DATA_DIR else \
            (directory / reconstructed_path(study).name)
        atomic_write_text(path, render_csv(study, params))
        sums[path.name] = sha256_file(path)
    atomic_write_text(directory / "SHA256SUMS",
                      "".join(f"{h}  {n}\n" for n, h in sorted(sums.items())))
    from .package import update_descriptor

    update_descriptor(directory, sums, params_dict(params))
    return sums


def params_dict(params: ReconstructionParams | None = None) -> dict:
    return asdict(params or ReconstructionParams())


def parameter_rows(params: ReconstructionParams | None = None) -> list[dict]:
    """The generating model's parameters per group, in words (one row a group)."""
    from .data import group_label

    p = params or ReconstructionParams()
    return [{"group": f"Study {study}, {group_label(g)}", "intercept a (log-odds at the border, first presentation)":
             gp.intercept, "slope b (log-odds per 10 cm beyond the border)": gp.slope,
             "later presentations c (log-odds)": gp.later_trials}
            for study, groups in ((1, p.study1), (2, p.study2)) for g, gp in groups.items()]


def generating_probabilities(params: ReconstructionParams | None = None) -> list[dict]:
    """The reconstruction's reach probabilities per group and distance (first and later trials),
    at the typical infant (u = 0), in percent, beside the log-odds they come from."""
    from .data import group_label

    p = params or ReconstructionParams()
    rows = []
    for study, groups in ((1, p.study1), (2, p.study2)):
        for g, gp in groups.items():
            row = {"group": f"Study {study}, {group_label(g)}"}
            for d in p.distances_cm:
                lo = gp.intercept + gp.slope * (d - p.boundary_cm) / 10
                row[f"{d:g} cm: log-odds"] = round(lo, 2)
                row[f"{d:g} cm: first (%)"] = round(100 * float(1 / (1 + np.exp(-lo))), 1)
                row[f"{d:g} cm: later (%)"] = round(100 * float(1 / (1 + np.exp(-(lo + gp.later_trials)))), 1)
            rows.append(row)
    return rows
