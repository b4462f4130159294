"""The book's Sphinx extension (listed in ``_config.yml``): what the reader downloads and reads
besides the pages.

- At the start of a build, every chapter of ``_toc.yml`` that is a MyST notebook is written as a
  Jupyter notebook, ``book/_generated/notebooks/<chapter>.ipynb`` (converted by MyST-NB's own
  reader, so no other converter is needed), and the BibTeX of ``CITATION.cff`` as
  ``book/_generated/citation.bib``; the pages link them with the ``{download}`` role.
- Every figure image gets the alt text :func:`replication.book.glue_figure` recorded for its PNG
  (the figure registry's description), instead of the file path Sphinx would use.
"""
from __future__ import annotations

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


def _on_builder_inited(app):
    from .citation import bibtex

    root = Path(app.srcdir)
    write_notebooks(root)
    GENERATED.mkdir(parents=True, exist_ok=True)
    (GENERATED / "citation.bib").write_text(bibtex(root / "CITATION.cff"), encoding="utf-8")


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
    return {"parallel_read_safe": True, "parallel_write_safe": True}
