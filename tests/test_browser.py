"""The built book in headless Chromium: images load, math renders offline, no tracebacks or
stderr, no broken internal links.  Screenshots of every chapter go to _build/screenshots/.

Run after the book is built (``make test`` does both).
"""
import functools
import http.server
import json
import re
import shutil
import subprocess
import tempfile
import threading
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

ROOT = Path(__file__).resolve().parent.parent
HTML = ROOT / "_build" / "html"
SHOTS = ROOT / "_build" / "screenshots"
PAGES = ["book/intro", "book/infants", "book/statistics", "book/model", "book/robot",
         "book/experiment1", "book/experiment2", "book/scorecard", "book/explorer", "book/limitations",
         "book/deviations", "book/reproducing", "book/results-keys", "book/configuration", "book/glossary", "book/api",
         "CHANGELOG"]

pytestmark = [pytest.mark.browser, pytest.mark.slow]

HARNESS = """<!doctype html><html><body><pre id="result">pending</pre><script>
const q = new URLSearchParams(location.search);
const page = q.get("page");
const f = document.createElement("iframe");
f.style.width = (q.get("w") || "1280") + "px"; f.style.height = (q.get("h") || "800") + "px";
f.style.border = "0";
f.src = page;
f.onload = async () => {
  const w = f.contentWindow, d = f.contentDocument;
  try { if (w.MathJax && w.MathJax.startup) { await w.MathJax.startup.promise; } } catch (e) {}
  await new Promise(r => setTimeout(r, 500));
  const imgs = [...d.images].map(i => ({src: (i.getAttribute("src") || "").slice(0, 120),
                                        ok: i.complete && i.naturalWidth > 0}));
  const mathSrc = d.querySelectorAll(".math, span.math, div.math").length;
  const mathOut = d.querySelectorAll("mjx-container").length;
  const text = d.body.innerText;
  const col = d.querySelector("article.bd-article") || d.querySelector("main") || d.body;
  const right = col.getBoundingClientRect().right;
  const scrolls = el => { for (let e = el.parentElement; e && e !== col; e = e.parentElement) {
      const o = w.getComputedStyle(e).overflowX; if (o === "auto" || o === "scroll" || o === "hidden") return true; }
    return false; };
  const wide = [...col.querySelectorAll("*")].filter(e => e.getBoundingClientRect().width > 0 &&
      e.getBoundingClientRect().right > right + 1 && !scrolls(e))
    .slice(0, 10).map(e => e.tagName + "." + e.className + ": " + (e.textContent || "").slice(0, 40));
  const figimgs = [...col.querySelectorAll("figure img, img.explorer-panels")].map(i => ({
      src: (i.getAttribute("src") || "").slice(0, 80), natural: i.naturalWidth, shown: i.clientWidth}));
  const captions = [...col.querySelectorAll("figure")].map(fg => {
      const c = fg.querySelector("figcaption"); return c ? c.textContent : ""; });
  const tables = [...col.querySelectorAll("table")];
  const firstTableTop = tables.length ? tables[0].getBoundingClientRect().top + w.scrollY : null;
  // what a reader sees before scrolling: the text of every paragraph that starts on the first screen
  const firstScreen = [...col.querySelectorAll("p")].filter(e => e.getBoundingClientRect().top + w.scrollY < w.innerHeight)
    .map(e => e.innerText).join(" ");
  let explorer = null;
  const root = d.getElementById("choice-explorer");
  if (root) {
    const img = root.querySelector("img.explorer-panels"), sel = root.querySelectorAll("select");
    const before = img.src, s1 = sel[sel.length - 1];
    s1.value = s1.options[1].value; s1.dispatchEvent(new w.Event("change"));
    await new Promise(r => setTimeout(r, 800));
    const rootRight = root.getBoundingClientRect().right;
    const layout = {figureFirst: img.getBoundingClientRect().top < sel[0].getBoundingClientRect().top,
      selectsFit: [...sel].every(x => x.getBoundingClientRect().right <= rootRight + 1)};
    s1.scrollIntoView({block: "end"}); await new Promise(r => setTimeout(r, 200));
    const ir = img.getBoundingClientRect();  // the figure in view beside the last box
    layout.figureInViewAtLastBox = ir.bottom > 0 && ir.top < w.innerHeight;
    w.scrollTo(0, 0);
    explorer = {layout, selects: sel.length, changed: img.src !== before, loaded: img.complete && img.naturalWidth > 0,
      label: root.querySelector(".explorer-current").textContent,
      rows: root.querySelectorAll("tbody.explorer-verdicts tr").length};
  }
  let mvExplorer = null;
  const mroot = d.getElementById("multiverse-explorer");
  if (mroot) {
    const count = mroot.querySelector(".mv-count"), sel = mroot.querySelectorAll("select");
    const before = count.textContent, cells = () => [...mroot.querySelectorAll("tbody.mv-shares td")].map(t => t.textContent);
    const shares0 = cells();
    sel[0].value = sel[0].options[1].value; sel[0].dispatchEvent(new w.Event("change"));
    await new Promise(r => setTimeout(r, 200));
    mvExplorer = {selects: sel.length, before, after: count.textContent, changed: JSON.stringify(cells()) !== JSON.stringify(shares0),
      rows: mroot.querySelectorAll("tbody.mv-shares tr").length};
    sel[0].value = ""; sel[0].dispatchEvent(new w.Event("change"));
  }
  const downloads = [...d.querySelectorAll("a.download")].map(a => a.getAttribute("href"));
  const uncaptioned = tables.filter(t => { const c = t.querySelector("caption");
      return !c || !c.textContent.trim(); }).map(t => (t.textContent || "").trim().slice(0, 60));
  const badAlt = [...col.querySelectorAll("img")].filter(i => { const a = (i.getAttribute("alt") || "").trim();
      return !a || /[\\/]|\\.(png|jpe?g|svg|gif)$/i.test(a); })
    .map(i => (i.getAttribute("src") || "").slice(0, 60) + " alt=" + JSON.stringify(i.getAttribute("alt")));
  // a figure's ink touching the edge of its image: text or lines clipped by the canvas
  const clipped = [];
  for (const i of col.querySelectorAll("figure img")) {
    if (!i.complete || !i.naturalWidth) continue;
    const c = d.createElement("canvas"); c.width = i.naturalWidth; c.height = i.naturalHeight;
    const g = c.getContext("2d"); g.drawImage(i, 0, 0);
    const W = c.width, H = c.height; let ink = 0;
    const px = g.getImageData(0, 0, W, H).data;
    const dark = (x, y) => { const k = 4 * (y * W + x); return px[k + 3] > 0 && (px[k] < 200 || px[k + 1] < 200 || px[k + 2] < 200); };
    for (let x = 0; x < W; x++) { if (dark(x, 0)) ink++; if (dark(x, H - 1)) ink++; }
    for (let y = 0; y < H; y++) { if (dark(0, y)) ink++; if (dark(W - 1, y)) ink++; }
    if (ink > 2) clipped.push((i.getAttribute("src") || "").slice(-40) + ": " + ink + " edge pixels");
  }
  // each figure followed (within a few elements) by a PNG download and a cite sentence
  const uncited = [...col.querySelectorAll("figure")].filter(fg => {
      let e = fg.nextElementSibling, png = false, cite = false;
      for (let k = 0; e && k < 4; k++, e = e.nextElementSibling) {
        if (e.querySelector && e.querySelector("a.download[href$='.png']")) png = true;
        if (/Cite this figure/.test(e.textContent || "")) cite = true;
      }
      return !(png && cite); }).map(fg => (fg.querySelector("figcaption") || fg).textContent.slice(0, 60));
  // a scroll box whose table is wider than the box must carry scrollcue.js's cue
  const uncued = [...col.querySelectorAll("*")].filter(e => {
      const o = w.getComputedStyle(e).overflowX;
      return (o === "auto" || o === "scroll") && e.querySelector("table") &&
        e.scrollWidth > e.clientWidth + 1 && !e.classList.contains("scroll-cue"); })
    .slice(0, 10).map(e => e.tagName + "." + e.className + ": " + (e.textContent || "").trim().slice(0, 40));
  const cued = [...col.querySelectorAll(".scroll-cue")].map(e => ({
      hint: w.getComputedStyle(e, "::before").content, top: e.getBoundingClientRect().top}));
  // a table that turns into cards on a narrow screen: its layout and its cells' labels
  const cards = [...col.querySelectorAll("table.cards")].map(t => {
      const box = t.parentElement, tds = [...t.querySelectorAll("tbody td")];
      return {display: w.getComputedStyle(t.querySelector("tbody tr")).display,
        overflows: box.scrollWidth > box.clientWidth + 1, height: t.getBoundingClientRect().height,
        rows: t.querySelectorAll("tbody tr").length,
        unlabelled: tds.filter(c => !c.dataset.label).length,
        shownLabels: tds.filter(c => (w.getComputedStyle(c, "::before").content || "").replace(/^"|"$/g, "") === c.dataset.label).length,
        cells: tds.length}; });
  const out = {imgs, uncued, cued, cards, mathSrc, mathOut, mathjax: !!(w.MathJax && w.MathJax.version), wide, figimgs,
    captions, firstTableTop, firstScreen, explorer, mvExplorer, downloads, uncaptioned, badAlt, clipped, uncited,
    duplicateIds: (() => { const seen = {}, dup = new Set();
      d.querySelectorAll("[id]").forEach(e => { if (seen[e.id]) dup.add(e.id); seen[e.id] = 1; });
      return [...dup].slice(0, 10); })(),
    traceback: /Traceback \\(most recent call last\\)/.test(text),
    stderr: d.querySelectorAll(".stderr, .output.stderr, [data-mime-type='application/vnd.jupyter.stderr']").length};
  document.getElementById("result").textContent = "RESULT" + JSON.stringify(out) + "END";
};
document.body.appendChild(f);
</script></body></html>"""


