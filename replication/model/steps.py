"""What both training engines share (:mod:`.training`'s numpy loop and :mod:`.rows`' compiled
rows): the uniforms one training step draws, the training ball's sideways offset, and the
per-chunk log of learning curves."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Uniforms per step: distance, estimate, reach action, hand, walk action, post-walk estimate,
# the ball's lateral offset.
_N_DRAWS = 7


def lateral_offsets(source, u_lateral) -> np.ndarray:
    """The training ball's sideways offset (cm) per step: for a body with a lateral jitter
    (:class:`~.bodies.MeasuredBody`) one of its lateral grid's offsets within +-jitter, uniformly
    (:func:`~.bodies.offsets_on_grid`, as the test presentations are placed), else on the line (0)."""
    from .bodies import offsets_on_grid

    jitter = float(getattr(source, "lateral_jitter_cm", 0.0) or 0.0)
    if jitter == 0.0:
        return np.zeros(np.shape(u_lateral))
    return offsets_on_grid(source.jitter_offsets_cm, u_lateral)


@dataclass
class TrainingLog:
    """Per-chunk means for each seed: rewards and errors (learning curves)."""

    steps: list = field(default_factory=list)  # last step of each chunk
    reach_reward: list = field(default_factory=list)  # (S,) per chunk
    reach_error_cm: list = field(default_factory=list)
    walk_reward: list = field(default_factory=list)
    walk_hit: list = field(default_factory=list)  # fraction of chosen steps == steps needed
    n_saturated_estimates: int = 0  # estimates outside the input range (coding.out_of_range)
    n_estimates: int = 0

    def as_arrays(self) -> dict:
        out = {"steps": np.asarray(self.steps)}
        for k in ("reach_reward", "reach_error_cm", "walk_reward", "walk_hit"):
            v = getattr(self, k)
            if v:
                out[k] = np.stack(v, axis=1)  # (S, n_chunks)
        return out
