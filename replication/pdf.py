"""The book as one PDF: a single-page HTML build printed by headless Chromium, offline.

``make pdf`` builds ``_build/singlehtml`` (the same strict, executed build as the HTML book) and
calls :func:`html_to_pdf`; Chromium comes from Debian's packages (``tools/ensure-chromium.sh``).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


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
        print("usage: python -m replication.pdf BOOK.html OUT.pdf", file=sys.stderr)
        return 2
    out = html_to_pdf(Path(args[0]), Path(args[1]))
    print(f"pdf: {out} ({out.stat().st_size // 1024} KiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
