"""The paper's printed facts, in one place: the numbers it states, its robot and model claims and
its own words about its figures (Grzyb, Castelló & del Pobil, RobotDoC 2012; the infant claims
live in ``data/infants/claims.json``).

The config's defaults (:mod:`replication.core.config`), the test design (:mod:`replication.core.roles`), the
scorecard's claim texts and the figures' captions read them here; nothing here is a result.  Each
fact names its section.
"""
from __future__ import annotations

# --- §3: the model ------------------------------------------------------------------------
#: "cover the range of distances from 13cm up to 142cm" with "n (n = 62) binary neurons".
INPUT_RANGE_CM = (13.0, 142.0)
INPUT_UNITS = 62
#: The reach network's output: 62 actions of 1 cm; the walking network's: 4 actions of 1 step.
REACH_ACTIONS, REACH_ACTION_CM = 62, 1.0
WALK_ACTIONS, WALK_ACTION_STEPS = 4, 1.0
#: Eq. 3's reward radius rho: 4 (reach), 0 (walk).
REACH_REWARD_RADIUS, WALK_REWARD_RADIUS = 4.0, 0.0
#: Eqs. 2 and 5: tau_0 = 10 and epsilon_0 = 0.05, both decaying over nu_tau = nu_epsilon = 50,000 steps.
SOFTMAX_TEMPERATURE0 = 10.0
LEARNING_RATE0 = 0.05
DECAY_STEPS = 50_000
#: Initial weights: v ~ U(-0.1, 0.1) (input -> hidden), w ~ U(-1, 1) (hidden -> output).
INIT_HIDDEN_RANGE, INIT_OUTPUT_RANGE = 0.1, 1.0

# --- §4: the experiments ------------------------------------------------------------------
#: §4.3: "trained during 50000 time steps".
TRAINING_STEPS = 50_000
#: §4.2: five test distances around the robot's border, 21 cm "precisely at the border".
TEST_DISTANCES_CM = (13.0, 15.0, 21.0, 23.0, 26.0)
BORDER_CM = 21.0
#: §4.3: "Each test trial is repeated 10 times".
TRIALS_PER_DISTANCE = 10
#: §4.2: "random variation on 20% of the robot's decisions".
NOISE_FRACTION = 0.2
#: §4.4, walking enabled: "reaching error < 1 cm".
WALKING_REACH_ERROR_CM = 1.0

# --- §2: the infant studies ---------------------------------------------------------------
INFANTS_PER_GROUP = 8


def _cm(values) -> str:
    return ", ".join(f"{v:g}" for v in values)


#: The robot and model claims: {id: (the claim, the paper's section)}.
CLAIMS = {
    "border": (f"The border of reachable space emerges at about {BORDER_CM:g} cm", "§3, §4.2"),
    "exp1_pattern": (f"Exp. 1: the robot reaches for near balls (the paper's {_cm(TEST_DISTANCES_CM[:2])} cm) "
                     f"but not far ones ({_cm(TEST_DISTANCES_CM[3:])} cm)", "§4.2-4.3, Fig. 4a"),
    "exp1_infant_match": ("Exp. 1 closely matches 12-month-old non-walking infants", "§4.3, Fig. 4a"),
    "exp2_became_reachable": ("Exp. 2 (walking blocked): the previously unreachable far distances "
                              f"(the paper's {' and '.join(f'{d:g}' for d in TEST_DISTANCES_CM[3:])} cm) "
                              "became reachable", "§4.4, Fig. 4b"),
    "exp2_near_space_kept": ("Exp. 2 (walking blocked): near space stays reachable (no distance "
                             "reached in Exp. 1 is given up)", "§4.4-5 (implied)"),
    "exp2_walking_enabled": ("Walking enabled: the robot walked, reached and grasped in all cases, "
                             f"reaching error < {WALKING_REACH_ERROR_CM:g} cm", "§4.4"),
    "training_length": (f"The reach network needs about {TRAINING_STEPS:,} training steps", "§4"),
}

ROBOT_CLAIMS = [{"id": cid, "claim": text, "section": section} for cid, (text, section) in CLAIMS.items()]

#: The paper's own words about each figure it shows (its images are not available): the caption,
#: and the sentence that states what the figure shows.  Quotations, shown beside the reproduced
#: figures; nothing here is a result.
PAPER_FIGURES = {
    "fig1": {"label": "Paper Fig. 1", "section": "§2",
             "caption": "Mean percentage of reaches to objects placed at far distances for 12-month "
                        "olds: non-walkers, walkers with help, and independent walkers.",
             "claim": "As is clearly seen, walkers (with and without help) reached more for distant "
                      "distances than non-walkers."},
    "fig4a": {"label": "Paper Fig. 4a", "section": "§4",
              "caption": "Mean reaching attempts to various distances in the empirical experiment with "
                         "infants and the robot experiment.",
              "claim": "As it can be seen, the results obtained with the robot closely match the "
                       "empirical results with human infants."},
    "fig4b": {"label": "Paper Fig. 4b", "section": "§4",
              "caption": "Mean reaching attempts to various distances in the empirical experiment with "
                         "infants and the robot experiment.",
              "claim": "It can be seen, that the representation of the near space has changed, and the "
                       "distances that previously were unreachable now became reachable."},
}


def paper_figure_note(fig_id: str) -> str:
    """Markdown for the box beside a reproduced figure: the paper's caption and claim, quoted."""
    f = PAPER_FIGURES[fig_id]
    return (f"**{f['label']} in the paper** ({f['section']}; the paper's image is not reproduced here). "
            f"Its caption: *\u201c{f['caption']}\u201d* What the text says it shows: "
            f"*\u201c{f['claim']}\u201d*")
