"""The deviations table: every place this replication had to choose ("Deviations and open choices").

Each row of :data:`CHOICES` names the configuration fields it covers (``fields``); its "default
here" is read from the configuration (a function of the context), never typed, wherever the
choice is a config field.  Rows without fields are the **registry of non-config choices**
(:func:`non_config_choices`: the simulator's substitutes, the infant data's reconstruction, the
statistics); every config field the metadata marks OPEN (:func:`open_fields`) has a row (test).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

from ...core import paper
from ...core.config import ReplicationConfig
from ...study.sensitivity import ACTION_WIDE_UNITS_HIGH_CM

Default = Union[str, Callable[..., str]]


@dataclass(frozen=True)
class Choice:
    """One place the replication had to choose: ``choice`` (what), ``paper`` (what the paper says),
    ``default`` (the reading used: text, or a function of the context for a config value), ``why``
    (why, and where the alternative is shown), ``shown_in`` (the chapters), ``fields`` (the
    config keys it covers; empty for a non-config choice) and, for a choice the robot chapter's
    table of modelling choices also lists, its ``status`` there."""

    choice: str
    paper: str
    default: Default
    why: str
    shown_in: str
    fields: tuple[str, ...] = ()
    #: how the robot chapter's table of modelling choices classes it (rows shown there only)
    status: str = ""

    def default_text(self, ctx) -> str:
        return self.default(ctx) if callable(self.default) else self.default


def _key(field: str) -> Callable[..., str]:
    """``"as described in the text (`reach.reward_reading`)"``: the field's value in the context's
    config, in words, and the field as code."""
    from ..sentences import value_label

    section, name = field.split(".")
    return lambda ctx: f"{value_label(getattr(getattr(ctx.cfg, section), name))} (`{field}`)"


def _floor(ctx) -> str:
    c = ctx.cfg
    return (f"floor = {c.reach.temperature_floor_fraction} × reward scale "
            f"(reach {c.reach.temperature_floor:g}, walk {c.walk.temperature_floor:g})")


def _units(ctx) -> str:
    c, r = ctx.cfg.coding, ctx.cfg.reach
    return (f"{c.n_units} over {c.low_cm:g}–{c.high_cm:g} cm ({(c.high_cm - c.low_cm) / c.n_units:.2f} cm each) "
            f"vs {r.n_actions} outputs of {r.action_bin:g} cm")


def _anchor(ctx) -> str:
    from ..sentences import value_label

    return (f"{value_label(ctx.cfg.protocol.distance_anchor)} (`protocol.distance_anchor`): "
            f"{', '.join(f'{d:g}' for d in ctx.results.distances_cm)} cm")


def _calibration(ctx) -> str:
    t = ctx.robot_data["trials"]
    bias = 100 * float(np.mean(np.array(t["estimate_cm"]) / np.array(t["true_cm"]) - 1))
    return f"the simulated camera as it is (bias {bias:+.2f} %, measured)"


def _ball_heights_swept(ctx) -> str:
    from ...robot import margins

    return f"{min(margins.BALL_HEIGHTS_CM):g}-{max(margins.BALL_HEIGHTS_CM):g} cm swept for the reach border's margins"


def _robot_trials(ctx) -> str:
    from ...robot.training_data import RobotDataConfig
    from ...study.experiments import run_config  # quick mode measures fewer
    c = RobotDataConfig.for_run(run_config(ctx.cfg, ctx.spec))
    return f"{c.n_trials} camera trials over {c.distance_low_cm:g}-{c.distance_high_cm:g} cm"


def _lateral(ctx) -> str:
    """Where a jittered ball stands sideways: the lateral grid of the run's jitter
    (:func:`replication.model.bodies.offsets_on_grid`), in training and at test."""
    from ...robot.command_outcomes import lateral_grid

    grid = lateral_grid(ctx.cfg.robot.lateral_jitter_cm)
    return ("one of " + ", ".join(f"{y:g}" for y in grid) + " cm, each equally likely, in training "
            "and at test (the run's seeded jitter)")


def _reach_duration(ctx) -> str:
    from ...robot import reach, sim

    return f"every dynamic reach runs {reach.REACH_SECONDS:g} s of simulated time at {1 / sim.TIME_STEP:.0f} Hz"


CHOICES: tuple[Choice, ...] = (
    Choice("Eq. 3 (reward)", "printed max(0, (ρ − d)²) never clips; text: zero outside the radius",
           _key("reach.reward_reading"), "follows the text; as printed shown in Exp. 1 and swept",
           "model, Exp. 1, scorecard", ("reach.reward_reading",)),
    Choice("Eq. 3's distance d", "the hand's error in bins; continuous or whole bins not said",
           _key("training.reach_error"), "the measured error as it is; rounding to whole bins swept",
           "model", ("training.reach_error",)),
    Choice("Walking reward, ρ = 0", "both printed readings give no usable signal", _key("walk.reward_reading"),
           "the minimal change that can teach; printed readings computed", "model",
           ("walk.reward_reading", "training.walk_reward")),
    Choice("Hidden units H", "not published", lambda ctx: f"H = {ctx.cfg.reach.hidden_units}",
           "a middle value, set before any run; 5 and 50 are swept", "model, scorecard",
           ("reach.hidden_units", "walk.hidden_units")),
    Choice("τ(t) at and after ν_τ", "τ reaches 0 (Eq. 2 undefined)", _floor,
           "keeps Eq. 2 defined; both nets end equally greedy; swept", "model, Exp. 2",
           ("reach.temperature_floor_fraction", "walk.temperature_floor_fraction")),
    Choice("Ball's sideways position", "not said (the ball is placed ahead of the robot)", _lateral,
           "one body: the palm table is measured at these offsets, so no palm is interpolated between "
           "them (interpolation missed the executed error at the border)", "robot, Exp. 2",
           ("robot.lateral_jitter_cm",)),
    Choice("Robot trials", "'real data collected with the use of our robot' (no count)", _robot_trials,
           "stratified to cover the range evenly; unswept", "robot", ("robot.training_trials",)),
    Choice("Training body", "'real data collected with the use of our robot'",
           "every reach command (13-74 cm) executed after 0-3 steps in the simulator; palm measured",
           "train on what the test body does (one body)", "robot, Exp. 2"),
    Choice("Walking-enabled outcome", "the robot walked, reached and grasped the ball",
           "each chosen command's cell of the walk-then-reach table (the free robot, measured in the simulator)",
           "every command the networks can issue for a test ball is a cell of the table, and executing it again "
           "reproduces the cell to the bit (tested), so executing it again would check nothing; a ball between "
           "the table's sideways offsets is not tested", "Exp. 2"),
    Choice("ε(t) at t = 0", "⌈0⌉ = 0", "steps count from 1", "ε(1) = ε₀", "model"),
    Choice("'decreases exponentially'", "formulas are linear / harmonic", "formulas as printed",
           "the formulas are explicit", "model"),
    Choice("Input units", _units, "as printed", f"{paper.REACH_ACTION_CM:g} cm units ({paper.INPUT_RANGE_CM[0]:g}-{ACTION_WIDE_UNITS_HIGH_CM:g} cm) swept",
           "model, Exp. 2, scorecard"),
    Choice("Estimates outside 13-142 cm", "not said; 13 cm is a test distance at the edge",
           _key("coding.out_of_range"), "counted in the results file", "model", ("coding.out_of_range",)),
    Choice("Reach action range", f"{paper.REACH_ACTIONS} actions, {paper.REACH_ACTION_CM:g} cm bins, offset unstated", "13-74 cm",
           "starts where the input starts", "model", ("reach.action_offset", "walk.action_offset")),
    Choice("Training distances", "not said", "uniform over the input range", "40 cm swept", "scorecard",
           ("training.distance_low_cm", "training.distance_high_cm")),
    Choice("Decision rule", "Q-values distinguish reachable from not; no rule",
           lambda ctx: f"max-Q > reward of a {ctx.cfg.protocol.success_tolerance_cm:g} cm reach",
           "set by the reward scale and the success criterion; swept", "Exp. 1, scorecard",
           ("protocol.decision_rule", "protocol.threshold_fraction", "protocol.decision_temperature")),
    Choice("20 % random variation", "mechanism not said", "fair coin on 20 % of trials", "'flip' and 'none' swept",
           "Exp. 1, scorecard", ("protocol.noise_mechanism",)),
    Choice("Exp. 2 episode", "'steps for walking and the remaining distance for reaching'",
           "reach net reads the pre-walk estimate", "the paper's 'before it gets close enough'; post-walk swept",
           "Exp. 2, scorecard", ("training.exp2_reach_input",)),
    Choice("Exp. 2 start and length", "not said",
           lambda ctx: f"from Exp. 1 weights, schedules restarted, {ctx.cfg.training.exp2_steps:,} steps",
           "one reach schedule long; fresh weights, continued schedules and 25,000 steps swept, all three in "
           "the multiverse", "Exp. 2, scorecard",
           ("training.exp2_reach_from_exp1", "training.exp2_restart_reach_schedule", "training.exp2_steps")),
    Choice("Exp. 2 training range", "not said",
           lambda ctx: f"{ctx.cfg.training.exp2_distance_low_cm:g}-{ctx.cfg.training.exp2_distance_high_cm:g} cm",
           "what 0-3 steps bring within reach; 60 and 142 cm swept and in the multiverse",
           "Exp. 2, scorecard", ("training.exp2_distance_low_cm", "training.exp2_distance_high_cm")),
    Choice("Test distances", "13, 15, 21, 23, 26 cm, chosen 'to reflect [the robot's] size'", _anchor,
           "the paper's design (offsets from its border) on this body; the printed numbers on the landing page "
           "and in the multiverse", "Exp. 1, intro, scorecard", ("protocol.distance_anchor",)),
    Choice("Success tolerance", f"'the error of the reaching distance was less than {paper.WALKING_REACH_ERROR_CM:g} cm'",
           lambda ctx: f"< {ctx.cfg.protocol.success_tolerance_cm:g} cm (also sets the steps a ball needs)",
           "0.75 and 1.25 cm swept and in the multiverse", "Exp. 2, scorecard",
           ("protocol.success_tolerance_cm",), "task definition"),
    Choice("Step length", "not said; NAO default MaxStepX 4 cm",
           lambda ctx: f"{ctx.cfg.body.step_length_cm:g} cm commanded, each step count's advance measured",
           "3 and 5 cm swept (6 cm is beyond this gait's leg reach)", "robot, scorecard", ("body.step_length_cm",),
           "published default, OPEN for the paper"),
    Choice("Camera calibration", "not said (a real NAO's familiar-size estimate has some bias)", _calibration,
           "+3 % (the previous renderer's bias) swept and in the multiverse", "robot, Exp. 1, Exp. 2, scorecard",
           ("body.estimate_calibration",)),
    Choice("Analytic stand-in body (no simulator)", "not applicable: the paper used a real NAO",
           lambda ctx: (f"estimate bias {100 * ctx.cfg.body.estimate_rel_bias:g} %, spread "
                        f"{100 * ctx.cfg.body.estimate_rel_sd:g} %, hand error SD {ctx.cfg.body.hand_error_sd_cm:g} cm"), "used only when the simulator is off; the simulated "
           "NAO measures its own", "model",
           ("body.estimate_rel_bias", "body.estimate_rel_sd", "body.hand_error_sd_cm")),
    Choice("Ball height", "a ball on a stand (photo); height not said",
           lambda ctx: f"{ctx.cfg.robot.ball_below_shoulder_cm:g} cm below the shoulder", _ball_heights_swept, "robot",
           ("robot.ball_below_shoulder_cm",), status="OPEN (height swept above)"),
    Choice("Reaching controller", "RBF module", "best pose (global search) + position control",
           "same role; failures are physical", "robot",
           status="substitute"),
    Choice("Reach duration", "not said", _reach_duration,
           "the free robot's palm is still creeping at the end, so a reach that stops when the arm has "
           "settled moves the palm by more than the simulation's run-to-run scale wherever it saves time; "
           "measured on every command of the walk-then-reach table (benchmarks/check_settle_criterion.py) "
           "and not adopted", "robot"),
    Choice("Walking", "NAO built-in LIPM walk", "quasi-static step-to gait", "stable in simulation; achieved step measured",
           "robot", status="substitute"),
    Choice("Distance reference point", "not said", "shoulder joint, horizontally",
           f"reproduces the ~{paper.BORDER_CM:g} cm border from the published arm", "robot", status="OPEN"),
    Choice("Infant data", "unpublished", "reconstructed (labelled everywhere)",
           "drop-in real data via REPLICATION_INFANT_DATA", "infants, statistics"),
    Choice("Far distances (infants)", "not defined", "47, 60, 70 cm", "beyond the assumed 42 cm border (claims.json)",
           "statistics"),
    Choice("Trials per distance (infants)", "unpublished", "3 in the reconstruction", "power computed at 3; OPEN",
           "statistics"),
    Choice("Study 2 distances", "unpublished", "Study 1's (30-70 cm)", "the schema allows others per study",
           "infants, statistics"),
    Choice("Infant tests", "'significantly'; no test named",
           "one pre-declared primary test per claim (permutation / sign-flip / TOST)",
           "size checked by simulation at 8 a group; GEE and ML mixed model secondary", "statistics"),
    Choice("Infant distances on the robot's scale (Fig. 4a)", "one figure, two scales",
           "matched by the reach border ratio in the figure; by order in the match rule",
           "the paper pairs the five distances in one plot", "Exp. 1, scorecard"),
)

COLUMNS = ("choice", "what the paper says", "default here", "why / alternative", "shown in")


def open_fields(cfg: ReplicationConfig | None = None) -> list[str]:
    """Every config field whose metadata marks its source OPEN (the paper leaves it open), as
    ``"section.name"`` in the configuration's order."""
    cfg = cfg or ReplicationConfig()
    return [f"{sec.name}.{f.name}" for sec in dataclasses.fields(cfg)
            for f in dataclasses.fields(getattr(cfg, sec.name)) if "OPEN" in f.metadata.get("source", "")]


