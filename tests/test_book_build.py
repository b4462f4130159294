"""The strict build fails on a failing cell; the toc and the chapters agree."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
JB = Path(sys.executable).parent / "jupyter-book"
HEADER = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---
"""


def _mini_book(tmp_path, cell: str) -> Path:
    (tmp_path / "_config.yml").write_text(
        "title: t\nonly_build_toc_files: true\nexecute:\n  execute_notebooks: force\n"
        "  allow_errors: false\n  stderr_output: error\n")
    (tmp_path / "_toc.yml").write_text("format: jb-book\nroot: index\n")
    (tmp_path / "index.md").write_text(HEADER + f"\n# T\n\n```{{code-cell}} ipython3\n{cell}\n```\n")
    return tmp_path


def _build(path):
    return subprocess.run([str(JB), "build", str(path), "-n", "-W", "--keep-going"],
                          capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_a_failing_cell_fails_the_strict_build(tmp_path):
    r = _build(_mini_book(tmp_path, "1/0"))
    assert r.returncode != 0
    assert "ZeroDivisionError" in (r.stdout + r.stderr) or "CellExecutionError" in (r.stdout + r.stderr)


@pytest.mark.slow
def test_stderr_in_a_cell_fails_the_strict_build(tmp_path):
    r = _build(_mini_book(tmp_path, "import sys; print('oops', file=sys.stderr)"))
    assert r.returncode != 0


@pytest.mark.slow
def test_a_good_cell_builds(tmp_path):
    r = _build(_mini_book(tmp_path, "print(1 + 1)"))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert (tmp_path / "_build" / "html" / "index.html").exists()


def test_toc_lists_every_chapter_and_each_is_an_executable_myst_notebook():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for c in toc["chapters"]]
    expected = ["intro", "infants", "statistics", "model", "robot", "experiment1", "experiment2",
                "scorecard", "explorer", "limitations", "deviations", "reproducing", "results-keys", "configuration",
                "glossary", "api", "CHANGELOG"]
    assert [Path(f).name for f in files] == expected
    for f in files[:-2]:  # the API page is autodoc and the changelog plain text, not notebooks
        text = (ROOT / f"{f}.md").read_text()
        assert "format_name: myst" in text, f
        assert "```{code-cell}" in text and "replication" in text, f


def test_config_is_strict_and_offline():
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    assert cfg["only_build_toc_files"] is True
    assert cfg["execute"]["execute_notebooks"] == "force"
    assert {".venv", ".git", "_build", "data", "tests", "replication"} <= set(cfg["exclude_patterns"])
    assert "sphinx-mathjax-offline" in cfg["sphinx"]["config"]["extensions"]


def test_the_extensions_are_jupyter_books_defaults_without_thebe():
    """``sphinx.config.extensions`` replaces jupyter-book's list: it must hold every default but
    sphinx_thebe (whose script names an external host and a Binder repository on every page),
    and jupyter-book must not add it back."""
    from jupyter_book.config import get_default_sphinx_config, get_final_config

    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    listed = cfg["sphinx"]["config"]["extensions"]
    defaults = get_default_sphinx_config()["extensions"]
    assert "sphinx_thebe" in defaults, "jupyter-book no longer loads sphinx_thebe by default: simplify _config.yml"
    assert [e for e in defaults if e != "sphinx_thebe"] == listed[:len(defaults) - 1]
    assert {"sphinxcontrib.bibtex", "replication.publish.sphinx_ext"} <= set(listed)
    final, _ = get_final_config(user_yaml=ROOT / "_config.yml", cli_config={"latex_individualpages": False},
                                sourcedir=ROOT)
    # jupyter-book appends its LaTeX helpers after the list; it adds nothing else
    assert "sphinx_thebe" not in final["extensions"] and final["extensions"][:len(listed)] == listed


def test_citation_cff_is_valid():
    import jsonschema

    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    person = {"type": "object", "anyOf": [{"required": ["family-names"]}, {"required": ["name"]}]}
    schema = {
        "type": "object",
        "required": ["cff-version", "message", "title", "authors", "preferred-citation"],
        "properties": {
            "cff-version": {"const": "1.2.0"},
            "message": {"type": "string", "minLength": 1},
            "title": {"type": "string"},
            "version": {"type": "string"},
            "license": {"type": "string"},
            "authors": {"type": "array", "minItems": 1, "items": person},
            "preferred-citation": {
                "type": "object", "required": ["type", "title", "authors"],
                "properties": {"type": {"enum": ["conference-paper", "article", "proceedings"]},
                               "authors": {"type": "array", "minItems": 3, "items": person}}},
            "references": {"type": "array", "items": {"type": "object", "required": ["type", "title", "authors"]}},
        },
    }
    jsonschema.validate(cff, schema)
    from replication import __version__

    assert cff["version"] == __version__
    first = next(line for line in (ROOT / "CHANGELOG.md").read_text().splitlines() if line.startswith("## "))
    assert first.startswith(f"## {__version__} "), "the changelog's newest entry is this version"
    assert "Reachable by walking" in cff["preferred-citation"]["title"]


def test_fork_workflow_runs_the_readme_test_command_and_no_invented_url():
    import re

    import yaml

    root = Path(__file__).resolve().parent.parent
    wf = yaml.safe_load((root / ".github" / "workflows" / "book.yml").read_text())
    runs = [s.get("run", "") for job in wf["jobs"].values() for s in job.get("steps", [])]
    assert any("make test" in r for r in runs)
    assert "make test" in (root / "README.md").read_text()
    for f in ("_config.yml", "CITATION.cff", "README.md"):
        text = (root / f).read_text()
        for url in re.findall(r"https?://github\.com/[\w.-]+/[\w.-]+", text):
            assert "OWNER/REPO" in url, f"{f} names a repository URL: {url}"


