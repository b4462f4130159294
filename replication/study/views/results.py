"""The results file typed: one frozen dataclass per block of ``results.schema.json``, each field
with its docstring (the record is read in one place), and :class:`Results`, the whole record.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property
from typing import Mapping

import numpy as np

from ...core.roles import DISTANCE_ROLES, distance_roles
from ._read import Summary, ViewError, _Fields, _block, _build, _dump, _index, _numbers, _raw, _summary, _value


# --- the blocks ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class DistanceAnchor(_Fields):
    """How the test distances were placed (``protocol.distance_anchor``)."""

    anchor: str = _value()
    """``border`` (the paper's offsets from its 21 cm border, on this body's border) or ``printed``"""
    printed_cm: np.ndarray = _numbers()
    """the config's ``protocol.distances_cm`` (the paper's printed 13/15/21/23/26 cm by default)"""
    success_border_cm: float = _value()
    """this body's success border, standing (cm)"""


@dataclass(frozen=True)
class BorderAtResolution(_Fields):
    """The border at the model's resolution: per seed, the farthest input unit above threshold."""

    unit_index: np.ndarray = _numbers()
    """per seed: index of the farthest input unit whose max-Q is above the threshold (-1: none)"""
    low_true_cm: np.ndarray = _numbers()
    """per seed: that unit's lower edge as a true distance (cm)"""
    high_true_cm: np.ndarray = _numbers()
    """per seed: its upper edge as a true distance (cm)"""
    unit_width_true_cm: float = _value()
    """one input unit's width as a true distance (cm)"""
    margin_inside: np.ndarray = _numbers()
    """per seed: max-Q minus threshold at the border unit"""
    margin_outside: np.ndarray = _numbers()
    """per seed: max-Q minus threshold at the next unit (NaN at the range's end)"""
    everything_reachable: np.ndarray = _numbers()
    """per seed: whether the last input unit is still above threshold"""


@dataclass(frozen=True)
class Condition(_Fields):
    """One test condition (paper §4.3-4.4): Exp. 1 (Fig. 4a) or Exp. 2 with walking blocked (Fig. 4b)."""

    reach_percent: Summary = _summary(over_distance=True)
    """% reach attempts per test distance, the protocol's 20 % noise included (pooled over seeds x trials)"""
    intended_reach_percent: Summary = _summary(over_distance=True)
    """% intended reaches (before the noise) per distance"""
    single_run_percent: np.ndarray = _numbers()
    """the first seed's % reach attempts per distance: one 10-trial run, as the paper ran it"""
    single_run_seed: int = _value()
    """that seed"""
    max_q: Summary = _summary(over_distance=True)
    """mean max_k Q(x, k) over the trials of each distance"""
    border_estimate_cm: Summary = _summary()
    """border of reachable space in depth-estimate space (cm), interpolated between unit centres"""
    border_true_cm: Summary = _summary()
    """the same border as a true distance (border_estimate_cm / estimate_scale, cm)"""
    border_at_resolution: BorderAtResolution = _block(BorderAtResolution)
    """the border at the model's resolution (no sub-unit precision claimed)"""
    q_map_first_seed: np.ndarray = _numbers()
    """Q(x_i, k) of the first seed, input units x reach actions (Eq. 1-2)"""
    max_q_per_seed: np.ndarray = _numbers()
    """max_k Q(x_i, k) per seed and input unit"""


@dataclass(frozen=True)
class Overshoot(_Fields):
    """The smallest shift of every palm along the ball line (cm) that flips a distance's status."""

    farther: np.ndarray = _numbers()
    """per distance, shifting farther (cm; NaN: nothing in range flips it)"""
    nearer: np.ndarray = _numbers()
    """per distance, shifting nearer (cm; NaN: nothing in range flips it)"""


@dataclass(frozen=True)
class EstimateBias(_Fields):
    """The smallest relative bias of every test estimate (%) that flips the predicted status."""

    over: np.ndarray = _numbers()
    """per distance, estimates too far (%; NaN: nothing in range flips it)"""
    under: np.ndarray = _numbers()
    """per distance, estimates too near (%; NaN: nothing in range flips it)"""


@dataclass(frozen=True)
class Margin(_Fields):
    """Per distance, how much would flip its status under the walking-enabled rule."""

    rule_percent: float = _value()
    """the rule's 'all cases' success threshold (%)"""
    overshoot_cm: Overshoot = _block(Overshoot)
    """palm shifts that flip the status"""
    estimate_bias_percent: EstimateBias = _block(EstimateBias)
    """estimate biases that flip the predicted status"""


