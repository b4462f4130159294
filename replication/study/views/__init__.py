"""The results file with a type: frozen views built once from the validated JSON.

:func:`replication.study.results.load_results` reads and validates ``results.json`` against
``replication/study/schemas/results.schema.json``; :meth:`Results.from_dict` turns it into frozen
dataclasses whose attributes carry the schema's key names, each with a docstring.  The readers in
``study/`` and ``publish/`` (scorecard, sensitivity, figures, reports) use the attributes::

    res = views.load("results.json")
    res.exp1.reach_percent.at(22.84).mean       # Exp. 1 % reach attempts at 22.84 cm (pooled)
    res.exp2_walking_blocked.border_true_cm.per_seed
    res.distances_cm, res.reach_threshold, res.roles

``_read`` holds how a field is read, ``results`` the record's blocks, ``sensitivity`` its table,
``multiverse`` the multiverse's record (``multiverse.json``).
The view only reads: :mod:`replication.study.results` builds and writes the file.
"""
from ._read import NoSuchField, Summary, ViewError, key_paths, plain
from .results import (AtDistance, Body, BorderAtResolution, Condition, DistanceAnchor, EstimateBias, Margin, Meta,
                      Overshoot, Presentations, Results, Training, Trajectory, WalkingEnabled, as_block, as_condition,
                      as_results, config_from_dict, load)
from .multiverse import ClaimMultiverse, Multiverse, as_multiverse
from .sensitivity import SensitivityRow, SensitivityTable, as_row, as_table

__all__ = ["AtDistance", "Body", "BorderAtResolution", "ClaimMultiverse", "Condition", "DistanceAnchor", "EstimateBias",
           "Margin", "Meta", "Multiverse", "NoSuchField", "Overshoot", "Presentations", "Results", "SensitivityRow", "SensitivityTable", "Summary", "Training",
           "Trajectory", "ViewError", "WalkingEnabled", "as_block", "as_condition", "as_multiverse", "as_results", "as_row", "as_table",
           "config_from_dict", "key_paths", "load", "plain"]
