"""The book's Sphinx extension (listed in ``_config.yml``): what the reader downloads and reads
besides the pages.

At the start of a build it writes every MyST-notebook chapter as a Jupyter notebook and
``CITATION.cff`` as BibTeX; at the end it replaces each chapter's download by the executed
notebook with its glued figures and text written out (:func:`readable_notebook`), gives every
figure image its registry description as alt text, and numbers every captioned table through the
book (:func:`number_tables`).  The notes below give the details.
"""

# Notes:
# - At the start of a build, every chapter of ``_toc.yml`` that is a MyST notebook is written as a
#   Jupyter notebook, ``book/_generated/notebooks/<chapter>.ipynb`` (converted by MyST-NB's own
#   reader, so no other converter is needed), and the BibTeX of ``CITATION.cff`` as
#   ``book/_generated/citation.bib``; the pages link them with the ``{download}`` role.
# - At the end of a build, each chapter's download is replaced by the notebook as MyST-NB executed
#   it (``_build/jupyter_execute``), with every glued figure shown as an image output where its
#   ``{glue:figure}`` stands (a code cell holding the figure, its caption below it) and every
#   ``{glue:text}`` written out: plain Jupyter, which knows no glue, shows the chapter with its
#   figures, tables and numbers (:func:`readable_notebook`).
# - Every figure image gets the alt text :func:`replication.publish.book.glue_figure` recorded for its PNG
#   (the figure registry's description), instead of the file path Sphinx would use.
# - Every captioned table is numbered like the figures, through the whole book in the toc's order
#   ("Table 7" before its caption): the chapters' tables are HTML written by their code cells, which
#   Sphinx's own ``numfig`` does not see, so their ``<caption>`` elements and Sphinx's titled tables
#   are counted together once every page is read, and the HTML ones numbered when a page is written
#   (:func:`number_tables`).
from __future__ import annotations

import re
from pathlib import Path

import yaml

from .book import ALT_DIR, GENERATED

NOTEBOOKS = GENERATED / "notebooks"


def chapters(root: Path) -> list[Path]:
    """The toc's documents that are MyST notebooks (their front matter names ``format_name: myst``)."""
    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    files = [toc["root"]] + [c["file"] for c in toc.get("chapters", [])]
    out = []
    for f in files:
        p = root / f"{f}.md"
        if p.is_file() and "format_name: myst" in p.read_text(encoding="utf-8")[:600]:
            out.append(p)
    return out


def write_notebooks(root: Path, out_dir: Path = NOTEBOOKS) -> list[Path]:
    """Write each MyST chapter as ``<name>.ipynb`` (unexecuted: run it in JupyterLab)."""
    import nbformat
    from myst_nb.core.read import read_myst_markdown_notebook

    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for p in chapters(root):
        nb = read_myst_markdown_notebook(p.read_text(encoding="utf-8"), path=p)
        nb.metadata.pop("jupytext", None)  # a plain notebook, not a paired one
        target = out_dir / f"{p.stem}.ipynb"
        text = nbformat.writes(nb)
        if not target.exists() or target.read_text(encoding="utf-8") != text:
            target.write_text(text, encoding="utf-8")
        written.append(target)
    return written


_GLUE_FIGURE = re.compile(r"^(`{3,}|:{3,})\{glue:figure\}\s+([\w.:-]+)[ \t]*\n(.*?)^\1[ \t]*$\n?", re.M | re.S)
_GLUE_TEXT = re.compile(r"\{glue(?::text)?\}`([\w.-]+)(?::([^`]*))?`")


def _glued_text(output, fmt: str | None) -> str:
    """A glued value as ``{glue:text}`` writes it: its plain text (a string without its quotes),
    formatted by ``fmt`` if given."""
    import ast

    text = output.get("data", {}).get("text/plain", "")
    try:
        value = ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text
    if fmt:
        return format(value, fmt)
    return value if isinstance(value, str) else text


def readable_notebook(nb, glue: dict):
    """``nb`` (an executed chapter) as plain Jupyter can show it, given the chapter's glue data
    (``{key: display_data output}``, as MyST-NB stores it): each ``{glue:figure} key`` block of a
    Markdown cell becomes a code cell whose output is the figure (its source says where it was
    drawn), then its caption as Markdown; each ``{glue:text}`key``` is replaced by its text.  A key
    with no glue data is left as written."""
    import nbformat

    cells = []
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            cells.append(cell)
            continue

        def text_of(m):
            out = glue.get(m.group(1))
            return m.group(0) if out is None else _glued_text(out, m.group(2))

        src, at = cell.source, 0
        for m in _GLUE_FIGURE.finditer(src):
            out = glue.get(m.group(2))
            if out is None or "image/png" not in out.get("data", {}):
                continue
            before = src[at:m.start()].strip()
            if before:
                cells.append(nbformat.v4.new_markdown_cell(_GLUE_TEXT.sub(text_of, before)))
            shown = nbformat.v4.new_output("display_data", data={k: v for k, v in out["data"].items()
                                                                 if k in ("image/png", "text/plain")})
            code = nbformat.v4.new_code_cell(f"# Figure {m.group(2)}: drawn and glued by the cells above "
                                             f"(`python -m replication figure {m.group(2)}` redraws it)",
                                             outputs=[shown])
            cells.append(code)
            caption = "\n".join(line for line in m.group(3).splitlines() if not line.startswith(":")).strip()
            if caption:
                cells.append(nbformat.v4.new_markdown_cell(_GLUE_TEXT.sub(text_of, caption)))
            at = m.end()
        if not at:  # no figure here: the cell itself, its glued text written out
            cell.source = _GLUE_TEXT.sub(text_of, src)
            cells.append(cell)
        elif src[at:].strip():
            cells.append(nbformat.v4.new_markdown_cell(_GLUE_TEXT.sub(text_of, src[at:].strip())))
    nb = nbformat.from_dict(dict(nb))
    nb.cells = cells
    for k, c in enumerate(nb.cells):  # ids by position: the same chapter, the same bytes
        c["id"] = f"cell-{k}"
    return nb