def _chromium():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        pytest.fail("chromium is not installed: run tools/ensure-chromium.sh (Debian package 'chromium')")
    return exe


def _flags(tmp):
    return ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            f"--user-data-dir={tmp}"]


# A page with the defects the checks must catch: a figure whose text runs off its canvas (drawn by
# matplotlib, as the book's figures are), an image with a file path as alt text, a figure without
# download or cite sentence, and a table without caption.
PLANTED = """<!doctype html><html><body><main>
<figure><img src="/__planted.png" alt="../_build/jupyter_execute/abc.png">
<figcaption>A planted figure. python -m replication figure planted</figcaption></figure>
<table><tr><th>a</th></tr><tr><td>1</td></tr></table>
<div style="overflow-x:auto"><table style="width:4000px"><caption>A planted wide table</caption><tr><td>w</td></tr></table></div>
</main></body></html>"""


def _planted_png() -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from replication.publish.outputs import render_png

    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, 1])
    ax.set_title("a title far too long for this small canvas, clipped at both ends")
    return render_png(fig)


def _serve(handler, body: bytes, ctype: str):
    handler.send_response(200)
    handler.send_header("Content-Type", ctype)
    handler.send_header("Content-Length", str(len(body)))
    handler.end_headers()
    handler.wfile.write(body)


