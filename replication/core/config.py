"""Configuration: every number the model and the experiments use, with the paper's values as
defaults and every unpublished choice as a named, validated field.

Each field's comment says where its default comes from:

* ``paper §N`` -- stated in Grzyb, Castelló & del Pobil (RobotDoC 2012);
* ``NAO doc`` -- Aldebaran's published NAO H25 figures (``shared/paper/facts.md`` §4);
* ``OPEN`` -- not published; the value is this replication's choice, justified in the book's
  chapter "Deviations and open choices" and swept in the sensitivity chapter.

Configs are frozen; derive variants with :func:`override`, which re-validates.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import paper
from .roles import PAPER_BORDER_CM, PAPER_DISTANCES_CM
OUT_OF_RANGE_RULES = ("error", "edge")
DECISION_RULES = ("max_q_threshold", "softmax_reach_vs_rest")
NOISE_MECHANISMS = ("coin", "flip", "none")
EXP2_REACH_INPUTS = ("pre_walk", "post_walk")
#: Eq. (3)'s readings (:mod:`replication.model.reward` computes each).
REWARD_READINGS = ("as_printed", "as_described", "exact_hit")
WALK_REWARDS = ("steps_needed", "shared_reach_reward")
REACH_ERRORS = ("continuous", "binned")
DISTANCE_ANCHORS = ("border", "printed")


class ConfigError(ValueError):
    """An impossible or inconsistent configuration value (the message names field and fix)."""


#: How a declared value of an OPEN choice stands to the paper (Del Giudice & Gangestad 2021): no
#: principled reason to prefer one value over another; a defensible reading with reasons either
#: way; or a reading the paper itself rules out (an erratum reading, shown beside the multiverse,
#: never sampled inside it).  :mod:`replication.study.multiverse` reads the classes from the metadata.
EQUIVALENT, UNCERTAIN, NOT_EQUIVALENT = "equivalent", "uncertain", "not equivalent"
EQUIVALENCE_CLASSES = (EQUIVALENT, UNCERTAIN, NOT_EQUIVALENT)


def _src(default, source: str, plausible=None, why: str = "", *, equivalence=UNCERTAIN, excluded=None):
    """A config field with its default, the provenance of that default (paper section, NAO
    documentation, or OPEN) and, for an OPEN choice, the values it could plausibly take with a
    one-line reason (``plausible``; a dict by network name for :class:`NetworkConfig` fields).
    ``equivalence`` classes the plausible values (:data:`EQUIVALENT` or :data:`UNCERTAIN`), and
    ``excluded`` maps each value the paper itself rules out to its reason (class
    :data:`NOT_EQUIVALENT`); both may be dicts by network name.  The book's configuration table,
    the sensitivity sweep and the multiverse read them from the field's metadata, so the plausible
    values and their classes are declared here, before any sweep is run."""
    meta = {"source": source}
    if plausible is not None:
        meta.update(plausible=plausible, why=why, equivalence=equivalence, excluded=excluded or {})
    return field(default=default, metadata=meta)


def plausible_values(section: str, name: str, net: str | None = None) -> tuple:
    """The declared plausible values of an OPEN field (empty if none are declared)."""
    cls = _SECTIONS[section]
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    vals = f.metadata.get("plausible", ())
    if isinstance(vals, dict):
        vals = vals.get(net or section, ())
    return tuple(vals)


def value_classes(section: str, name: str, net: str | None = None) -> tuple[str, dict]:
    """The class of an OPEN field's retained plausible values and ``{excluded value: reason}``."""
    cls = _SECTIONS[section]
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    eq, ex = f.metadata.get("equivalence", UNCERTAIN), f.metadata.get("excluded", {})
    if isinstance(eq, dict):
        eq = eq.get(net or section, UNCERTAIN)
    if ex and all(isinstance(v, dict) for v in ex.values()) and set(ex) <= {"reach", "walk"}:
        ex = ex.get(net or section, {})
    return eq, dict(ex)


def open_choices() -> list[dict]:
    """Every OPEN field with declared plausible values: ``{"field", "default", "plausible", "why",
    "equivalence", "excluded"}``, in the order of the configuration (one entry per network for
    network fields)."""
    base = ReplicationConfig()
    out = []
    for sec in dataclasses.fields(base):
        sub = getattr(base, sec.name)
        for f in dataclasses.fields(sub):
            if "plausible" not in f.metadata:
                continue
            vals = plausible_values(sec.name, f.name)
            eq, ex = value_classes(sec.name, f.name)
            out.append({"field": f"{sec.name}.{f.name}", "default": getattr(sub, f.name),
                        "plausible": vals, "why": f.metadata.get("why", ""),
                        "equivalence": eq, "excluded": ex})
    return out