@dataclass(frozen=True)
class WalkingEnabled(_Fields):
    """Exp. 2 with walking enabled (paper §4.4): walk the chosen steps, then reach; each command's
    outcome is its cell of the walk-then-reach table (measured in PyBullet)."""

    success_percent: Summary = _summary(over_distance=True)
    """% trials with hand error < tolerance"""
    success_le_tolerance_percent: Summary = _summary(over_distance=True)
    """% trials with hand error <= tolerance"""
    steps_correct_percent: Summary = _summary(over_distance=True)
    """% trials where the walking net chose the steps the ball needs where it stands"""
    reach_error_cm: Summary = _summary(over_distance=True)
    """mean hand error (cm) per distance"""
    reach_error_median_cm: np.ndarray = _numbers()
    """per distance: median hand error (cm) over seeds and trials"""
    reach_error_p90_cm: np.ndarray = _numbers()
    """per distance: 90th percentile of the hand error (cm)"""
    max_reach_error_cm: float = _value()
    """largest hand error (cm)"""
    hand_error_cm_per_trial: np.ndarray = _numbers()
    """hand error (cm) per seed, distance and trial (S x D x T)"""
    lateral_cm: np.ndarray = _numbers()
    """each presentation's sideways offset of the ball (cm), distance x trial"""
    best_hand_error_cm: np.ndarray | None = _numbers(nullable=True)
    """the smallest hand error (cm) any reach achieves after each step count, per test distance
    and lateral grid offset (steps x D x L); None for the analytic stand-in"""
    margin: Margin = _block(Margin)
    """how much would flip each distance's status"""
    steps_chosen: Summary = _summary(over_distance=True)
    """mean steps chosen per distance"""
    steps_needed: np.ndarray = _numbers()
    """steps each test distance needs for a ball on the line (the fewest after which some reach
    succeeds); ``steps_correct_percent`` counts the need at each ball's own offset"""
    reach_target_cm: Summary = _summary(over_distance=True)
    """mean reach command (cm) per distance"""
    resolution_bound_cm: np.ndarray = _numbers()
    """per distance: the smallest worst-case error any (steps, target) policy of this coding can have"""
    outcome_source: str = _value()
    """where the walking-enabled outcome comes from"""
    distinct_commands: int = _value()
    """distinct (steps, target, offset) commands the networks issued"""
    walk_fell: bool = _value()
    """whether any walk the networks chose fell"""
    training_body_lateral_cm: np.ndarray | None = _numbers(nullable=True)
    """the training body's lateral grid (cm); None for the analytic stand-in"""


@dataclass(frozen=True)
class Trajectory(_Fields):
    """Beyond the paper: the developmental trajectory along walking experience."""

    exp2_steps: np.ndarray = _numbers()
    """Exp. 2 training steps at which the reach net was sampled (0: before walking)"""
    reach_percent: Summary = _summary(over_distance=True)
    """expected % reach attempts (walking blocked), per sampled step and distance"""
    border_true_cm: Summary = _summary()
    """border (true cm) per sampled step"""
    note: str = _value()
    """how the curve is computed"""


@dataclass(frozen=True)
class Presentations(_Fields):
    """The test presentations both experiments share (paper §4.2)."""

    source: str = _value()
    """what produced the test presentations"""
    estimate_cm: np.ndarray = _numbers()
    """familiar-size estimate of each presentation (distance x trial, cm)"""
    hand_error_cm_reaching_for_ball: np.ndarray = _numbers()
    """hand error when reaching for the true ball (cm)"""
    success_reaching_for_ball_percent: np.ndarray = _numbers()
    """% presentations whose reach for the true ball succeeds"""
    estimates_outside_input_range: int = _value()
    """presentations whose estimate lies outside the input range"""


@dataclass(frozen=True)
class Training(_Fields):
    """The learning curves (per training chunk, across seeds)."""

    exp1_steps: np.ndarray = _numbers()
    """last step of each Exp. 1 training chunk"""
    exp1_reward: Summary = _summary()
    """mean reward (Eq. 3) per chunk"""
    exp1_reach_error_cm: Summary = _summary()
    """mean hand error per chunk (cm)"""
    exp1_border_steps: np.ndarray = _numbers()
    """steps at which the Exp. 1 border was recorded"""
    exp1_border_cm: Summary = _summary()
    """the Exp. 1 border (estimate cm) at those steps"""
    exp2_steps: np.ndarray = _numbers()
    """last step of each Exp. 2 training chunk"""
    exp2_reach_reward: Summary = _summary()
    """mean reach reward per chunk (Exp. 2)"""
    exp2_walk_hit: Summary = _summary()
    """share of chosen steps equal to the steps needed, per chunk"""
    saturated_estimates: Mapping = _raw()
    """[saturated, total] training estimates outside the input range, per experiment"""