@pytest.fixture(scope="module")
def server():
    if not (HTML / "index.html").exists():
        pytest.fail("the book is not built: run `make book` first")
    planted_png = _planted_png()

    class Handler(http.server.SimpleHTTPRequestHandler):
        def do_GET(self):
            if self.path.startswith("/__harness.html"):
                return _serve(self, HARNESS.encode(), "text/html")
            if self.path.startswith("/__planted.html"):
                return _serve(self, PLANTED.encode(), "text/html")
            if self.path.startswith("/__planted.png"):
                return _serve(self, planted_png, "image/png")
            super().do_GET()

        def log_message(self, *a):
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Handler, directory=str(HTML)))
    t = threading.Thread(target=httpd.serve_forever, daemon=True)
    t.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()


def _harness(exe, server, url: str, width: int = 1280, height: int = 800) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([exe, *_flags(tmp), "--virtual-time-budget=30000", "--dump-dom",
                            f"{server}/__harness.html?page={url}&w={width}&h={height}"],
                           capture_output=True, text=True, timeout=180)
    m = re.search(r"RESULT(.*?)END", r.stdout, re.S)
    assert m, f"{url}: the harness produced no result (stderr: {r.stderr[-500:]})"
    import html as _html

    return json.loads(_html.unescape(m.group(1)))