def _check_types(obj, section: str) -> None:
    """Integers are integers, booleans booleans, floats finite numbers, strings strings: a wrong
    type raises :class:`ConfigError` naming the field, the value and the fix (before any range
    check can misread it, e.g. ``"no"`` as true or ``62.5`` actions)."""
    import math
    import typing

    hints = typing.get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        t = hints.get(f.name)
        where = f"{section}.{f.name}" if section else f.name
        if t is bool:
            _check(isinstance(v, bool), where, v, "give true or false")
        elif t is int:
            _check(isinstance(v, int) and not isinstance(v, bool), where, v, "give a whole number")
        elif t is float or t == (float | None):
            if v is None and t != float:
                continue
            _check(isinstance(v, (int, float)) and not isinstance(v, bool), where, v, "give a number")
            _check(math.isfinite(v), where, v, "give a finite number")
        elif t is str:
            _check(isinstance(v, str), where, v, "give a text value")
        elif typing.get_origin(t) is tuple:
            _check(isinstance(v, (tuple, list)) and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                        and math.isfinite(x) for x in v),
                   where, v, "give a list of finite numbers")


def _check(cond: bool, where: str, value: Any, fix: str) -> None:
    if not cond:
        raise ConfigError(f"{where} = {value!r} is not allowed: {fix}")


# Upper bounds that keep one run's memory and time bounded (issue 26): each is far above any
# value the paper or the sweeps use, and far below what would exhaust memory or run for days.
MAX_UNITS = 10_000  # input units, actions, hidden units: weight matrices stay under ~1 GB
MAX_STEPS = 10_000_000  # training steps per experiment: 200x the paper's 50,000
MAX_SCHEDULE_STEPS = 1_000_000_000  # decay horizons of tau and epsilon (Eqs. 2, 5)
MAX_TRIALS = 10_000  # test trials per distance (the paper: 10)
MAX_DISTANCES = 100  # test distances (the paper: 5)
MAX_CM = 10_000.0  # any length in cm: 100 m, far beyond a room
MAX_LEARNING_RATE = 10.0  # Eq. 5's epsilon_0 (the paper: 0.05); larger diverges at once
MAX_TEMPERATURE = 1e6  # Eq. 2's tau_0 and the softmax decision's temperature
MAX_INIT_RANGE = 100.0  # initial weight ranges (the paper: 0.1 and 1)


def _at_most(where: str, value, bound, what: str) -> None:
    b = f"{int(bound):,}" if float(bound).is_integer() else f"{bound:g}"
    _check(value <= bound, where, value, f"at most {b}{' ' + what if what else ''} (bounds the run's memory and time)")


def _choice(where: str, value: str, allowed: tuple[str, ...]) -> None:
    _check(value in allowed, where, value, f"use one of {', '.join(allowed)}")


@dataclass(frozen=True)
class InputCoding:
    """Familiar-size depth estimate -> one active input unit (the x_i of Eq. 1)."""

    low_cm: float = _src(paper.INPUT_RANGE_CM[0], "paper §3")  # paper §3: "cover the range of distances from 13cm"
    high_cm: float = _src(paper.INPUT_RANGE_CM[1], "paper §3")  # paper §3: "up to 142cm"
    n_units: int = _src(paper.INPUT_UNITS, "paper §3")  # paper §3: n = 62
    # OPEN: what an estimate outside [low, high] does. "edge" maps it to the first/last unit
    # (saturating receptive fields; every such estimate is counted and reported); "error"
    # refuses it. "edge" is the default because the paper's nearest test distance, 13 cm, is the
    # range's lower edge: any estimate error below it would otherwise be unrepresentable.
    out_of_range: str = _src("edge", "OPEN", ("edge",),
                             "'error' refuses the estimates just under 13 cm that the 13 cm test ball "
                             "gives: not a runnable alternative")

    def __post_init__(self) -> None:
        _check_types(self, "coding")
        _check(self.n_units >= 2, "coding.n_units", self.n_units, "need at least 2 input units")
        _check(0 < self.low_cm < self.high_cm, "coding.low_cm/high_cm",
               (self.low_cm, self.high_cm), "need 0 < low_cm < high_cm")
        _at_most("coding.n_units", self.n_units, MAX_UNITS, "input units")
        _at_most("coding.high_cm", self.high_cm, MAX_CM, "cm")
        _choice("coding.out_of_range", self.out_of_range, OUT_OF_RANGE_RULES)

    @property
    def unit_width_cm(self) -> float:
        return (self.high_cm - self.low_cm) / self.n_units