@dataclass(frozen=True)
class Body(_Fields):
    """The training body, one shape for the simulated NAO and the analytic stand-in."""

    source: str = _value()
    """which body"""
    reach_border_cm: float = _value()
    """the palm's farthest reach ahead of the shoulder (cm)"""
    success_border_cm: float = _value()
    """farthest ball hit within the tolerance, standing (cm)"""
    step_advance_cm: np.ndarray = _numbers()
    """measured advance of 0, 1, ... steps (cm)"""
    estimate_rel_bias: float = _value()
    """mean relative error of the familiar-size estimate"""
    estimate_rel_sd: float = _value()
    """its spread"""
    hand_error_sd_cm: float = _value()
    """hand noise (0 for the simulated robot: deterministic)"""
    n_estimation_trials: int | None = _value()
    """camera trials behind the estimate model (None: analytic)"""
    lateral_cm: np.ndarray | None = _numbers(optional=True)
    """lateral offsets (cm) of the palm table's balls (absent when just 0)"""
    lateral_jitter_cm: float | None = _value(optional=True)
    """training balls stand up to this far left/right of the line (cm)"""


@dataclass(frozen=True)
class Meta(_Fields):
    """Provenance of the run."""

    package_version: str = _value()
    """replication package version"""
    seeds: tuple = _value()
    """the independently trained seeds"""
    run_spec: Mapping = _raw()
    """the RunSpec (seeds, body, robot data seed, quick mode)"""
    config: Mapping = _raw()
    """the full ReplicationConfig as given (``ReplicationConfig.to_dict()``; typed: :attr:`Results.config`)"""
    body: Body = _block(Body)
    """the training body"""
    robot_data: Mapping | None = _raw()
    """the simulated robot's border probes and walk probe (None for the analytic body)"""
    versions: Mapping = _raw()
    """Python and package versions"""
    open_choices: Mapping | None = _raw(optional=True)
    """the multiverse's declaration (every open choice's values, classes and reasons) and its hash"""


@dataclass(frozen=True)
class Results(_Fields):
    """One run's results file (schema ``reachable-by-walking-results/3``), typed.

    Build it with :meth:`from_dict` (a validated dictionary), :func:`load` (a file) or
    :func:`as_results` (a dictionary or a view: what the readers accept)."""

    schema: str = _value()
    """the schema's id"""
    distances_cm: tuple = _value()
    """the distances the robot was tested at, cm ahead of the shoulder (paper §4.2; see distance_anchor)"""
    distance_anchor: DistanceAnchor = _block(DistanceAnchor)
    """how the test distances were placed"""
    distance_roles: tuple = _value()
    """each test distance's role in the design as recorded: near / border / far (use :attr:`roles`)"""
    trials_per_distance: int = _value()
    """test trials per distance (paper §4.3: 10)"""
    reach_threshold: float = _value()
    """the Q-value above which the robot reaches (decision rule)"""
    success_tolerance_cm: float = _value()
    """palm-to-ball distance below which a reach succeeds (cm)"""
    estimate_scale: float = _value()
    """mean ratio familiar-size estimate / true distance of the body"""
    exp1: Condition = _block(Condition)
    """Experiment 1, before walking (Fig. 4a)"""
    exp2_walking_blocked: Condition = _block(Condition)
    """Experiment 2, walking blocked at test (Fig. 4b)"""
    walk_net_greedy_steps_per_seed: np.ndarray = _numbers()
    """the walking net's greedy number of steps per seed and input unit"""
    exp2_walking_enabled: WalkingEnabled = _block(WalkingEnabled)
    """Experiment 2 with walking enabled"""
    trajectory: Trajectory = _block(Trajectory)
    """beyond the paper: reach rates and border along walking experience"""
    presentations: Presentations = _block(Presentations)
    """the shared test presentations"""
    training: Training = _block(Training)
    """the learning curves"""
    meta: Meta = _block(Meta)
    """provenance"""
    partial: bool = field(default=False, repr=False, compare=False)
    """True for a fragment read with absent keys as None (not a results file)"""

    @classmethod
    def from_dict(cls, d: Mapping, partial: bool = False) -> "Results":
        """The view of a results dictionary; ``partial``: absent keys are None (else an error)."""
        if not isinstance(d, Mapping):
            raise ViewError(f"key (top level): a results file is a JSON object, not {type(d).__name__}")
        distances = tuple(d["distances_cm"]) if isinstance(d.get("distances_cm"), (list, tuple)) else None
        r = _build(cls, d, "", partial, distances)
        return dataclasses.replace(r, partial=partial) if partial else r

    def to_dict(self) -> dict:
        """The results dictionary again, key for key (NaN as None)."""
        return _dump(self)

    # --- derived, in the paper's terms ---------------------------------------------------------
    @cached_property
    def roles(self) -> tuple:
        """Each test distance's role (near / border / far): :attr:`distance_roles` if it has one
        valid role per distance, else derived from the distances in the paper's frame
        (:func:`replication.core.roles.distance_roles`)."""
        r = self.distance_roles
        if isinstance(r, tuple) and len(r) == len(self.distances_cm) and all(x in DISTANCE_ROLES for x in r):
            return r
        return tuple(distance_roles(list(self.distances_cm)))

    def distances_with_role(self, role: str) -> tuple:
        """The test distances (cm) of one role, in the protocol's order."""
        return tuple(d for d, r in zip(self.distances_cm, self.roles) if r == role)

    def index_of(self, distance_cm: float) -> int:
        """The position of a test distance (cm) in :attr:`distances_cm`."""
        return _index(self.distances_cm, distance_cm)

    def at(self, distance_cm: float) -> "AtDistance":
        """Everything measured at one test distance (cm)."""
        return AtDistance(self, self.index_of(distance_cm))

    @property
    def n_seeds(self) -> int:
        """How many seeds the run trained (``meta.seeds``)."""
        return len(self.meta.seeds)

    @cached_property
    def coding(self):
        """The run's input coding (Eq. 1) as an :class:`~replication.core.config.InputCoding`, from
        ``meta.config.coding``; None when the record has none (a fragment)."""
        from ...core.config import InputCoding

        cfg = (self.meta.config if self.meta is not None else None) or {}
        c = cfg.get("coding") or {}
        if not all(isinstance(c.get(k), (int, float)) for k in ("low_cm", "high_cm", "n_units")):
            return None
        return InputCoding(**c)

    @cached_property
    def config(self):
        """The run's configuration as given, typed (:class:`~replication.core.config.ReplicationConfig`),
        rebuilt from ``meta.config``."""
        return config_from_dict(self.meta.config)