def _executed_downloads(app, exception):
    """Replace each chapter's downloaded notebook with :func:`readable_notebook` of the executed one."""
    import json

    import nbformat

    from ..core.io import atomic_write_text

    if exception is not None or app.builder.format != "html":
        return
    executed = Path(app.env.mystnb_config.output_folder)
    wanted = {f"{p.stem}.ipynb": p for p in chapters(Path(app.srcdir))}
    for src, (_docs, dest) in app.env.dlfiles.items():
        name = Path(src).name
        if Path(src).parent != Path("book/_generated/notebooks") or name not in wanted:
            continue
        doc = Path(wanted[name]).relative_to(app.srcdir).with_suffix("")
        nb_path, glue_path = executed / f"{doc}.ipynb", executed / f"{doc}.glue.json"
        if not nb_path.is_file():
            continue  # not executed in this build folder: the download stays the unexecuted notebook
        glue = json.loads(glue_path.read_text(encoding="utf-8")) if glue_path.is_file() else {}
        nb = readable_notebook(nbformat.read(nb_path, as_version=4), glue)
        nb.metadata.pop("jupytext", None)
        atomic_write_text(Path(app.outdir) / "_downloads" / dest, nbformat.writes(nb))


def _on_builder_inited(app):
    from .citation import bibtex

    root = Path(app.srcdir)
    write_notebooks(root)
    GENERATED.mkdir(parents=True, exist_ok=True)
    (GENERATED / "citation.bib").write_text(bibtex(root / "CITATION.cff"), encoding="utf-8")


_CAPTION = None


def _caption_re():
    global _CAPTION
    if _CAPTION is None:
        import re

        _CAPTION = re.compile(r"(<caption[^>]*>)")
    return _CAPTION


def _html_tables(doctree):
    """The raw HTML nodes of a page that hold a captioned table (a code cell's table output)."""
    from docutils import nodes

    return [n for n in doctree.findall(nodes.raw) if "html" in n.get("format", "").split()
            and _caption_re().search(n.astext())]


def number_tables(html: str, first: int) -> tuple[str, int]:
    """``html`` with each ``<caption>`` opened by its number (from ``first``), and the next number."""
    counter = [first]

    def numbered(m):
        n = counter[0]
        counter[0] += 1
        return f'{m.group(1)}<span class="caption-number">Table {n} </span>'

    return _caption_re().sub(numbered, html), counter[0]


def _toc_order(env) -> list[str]:
    """The documents in reading order: the root, then its toctree depth first."""
    order, seen = [], set()

    def walk(doc):
        if doc in seen:
            return
        seen.add(doc)
        order.append(doc)
        for child in env.toctree_includes.get(doc, []):
            walk(child)

    walk(env.config.root_doc)
    return order + sorted(d for d in env.found_docs if d not in seen)


def _assign_table_numbers(app, env):
    """After Sphinx numbers its own tables (``numfig``: a ``{table}``/``{list-table}`` with a
    title), number every captioned table once through the book in the toc's order -- Sphinx's
    tables and the code cells' HTML tables alike -- so "Table N" counts both.  Sphinx's get their
    number in ``env.toc_fignumbers``; each page's HTML tables, the first number of each raw node
    (in ``env.replication_table_numbers``, used when the page is written)."""
    from docutils import nodes

    std = env.domains["std"]
    n, raw_numbers, changed = 1, {}, []
    for doc in _toc_order(env):
        if doc not in env.found_docs:
            continue
        doctree = env.get_doctree(doc)
        firsts = []
        for node in doctree.findall(lambda x: isinstance(x, (nodes.table, nodes.raw))):
            if isinstance(node, nodes.table):
                if node["ids"] and std.get_enumerable_node_type(node) == "table" and std.get_numfig_title(node):
                    env.toc_fignumbers.setdefault(doc, {}).setdefault("table", {})[node["ids"][0]] = (n,)
                    n += 1
            elif "html" in node.get("format", "").split():
                k = len(_caption_re().findall(node.astext()))
                if k:
                    firsts.append(n)
                    n += k
        raw_numbers[doc] = firsts
        changed.append(doc)
    env.replication_table_numbers = raw_numbers
    return changed


def _on_doctree_resolved(app, doctree, docname):
    from docutils import nodes

    firsts = getattr(app.env, "replication_table_numbers", {}).get(docname, [])
    for node, first in zip(_html_tables(doctree), firsts):
        text, _ = number_tables(node.astext(), first)
        node.replace_self(nodes.raw("", text, format="html"))


def _on_doctree_read(app, doctree):
    from docutils import nodes

    for img in doctree.findall(nodes.image):
        if img.get("alt"):
            continue
        alt = ALT_DIR / (Path(str(img.get("uri", ""))).stem + ".txt")
        if alt.is_file():
            img["alt"] = alt.read_text(encoding="utf-8")


def setup(app):
    app.connect("builder-inited", _on_builder_inited)
    app.connect("doctree-read", _on_doctree_read)
    app.connect("doctree-resolved", _on_doctree_resolved)
    app.connect("env-get-updated", _assign_table_numbers, priority=900)  # after Sphinx's own numfig
    app.connect("build-finished", _executed_downloads)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