@dataclass(frozen=True)
class NetworkConfig:
    """One three-layer Q network (Eqs. 1-5) and its schedules."""

    name: str
    n_actions: int = field(metadata={"source": "paper §3"})  # paper §3: 62 reach actions / 4 walk actions
    action_offset: float = field(metadata={  # OPEN (reach: 13 cm, the input range's start; walk: 0 steps)
        "source": "OPEN", "plausible": {"reach": (13.0,), "walk": (0.0,)},
        "why": "actions start where the input range starts (reach) and at no step (walk); a later "
               "start removes commands the near balls need"})
    action_bin: float = field(metadata={"source": "paper §3"})  # paper §3: 1 cm / 1 step
    reward_radius: float = field(metadata={"source": "paper §3"})  # paper §3: rho = 4 (reach) / 0 (walk)
    hidden_units: int = _src(20, "OPEN", {"reach": (5, 20, 50), "walk": (5, 20, 50)},
                             "unpublished; 5-50 spans a small to a generous layer for 62 one-hot inputs",
                             equivalence=EQUIVALENT)  # OPEN: not published; chosen in the model chapter's sweep
    softmax_temperature0: float = _src(paper.SOFTMAX_TEMPERATURE0, "paper §3")  # paper §3: tau_0 = 10
    temperature_decay_steps: int = _src(paper.DECAY_STEPS, "paper §3")  # paper §3: nu_tau
    # OPEN: Eq. 2's tau(t) reaches 0 at t = nu_tau; it is floored so that Eq. 2 stays defined.
    # The floor is a fraction of the network's reward scale, so that both networks end equally
    # greedy: at 0.005, an action 5 % of the reward scale worse than the best is chosen e^-10 as
    # often.  (A fixed floor of 0.1 is 10 % of the walking net's 0-1 scale: it never settles.)
    temperature_floor_fraction: float = _src(
        0.005, "OPEN", {"reach": (0.005, 0.02, 0.1), "walk": (0.005, 0.02, 0.1)},
        "tau(t) reaches 0 at the end of its schedule: floors from nearly greedy (0.5 %) to 10 % of the reward scale",
        equivalence=EQUIVALENT)
    learning_rate0: float = _src(paper.LEARNING_RATE0, "paper §3")  # paper §3: epsilon_0 = 0.05
    learning_rate_decay_steps: int = _src(paper.DECAY_STEPS, "paper §3")  # paper §3: nu_epsilon
    # OPEN: Eq. 3 as printed, max(0,(rho-d)^2), rises again outside the radius; the prose
    # ("zero otherwise") is max(0, rho-d)^2; for rho = 0 neither teaches, "exact_hit" = 1 if d < 0.5.
    reward_reading: str = _src("as_described", "OPEN (Eq. 3)",
                               {"reach": ("as_described", "as_printed"),
                                "walk": ("exact_hit", "as_printed", "as_described")},
                               "Eq. 3 as printed vs its prose; for rho = 0 only an exact-hit reward teaches",
                               excluded={
                                   "reach": {"as_printed": "Eq. 3 as printed rises again outside the radius "
                                             "(16, 9, 4, 1, 0, 1, 4, ...), against the paper's own prose "
                                             "('zero otherwise'): an erratum reading"},
                                   "walk": {"as_printed": "with rho = 0 the printed Eq. 3 is the squared error: "
                                            "it rewards missing, against the prose ('decaying'): an erratum reading",
                                            "as_described": "with rho = 0 the prose's reward is zero for every "
                                            "action: no learning signal, so no walking network (the paper trains one)"}})
    init_hidden_range: float = _src(paper.INIT_HIDDEN_RANGE, "paper §3")  # paper §3: v ~ U(-0.1, 0.1)
    init_output_range: float = _src(paper.INIT_OUTPUT_RANGE, "paper §3")  # paper §3: w ~ U(-1, 1)

    def __post_init__(self) -> None:
        _check_types(self, self.name)
        p = f"{self.name}"
        _check(self.n_actions >= 2, f"{p}.n_actions", self.n_actions, "need >= 2 actions")
        _check(self.action_bin > 0, f"{p}.action_bin", self.action_bin, "must be > 0")
        _check(self.hidden_units >= 1, f"{p}.hidden_units", self.hidden_units, "need >= 1 hidden unit")
        _check(self.reward_radius >= 0, f"{p}.reward_radius", self.reward_radius, "must be >= 0")
        _check(self.softmax_temperature0 > 0, f"{p}.softmax_temperature0",
               self.softmax_temperature0, "must be > 0 (Eq. 2 divides by tau)")
        _check(self.temperature_decay_steps >= 1, f"{p}.temperature_decay_steps",
               self.temperature_decay_steps, "must be >= 1")
        _check(0 < self.temperature_floor_fraction < 1, f"{p}.temperature_floor_fraction",
               self.temperature_floor_fraction,
               "must be in (0, 1): tau(nu_tau) = 0 would make Eq. 2 undefined")
        _check(self.learning_rate0 > 0, f"{p}.learning_rate0", self.learning_rate0, "must be > 0")
        _check(self.learning_rate_decay_steps >= 1, f"{p}.learning_rate_decay_steps",
               self.learning_rate_decay_steps, "must be >= 1")
        _choice(f"{p}.reward_reading", self.reward_reading, REWARD_READINGS)
        _check(self.init_hidden_range >= 0 and self.init_output_range >= 0, f"{p}.init_*_range",
               (self.init_hidden_range, self.init_output_range), "must be >= 0")
        _at_most(f"{p}.n_actions", self.n_actions, MAX_UNITS, "actions")
        _at_most(f"{p}.hidden_units", self.hidden_units, MAX_UNITS, "hidden units")
        _at_most(f"{p}.action_bin", self.action_bin, MAX_CM, "cm (or steps) per action")
        _check(abs(self.action_offset) <= MAX_CM, f"{p}.action_offset", self.action_offset,
               f"between -{MAX_CM:,g} and {MAX_CM:,g} (bounds the run's memory and time)")
        _at_most(f"{p}.reward_radius", self.reward_radius, MAX_CM, "bins")
        _at_most(f"{p}.softmax_temperature0", self.softmax_temperature0, MAX_TEMPERATURE, "")
        _at_most(f"{p}.temperature_decay_steps", self.temperature_decay_steps, MAX_SCHEDULE_STEPS, "steps")
        _at_most(f"{p}.learning_rate0", self.learning_rate0, MAX_LEARNING_RATE, "")
        _at_most(f"{p}.learning_rate_decay_steps", self.learning_rate_decay_steps, MAX_SCHEDULE_STEPS, "steps")
        _at_most(f"{p}.init_hidden_range", self.init_hidden_range, MAX_INIT_RANGE, "")
        _at_most(f"{p}.init_output_range", self.init_output_range, MAX_INIT_RANGE, "")

    @property
    def max_reward(self) -> float:
        """Largest reward Eq. 3 can give under this reading (at zero error)."""
        return 1.0 if self.reward_reading == "exact_hit" else float(self.reward_radius) ** 2

    @property
    def reward_scale(self) -> float:
        """The reward's scale, for the temperature floor: max reward, at least 1 (rho = 0 readings)."""
        return max(self.max_reward, 1.0)

    @property
    def temperature_floor(self) -> float:
        """The floor of tau(t): ``temperature_floor_fraction`` x the reward scale."""
        return self.temperature_floor_fraction * self.reward_scale

    def action_values(self):
        """What each output unit means (cm for reach, steps for walk)."""
        return self.action_offset + self.action_bin * np.arange(self.n_actions)