@dataclass(frozen=True)
class AtDistance(_Fields):
    """The measurements at one test distance (paper §4.2: each distance is a test condition)."""

    results: Results = field(repr=False)
    """the run"""
    index: int
    """the distance's position in the protocol"""

    @property
    def distance_cm(self) -> float:
        """the test distance (cm ahead of the shoulder)"""
        return float(self.results.distances_cm[self.index])

    @property
    def role(self) -> str:
        """near / border / far"""
        return self.results.roles[self.index]

    @property
    def exp1_reach_percent(self) -> Summary:
        """Exp. 1 % reach attempts here"""
        return self.results.exp1.reach_percent.at(self.distance_cm)

    @property
    def exp2_blocked_reach_percent(self) -> Summary:
        """Exp. 2 (walking blocked) % reach attempts here"""
        return self.results.exp2_walking_blocked.reach_percent.at(self.distance_cm)

    @property
    def steps_needed(self) -> int:
        """the steps this distance needs (the fewest that bring it within the success border)"""
        return int(self.results.exp2_walking_enabled.steps_needed[self.index])


def config_from_dict(d: Mapping):
    """A :class:`~replication.core.config.ReplicationConfig` from its ``to_dict()`` (lists as tuples);
    errors name the section."""
    from ...core.config import ReplicationConfig

    default = ReplicationConfig()
    sections = {f.name for f in dataclasses.fields(ReplicationConfig)}
    kw = {}
    for name, value in d.items():
        if name not in sections:
            raise ViewError(f"key meta.config.{name}: not a config section (use one of {', '.join(sorted(sections))})")
        kw[name] = type(getattr(default, name))(**{k: tuple(v) if isinstance(v, list) else v
                                                   for k, v in value.items()})
    return ReplicationConfig(**kw)


def load(path) -> Results:
    """The typed view of a results file (read and validated by :func:`replication.study.results.load_results`)."""
    from ..results import load_results

    return Results.from_dict(load_results(path))


def as_results(results) -> Results:
    """A :class:`Results` from what a reader is given: a view (returned as it is), a results file's
    dictionary (read strictly: every key), or a fragment without ``schema`` (absent keys None)."""
    if isinstance(results, Results):
        return results
    if not isinstance(results, Mapping):
        raise ViewError(f"expected a results dictionary or replication.study.views.Results, got {type(results).__name__}")
    return Results.from_dict(results, partial="schema" not in results)


def as_block(cls, block):
    """A block of the view (``cls``: :class:`Condition`, :class:`Margin`, ...) from itself or
    from that block's dictionary (read strictly: every key)."""
    return block if isinstance(block, cls) else _build(cls, block, cls.__name__, False, None)


def as_condition(condition) -> Condition:
    """A :class:`Condition` from ``res.exp1`` / ``res.exp2_walking_blocked`` or that block's dictionary."""
    return as_block(Condition, condition)


