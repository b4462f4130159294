"""Bodies: what the robot contributes to a training episode or a test trial.

:class:`AnalyticBody` is the fast, documented stand-in (a reach limit, a step length, Gaussian
noise).  :class:`MeasuredBody` answers from measurements of the simulated NAO
(:mod:`replication.robot.command_outcomes`): the palm for every reach command the network can
issue and the advance for every step count, so that training rewards what the simulated robot
would get ("one body").
"""

# Notes:
# The model never sees the body directly.  A body answers, vectorised over any shape, the questions
# a training step asks of it, each from uniforms the caller drew from its own seeded Generator (so
# a body holds no random state):
#
# * ``estimate(d, u)``: the familiar-size depth estimate (cm) of a ball at true distance ``d``;
# * ``reach_error(target, d, u, n_steps=0, lateral_cm=0)``: the hand error (cm, palm point to ball
#   centre) when the robot has walked ``n_steps`` towards a ball ``d`` cm ahead of its starting
#   shoulder and ``lateral_cm`` to the side, and the reaching skill is then commanded to ``target``
#   cm ahead at the ball's lateral offset -- including targets far past the arm's border, which the
#   arm executes as it executes them;
# * ``walk(n_steps)``: how far (cm) ``n_steps`` of walking carry the robot;
# * ``best_error(d, n_steps, lateral_cm=0)``: the smallest hand error any reach command achieves;
#   a ball needs the fewest steps after which it is below the success tolerance (:func:`steps_needed`).
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import ndtri

from ..core.config import BodyStandIn


def _normal(u: np.ndarray) -> np.ndarray:
    # Inverse-CDF normals from uniforms; the open interval keeps ndtri finite.
    return ndtri(np.clip(u, 1e-12, 1 - 1e-12))


@dataclass(frozen=True)
class AnalyticBody:
    """A documented analytic stand-in for the robot (no simulator)."""

    body: BodyStandIn
    success_tolerance_cm: float = 1.0
    n_steps_max: int = 3
    label: str = "analytic stand-in"

    @property
    def reach_border_cm(self) -> float:
        return self.body.arm_reach_cm

    @property
    def success_border_cm(self) -> float:
        return self.body.arm_reach_cm + self.success_tolerance_cm

    @property
    def estimate_ratio(self) -> float:
        return 1.0 + self.body.estimate_rel_bias

    def estimate(self, d, u):
        return np.asarray(d) * (1.0 + self.body.estimate_rel_bias
                                + self.body.estimate_rel_sd * _normal(np.asarray(u)))

    def reach_error(self, target, d, u, n_steps=0, lateral_cm=0.0):
        """The analytic arm reaches along the line through the ball wherever it stands sideways:
        ``lateral_cm`` does not change the error."""
        palm = np.minimum(target, self.body.arm_reach_cm) + self.body.hand_error_sd_cm * _normal(np.asarray(u))
        return np.abs(palm - (np.asarray(d) - self.walk(n_steps)))

    def best_error(self, d, n_steps=0, lateral_cm=0.0):
        return np.maximum(0.0, np.asarray(d) - self.walk(n_steps) - self.body.arm_reach_cm)

    def walk(self, n_steps):
        return np.asarray(n_steps) * self.body.step_length_cm

    def describe(self) -> dict:
        return {"source": self.label, "reach_border_cm": self.reach_border_cm,
                "success_border_cm": self.success_border_cm,
                "step_advance_cm": self.walk(np.arange(self.n_steps_max + 1)).tolist(),
                "estimate_rel_bias": self.body.estimate_rel_bias,
                "estimate_rel_sd": self.body.estimate_rel_sd,
                "hand_error_sd_cm": self.body.hand_error_sd_cm, "n_estimation_trials": None}


