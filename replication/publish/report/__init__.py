"""One report function per chapter: the facts a chapter's prose glues, its tables with their
captions and the figures it shows, computed from the shared context.

The book's chapters (``book/*.md``) narrate only: a chapter calls its report function once,
glues its facts (``book.glue_page``) and shows its tables (``book.show``).  Every number or
verdict on a page comes from here, so each is tested (``tests/test_report.py``) and no chapter
holds a rule of its own.  :class:`Page` is deliberately small: facts are plain values (numbers
or text, formatted by :mod:`replication.publish.report.format`), tables pandas DataFrames.
"""
from __future__ import annotations

from .page import Page, Table, Text

# one function per chapter (its module named for what the chapter is about)
from .choices import deviations
from .exp1 import experiment1
from .exp2 import experiment2
from .glossary import glossary
from .networks import model
from .nao import robot
from .infant_tests import statistics
from .landing import infants, intro
from .verdicts import limitations, scorecard

__all__ = ["Page", "Table", "Text", "deviations", "experiment1", "experiment2", "glossary", "infants", "intro", "limitations", "model", "robot", "scorecard",
           "statistics"]
