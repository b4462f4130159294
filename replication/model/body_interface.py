"""The body interface: what training (:mod:`.training`), the test protocol and the test
presentations ask of a body.  :class:`~.bodies.AnalyticBody` and :class:`~.bodies.MeasuredBody`
provide :class:`Body`; the measured one also :class:`IndexedBody` (the training loop's fast path)."""
from __future__ import annotations

from typing import Protocol, runtime_checkable


class Body(Protocol):
    """What training, the test protocol and the test presentations ask of a body (distances in
    cm; ``u`` are uniforms from the caller's seeded Generator)."""

    @property
    def reach_border_cm(self) -> float: ...

    @property
    def success_border_cm(self) -> float: ...

    @property
    def estimate_ratio(self) -> float: ...

    def estimate(self, d, u): ...

    def reach_error(self, target, d, u, n_steps=0, lateral_cm=0.0): ...

    def best_error(self, d, n_steps=0, lateral_cm=0.0): ...

    def walk(self, n_steps): ...

    def describe(self) -> dict: ...


@runtime_checkable
class IndexedBody(Protocol):
    """A body whose reach outcomes can be looked up by the reach action's index -- the training
    loop's fast path, taken when :meth:`commands_match` says its commands are the reach actions
    (:class:`~.bodies.MeasuredBody`)."""

    def commands_match(self, reach_actions_cm) -> bool: ...

    def reach_error_at(self, action_index, d, steps_index, lateral_cm=0.0): ...