def default_reach_net() -> NetworkConfig:
    return NetworkConfig(name="reach", n_actions=paper.REACH_ACTIONS, action_offset=paper.INPUT_RANGE_CM[0],
                         action_bin=paper.REACH_ACTION_CM, reward_radius=paper.REACH_REWARD_RADIUS)


def default_walk_net() -> NetworkConfig:
    # Walking: the printed rho = 0 with either printed reading cannot teach (see the model
    # chapter); the default is the minimal change that does: an exact-hit reward.
    return NetworkConfig(name="walk", n_actions=paper.WALK_ACTIONS, action_offset=0.0,
                         action_bin=paper.WALK_ACTION_STEPS, reward_radius=paper.WALK_REWARD_RADIUS,
                         temperature_decay_steps=5_000,
                         learning_rate_decay_steps=200, reward_reading="exact_hit")


@dataclass(frozen=True)
class BodyStandIn:
    """The analytic robot: what the model needs to know of a body, without a simulator.

    The simulated NAO (``replication.robot``) measures the same quantities; see
    :class:`replication.model.bodies.MeasuredBody`.
    """

    # DERIVED from NAO doc: horizontal shoulder->palm reach to a ball centre 3 cm below the
    # shoulder, sqrt(21.9^2 - 3^2) ~ 21.7 cm (shoulder->palm 218.7 mm plus the 12.3 mm palm offset).
    arm_reach_cm: float = _src(21.7, "NAO doc (derived)")
    step_length_cm: float = _src(4.0, "NAO doc / OPEN", (3.0, 4.0, 5.0),
                                 "NAO's default MaxStepX is 4 cm, the paper's step is unpublished; "
                                 "6 cm is past the gait's leg reach")  # NAO doc: MaxStepX default 0.04 m; OPEN for the paper
    estimate_rel_bias: float = _src(0.0, "OPEN", (0.0,), "analytic stand-in only: the simulated "
                                    "NAO measures its own (see estimate_calibration)")  # OPEN: familiar-size estimate's relative bias
    estimate_rel_sd: float = _src(0.03, "OPEN", (0.03,), "analytic stand-in only: the simulated NAO "
                                  "measures its own")  # OPEN: its relative spread (the simulator measures ~1-4 %)
    hand_error_sd_cm: float = _src(0.2, "OPEN", (0.2,), "analytic stand-in only: the simulated "
                                   "reach has no motor noise")  # OPEN: reaching controller's residual scatter
    # OPEN: a relative miscalibration applied to every simulated familiar-size estimate, in
    # training and at test alike (one body).  0: the camera as simulated (bias ~ +0.2 %); +0.03
    # reproduces the previous renderer's ~+3 % bias, to show what a camera bias does to the verdicts.
    estimate_calibration: float = _src(0.0, "OPEN", (0.0, 0.03),
                                       "the camera as simulated, or the previous renderer's +3 % bias")

    def __post_init__(self) -> None:
        _check_types(self, "body")
        _check(self.arm_reach_cm > 0, "body.arm_reach_cm", self.arm_reach_cm, "must be > 0")
        _check(self.step_length_cm > 0, "body.step_length_cm", self.step_length_cm, "must be > 0")
        _check(self.estimate_rel_sd >= 0, "body.estimate_rel_sd", self.estimate_rel_sd, "must be >= 0")
        _check(abs(self.estimate_rel_bias) < 0.5, "body.estimate_rel_bias",
               self.estimate_rel_bias, "use a relative bias between -0.5 and 0.5")
        _check(self.hand_error_sd_cm >= 0, "body.hand_error_sd_cm", self.hand_error_sd_cm,
               "must be >= 0")
        _check(abs(self.estimate_calibration) < 0.5, "body.estimate_calibration", self.estimate_calibration,
               "use a relative miscalibration between -0.5 and 0.5")
        for name in ("arm_reach_cm", "step_length_cm", "hand_error_sd_cm"):
            _at_most(f"body.{name}", getattr(self, name), MAX_CM, "cm")
        _at_most("body.estimate_rel_sd", self.estimate_rel_sd, 10.0, "(a relative spread)")


