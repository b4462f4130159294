"""One module per chapter, named after it, each with ``page(ctx)``: the facts a chapter's prose
glues, its tables with their captions and the figures it shows, computed from the shared context.

The book's chapters (``book/*.md``) narrate only: a chapter calls its report once
(``report.<chapter>.page(ctx)``), glues its facts (``book.glue_page``) and shows its tables
(``book.show``).  Every number or verdict on a page comes from here, so each is tested
(``tests/test_report.py``) and no chapter holds a rule of its own.  :class:`Page` is
deliberately small: facts are plain values (numbers or text, formatted by
:mod:`replication.publish.report.format`), tables pandas DataFrames.  Shared helpers:
``common``, ``tables``, ``format``, ``page``, ``multiverse_tables``.
"""
from __future__ import annotations

from .page import Page, Table, Text

# one module per chapter (book/<chapter>.md), each with page(ctx)
from . import (deviations, experiment1, experiment2, glossary, infants, intro, limitations, model, robot, scorecard,
               statistics)

#: the chapters, each a module of this package named after its book page
CHAPTERS = ("deviations", "experiment1", "experiment2", "glossary", "infants", "intro", "limitations", "model", "robot",
            "scorecard", "statistics")

__all__ = ["CHAPTERS", "Page", "Table", "Text", *CHAPTERS]