def non_config_choices() -> tuple[Choice, ...]:
    """The registry of choices that are not config fields (the simulator's substitutes, the
    infant data, the statistics): the rows of :data:`CHOICES` without fields."""
    return tuple(c for c in CHOICES if not c.fields)


def robot_rows(ctx) -> list[tuple[str, str, str]]:
    """The choices the robot chapter's table of modelling choices shares with this table (those
    with a ``status``), as that table shows them: (choice: default here, what the paper says, status)."""
    return [(f"{c.choice}: {c.default_text(ctx)}", _text(c.paper, ctx), c.status) for c in CHOICES if c.status]


def _text(value, ctx) -> str:
    return value(ctx) if callable(value) else value


def deviations_table(ctx):
    """The deviations table: one row per :data:`CHOICES` entry, config values read from ``ctx.cfg``."""
    import pandas as pd

    return pd.DataFrame([(c.choice, _text(c.paper, ctx), c.default_text(ctx), _text(c.why, ctx), c.shown_in)
                         for c in CHOICES], columns=list(COLUMNS))


def moves_per_choice(sens: dict) -> list[dict]:
    """Per swept choice and value (the sensitivity table's rows after the defaults'), the verdicts
    it moves, as "claim: default → verdict", or "—" when it moves none."""
    base = sens["rows"][0]["verdicts"]
    rows = []
    for r in sens["rows"][1:]:
        moved = [f"{sens['claim_labels'][c]}: {base[c]} → {r['verdicts'][c]}" for c in sens["claims"]
                 if r["verdicts"][c] != base[c]]
        rows.append({"choice": r["choice"], "value": str(r["value"]), "verdicts it moves": "; ".join(moved) or "—"})
    return rows