@dataclass(frozen=True)
class TrainingConfig:
    reach_steps: int = _src(paper.TRAINING_STEPS, "paper §4.3")  # paper §4.3: "trained during 50000 time steps"
    # OPEN: Exp. 2's length is unpublished; one reach schedule (nu_tau = 50,000) long.
    exp2_steps: int = _src(50_000, "OPEN", (25_000, 50_000),
                           "one reach schedule long, or half (the walk net's schedule is 5,000)",
                           equivalence=EQUIVALENT)
    # OPEN: training distances, uniform over [low, high] cm. Default: the whole input range.
    distance_low_cm: float = _src(13.0, "OPEN", (13.0,), "the input range's start, the nearest test ball")
    distance_high_cm: float = _src(142.0, "OPEN", (142.0, 40.0),
                                   "the whole input range, or the near room a seated robot sees")
    # OPEN: Exp. 2 training distances (uniform); default: what the walk net's 0-3 steps can
    # bring within reach (13 cm up to reach + 3 steps).
    exp2_distance_low_cm: float = _src(13.0, "OPEN", (13.0,), "the input range's start")
    exp2_distance_high_cm: float = _src(33.0, "OPEN", (33.0, 60.0, 142.0),
                                        "what 0-3 steps bring within reach; a wider room; the whole "
                                        "input range as in Exp. 1")
    # OPEN: the reach network's input in Exp. 2: the estimate taken before walking ("estimate the
    # distance of an object before it gets close enough to reach for it", paper §4.4) or after.
    exp2_reach_input: str = _src("pre_walk", "OPEN", EXP2_REACH_INPUTS,
                                 "§4.4 reads as the estimate before walking; after walking is the alternative")
    # OPEN: Exp. 2 starts from Exp. 1's reach weights (the developmental path), and restarts the
    # reach schedules (tau_0 again) as the walking network's training "begins with a high tau".
    exp2_reach_from_exp1: bool = _src(True, "OPEN", (True, False),
                                      "the developmental path, or Exp. 2 from fresh weights")
    exp2_restart_reach_schedule: bool = _src(True, "OPEN", (True, False),
                                             "'begins with a high tau' (§4.4), or Exp. 1's schedules continued")
    # OPEN: walking reward: exact hit on the steps actually needed, or the reach reward it led to.
    walk_reward: str = _src("steps_needed", "OPEN", WALK_REWARDS,
                            "the steps the ball needs, or the reach reward the walk led to")
    # OPEN: reach error in Eq. 3 as the continuous hand error in bins, or rounded to whole bins.
    reach_error: str = _src("continuous", "OPEN", REACH_ERRORS,
                            "the hand error in bins as measured, or rounded to whole bins (the bin distance of Eq. 3)",
                            equivalence=EQUIVALENT)
    chunk_steps: int = _src(2_000, "implementation")  # random draws are made per seed in chunks of this many steps

    def __post_init__(self) -> None:
        _check_types(self, "training")
        _check(self.reach_steps >= 1, "training.reach_steps", self.reach_steps, "must be >= 1")
        _check(self.exp2_steps >= 1, "training.exp2_steps", self.exp2_steps, "must be >= 1")
        _check(0 < self.distance_low_cm < self.distance_high_cm, "training.distance_low_cm/high_cm",
               (self.distance_low_cm, self.distance_high_cm), "need 0 < low < high")
        _check(0 < self.exp2_distance_low_cm < self.exp2_distance_high_cm,
               "training.exp2_distance_low_cm/high_cm",
               (self.exp2_distance_low_cm, self.exp2_distance_high_cm), "need 0 < low < high")
        _choice("training.exp2_reach_input", self.exp2_reach_input, EXP2_REACH_INPUTS)
        _choice("training.walk_reward", self.walk_reward, WALK_REWARDS)
        _choice("training.reach_error", self.reach_error, REACH_ERRORS)
        _check(self.chunk_steps >= 1, "training.chunk_steps", self.chunk_steps, "must be >= 1")
        _at_most("training.reach_steps", self.reach_steps, MAX_STEPS, "steps")
        _at_most("training.exp2_steps", self.exp2_steps, MAX_STEPS, "steps")
        _at_most("training.chunk_steps", self.chunk_steps, 1_000_000, "steps")
        _at_most("training.distance_high_cm", self.distance_high_cm, MAX_CM, "cm")
        _at_most("training.exp2_distance_high_cm", self.exp2_distance_high_cm, MAX_CM, "cm")