@pytest.fixture(scope="module")
def checks(server):
    exe = _chromium()
    out = {}
    SHOTS.mkdir(parents=True, exist_ok=True)
    for page in PAGES:
        out[page] = _harness(exe, server, f"/{page}.html")
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([exe, *_flags(tmp), "--window-size=1280,2400", "--virtual-time-budget=20000",
                            "--hide-scrollbars",
                            f"--screenshot={SHOTS / (Path(page).name + '.png')}", f"{server}/{page}.html"],
                           capture_output=True, text=True, timeout=180)
    out["book/intro@phone"] = _harness(exe, server, "/book/intro.html", width=390, height=844)
    with tempfile.TemporaryDirectory() as tmp:  # the landing page on a phone
        subprocess.run([exe, *_flags(tmp), "--window-size=390,1600", "--virtual-time-budget=20000",
                        "--hide-scrollbars", f"--screenshot={SHOTS / 'intro-phone.png'}",
                        f"{server}/book/intro.html"], capture_output=True, text=True, timeout=180)
    with tempfile.TemporaryDirectory() as tmp:  # what a reader sees first on the landing page
        subprocess.run([exe, *_flags(tmp), "--window-size=1280,800", "--virtual-time-budget=20000",
                        "--hide-scrollbars", f"--screenshot={SHOTS / 'intro-first-screen.png'}",
                        f"{server}/book/intro.html"], capture_output=True, text=True, timeout=180)
    return out


@pytest.mark.parametrize("page", PAGES)
def test_every_image_loads(checks, page):
    bad = [i["src"] for i in checks[page]["imgs"] if not i["ok"]]
    assert not bad, f"{page}: images that did not load: {bad}"


@pytest.mark.parametrize("page", PAGES)
def test_no_traceback_or_stderr(checks, page):
    assert not checks[page]["traceback"] and checks[page]["stderr"] == 0


def test_math_renders_offline(checks):
    assert checks["book/model"]["mathjax"], "MathJax did not load (it must be served locally)"
    assert checks["book/model"]["mathOut"] >= 5


def test_figures_are_present(checks):
    n = sum(len(checks[p]["imgs"]) for p in PAGES)
    assert n >= 15


def test_screenshots_saved(checks):
    for page in PAGES:
        assert (SHOTS / f"{Path(page).name}.png").stat().st_size > 10_000


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.hrefs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.hrefs.append(a["href"])
        if tag in ("img", "script") and a.get("src"):
            self.hrefs.append(a["src"])
        if tag == "link" and a.get("href"):
            self.hrefs.append(a["href"])


class _Scripts(HTMLParser):
    """Every ``<script>``'s src and body of a page."""

    def __init__(self):
        super().__init__()
        self.srcs, self.bodies, self._open = [], [], False

    def handle_starttag(self, tag, attrs):
        if tag == "script":
            a = dict(attrs)
            if a.get("src"):
                self.srcs.append(a["src"])
            self._open = True
            self.bodies.append("")

    def handle_endtag(self, tag):
        if tag == "script":
            self._open = False

    def handle_data(self, data):
        if self._open:
            self.bodies[-1] += data


EXTERNAL = re.compile(r"(?:https?:)?//[A-Za-z0-9.-]+\.[A-Za-z]{2,}[^\s\"'`]*")


