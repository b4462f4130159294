"""The small typed object a chapter's report function returns (:class:`Page`)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Table:
    """A table as a page shows it: the frame, its caption (what it shows, with units) and
    whether it scrolls in its own box when wider than the page."""

    frame: Any
    caption: str
    scroll: bool = False
    #: a data table whose caption names the data's provenance (``book.labelled``), shown with
    #: this many decimals; ``None``: an ordinary table
    precision: int | None = None
    #: a data file's own rows, as written (its column names and values are the data: the label
    #: check of :mod:`replication.publish.labelcheck` leaves them alone)
    preview: bool = False
    #: on a narrow screen each row becomes a card (every cell under its column's name): for a
    #: table of a few long rows that would otherwise scroll sideways on a phone
    cards: bool = False


@dataclass(frozen=True)
class Text:
    """A block of Markdown a page shows as it is (e.g. a list computed from declarations)."""

    markdown: str


@dataclass
class Page:
    """What one chapter shows: ``facts`` (glued by name for ``{glue:text}``), ``tables`` (by
    name; a :class:`Text` is a Markdown block) and ``figures`` (figure-registry ids glued as ``{glue:figure}``)."""

    facts: dict[str, Any] = field(default_factory=dict)
    tables: dict[str, Table] = field(default_factory=dict)
    figures: tuple[str, ...] = ()

    def table(self, name: str, frame, caption: str, scroll: bool = False, precision: int | None = None,
              preview: bool = False, cards: bool = False) -> None:
        if not caption or not caption.strip():
            raise ValueError(f"report table {name!r}: give it a caption (what it shows, with units)")
        self.tables[name] = Table(frame, caption, scroll, precision, preview, cards)

    def text(self, name: str, markdown: str) -> None:
        self.tables[name] = Text(markdown)
