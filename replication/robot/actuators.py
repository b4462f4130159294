"""Where NAO's actuator caps bind during a reach, and what they do to it.

Every motor of the simulated NAO is capped at its joint's published torque limit
(``body.ACTUATORS``) and commanded at ``body.COMMAND_SPEED_RAD_S`` at most.  :func:`reach_under_caps`
executes one fixed-base dynamic reach step by step and records, per arm joint, how long its applied
torque sat at the cap; how long the palm took to settle (the last time it was farther than
:data:`SETTLED_CM` from where it ended); and the final hand error.  :func:`cap_effects` does that
for a few balls with the published caps and with every cap raised tenfold (a counterfactual robot,
``World(effort_scale=10)``), so the chapter can say what the caps cost.  Nothing here is random.
"""
from __future__ import annotations

import numpy as np

from . import body
from .reach import REACH_SECONDS, solve_ik
from .sim import TIME_STEP, World

#: The balls (cm ahead of the shoulder, on the ball line) of the caps' check.
CAP_CHECK_DISTANCES_CM = (13.0, 17.0, 21.0, 23.0, 26.0)
#: The palm has reached when it stays within this (cm) of its final point.
SETTLED_CM = 0.01
#: The counterfactual robot's torque caps, as a multiple of the published ones.
RAISED_CAPS = 10.0


def reach_under_caps(distance_cm: float, effort_scale: float = 1.0, side: str = "L",
                     ball_below_cm: float | None = None) -> dict:
    """One dynamic reach on the fixed base for a ball ``distance_cm`` ahead of the shoulder, the
    motors' torque caps ``effort_scale`` times the published ones.  Returns, per arm joint, the
    seconds at its cap and the largest applied torque (N m); the palm's settling time (s); the
    final hand error (cm)."""
    names = [f"{side}{j}" for j in body.ARM_JOINTS]
    n_steps = int(round(REACH_SECONDS / TIME_STEP))
    with World(fixed_base=True, effort_scale=effort_scale, ball_below_cm=ball_below_cm) as w:
        w.set_joints({**body.rest_arm_angles("L"), **body.rest_arm_angles("R")})
        w.place_ball(distance_cm / 100)
        w.set_joints(solve_ik(w, w.ball.position, side), reset=False)
        idx = [w.joint[n][0] for n in names]
        caps = np.array([effort_scale * body.actuator(n)[0] for n in names])
        torque = np.zeros((n_steps, len(names)))
        palm = np.zeros((n_steps, 3))
        for k in range(n_steps):
            w.step()
            states = w.p.getJointStates(w.robot, idx, physicsClientId=w.cid)
            torque[k] = [abs(s[3]) for s in states]
            palm[k] = w.link_position(f"{side}Palm")
        ball = w.ball.position
    at_cap = torque >= caps * (1 - 1e-6)
    away = np.linalg.norm(palm - palm[-1], axis=1) > SETTLED_CM / 100
    settle = (int(np.nonzero(away)[0][-1]) + 1) * TIME_STEP if away.any() else 0.0
    return {"distance_cm": float(distance_cm), "effort_scale": float(effort_scale),
            "seconds_at_cap": {n: float(at_cap[:, i].sum() * TIME_STEP) for i, n in enumerate(names)},
            "max_torque_nm": {n: float(torque[:, i].max()) for i, n in enumerate(names)},
            "settling_s": float(settle),
            "hand_error_cm": 100 * float(np.linalg.norm(palm[-1] - ball))}


def cap_effects(distances_cm=CAP_CHECK_DISTANCES_CM, ball_below_cm: float | None = None) -> list[dict]:
    """One row per ball: which arm joints sit at their torque cap and for how long (published
    caps), the palm's settling time and final error with the published caps and with the caps
    raised :data:`RAISED_CAPS` times."""
    rows = []
    for d in distances_cm:
        real = reach_under_caps(d, ball_below_cm=ball_below_cm)
        raised = reach_under_caps(d, RAISED_CAPS, ball_below_cm=ball_below_cm)
        binding = [n for n, s in real["seconds_at_cap"].items() if s > 0]
        rows.append({"distance_cm": float(d),
                     "joints_at_cap": ", ".join(f"{n[1:]} {1000 * real['seconds_at_cap'][n]:.0f} ms"
                                                for n in binding) or "none",
                     "settling_s": real["settling_s"], "settling_raised_s": raised["settling_s"],
                     "hand_error_cm": real["hand_error_cm"], "hand_error_raised_cm": raised["hand_error_cm"],
                     "max_torque_raised_nm": max(raised["max_torque_nm"].values())})
    return rows


def cached_cap_effects(cache_dir=None, *, ball_below_cm: float) -> list[dict]:
    """:func:`cap_effects` at :data:`CAP_CHECK_DISTANCES_CM` and the run's ball height, cached on disk."""
    from ..core.cache import cached_json

    below = float(ball_below_cm)
    return cached_json("actuator-caps", [list(CAP_CHECK_DISTANCES_CM), RAISED_CAPS, SETTLED_CM, below],
                       lambda: cap_effects(ball_below_cm=below), cache_dir)