def external_script_urls(page_html: str) -> list[str]:
    """Every address on another host in a page's scripts: a ``src`` with a scheme or starting with
    ``//``, or a URL written in a script's body (a configuration naming a CDN or a Binder repository)."""
    parser = _Scripts()
    parser.feed(page_html)
    found = [s for s in parser.srcs if urlparse(s).scheme or s.startswith("//")]
    for body in parser.bodies:
        found += EXTERNAL.findall(body)
        if "binderOptions" in body or "x-thebe-config" in body:
            found.append("a thebe/Binder configuration")
    return found


def test_the_external_script_check_catches_sphinx_thebes_defaults():
    planted = ('<script src="_static/ok.js"></script><script>const THEBE_JS_URL = "https://unpkg.com/thebe@0.8.2/lib/index.js"'
               '</script><script type="text/x-thebe-config">{binderOptions: {repo: "binder-examples/x"}}</script>'
               '<script src="https://cdn.example.org/a.js"></script><script src="//cdn.example.org/b.js"></script>')
    found = external_script_urls(planted)
    assert "https://unpkg.com/thebe@0.8.2/lib/index.js" in found and "a thebe/Binder configuration" in found
    assert "https://cdn.example.org/a.js" in found and "//cdn.example.org/b.js" in found
    assert external_script_urls('<script src="../_static/x.js"></script><script>var a = 1 / 2;</script>') == []


def test_no_page_names_an_external_address_in_its_scripts():
    """The book is read offline: no page's scripts load from (or configure) another host."""
    bad = {}
    for p in sorted(HTML.rglob("*.html")):
        if "_static" in p.parts:
            continue
        found = external_script_urls(p.read_text(encoding="utf-8"))
        if found:
            bad[str(p.relative_to(HTML))] = sorted(set(found))[:5]
    assert not bad, f"{len(bad)} page(s) with external addresses in <script>: {dict(list(bad.items())[:5])}"


class _Reader(HTMLParser):
    """What a reader reads on a page's article: its prose (outside code, math, scripts and the code
    cells' inputs) and its tables (rows of cell texts; a file's own rows, ``file-preview``, aside)."""

    SKIP_TAGS = {"script", "style", "code", "pre", "kbd", "samp", "nav", "header", "footer"}
    SKIP_CLASSES = {"cell_input", "highlight", "math", "headerlink", "caption-number", "file-preview"}
    VOID = {"br", "img", "hr", "input", "meta", "link", "wbr", "source", "col"}

    def __init__(self):
        super().__init__()
        self.stack, self.in_article, self.prose, self.tables = [], 0, [], []
        self._cell = None

    def _skipping(self):
        return any(skip for _, skip in self.stack)

    def handle_starttag(self, tag, attrs):
        if tag in self.VOID:
            return
        a = dict(attrs)
        classes = set((a.get("class") or "").split())
        skip = tag in self.SKIP_TAGS or bool(classes & self.SKIP_CLASSES)
        if tag == "article":
            self.in_article += 1
        self.stack.append((tag, skip))
        if self.in_article and not self._skipping():
            if tag == "table":
                self.tables.append([])
            elif tag == "tr" and self.tables:
                self.tables[-1].append([])
            elif tag in ("td", "th") and self.tables and self.tables[-1]:
                self._cell = []

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        while self.stack:
            t, _ = self.stack.pop()
            if t == "article":
                self.in_article -= 1
            if t in ("td", "th") and self._cell is not None and self.tables and self.tables[-1]:
                self.tables[-1][-1].append(" ".join("".join(self._cell).split()))
                self._cell = None
            if t == tag:
                break

    def handle_data(self, data):
        if not self.in_article or self._skipping():
            return
        if self._cell is not None:
            self._cell.append(data)
        else:
            self.prose.append(data)