@dataclass(frozen=True)
class ProtocolConfig:
    """Paper §4.2-4.4: the robot decides whether to reach for a ball at each test distance."""

    distances_cm: tuple[float, ...] = _src(PAPER_DISTANCES_CM, "paper §4.2")  # paper §4.2
    # OPEN: where the test distances stand.  The paper printed 13/15/21/23/26 cm and says why:
    # two "easily" reachable, one "precisely at the border", two "clearly outside", chosen "to
    # reflect [its robot's] size".  "border" keeps that design on this body: the printed offsets
    # from the paper's border (-8/-6/0/+2/+5 cm) added to this robot's measured success border;
    # "printed" uses the printed numbers as they stand.  The principle that picks the default: a
    # replication tests the paper's design (each distance's role), not its robot's numbers -- on
    # this body the printed 23 cm lies inside the border's own input unit, not "clearly outside".
    distance_anchor: str = _src("border", "OPEN", DISTANCE_ANCHORS,
                                "the paper's design (offsets from its robot's border) on this body, "
                                "or its printed numbers")
    trials_per_distance: int = _src(paper.TRIALS_PER_DISTANCE, "paper §4.3")  # paper §4.3: "Each test trial is repeated 10 times"
    # OPEN: decision rule. "max_q_threshold": reach iff max_k Q(x, k) > threshold.
    decision_rule: str = _src("max_q_threshold", "OPEN", DECISION_RULES,
                              "unpublished: a threshold on the best Q, or a soft choice around it")
    # OPEN: threshold as a fraction of the reach reward scale. Default: the reward of a reach that
    # just meets the success criterion (1 cm hand error): (rho - 1)^2 / rho^2 = 9/16.
    threshold_fraction: float | None = _src(None, "OPEN", (None, 0.25, 0.75),
                                            "the reward of a just-successful reach (9/16), or a quarter "
                                            "and three quarters of the maximal reward")
    success_tolerance_cm: float = _src(1.0, "task definition / OPEN", (0.75, 1.0, 1.25),
                                       "the paper's < 1 cm; what the body counts as within reach "
                                       "(the steps a ball needs) is a modelling choice either side")  # task spec: palm-to-ball centre < 1 cm is a success
    decision_temperature: float = _src(1.0, "OPEN", (1.0,), "only for the softmax decision rule")  # only for "softmax_reach_vs_rest"
    noise_fraction: float = _src(paper.NOISE_FRACTION, "paper §4.2")  # paper §4.2: "random variation on 20% of the robot's decisions"
    noise_mechanism: str = _src("coin", "OPEN", NOISE_MECHANISMS,
                                "the 20 % 'random variation' as a fair coin, an inverted decision, or none",
                                excluded={"none": "the paper states a random variation on 20 % of the decisions "
                                          "(§4.2): a protocol without it drops a stated part of the test"})  # OPEN: on a noisy trial the decision is a fair coin

    def __post_init__(self) -> None:
        _check_types(self, "protocol")
        _check(len(self.distances_cm) >= 1 and all(d > 0 for d in self.distances_cm),
               "protocol.distances_cm", self.distances_cm, "give positive distances in cm")
        _check(self.trials_per_distance >= 1, "protocol.trials_per_distance",
               self.trials_per_distance, "must be >= 1")
        _at_most("protocol.trials_per_distance", self.trials_per_distance, MAX_TRIALS, "trials")
        _at_most("protocol.distances_cm", len(self.distances_cm), MAX_DISTANCES, "distances")
        _at_most("protocol.distances_cm", max(self.distances_cm), MAX_CM, "cm")
        _at_most("protocol.success_tolerance_cm", self.success_tolerance_cm, MAX_CM, "cm")
        _at_most("protocol.decision_temperature", self.decision_temperature, MAX_TEMPERATURE, "")
        _choice("protocol.decision_rule", self.decision_rule, DECISION_RULES)
        if self.threshold_fraction is not None:
            _check(0 <= self.threshold_fraction <= 1, "protocol.threshold_fraction",
                   self.threshold_fraction, "a fraction of the maximal reward, in [0, 1], or None")
        _check(self.success_tolerance_cm > 0, "protocol.success_tolerance_cm",
               self.success_tolerance_cm, "must be > 0")
        _check(self.decision_temperature > 0, "protocol.decision_temperature",
               self.decision_temperature, "must be > 0")
        _check(0 <= self.noise_fraction <= 1, "protocol.noise_fraction", self.noise_fraction,
               "a probability in [0, 1]")
        _choice("protocol.noise_mechanism", self.noise_mechanism, NOISE_MECHANISMS)
        _choice("protocol.distance_anchor", self.distance_anchor, DISTANCE_ANCHORS)

    def test_distances_cm(self, success_border_cm: float) -> tuple[float, ...]:
        """The distances the robot is tested at (cm ahead of the shoulder), on a body whose
        measured success border is ``success_border_cm``: the printed ones, or (``border``) their
        offsets from the paper's 21 cm added to this border, rounded to 0.01 cm."""
        if self.distance_anchor == "printed":
            return tuple(float(d) for d in self.distances_cm)
        import math

        if not math.isfinite(success_border_cm) or success_border_cm <= 0:
            raise ConfigError(f"protocol.distance_anchor = 'border' needs the body's success border, "
                              f"got {success_border_cm!r}: use distance_anchor = 'printed'")
        out = tuple(round(float(success_border_cm) + d - PAPER_BORDER_CM, 2) for d in self.distances_cm)
        _check(all(d > 0 for d in out), "protocol.distances_cm", self.distances_cm,
               f"with the border anchor ({success_border_cm:.2f} cm) every distance must stay > 0")
        return out


