"""Facts several chapters' prose names: the paper's printed design (its test distances, border,
trials and noise, from :mod:`replication.core.roles` and the config's paper defaults) as this run
uses them, formatted once."""
from __future__ import annotations

from ...core.roles import PAPER_BORDER_CM, PAPER_DISTANCES_CM, distance_roles


def _minus(x: float) -> str:
    return f"{x:+g}".replace("-", "−") if x else "0"


def design_facts(cfg) -> dict:
    """``paper_d`` ("13, 15, 21, 23 and 26"), ``paper_near`` / ``paper_far`` ("13 and 15" / "23 and 26", by the roles of
    :func:`replication.core.roles.distance_roles`, as a run's distances get theirs),
    ``paper_border``, ``paper_offsets`` ("−8/−6/0/+2/+5", from the border), ``tol`` (the success
    tolerance, cm), ``noise`` (%), ``trials_per_distance``, ``reach_steps`` (Exp. 1's length)
    and ``step_counts`` ("0–3", the walk net's actions)."""
    d = [f"{x:g}" for x in PAPER_DISTANCES_CM]
    roles = distance_roles(PAPER_DISTANCES_CM)  # the one rule that gives a distance its role
    near = [f"{x:g}" for x, r in zip(PAPER_DISTANCES_CM, roles) if r == "near"]
    far = [f"{x:g}" for x, r in zip(PAPER_DISTANCES_CM, roles) if r == "far"]
    return {"paper_d": ", ".join(d[:-1]) + " and " + d[-1],
            "paper_near": " and ".join(near), "paper_far": " and ".join(far),
            "paper_border": f"{PAPER_BORDER_CM:g}",
            "paper_offsets": "/".join(_minus(x - PAPER_BORDER_CM) for x in PAPER_DISTANCES_CM),
            "tol_cm": f"{cfg.protocol.success_tolerance_cm:g}",
            "noise_pct": f"{100 * cfg.protocol.noise_fraction:g}",
            "trials_per_distance": cfg.protocol.trials_per_distance,
            "reach_steps": f"{cfg.training.reach_steps:,}",
            "step_counts": f"0–{cfg.walk.n_actions - 1}"}