def label_problems(page_html: str) -> list[str]:
    """A built page's dishonest labels: a "(%)" column of fractions, a raw id or config key outside
    code (:mod:`replication.publish.labelcheck`, the check every report table passes at build)."""
    import pandas as pd

    from replication.publish.labelcheck import fraction_columns, raw_names

    r = _Reader()
    r.feed(page_html)
    out = [f"prose: {n!r}" for n in raw_names(" ".join(r.prose))]
    for rows in r.tables:
        rows = [row for row in rows if row]
        if len(rows) < 2:
            continue
        head, body = rows[0], [row for row in rows[1:] if len(row) == len(rows[0])]
        for j, h in enumerate(head):
            if body and fraction_columns(pd.DataFrame({h: [row[j] for row in body]})):
                out.append(f"column {h!r} holds fractions")
        out += [f"table cell: {n!r}" for row in rows for cell in row for n in raw_names(cell)]
    return out


def test_the_label_check_catches_a_planted_fraction_column_and_raw_names():
    planted = ("<article><p>Groups: walker_with_help; see <code>walker_with_help</code> and "
               "protocol.success_tolerance_cm.</p><div class='cell_input'>x_y = 1</div>"
               "<table><tr><th>group</th><th>Reach probability (%)</th></tr>"
               "<tr><td>s1_12m_more</td><td>0.917</td></tr><tr><td>b</td><td>0.5</td></tr></table>"
               "<table class='file-preview'><tr><th>infant_id</th></tr><tr><td>1</td></tr></table>"
               "<span class='math'>k_t</span></article><nav>some_nav_id</nav>")
    found = " | ".join(label_problems(planted))
    for what in ("'walker_with_help'", "protocol.success_tolerance_cm", "'Reach probability (%)'", "s1_12m_more"):
        assert what in found, what
    for what in ("x_y", "infant_id", "k_t", "some_nav_id"):
        assert what not in found, what


@pytest.mark.parametrize("page", [p for p in PAGES if Path(p).name not in __import__(
    "replication.publish.labelcheck", fromlist=["NAME_PAGES"]).NAME_PAGES])
def test_no_page_shows_fractions_under_percent_or_raw_names(page):
    problems = label_problems((HTML / f"{page}.html").read_text(encoding="utf-8"))
    assert not problems, f"{page}: {sorted(set(problems))[:15]}"


def test_every_table_is_numbered_in_book_order():
    """Tables are numbered like figures: "Table N" in each caption, 1, 2, 3 ... through the pages
    in the toc's order."""
    numbers, unnumbered = [], []
    for page in PAGES:
        text = (HTML / f"{page}.html").read_text(encoding="utf-8")
        for cap in re.findall(r"<caption[^>]*>(.*?)</caption>", text, re.S):
            m = re.match(r'\s*<span class="caption-number">Table (\d+) </span>', cap)
            if m:
                numbers.append(int(m.group(1)))
            else:
                unnumbered.append(f"{page}: {re.sub('<[^>]+>', '', cap)[:60]}")
    assert not unnumbered, unnumbered[:5]
    assert numbers == list(range(1, len(numbers) + 1)), numbers[:40]


def test_no_broken_internal_links():
    pages = {}
    for p in HTML.rglob("*.html"):
        if "_static" in p.parts or "reports" in p.parts:
            continue
        parser = _Links()
        parser.feed(p.read_text(encoding="utf-8"))
        pages[p.resolve()] = parser
    broken = []
    for p, parser in pages.items():
        for href in parser.hrefs:
            u = urlparse(href)
            if u.scheme or href.startswith("//") or href.startswith("mailto:"):
                continue
            target = (p.parent / unquote(u.path)).resolve() if u.path else p
            if not target.exists():
                broken.append(f"{p.relative_to(HTML.resolve())}: {href}")
                continue
            if u.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else set()
                if u.fragment not in ids:
                    broken.append(f"{p.relative_to(HTML.resolve())}: {href} (no #{u.fragment})")
    assert not broken, "\n".join(broken[:20])


def test_index_links_every_chapter():
    text = (HTML / "book" / "intro.html").read_text(encoding="utf-8")
    for page in PAGES[1:]:
        assert f"{Path(page).name}.html" in text, page
    assert (HTML / "index.html").exists()


def test_no_numpy_scalar_reprs_on_any_page():
    for page in PAGES:
        text = (HTML / f"{page}.html").read_text(encoding="utf-8")
        found = re.findall(r"np\.(?:float|int)\d+\(", text)
        assert not found, f"{page}: {found[:3]}"