def _readable(rows: list[dict]) -> list[dict]:
    """Rows whose ``choice`` and ``value`` are shown in the reader's words (config keys and codes named)."""
    from ..sentences import choice_text, reading_text

    return [{**r, "choice": choice_text(str(r["choice"])), "value": reading_text(str(r["value"]))} for r in rows]


def page(ctx):
    """The deviations chapter: the deviations table, the open choices, and the sensitivity runs
    (their verdicts, the readings, which verdicts each choice moves and what each claim depends on)."""
    import pandas as pd

    from ...study import sensitivity
    from .. import sentences
    from .page import Page

    page = Page(figures=("fig-sensitivity",))
    sens = ctx.sensitivity
    page.table("deviations", deviations_table(ctx),
               "Every place this replication had to choose: what the paper says, the default and where the alternative is shown")
    page.table("open_choices", _open_choices_table(),
               "The open choices: default, the plausible values swept, and why", scroll=True)
    from ...core.declaration import declaration
    from .multiverse_tables import declaration_table

    page.table("declaration", declaration_table(declaration()),
               "The multiverse's declaration: every value of every open choice with more than one, its class "
               "(equivalent, uncertain, or not equivalent: not sampled) and the reason", scroll=True)
    page.table("runs", pd.DataFrame(_readable([{"choice": r["choice"], "value": str(r["value"]),
                                      **{sens["claim_labels"][c]: r["verdicts"][c] for c in sens["claims"]},
                                      "Exp. 1 border (cm)": "—" if r["exp1_border_true_cm"] is None
                                      else round(r["exp1_border_true_cm"], 1)} for r in sens["rows"]])),
               "The sensitivity runs, one row per open choice and value: each claim's verdict and the Exp. 1 border (cm)",
               scroll=True)
    page.table("readings", sensitivity.readings_table(
        sens, tolerance_cm=ctx.cfg.protocol.success_tolerance_cm, label=lambda c, v: f"{sentences.choice_text(c)}: {sentences.reading_text(v)}"),
               "Every reading of the open choices: Exp. 1 border (cm), Exp. 2 reach rates (%) and walking-enabled outcomes",
               scroll=True)
    page.table("moves", pd.DataFrame(_readable(moves_per_choice(sens))),
               "Verdicts each open choice moves (computed from the sensitivity runs)")
    base = sens["rows"][0]["verdicts"]
    moved = sensitivity.moved_verdicts(sens)
    page.table("depends", pd.DataFrame([{"claim": sens["claim_labels"][c], "default verdict": base[c],
                                         "same under every choice swept": "yes" if not moved[c] else "no",
                                         "choices that change it": "; ".join(
                                             f"{sentences.choice_text(str(ch))} = {sentences.reading_text(str(v))} ({verdict})"
                                             for ch, v, verdict in moved[c]) or "-"}
                                        for c in sens["claims"]]),
               "Per claim: its default verdict, whether every swept choice keeps it, and the choices that change it",
               scroll=True)
    return page


def _open_choices_table():
    """Every OPEN field with the values it could plausibly take and why (declared in the config
    before any sweep; the sensitivity analysis reruns the pipeline at each non-default value)."""
    import pandas as pd

    from ...core.config import open_choices
    from ..sentences import choice_label, value_label
    from .tables import code_raw

    return pd.DataFrame([{"choice": choice_label(c["field"]), "config key": f"`{c['field']}`",
                          "default": value_label(c["default"]),
                          "plausible values": ", ".join(map(value_label, c["plausible"])),
                          "swept": "yes" if len(c["plausible"]) > 1 else "no (one value)", "why": code_raw(c["why"])}
                         for c in open_choices()])
