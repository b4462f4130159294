"""One function per figure of the book.  Each returns a matplotlib Figure.

The chapters and ``python -m replication figure <id>`` call the same functions, so the book and
the reproduced files cannot disagree.  Figures that draw reconstructed infant data say so in their
title.  One module per chapter (:mod:`.infants`, :mod:`.model`, :mod:`.robot`, :mod:`.experiments`,
:mod:`.verdicts` for the sensitivity and multiverse figures), one for the shared style
(:mod:`._style`: the palette, the rc settings a figure is drawn in, the shared axis code); this
package re-exports them.  Importing it changes no global matplotlib state (no backend, no
rcParams): each figure function is drawn in the style (:func:`styled`).  The figures of a run
read it through the typed results view (:mod:`replication.study.views`; the view or a results
dictionary is accepted), the sensitivity grid the table's view.
"""
from __future__ import annotations

from ._style import (EXP2_C, INFANT_C, INFANT_GROUPS, MIN_FONT_PT, OKABE_ITO, PHONE_FONT_PT, PHONE_WIDTH_IN, RC,
                     ROBOT_C, SINGLE_C, STEP_TICKS, style, styled)
from .experiments import fig4a, fig4b, fig_key, fig_trajectory, fig_walking_enabled, infant_curve_on_robot_scale
from .infants import fig1_far_reach_by_walking_group, fig1_title, fig_infant_age_curves, fig_power
from .model import fig_far_input_drift, fig_learning_curves, fig_q_map, fig_reward_readings
from .robot import (external_pixel, fig_depth_error, fig_reach_envelope, fig_reach_snapshots, fig_robot_views,
                    fig_walking_strip)
from .verdicts import (CLAIM_SHORT, SENSITIVITY_LABEL_CHARS, SPEC_CURVE_CHOICES, VERDICT_COLOURS, fig_multiverse_shares,
                       fig_sensitivity, fig_spec_curve, spec_curve_choices)

__all__ = [
    "CLAIM_SHORT", "EXP2_C", "INFANT_C", "INFANT_GROUPS", "MIN_FONT_PT", "OKABE_ITO", "PHONE_FONT_PT",
    "PHONE_WIDTH_IN", "RC", "ROBOT_C", "SENSITIVITY_LABEL_CHARS", "SINGLE_C", "SPEC_CURVE_CHOICES",
    "STEP_TICKS", "VERDICT_COLOURS", "external_pixel", "fig1_far_reach_by_walking_group", "fig1_title",
    "fig4a", "fig4b", "fig_depth_error", "fig_far_input_drift", "fig_infant_age_curves", "fig_key",
    "fig_learning_curves", "fig_multiverse_shares", "fig_power", "fig_q_map", "fig_reach_envelope",
    "fig_reach_snapshots", "fig_reward_readings", "fig_robot_views", "fig_sensitivity",
    "fig_spec_curve", "fig_trajectory", "fig_walking_enabled", "fig_walking_strip",
    "infant_curve_on_robot_scale", "spec_curve_choices", "style", "styled",
]