@dataclass(frozen=True)
class RobotSetup:
    """The simulated NAO's scene and sampling (:mod:`replication.robot`): where the ball stands and
    how often the robot looks at it while its body is measured.  The paper shows a ball on a stand
    and gives no count, height or placement tolerance; the analytic stand-in reads none of these."""

    training_trials: int = _src(160, "OPEN", (160,),
                                "the paper's count is unknown: enough camera trials to cover the "
                                "input range about one per input unit twice over; unswept")
    # One body: one bound for the sideways jitter of the camera trials (anywhere within it), the
    # walk-then-reach table's lateral grid and the test presentations (at the grid's offsets).
    lateral_jitter_cm: float = _src(1.0, "OPEN", (1.0,),
                                    "a hand-placed ball stands within about a centimetre of the line; "
                                    "the same jitter in training and at test; unswept")
    ball_below_shoulder_cm: float = _src(3.0, "OPEN", (3.0,),
                                         "a ball on a stand at about chest height (the paper's photo); "
                                         "the robot chapter measures the border at 0-6 cm; unswept")

    def __post_init__(self) -> None:
        _check_types(self, "robot")
        _check(self.training_trials >= 8, "robot.training_trials", self.training_trials,
               "give at least 8 trials (the camera's estimate needs several per part of the range)")
        _at_most("robot.training_trials", self.training_trials, MAX_TRIALS, "trials")
        _check(0 <= self.lateral_jitter_cm <= 10, "robot.lateral_jitter_cm", self.lateral_jitter_cm,
               "give 0-10 cm (a ball further off the line is no longer straight ahead)")
        _check(0 <= self.ball_below_shoulder_cm <= 6, "robot.ball_below_shoulder_cm", self.ball_below_shoulder_cm,
               "give 0-6 cm below the shoulder (the heights the robot chapter's border search is measured on)")