@pytest.mark.parametrize("page", PAGES)
def test_nothing_is_wider_than_the_content_column_outside_a_scroll_box(checks, page):
    assert not checks[page]["wide"], f"{page}: {checks[page]['wide']}"


@pytest.mark.parametrize("page", PAGES)
def test_figure_images_are_drawn_at_least_one_and_a_half_times_their_displayed_width(checks, page):
    small = [f for f in checks[page]["figimgs"] if f["shown"] and f["natural"] < 1.5 * f["shown"]]
    assert not small, f"{page}: {small}"


@pytest.mark.parametrize("page", PAGES)
def test_every_figure_caption_names_its_command(checks, page):
    missing = [c[:80] for c in checks[page]["captions"] if "python -m replication" not in c]
    assert not missing, f"{page}: captions without a command: {missing}"


def test_the_landing_page_shows_the_verdict_table_on_its_first_screen(checks):
    top = checks["book/intro"]["firstTableTop"]
    assert top is not None and top < 800 - 60, f"the verdict table starts at {top} px (screen: 800 px)"


def test_the_landing_pages_first_screen_states_each_robot_claims_multiverse_share(checks):
    """The opening paragraph, on the first screen, gives every robot claim's replicated share over
    the multiverse, as this build's scorecard.json records it."""
    import json

    from replication.publish.report.multiverse_tables import OPENING_CLAIM_WORDS

    rows = json.loads((ROOT / "book" / "_generated" / "scorecard.json").read_text())["rows"]
    text = checks["book/intro"]["firstScreen"].replace("\u2019", "'")  # Sphinx's smart quotes
    judged = [r for r in rows if r.get("multiverse")]
    assert len(judged) >= 6, [r["id"] for r in rows]
    for r in judged:
        share = f"{OPENING_CLAIM_WORDS[r['id']]} in {100 * r['multiverse']['shares']['replicated']:.0f} %"
        assert share in text, f"not on the first screen: {share!r}"


def test_the_multiverse_explorer_filters_the_readings_by_a_choice(checks):
    """Setting one box to one value shows fewer readings and their shares (the table changes)."""
    e = checks["book/explorer"]["mvExplorer"]
    assert e is not None, "no multiverse explorer on the explorer page"
    n_all, n_sel = int(e["before"].split()[0]), int(e["after"].split()[0])
    assert e["selects"] >= 10 and e["rows"] >= 6 and 0 < n_sel < n_all, e
    assert e["changed"], e


def test_the_explorer_swaps_the_panels_and_the_verdict_row(checks):
    e = checks["book/explorer"]["explorer"]
    assert e is not None, "no explorer on the explorer page"
    assert e["selects"] >= 5 and e["changed"] and e["loaded"], e
    assert e["label"] != "defaults" and e["rows"] >= 5, e


def test_the_explorer_shows_its_figure_first_and_keeps_it_in_view(checks):
    """The figure comes before the 24 select boxes, stays on screen beside the last of them (it is
    sticky), and no box runs past the explorer's right edge (they used to be clipped)."""
    layout = checks["book/explorer"]["explorer"]["layout"]
    assert layout == {"figureFirst": True, "selectsFit": True, "figureInViewAtLastBox": True}, layout


def test_every_download_link_resolves_to_a_file():
    n = 0
    for page in PAGES:
        path = HTML / f"{page}.html"
        parser = _Links()
        parser.feed(path.read_text(encoding="utf-8"))
        for href in parser.hrefs:
            if "_downloads/" in href:
                target = (path.parent / unquote(urlparse(href).path)).resolve()
                assert target.is_file() and target.stat().st_size > 0, f"{page}: {href}"
                n += 1
    assert n >= 10, f"only {n} download links in the book"


@pytest.mark.parametrize("page", PAGES)
def test_every_table_has_a_caption(checks, page):
    assert not checks[page]["uncaptioned"], f"{page}: tables without a caption: {checks[page]['uncaptioned']}"