def test_lab_extra_lock_is_hashed_and_pins_the_books_versions():
    import re

    root = Path(__file__).resolve().parent.parent

    def pins(name):
        text = (root / name).read_text()
        blocks = re.split(r"\n(?=[A-Za-z0-9_.\-]+==)", text)
        out = {}
        for b in blocks:
            m = re.match(r"([A-Za-z0-9_.\-]+)==(\S+)", b)
            if m:
                assert "--hash=sha256:" in b, f"{name}: {m.group(1)} has no hash"
                out[m.group(1).lower()] = m.group(2)
        return out

    main, lab = pins("environment.lock"), pins("environment-lab.lock")
    assert {"jupyterlab", "jupytext"} <= set(lab)
    assert all(lab[k] == v for k, v in main.items()), "the lab extra must not move the book's pins"
    assert "lab:" in (root / "Makefile").read_text()


@pytest.mark.slow
@pytest.mark.browser
def test_the_pdf_conversion_prints_a_single_page_build(tmp_path):
    from replication.publish.pdf import html_to_pdf, single_page

    (tmp_path / "b").mkdir()
    book = _mini_book(tmp_path / "b", "print('PDF check', 6 * 7)")
    # the root document in a subfolder, as the real book's book/intro
    (book / "sub").mkdir()
    (book / "index.md").rename(book / "sub" / "page.md")
    (book / "_toc.yml").write_text("format: jb-book\nroot: sub/page\n")
    r = subprocess.run([str(JB), "build", str(book), "--builder", "singlehtml", "-n", "-W", "--keep-going"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    page = single_page(book / "_build" / "singlehtml")
    assert page.name == "book.html" and (page.parent / "_static").is_dir()
    assert 'href="_static/' in page.read_text(encoding="utf-8")  # resolves from where the page now is
    pdf = html_to_pdf(page, tmp_path / "out" / "book.pdf")
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF-") and len(data) > 2000
    assert [p.name for p in pdf.parent.iterdir()] == ["book.pdf"]  # no temporary file left
    with pytest.raises(FileNotFoundError, match="single-page book"):
        html_to_pdf(tmp_path / "missing.html", tmp_path / "x.pdf")
    with pytest.raises(FileNotFoundError, match="no single-page build"):
        single_page(tmp_path / "nothing")


@pytest.mark.slow  # seconds: outside the fast loop, still in CI
def test_a_figure_with_clipped_text_fails_the_strict_build(tmp_path):
    """book.glue_figure runs the layout check (replication.publish.figcheck) on every figure the book shows."""
    cell = ("import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n"
            "from replication.publish import book\n"
            "fig, ax = plt.subplots(figsize=(2, 1.5))\n"
            "ax.set_title('a planted title far too long for a two-inch figure')\n"
            "book.glue_figure('fig4a', fig)")
    r = _build(_mini_book(tmp_path, cell))
    assert r.returncode != 0
    reports = "".join(p.read_text() for p in (tmp_path / "_build" / "html" / "reports").glob("*.log"))
    assert "FigureLayoutError" in reports and "outside the canvas" in reports, reports[-2000:]


def test_tables_are_numbered_through_the_book_like_figures():
    from types import SimpleNamespace

    from replication.publish.sphinx_ext import _toc_order, number_tables

    html, nxt = number_tables('<table><caption>A</caption></table><table class="x"><caption class="c">B</caption>', 4)
    assert nxt == 6 and 'Table 4 </span>A' in html and '<caption class="c"><span class="caption-number">Table 5 ' in html
    env = SimpleNamespace(config=SimpleNamespace(root_doc="intro"), found_docs={"intro", "a", "b", "c", "orphan"},
                          toctree_includes={"intro": ["a", "b"], "a": ["c"]})
    assert _toc_order(env) == ["intro", "a", "c", "b", "orphan"]


def test_sphinx_tables_and_html_tables_share_one_numbering(tmp_path):
    """A two-page Sphinx project: a titled docutils table (Sphinx's numfig) and code-cell-like
    HTML tables are numbered together, in toc order, across pages."""
    from sphinx.application import Sphinx

    (tmp_path / "conf.py").write_text(
        "numfig = True\n"
        "def setup(app):\n"
        "    from replication.publish import sphinx_ext as s\n"
        "    app.connect('env-get-updated', s._assign_table_numbers, priority=900)\n"
        "    app.connect('doctree-resolved', s._on_doctree_resolved)\n")
    (tmp_path / "index.rst").write_text(
        "Root\n====\n\n.. toctree::\n\n   a\n   b\n\n.. raw:: html\n\n   <table><caption>R1</caption></table>\n")
    (tmp_path / "a.rst").write_text(
        "A\n=\n\n.. table:: Docutils one\n\n   ==  ==\n   x   y\n   ==  ==\n\n"
        ".. raw:: html\n\n   <table><caption>R2</caption></table><table><caption>R3</caption></table>\n")
    (tmp_path / "b.rst").write_text("B\n=\n\n.. raw:: html\n\n   <table><caption>R4</caption></table>\n")
    app = Sphinx(str(tmp_path), str(tmp_path), str(tmp_path / "_out"), str(tmp_path / "_dt"), "html",
                 status=None, warning=None, freshenv=True)
    app.build()
    out = {p: (tmp_path / "_out" / f"{p}.html").read_text() for p in ("index", "a", "b")}
    assert 'Table 1 </span>R1' in out["index"]
    assert 'Table 2 </span><span class="caption-text">Docutils one' in out["a"]
    assert 'Table 3 </span>R2' in out["a"] and 'Table 4 </span>R3' in out["a"]
    assert 'Table 5 </span>R4' in out["b"]
