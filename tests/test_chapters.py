"""The chapters narrate (issue 24): no code cell over :data:`MAX_CELL_LINES` lines, and no number
typed in a chapter's prose -- every number a page states is glued from the package.

Prose is what a reader reads as text: everything outside the front matter, code cells, inline
code, MyST roles (``{glue:text}``, ``{numref}``, ``{cite}`` ...), math, directive options,
target labels and link targets.  What remains may hold a digit only inside a name from the
paper or the world (:data:`NAMES`): "Eq. (3)", "Fig. 4a", "§4.3", "Experiment 2", "9- and
12-month-olds" are the paper's names for its parts and groups, not results.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

BOOK = Path(__file__).resolve().parent.parent / "book"
CHAPTERS = sorted(BOOK.glob("*.md"))
MAX_CELL_LINES = 15

#: Names with a digit that are not results (each a name the paper or the world gives a thing).
NAMES = (
    r"Eqs?\. ?\(?\d\)?(?:\s*(?:–|-|and|,)\s*\(?\d\)?)*",  # the paper's equations: Eq. (3), Eqs. (4)–(5)
    r"Fig(?:ure|s?\.)\s?\d[ab]?(?:\s*(?:and|,)\s*\d[ab]?)*",  # the paper's figures: Fig. 4a, Figs. 4a and 4b
    r"§\s?\d(?:\.\d)*",  # the paper's sections
    r"(?:Experiment|Exp\.|Study|Studies)[\s-]?\d(?:\s*(?:and|–|-)\s*\d)?(?:'s)?",  # the paper's experiments and studies
    r"\b9-(?: and| vs) 12-month|\b(?:9|12)-month",  # the infant groups the paper names (9- and 12-month-olds)
    r"RobotDoC 2012|\(2013[;,)]|2012 study",  # the paper and its journal version
    r"NAO(?: H25| V\d)|\bV[45]\b|H25",  # NAO's model names
    r"\b0\.\d\.\d\b|\bschema \d\b",  # release and schema numbers in the changelog's sense (the rules' history)
    r"\(?95 % (?:CI|interval|Wilson|t interval|confidence|band)|\b90th percentile",  # an interval's or a statistic's name
    r"qibullet \d+(?:\.\d+)+|CC BY \d\.\d|\bsha256\b|\blme4\b",  # software, licence and hash names
)
_NAMES = re.compile("|".join("(?:" + n.replace(" ", r"[ \n]+") + ")" for n in NAMES))  # a name may wrap a line


def code_cells(text: str) -> list[list[str]]:
    """Each ``{code-cell}``'s source lines (its ``:tags:``-style option lines left out)."""
    cells, cur = [], None
    for line in text.splitlines():
        if cur is None and line.startswith("```{code-cell}"):
            cur = []
        elif cur is not None and line.startswith("```"):
            cells.append(cur)
            cur = None
        elif cur is not None and not (not cur and line.startswith(":")):
            cur.append(line)
    return cells


def _drop_code(text: str) -> str:
    """The text without code cells and code blocks, and without directive fences (a directive's
    body -- a caption, an admonition -- is prose)."""
    out, open_fences, skipping = [], [], None
    for line in text.splitlines():
        fence = re.match(r"^(`{3,}|:{3,})(\{[^}]+\})?(\S*)", line)
        if skipping is not None:
            if line.strip() == skipping:
                skipping = None
            continue
        if not fence:
            out.append(line)
        elif fence.group(2) == "{code-cell}" or (fence.group(3) and not fence.group(2)):
            skipping = fence.group(1)  # a code cell, or a code block with a language
        elif fence.group(2):
            open_fences.append(fence.group(1))  # a directive: keep its body
        elif open_fences and line.strip() == open_fences[-1]:
            open_fences.pop()
        else:
            skipping = fence.group(1)  # a bare code block
    return "\n".join(out)