@pytest.mark.parametrize("page", PAGES)
def test_no_image_has_a_file_path_or_nothing_as_alt_text(checks, page):
    assert not checks[page]["badAlt"], f"{page}: {checks[page]['badAlt']}"


@pytest.mark.parametrize("page", PAGES)
def test_no_figure_has_ink_at_the_edge_of_its_image(checks, page):
    assert not checks[page]["clipped"], f"{page}: figures clipped at their canvas: {checks[page]['clipped']}"


@pytest.mark.parametrize("page", ["book/experiment1", "book/experiment2"])
def test_every_figure_on_the_experiment_pages_has_a_png_download_and_a_cite_sentence(checks, page):
    assert checks[page]["captions"], page
    assert not checks[page]["uncited"], f"{page}: figures without download and cite sentence: {checks[page]['uncited']}"


def test_the_checks_catch_a_planted_clipped_figure_path_alt_and_uncaptioned_table(server):
    r = _harness(_chromium(), server, "/__planted.html")
    assert r["clipped"], r  # the planted figure's title runs off its canvas
    assert r["uncaptioned"] == ["a1"], r
    assert r["badAlt"] and r["uncited"], r
    assert r["uncued"] and r["uncued"][0].startswith("DIV"), r  # a wide table box without its scroll cue


@pytest.mark.parametrize("page", PAGES)
def test_every_table_wider_than_its_box_carries_a_scroll_cue(checks, page):
    assert not checks[page]["uncued"], f"{page}: wide tables without a scroll cue: {checks[page]['uncued']}"


def test_on_a_phone_the_verdict_table_is_a_card_per_claim(checks):
    """390 px (a phone): the landing page's verdict table becomes one card per claim, every cell
    under its column's name, and fits the screen (no sideways scrolling hides a column); at 1,280 px
    it is the table.  Any table still wider than a phone carries the scroll cue."""
    phone, desk = checks["book/intro@phone"], checks["book/intro"]
    assert not phone["uncued"], phone["uncued"]
    assert all("scroll sideways" in c["hint"] for c in phone["cued"]), phone["cued"]
    (card,) = phone["cards"]
    assert card["display"] == "block" and not card["overflows"], card
    assert card["rows"] >= 6 and card["unlabelled"] == 0 and card["shownLabels"] == card["cells"], card
    (table,) = desk["cards"]
    assert table["display"] == "table-row" and table["rows"] == card["rows"], table


def test_every_chapter_is_downloadable_as_a_notebook():
    import nbformat
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    names = [Path(f).name for f in [toc["root"]] + [c["file"] for c in toc["chapters"]]
             if "format_name: myst" in (ROOT / f"{f}.md").read_text()[:600]]
    assert len(names) >= 12
    for name in names:
        page = HTML / "book" / f"{name}.html"
        parser = _Links()
        parser.feed(page.read_text(encoding="utf-8"))
        hrefs = [h for h in parser.hrefs if h.endswith(f"/{name}.ipynb") and "_downloads/" in h]
        assert hrefs, f"{name}: no link to {name}.ipynb"
        nb = nbformat.read(str((page.parent / unquote(hrefs[0])).resolve()), as_version=4)
        nbformat.validate(nb)
        assert any(c.cell_type == "code" for c in nb.cells), name


def test_citation_files_are_downloadable():
    text = (HTML / "book" / "reproducing.html").read_text(encoding="utf-8")
    assert re.search(r'href="[^"]*_downloads/[^"]*/CITATION\.cff"', text)
    m = re.search(r'href="([^"]*_downloads/[^"]*/citation\.bib)"', text)
    assert m, "no BibTeX download"
    bib = (HTML / "book" / unquote(m.group(1))).read_text(encoding="utf-8")
    assert "@inproceedings{grzyb2012reachable," in bib and "@software{" in bib


@pytest.mark.parametrize("page", PAGES)
def test_no_two_elements_share_an_id(checks, page):
    assert not checks[page]["duplicateIds"], f"{page}: ids used twice: {checks[page]['duplicateIds']}"