@dataclass(frozen=True)
class MeasuredBody:
    """The simulated NAO, as measured.

    ``true_cm``/``estimate_cm`` are the robot's depth-estimation trials; an estimate for a new
    distance takes the relative error of one of the ``window`` recorded trials nearest in distance
    (chosen by ``u``).  ``palm_cm[n, k]`` is the measured palm point (cm, relative to the shoulder
    before walking) after walking ``n`` steps and then reaching for ``targets_cm[k]``; the hand
    error for a ball ``d`` cm ahead and ``below_cm`` below that shoulder is the distance between
    them (deterministic: the simulator has no motor noise).  ``advance_cm[n]`` is the measured
    advance of ``n`` steps.  Reach commands between measured targets are interpolated; commands
    outside them are refused.

    Lateral axis: ``palm_cm`` may be (n_steps, K, L, 3), measured for balls at the lateral offsets
    ``lateral_cm`` (L increasing values, cm to the side; default the single offset 0, and a
    (n_steps, K, 3) table means L = 1).  A command for a ball at (d, y) targets the point
    ``targets_cm[k]`` ahead at the ball's own offset y; its palm point is interpolated linearly in
    y across the grid, and the hand error is ``|palm(n, k, y) - (d, y, -below_cm)|``.  Offsets outside
    the grid are refused.  In training, each step's ball stands at one of the grid's offsets within
    +-``lateral_jitter_cm`` (:func:`offsets_on_grid` of the step's lateral uniform; the test
    presentations are placed the same way), so the grid must span +-``lateral_jitter_cm``.
    """

    true_cm: np.ndarray
    estimate_cm: np.ndarray
    targets_cm: np.ndarray
    palm_cm: np.ndarray
    below_cm: float
    advance_cm: np.ndarray
    success_tolerance_cm: float = 1.0
    window: int = 8
    label: str = "simulated NAO (measured commands)"
    lateral_cm: np.ndarray = None  # (L,) lateral offsets of the palm table's balls; None: (0.0,)
    lateral_jitter_cm: float = 0.0  # training balls stand up to this far left/right of the line
    _best: np.ndarray = field(default=None, repr=False)  # (n_steps, L, grid) best error on a grid
    _needed: np.ndarray = field(default=None, repr=False)  # (L, grid) fewest steps to within tolerance

    _GRID_CM = 0.01

    def __post_init__(self):
        order = np.argsort(self.true_cm, kind="stable")
        object.__setattr__(self, "true_cm", np.asarray(self.true_cm, float)[order])
        object.__setattr__(self, "estimate_cm", np.asarray(self.estimate_cm, float)[order])
        object.__setattr__(self, "targets_cm", np.asarray(self.targets_cm, float))
        object.__setattr__(self, "advance_cm", np.asarray(self.advance_cm, float))
        lat = np.zeros(1) if self.lateral_cm is None else np.atleast_1d(np.asarray(self.lateral_cm, float))
        object.__setattr__(self, "lateral_cm", lat)
        palm = np.asarray(self.palm_cm, float)
        if palm.ndim == 3:
            palm = palm[:, :, None, :]
        object.__setattr__(self, "palm_cm", palm)
        if len(self.true_cm) < self.window:
            raise ValueError(f"MeasuredBody needs at least window={self.window} estimation trials, "
                             f"got {len(self.true_cm)}")
        if palm.shape != (len(self.advance_cm), len(self.targets_cm), len(lat), 3) or len(self.targets_cm) < 2:
            raise ValueError(f"MeasuredBody needs a palm point per (step count, reach target, lateral "
                             f"offset): got {palm.shape} for {len(self.advance_cm)} step counts, "
                             f"{len(self.targets_cm)} targets and {len(lat)} lateral offsets")
        if np.any(np.diff(self.targets_cm) <= 0):
            raise ValueError("MeasuredBody reach targets must be increasing")
        if np.any(np.diff(lat) <= 0):
            raise ValueError(f"MeasuredBody lateral offsets {lat.tolist()} must be increasing")
        if not self.lateral_jitter_cm >= 0:
            raise ValueError(f"MeasuredBody lateral_jitter_cm = {self.lateral_jitter_cm}: give a "
                             "distance >= 0 (cm)")
        if self.lateral_jitter_cm > 0 and not (lat[0] <= -self.lateral_jitter_cm and lat[-1] >= self.lateral_jitter_cm):
            raise ValueError(f"MeasuredBody lateral_jitter_cm = {self.lateral_jitter_cm} cm but the palm "
                             f"table covers lateral offsets {lat[0]:g} to {lat[-1]:g} cm: measure the "
                             "palm over the jitter's range (no extrapolation)")
        if self.lateral_jitter_cm > 0 and len(self.jitter_offsets_cm) < 2:
            raise ValueError(f"MeasuredBody lateral_jitter_cm = {self.lateral_jitter_cm} cm: the lateral grid "
                             f"{lat.tolist()} has fewer than 2 offsets within it; measure one spanning it")
        if len(lat) == 1 and lat[0] != 0.0:
            raise ValueError(f"MeasuredBody with a single lateral offset needs it at 0, got {lat[0]:g} cm")
        grid = np.arange(0.0, self.targets_cm[-1] + self.advance_cm[-1] + 10.0, self._GRID_CM)
        best = np.stack([np.stack([palm_to_ball_cm(palm[n, :, l][:, None, :], grid[None, :], y, self.below_cm).min(axis=0)
                                   for l, y in enumerate(lat)]) for n in range(len(self.advance_cm))])
        object.__setattr__(self, "_best", best)
        ok = best < self.success_tolerance_cm  # (n_steps, L, grid)
        object.__setattr__(self, "_needed", np.where(ok.any(axis=0), ok.argmax(axis=0), self.n_steps_max).astype(np.int64))

    def steps_needed_on_grid(self, d, lateral_cm):
        """:func:`steps_needed` for balls standing at offsets of the lateral grid (every training
        ball and test presentation does: :func:`offsets_on_grid`), as one lookup in a table of the
        fewest steps per (offset, 0.01 cm distance); ``None`` if some offset is off the grid.

        The same numbers as the general rule: at a grid offset its interpolation weights are
        exactly 0 and 1, so the interpolated best error is the offset's own (tested)."""
        y = np.asarray(lateral_cm, float)
        lat = self.lateral_cm
        col = np.minimum(np.searchsorted(lat, y), len(lat) - 1)
        if not np.array_equal(lat[col], y):
            return None
        i = np.clip(np.rint(np.asarray(d, float) / self._GRID_CM).astype(np.int64), 0, self._best.shape[2] - 1)
        if len(lat) == 1:  # the general rule ignores the offsets' shape then (one column)
            col = 0
        return np.asarray(self._needed[col, i])

    @property
    def n_steps_max(self) -> int:
        return len(self.advance_cm) - 1

    @property
    def reach_border_cm(self) -> float:
        """How far ahead of the shoulder the palm gets at most, standing, for a ball on the line
        (lateral offset 0): the arm's physical reach."""
        return float(self._palm_rows(0, np.arange(len(self.targets_cm)), 0.0)[:, 0].max())

    @property
    def success_border_cm(self) -> float:
        """The farthest ball on the line (standing, no steps) some reach command hits within the
        tolerance."""
        ok = np.nonzero(self._best_rows(0, 0.0) < self.success_tolerance_cm)[0]
        return float(ok[-1] * self._GRID_CM) if ok.size else float("nan")

    @property
    def jitter_offsets_cm(self) -> np.ndarray:
        """The offsets a jittered ball stands at: the grid's within +-jitter (``(0,)`` without)."""
        lat, j = self.lateral_cm, float(self.lateral_jitter_cm)
        return lat[(lat >= -j - 1e-9) & (lat <= j + 1e-9)] if j > 0 else np.zeros(1)

    def lateral_weights(self, lateral_cm):
        """Where offsets ``lateral_cm`` fall in the lateral grid: (lower index, fraction to the next),
        for the linear interpolation in y (L = 1: index 0, fraction 0, no interpolation)."""
        y = np.asarray(lateral_cm, float)
        lat = self.lateral_cm
        if len(lat) == 1:
            return np.zeros(y.shape, np.int64), np.zeros(y.shape)
        pos = np.clip(np.searchsorted(lat, y) - 1, 0, len(lat) - 2)
        return pos, (y - lat[pos]) / (lat[pos + 1] - lat[pos])

    def _check_lateral(self, lateral_cm) -> None:
        y = np.asarray(lateral_cm, float)
        lat = self.lateral_cm
        if np.any((y < lat[0] - 1e-9) | (y > lat[-1] + 1e-9)):
            bad = y[(y < lat[0] - 1e-9) | (y > lat[-1] + 1e-9)].flat[0]
            raise ValueError(f"lateral offset {bad:.2f} cm was not measured (measured {lat[0]:g} to "
                             f"{lat[-1]:g} cm): measure the palm table over the lateral offsets used")

    def _palm_rows(self, n, k, lateral_cm):
        """Palm points (..., 3) of measured commands ``k`` after ``n`` steps for balls at
        ``lateral_cm`` (interpolated in y; indices broadcast)."""
        if len(self.lateral_cm) == 1:
            return self.palm_cm[n, k, 0]
        pos, f = self.lateral_weights(lateral_cm)
        f = f[..., None]
        return (1 - f) * self.palm_cm[n, k, pos] + f * self.palm_cm[n, k, pos + 1]

    def _best_rows(self, n, lateral_cm, i=slice(None)):
        if len(self.lateral_cm) == 1:
            return self._best[n, 0, i]
        pos, f = self.lateral_weights(lateral_cm)
        return (1 - f) * self._best[n, pos, i] + f * self._best[n, pos + 1, i]

    @property
    def estimate_ratio(self) -> float:
        return float(np.mean(self.estimate_cm / self.true_cm))

    def estimate(self, d, u):
        d = np.asarray(d, float)
        n = len(self.true_cm)
        p = np.searchsorted(self.true_cm, d)
        start = np.clip(p - self.window // 2, 0, n - self.window)
        j = start + np.minimum((np.asarray(u) * self.window).astype(np.int64), self.window - 1)
        return d * (self.estimate_cm[j] / self.true_cm[j])

    def _steps_index(self, n_steps) -> np.ndarray:
        n = np.asarray(n_steps)
        if np.any((n < 0) | (n > self.n_steps_max)) or np.any(n != np.rint(n)):
            raise ValueError(f"walk of {n_steps} steps: only 0-{self.n_steps_max} whole steps were measured")
        return n.astype(np.int64)

    def palm(self, target, n_steps=0, lateral_cm=0.0) -> np.ndarray:
        """Measured palm point (cm, initial shoulder frame) for reach commands ``target`` (..., 3)
        at a ball's lateral offset ``lateral_cm`` (interpolated in target and offset)."""
        t = np.asarray(target, float)
        lo, hi = self.targets_cm[0], self.targets_cm[-1]
        if np.any((t < lo - 1e-9) | (t > hi + 1e-9)):
            bad = t[(t < lo - 1e-9) | (t > hi + 1e-9)].flat[0]
            raise ValueError(f"reach command {bad:.2f} cm was not measured (measured {lo:g}-{hi:g} cm): "
                             "measure the body for the network's reach actions")
        self._check_lateral(lateral_cm)
        y = np.asarray(lateral_cm, float)
        shape = np.broadcast_shapes(t.shape, y.shape)
        t = np.broadcast_to(t, shape)
        y = np.broadcast_to(y, shape)
        n = np.broadcast_to(self._steps_index(n_steps), shape)
        pos = np.clip(np.searchsorted(self.targets_cm, t) - 1, 0, len(self.targets_cm) - 2)
        f = ((t - self.targets_cm[pos]) / (self.targets_cm[pos + 1] - self.targets_cm[pos]))[..., None]
        return (1 - f) * self._palm_rows(n, pos, y) + f * self._palm_rows(n, pos + 1, y)

    def reach_error(self, target, d, u=None, n_steps=0, lateral_cm=0.0):
        """Hand error (cm) of reach command ``target`` for a ball ``d`` cm ahead, ``lateral_cm`` to
        the side, after ``n_steps`` steps (deterministic: ``u`` is not used)."""
        return palm_to_ball_cm(self.palm(target, n_steps, lateral_cm), d, lateral_cm, self.below_cm)

    def commands_match(self, reach_actions_cm) -> bool:
        """True if the measured targets are exactly these reach actions (fast path in training)."""
        a = np.asarray(reach_actions_cm, float)
        return a.shape == self.targets_cm.shape and bool(np.all(a == self.targets_cm))

    def reach_error_at(self, action_index, d, steps_index, lateral_cm=0.0):
        """:meth:`reach_error` for measured commands given by index (no interpolation between
        commands, no checks: the training loop's hot path, used only when :meth:`commands_match`)."""
        return palm_to_ball_cm(self._palm_rows(steps_index, action_index, lateral_cm), d, lateral_cm,
                           self.below_cm)

    def best_error(self, d, n_steps=0, lateral_cm=0.0):
        """The smallest hand error any measured command achieves for a ball at (``d``,
        ``lateral_cm``) after ``n_steps``: looked up on a 0.01 cm grid of ``d``, and between
        lateral grid offsets interpolated linearly between the neighbouring offsets' best errors."""
        self._check_lateral(lateral_cm)
        i = np.clip(np.rint(np.asarray(d, float) / self._GRID_CM).astype(np.int64), 0, self._best.shape[2] - 1)
        return self._best_rows(self._steps_index(n_steps), lateral_cm, i)

    def walk(self, n_steps):
        return self.advance_cm[self._steps_index(n_steps)]

    def describe(self) -> dict:
        rel = self.estimate_cm / self.true_cm - 1
        return {"source": self.label, "n_estimation_trials": int(len(self.true_cm)),
                "reach_border_cm": self.reach_border_cm,
                "success_border_cm": self.success_border_cm,
                "step_advance_cm": self.advance_cm.tolist(),
                "estimate_rel_bias": float(rel.mean()), "estimate_rel_sd": float(rel.std()),
                "hand_error_sd_cm": 0.0,
                **({"lateral_cm": self.lateral_cm.tolist(), "lateral_jitter_cm": float(self.lateral_jitter_cm)}
                   if len(self.lateral_cm) > 1 or self.lateral_jitter_cm else {})}


def offsets_on_grid(grid_cm, u) -> np.ndarray:
    """A jittered ball's sideways offset (cm): the lateral grid offset ``grid_cm[floor(u L)]`` for
    uniforms ``u`` in [0, 1), each of the L offsets alike.  Training balls and test presentations
    are both placed so ("one body"): the training body answers every ball from a measured palm,
    never one interpolated between offsets (at the border distance the best errors lie within
    ~0.01 cm of the tolerance, and an interpolated palm flipped trials there)."""
    g = np.asarray(grid_cm, float)
    return g[np.minimum((np.asarray(u, float) * len(g)).astype(np.int64), len(g) - 1)]


def palm_to_ball_cm(palm, d, lateral_cm, below_cm):
    """``|palm - (d, y, -below)|``: palm points (..., 3) to balls ``d`` cm ahead, ``lateral_cm`` aside
    (the one palm-to-ball distance: the robot's measurements use it too)."""
    palm = np.asarray(palm, float)
    d = np.asarray(d, float)
    y = np.asarray(lateral_cm, float)
    return np.sqrt((palm[..., 0] - d) ** 2 + (palm[..., 1] - y) ** 2 + (palm[..., 2] + below_cm) ** 2)


def steps_needed(d, body, lateral_cm=0.0) -> np.ndarray:
    """The fewest whole steps after which some reach command hits a ball at ``d`` cm (and
    ``lateral_cm`` to the side) within the success tolerance.  Balls that even the longest walk
    does not bring within reach need ``n_steps_max`` (the most the walking network can command);
    :func:`unreachable_by_walking` flags them."""
    if isinstance(body, MeasuredBody):
        table = body.steps_needed_on_grid(d, lateral_cm)
        if table is not None:
            return table
    d = np.asarray(d, float)
    ok = np.stack([body.best_error(d, n, lateral_cm) < body.success_tolerance_cm
                   for n in range(body.n_steps_max + 1)], axis=-1)
    return np.where(ok.any(axis=-1), ok.argmax(axis=-1), body.n_steps_max).astype(np.int64)


def unreachable_by_walking(d, body) -> np.ndarray:
    return ~(np.asarray(body.best_error(d, body.n_steps_max)) < body.success_tolerance_cm)