def prose(text: str) -> str:
    """The text a reader reads as prose (see the module docstring)."""
    text = re.sub(r"\A---\n.*?\n---\n", "", text, flags=re.S)  # front matter
    text = _drop_code(text)
    text = re.sub(r"^:[\w-]+:.*$", "", text, flags=re.M)  # directive options (:name:, :tags:)
    text = re.sub(r"^>.*$", "", text, flags=re.M)  # the paper quoted (its own words and numbers)
    text = re.sub(r"^\s*\d+\.\s", "", text, flags=re.M)  # numbered-list markers
    text = re.sub(r"^\([\w-]+\)=\s*$", "", text, flags=re.M)  # target labels
    text = re.sub(r"^\.\. .*$", "", text, flags=re.M)  # reStructuredText directives (the API page)
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    text = re.sub(r"\$\$.*?\$\$", "", text, flags=re.S)  # display math
    text = re.sub(r"\{[\w:-]+\}`[^`]*`", "", text)  # roles: {glue:text}`x`, {numref}`fig-x`, {cite}`key`
    text = re.sub(r"`[^`]*`", "", text)  # inline code
    text = re.sub(r"\$[^$\n]+\$", "", text)  # inline math
    text = re.sub(r"\]\([^)]*\)", "]", text)  # link targets
    return text


def typed_numbers(text: str) -> list[str]:
    """Every digit-bearing word of the prose that is not a name in :data:`NAMES`, with context."""
    out = []
    for line in _NAMES.sub("", prose(text)).splitlines():
        for m in re.finditer(r"[^\s]*\d[^\s]*", line):
            out.append(f"{m.group(0)!r} in: {line.strip()[:100]}")
    return out


#: Chapters whose prose still holds typed numbers (issue 24 item 5, in progress): each must still
#: fail the check (strict xfail), so that a converted chapter leaves this list.
PENDING_PROSE: frozenset[str] = frozenset()


#: Chapters whose code cells are still over the limit (in progress; strict xfail likewise).
PENDING_CELLS: frozenset[str] = frozenset()


def _params(pending):
    return [pytest.param(p, marks=pytest.mark.xfail(strict=True, reason="chapter not converted yet"))
            if p.name in pending else p for p in CHAPTERS]


@pytest.mark.parametrize("path", _params(PENDING_CELLS), ids=lambda p: p.name)
def test_no_chapter_code_cell_is_longer_than_the_limit(path):
    long = [len(c) for c in code_cells(path.read_text(encoding="utf-8")) if len(c) > MAX_CELL_LINES]
    assert not long, (f"{path.name}: code cells of {long} lines (limit {MAX_CELL_LINES}): move the logic into "
                      "the chapter's report function (replication/publish/report/)")


@pytest.mark.parametrize("path", _params(PENDING_PROSE), ids=lambda p: p.name)
def test_no_number_is_typed_in_a_chapters_prose(path):
    typed = typed_numbers(path.read_text(encoding="utf-8"))
    assert not typed, (f"{path.name}: numbers typed in the prose (glue them from the chapter's report, or add a "
                       "paper's name to NAMES):\n" + "\n".join(typed))


def test_the_checks_catch_a_long_cell_and_a_typed_number():
    cell = "```{code-cell} ipython3\n:tags: [hide-input]\n" + "x = 1\n" * 16 + "```\n"
    assert [len(c) for c in code_cells(cell)] == [16]
    page = ("Eq. (3) and Fig. 4a in §4.3 of Experiment 2, for 9- and 12-month-olds; the border is "
            "{glue:text}`b` cm, $\\rho = 4$, `x = 2`, {numref}`fig-4a`.\n")
    assert typed_numbers(page) == []
    assert typed_numbers("The border is 21.3 cm.\n") == ["'21.3' in: The border is 21.3 cm."]


def _name_params():
    from replication.publish.labelcheck import NAME_PAGES

    return [p for p in CHAPTERS if p.stem not in NAME_PAGES]


@pytest.mark.parametrize("path", _name_params(), ids=lambda p: p.name)
def test_no_raw_id_or_config_key_in_a_chapters_prose(path):
    """A reader reads words: a snake_case id or a dotted config key in prose goes in backticks
    (code) or becomes the reader's name for it.  The pages about names (commands, configuration,
    results keys, API) are exempt (:data:`replication.publish.labelcheck.NAME_PAGES`)."""
    from replication.publish.labelcheck import raw_names

    found = []
    for line in prose(path.read_text(encoding="utf-8")).splitlines():
        found += [f"{n!r} in: {line.strip()[:100]}" for n in raw_names(line)]
    assert not found, f"{path.name}: raw names in the prose:\n" + "\n".join(found)