@dataclass(frozen=True)
class ReplicationConfig:
    coding: InputCoding = field(default_factory=InputCoding)
    reach: NetworkConfig = field(default_factory=default_reach_net)
    walk: NetworkConfig = field(default_factory=default_walk_net)
    body: BodyStandIn = field(default_factory=BodyStandIn)
    training: TrainingConfig = field(default_factory=TrainingConfig)
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)
    robot: RobotSetup = field(default_factory=RobotSetup)

    def __post_init__(self) -> None:
        reach_top = self.reach.action_values()[-1]
        _check(self.training.distance_low_cm >= self.coding.low_cm
               and self.training.distance_high_cm <= self.coding.high_cm,
               "training.distance_low_cm/high_cm",
               (self.training.distance_low_cm, self.training.distance_high_cm),
               f"training distances must lie inside the input range "
               f"[{self.coding.low_cm}, {self.coding.high_cm}] cm")
        _check(self.training.exp2_distance_low_cm >= self.coding.low_cm
               and self.training.exp2_distance_high_cm <= self.coding.high_cm,
               "training.exp2_distance_low_cm/high_cm",
               (self.training.exp2_distance_low_cm, self.training.exp2_distance_high_cm),
               f"Exp. 2 distances must lie inside the input range "
               f"[{self.coding.low_cm}, {self.coding.high_cm}] cm")
        _check(reach_top > self.body.arm_reach_cm, "reach.n_actions", self.reach.n_actions,
               f"the reach actions must extend past the arm's reach ({self.body.arm_reach_cm} cm) "
               "for the border of reachable space to be learnable")
        if self.protocol.decision_rule == "max_q_threshold" and self.protocol.threshold_fraction is None:
            _check(self.reach.reward_radius > self.protocol.success_tolerance_cm
                   or self.reach.reward_reading == "exact_hit",
                   "reach.reward_radius", self.reach.reward_radius,
                   "the default threshold needs rho > success tolerance; set "
                   "protocol.threshold_fraction explicitly")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)


#: Each section's class by name (the two network sections share one).
_SECTIONS = {"coding": InputCoding, "reach": NetworkConfig, "walk": NetworkConfig, "body": BodyStandIn,
             "training": TrainingConfig, "protocol": ProtocolConfig, "robot": RobotSetup}

def override(cfg: ReplicationConfig, **changes: Any) -> ReplicationConfig:
    """Return ``cfg`` with dotted fields replaced, e.g. ``override(cfg, **{"reach.hidden_units": 5})``.

    Unknown field names raise :class:`ConfigError` (no silent typos in a sweep).
    """
    grouped: dict[str, dict[str, Any]] = {}
    top: dict[str, Any] = {}
    for key, value in changes.items():
        key = key.replace("__", ".")
        if "." in key:
            section, name = key.split(".", 1)
            grouped.setdefault(section, {})[name] = value
        else:
            top[key] = value
    for section, vals in grouped.items():
        if not hasattr(cfg, section):
            raise ConfigError(f"unknown config section {section!r}: use one of "
                              f"{', '.join(f.name for f in dataclasses.fields(cfg))}")
        sub = getattr(cfg, section)
        names = {f.name for f in dataclasses.fields(sub)}
        bad = set(vals) - names
        if bad:
            raise ConfigError(f"unknown field(s) {sorted(bad)} in {section}: use one of {sorted(names)}")
        top[section] = dataclasses.replace(sub, **vals)
    return dataclasses.replace(cfg, **top)
