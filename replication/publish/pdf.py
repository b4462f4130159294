"""The book as one PDF: a single-page HTML build printed by headless Chromium, offline.

``make pdf`` builds ``_build/singlehtml`` (the same strict, executed build as the HTML book),
picks its page (:func:`single_page`) and calls :func:`html_to_pdf`; Chromium comes from Debian's packages (``tools/ensure-chromium.sh``).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def single_page(singlehtml_dir: Path) -> Path:
    """The page of a ``singlehtml`` build to print.

    With the root document in a subfolder (``book/intro``) Sphinx writes the one page there but
    its asset paths (``_static/``, ``_images/``) relative to the build root, and ``index.html``
    only redirects to it.  The page is then copied to the root as ``book.html``, where its paths
    resolve; otherwise ``index.html`` is the page.
    """
    import re

    root = Path(singlehtml_dir)
    index = root / "index.html"
    if not index.is_file():
        raise FileNotFoundError(f"{index}: no single-page build here; run "
                                "`jupyter-book build . --builder singlehtml` first (`make pdf` does)")
    m = re.search(r'http-equiv="Refresh" content="0; url=([^"]+)"', index.read_text(encoding="utf-8"))
    if not m:
        return index
    target = root / m.group(1)
    out = root / "book.html"
    shutil.copyfile(target, out)
    return out


def html_to_pdf(html: Path, pdf: Path, chromium: str | None = None, timeout_s: float = 600) -> Path:
    """Print ``html`` (a local file) to ``pdf`` with headless Chromium; the PDF appears only when
    it is complete (written beside it, then renamed)."""
    html, pdf = Path(html).resolve(), Path(pdf)
    if not html.is_file():
        raise FileNotFoundError(f"{html}: no such HTML file; build the single-page book first "
                                "(`make pdf` does both)")
    exe = chromium or shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        raise FileNotFoundError("chromium is not installed: run tools/ensure-chromium.sh "
                                "(Debian package 'chromium')")
    pdf.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{pdf.name}.", suffix=".tmp", dir=pdf.parent)
    os.close(fd)
    try:
        with tempfile.TemporaryDirectory() as profile:
            r = subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                                "--disable-background-networking", "--disable-component-update",
                                f"--user-data-dir={profile}", "--no-pdf-header-footer",
                                "--virtual-time-budget=60000", f"--print-to-pdf={tmp}", html.as_uri()],
                               capture_output=True, text=True, timeout=timeout_s)
        with open(tmp, "rb") as fh:
            head = fh.read(5)
        if r.returncode != 0 or head != b"%PDF-":
            raise RuntimeError(f"chromium did not print {html} to PDF (exit {r.returncode}): "
                               f"{r.stderr.strip()[-500:]}")
        os.replace(tmp, pdf)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return pdf


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m replication.publish.pdf SINGLEHTML_DIR OUT.pdf", file=sys.stderr)
        return 2
    out = html_to_pdf(single_page(Path(args[0])), Path(args[1]))
    print(f"pdf: {out} ({out.stat().st_size // 1024} KiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
