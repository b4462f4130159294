"""The test distances' roles in the paper's design (§4.2): near, at the border, far.

Pure facts (the design's numbers are the paper's, :mod:`replication.core.paper`) and one rule: the
config's defaults, the results file and the verdict rules all read them here.
"""
from __future__ import annotations

import numpy as np

from .paper import BORDER_CM, TEST_DISTANCES_CM

#: The paper's test design (§4.2): five distances around its robot's border, 21 cm "precisely at
#: the border"; the nearer two reachable, the farther two "clearly outside".  A distance's role is
#: the sign of its offset from the border distance (-8, -6, 0, +2, +5 cm in the paper).
PAPER_DISTANCES_CM = TEST_DISTANCES_CM
PAPER_BORDER_CM = BORDER_CM
DISTANCE_ROLES = ("near", "border", "far")
#: The paper's "in all cases" at one distance (Exp. 2, walking enabled), read over seeds x trials:
#: >= 95 % success.  The walking-enabled rule of the scorecard and the test trials' margins read it.
ALL_CASES_PERCENT = 95.0


def distance_roles(distances_cm, border_cm: float = PAPER_BORDER_CM) -> list[str]:
    """Each test distance's role in the protocol: ``near`` before the border distance, ``border``
    at it (to 1 mm), ``far`` past it.  The paper's design gives near, near, border, far, far.

    Roles come from the *design* (the distances as the protocol states them, in the paper's frame
    with its 21 cm border); a protocol that moves every distance by one amount (the ``border``
    distance anchor: this robot's border plus the paper's offsets) keeps each offset, hence each
    role.  Pass ``border_cm`` when the distances are given in another frame.
    """
    off = np.asarray(distances_cm, float) - float(border_cm)
    return ["border" if abs(o) < 0.1 else "near" if o < 0 else "far" for o in off]


def design_distance_roles(cfg, border_cm: float = PAPER_BORDER_CM) -> list[str]:
    """:func:`distance_roles` of the run's protocol (``results.json`` key ``distance_roles``).

    ``cfg.protocol.distances_cm`` is read as the design, in the paper's frame.  A caller that has
    already moved the distances to another border (e.g. this robot's measured one) passes that
    border as ``border_cm``, so that each distance keeps its offset's role.
    """
    return distance_roles(cfg.protocol.distances_cm, border_cm)
