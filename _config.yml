# Jupyter Book 1.x configuration (Sphinx-based). Build: `make book` (see README).
title: "Reachable by walking — a reference replication"
author: "Reachable-by-walking replication team"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - .venv
  - .venv-lab
  - .github
  - venv
  - .git
  - .pytest_cache
  - .cache
  - _build
  - data
  - tests
  - replication
  - benchmarks
  - tools
  - .ci
  - out
  - README.md
  - "**/.ipynb_checkpoints"
  - book/_generated  # downloads written at build (the chapters as .ipynb): not pages

execute:
  # Every notebook is executed at build time. CI builds from a clean _build. For local drafting
  # only, `make draft` switches to cache mode (never used for CI: it keys on cell text only).
  execute_notebooks: force
  timeout: 1800
  allow_errors: false
  stderr_output: error

bibtex_bibfiles:
  - book/references.bib

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

sphinx:
  config:
    # The whole extension list, given here because it is jupyter-book 1.x's defaults *without*
    # sphinx_thebe: that extension writes a script naming a JavaScript bundle on an external host
    # (unpkg.com) and a Binder repository (binder-examples/...) into every page even when no page
    # has a live-kernel button, and this book has none (it is read offline). `sphinx.config`
    # replaces the list jupyter-book builds (from `extra_extensions` and `bibtex_bibfiles`), so the
    # BibTeX extension and the book's extras are listed too; tests/test_book_build.py compares
    # this list with jupyter-book's defaults.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx.ext.intersphinx
      - sphinx_design
      - sphinx_book_theme
      - sphinxcontrib.bibtex
      - sphinx-mathjax-offline
      - sphinx.ext.autodoc
      - sphinx.ext.viewcode
      # the book's own: chapters as .ipynb downloads, BibTeX, figure alt texts (replication/publish/sphinx_ext.py)
      - replication.publish.sphinx_ext
    autodoc_typehints: none
    autodoc_member_order: bysource
    # Docstrings cite helpers by short name (:class:`RobotTrialSource`); those are not all on the
    # API page, so unresolved Python cross-references are not treated as errors.
    nitpick_ignore_regex:
      - ["py:.*", ".*"]
    bibtex_reference_style: author_year
    numfig: true
    numfig_secnum_depth: 0
    # The book's own numbers read "Figure N"; the paper's figures are named "Paper Fig. 4a" in
    # the captions of their reproductions, so the two numbering schemes cannot be confused.
    numfig_format:
      figure: "Figure %s"
    nb_merge_streams: true
    html_last_updated_fmt: ""
    html_static_path: ["_static"]
    html_js_files: ["scrollcue.js"]  # a cue on tables wider than the screen (phones)
    html_css_files: ["print.css", "book.css"]  # print.css: make pdf (no permalink markers or page navigation in print)
    mathjax3_config:
      tex:
        tags: ams

# No repository section: this book names no hosting address. A fork that publishes the book can
# add `repository: {url: https://github.com/OWNER/REPO, path_to_book: ., branch: main}` here.

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  extra_footer: |
    <p>Code: MIT licence. Book text and figures: CC BY 4.0. Infant data in this book are
    reconstructed — not the authors' data.</p>

launch_buttons:
  notebook_interface: none
