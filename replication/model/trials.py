"""Trial sources: what the body contributes to a training episode.

The model never sees the body directly.  A trial source answers, vectorised over any shape, the
questions a training step asks of it, each from uniforms the caller drew from its own seeded
Generator (so a source holds no random state):

* ``estimate(d, u)``: the familiar-size depth estimate (cm) of a ball at true distance ``d``;
* ``hand_reach(target, u)``: where (cm, horizontally from the shoulder) the palm ends when the
  reaching skill is commanded to ``target``; targets past the arm's reach end at its border;
* ``walk(n_steps)``: how far (cm) ``n_steps`` of walking carry the robot;
* ``reach_border_cm`` and ``step_length_cm``: used to count the steps a distance needs.

:class:`AnalyticBody` is the fast stand-in (a reach limit, a step length, Gaussian estimate
noise).  :class:`RobotTrialSource` replays what the simulated NAO measured
(:mod:`replication.robot.trials`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtri

from ..config import BodyStandIn


def _normal(u: np.ndarray) -> np.ndarray:
    # Inverse-CDF normals from uniforms; the open interval keeps ndtri finite.
    return ndtri(np.clip(u, 1e-12, 1 - 1e-12))


@dataclass(frozen=True)
class AnalyticBody:
    """A documented analytic stand-in for the robot (no simulator)."""

    body: BodyStandIn
    label: str = "analytic stand-in"

    @property
    def reach_border_cm(self) -> float:
        return self.body.arm_reach_cm

    @property
    def step_length_cm(self) -> float:
        return self.body.step_length_cm

    def estimate(self, d, u):
        return np.asarray(d) * (1.0 + self.body.estimate_rel_bias
                                + self.body.estimate_rel_sd * _normal(np.asarray(u)))

    def hand_reach(self, target, u):
        return np.minimum(target, self.body.arm_reach_cm) + self.body.hand_error_sd_cm * _normal(np.asarray(u))

    def walk(self, n_steps):
        return np.asarray(n_steps) * self.body.step_length_cm

    def describe(self) -> dict:
        return {"source": self.label, **self.body.__dict__}


@dataclass(frozen=True)
class RobotTrialSource:
    """Replays the simulated NAO's measured trials.

    ``true_cm``/``estimate_cm`` are the robot's depth-estimation trials; an estimate for a new
    distance takes the relative error of one of the ``window`` recorded trials nearest in
    distance (chosen by ``u``).  Reaching ends at ``min(target, reach_border_cm)`` plus one of the
    recorded residual hand errors of successful reaches; walking moves ``step_length_cm`` a step,
    the mean step the simulated gait achieved.
    """

    true_cm: np.ndarray
    estimate_cm: np.ndarray
    hand_residual_cm: np.ndarray
    reach_border_cm: float
    step_length_cm: float
    window: int = 8
    label: str = "simulated NAO trials"

    def __post_init__(self):
        order = np.argsort(self.true_cm, kind="stable")
        object.__setattr__(self, "true_cm", np.asarray(self.true_cm, float)[order])
        object.__setattr__(self, "estimate_cm", np.asarray(self.estimate_cm, float)[order])
        if len(self.true_cm) < self.window:
            raise ValueError(f"RobotTrialSource needs at least window={self.window} trials, "
                             f"got {len(self.true_cm)}")
        if len(self.hand_residual_cm) == 0:
            raise ValueError("RobotTrialSource needs at least one successful reach's residual")

    def estimate(self, d, u):
        d = np.asarray(d, float)
        n = len(self.true_cm)
        p = np.searchsorted(self.true_cm, d)
        start = np.clip(p - self.window // 2, 0, n - self.window)
        j = start + np.minimum((np.asarray(u) * self.window).astype(np.int64), self.window - 1)
        return d * (self.estimate_cm[j] / self.true_cm[j])

    def hand_reach(self, target, u):
        res = np.asarray(self.hand_residual_cm, float)
        j = np.minimum((np.asarray(u) * len(res)).astype(np.int64), len(res) - 1)
        return np.minimum(target, self.reach_border_cm) + res[j]

    def walk(self, n_steps):
        return np.asarray(n_steps) * self.step_length_cm

    def describe(self) -> dict:
        rel = self.estimate_cm / self.true_cm - 1
        return {"source": self.label, "n_trials": int(len(self.true_cm)),
                "reach_border_cm": float(self.reach_border_cm),
                "step_length_cm": float(self.step_length_cm),
                "estimate_rel_bias": float(rel.mean()), "estimate_rel_sd": float(rel.std()),
                "hand_residual_sd_cm": float(np.std(self.hand_residual_cm))}


def steps_needed(d, source) -> np.ndarray:
    """The fewest whole steps after which a ball at ``d`` cm lies within the reach border."""
    gap = np.asarray(d, float) - source.reach_border_cm
    return np.maximum(0, np.ceil(gap / source.step_length_cm - 1e-9)).astype(np.int64)
