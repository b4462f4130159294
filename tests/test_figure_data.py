"""Every registered figure is citable and rerunnable: its data as CSV (read from the drawn figure
by replication.publish.figdata), written beside its PNG by reproduce, listed in the manifest, and placed
on a book page with its downloads and cite sentence (registry = manifest = pages)."""
import csv
import io
import json
import re
from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from replication.publish import figdata, figures  # noqa: E402
from replication.publish.reproduce import FIGURES, OUTPUT_NAMES  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _rows(fig):
    text = figdata.figure_csv(fig).decode("utf-8")
    plt.close(fig)
    return list(csv.DictReader(io.StringIO(text)))


def test_a_line_with_its_band_is_one_series_with_units_in_the_header():
    fig, ax = plt.subplots()
    x = np.array([13.0, 15.0, 21.0])
    ax.plot(x, [90.0, 80.0, 10.0], "o-", color="C0", label="robot")
    ax.fill_between(x, [85.0, 70.0, 5.0], [95.0, 88.0, 20.0], color="C0", alpha=0.2)
    ax.axhline(50, color="k", label="threshold")
    ax.set_xlabel("distance ahead of the shoulder (cm); ticks at the test distances")
    ax.set_ylabel("% reach attempts")
    rows = _rows(fig)
    assert list(rows[0]) == ["series", "distance ahead of the shoulder (cm)", "% reach attempts",
                             "% reach attempts: interval low", "% reach attempts: interval high"]
    robot = [r for r in rows if r["series"] == "robot"]
    assert [(r["distance ahead of the shoulder (cm)"], r["% reach attempts"], r["% reach attempts: interval low"],
             r["% reach attempts: interval high"]) for r in robot] == [("13", "90", "85", "95"), ("15", "80", "70", "88"),
                                                                      ("21", "10", "5", "20")]
    assert [r["% reach attempts"] for r in rows if r["series"] == "threshold"] == ["50"]


def test_bars_points_regions_and_image_cells_are_read():
    fig, (a, b) = plt.subplots(1, 2)
    a.bar([0, 1], [30.0, 60.0], gid="mean")
    a.scatter([0.1, 1.1], [25.0, 65.0], gid="one infant")
    a.set_xticks([0, 1], ["non-walkers", "walkers"])
    a.axvspan(0.5, 1.5, color="0.9", gid="beyond reach")
    a.set_ylabel("% far reaches")
    a.set_title("left")
    im = b.imshow(np.array([[1.0, 2.0], [3.0, 4.0]]), origin="lower", extent=(10, 30, 0, 2))
    fig.colorbar(im, ax=b, label="Q (predicted reward)")
    b.set_xlabel("depth estimate (cm)")
    b.set_ylabel("reach action (cm)")
    b.set_title("right")
    rows = _rows(fig)
    left = [r for r in rows if r["panel"] == "left"]
    assert [(r["series"], r["category"], r["% far reaches"]) for r in left if r["series"] != "beyond reach"] == [
        ("mean", "non-walkers", "30"), ("mean", "walkers", "60"), ("one infant", "non-walkers", "25"),
        ("one infant", "walkers", "65")]
    span = next(r for r in left if r["series"] == "beyond reach")
    assert (span["category from"], span["category to"]) == ("0.5", "1.5")
    cells = {(r["depth estimate (cm)"], r["reach action (cm)"]): r["Q (predicted reward)"]
             for r in rows if r["panel"] == "right"}
    assert cells == {("15", "0.5"): "1", ("25", "0.5"): "2", ("15", "1.5"): "3", ("25", "1.5"): "4"}


def test_the_csv_holds_the_numbers_the_key_figure_draws():
    """Two independent things: the values handed to the figure function, and the CSV read back
    from the drawn artists."""
    def summ(m):
        return {"mean": m, "ci95_low": [v - 10 for v in m], "ci95_high": [v + 5 for v in m]}

    res = {"distances_cm": [13, 15, 21, 23, 26], "meta": {"seeds": list(range(20))},
           "distance_roles": ["near", "near", "border", "far", "far"],
           "exp1": {"reach_percent": summ([95, 90, 85, 10, 5])},
           "exp2_walking_blocked": {"reach_percent": summ([95, 95, 90, 80, 75])}}
    rows = _rows(figures.fig_key(res, [12, 14, 20, 25, 30], [90, 85, 60, 20, 10], "12-month non-walkers"))
    x, y = "distance (cm)", "% reach attempts"
    blocked = [r for r in rows if r["series"] == "Exp. 2, walking blocked"]
    assert [float(r[x]) for r in blocked] == res["distances_cm"]
    assert [float(r[y]) for r in blocked] == [95, 95, 90, 80, 75]
    assert [float(r[f"{y}: interval low"]) for r in blocked] == [85, 85, 80, 70, 65]
    infants = [r for r in rows if r["series"].startswith("12-month")]
    assert [float(r[y]) for r in infants] == [90, 85, 60, 20, 10]
    bands = [r for r in rows if r["series"].startswith("paper's pattern")]
    assert len(bands) == 4 and {r[f"{y} to"] for r in bands if float(r[f"{y} from"]) > 0} == {"100"}


def test_the_csv_bytes_are_stable():
    a = figdata.figure_csv(figures.fig_reward_readings())
    b = figdata.figure_csv(figures.fig_reward_readings())
    plt.close("all")
    assert a == b and a.endswith(b"\n") and b"\r" not in a


def _fake_ctx():
    from replication.core.config import ReplicationConfig
    from replication.study.experiments import RunSpec

    return SimpleNamespace(key=lambda: "fake-run", spec=RunSpec(seeds=(0, 1)), quick=True, progress=False,
                           cfg=ReplicationConfig())


def _tiny_figure(value):
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([1, 2], [value, value + 1], label="series")
    ax.set_xlabel("distance (cm)")
    ax.set_ylabel("% reach attempts")
    return fig


@pytest.mark.slow  # ~2 s: the fast loop stays within its minute; CI runs it
def test_reproduce_writes_a_csv_beside_every_png_and_the_manifest_lists_every_figure(tmp_path, monkeypatch):
    from replication.publish import reproduce as rep

    fake = {fid: rep.Figure(f.title, lambda c, k=k: _tiny_figure(float(k))) for k, (fid, f) in enumerate(FIGURES.items())}
    monkeypatch.setattr(rep, "FIGURES", fake)
    (tmp_path / "notes.csv").write_text("a user's file")
    rep.reproduce(tmp_path, _fake_ctx(), with_results=False)
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert set(m["outputs"]) == {f"{fid}.{ext}" for fid in FIGURES for ext in ("png", "csv")}
    for k, fid in enumerate(FIGURES):
        rows = list(csv.DictReader(io.StringIO((tmp_path / f"{fid}.csv").read_text())))
        assert [float(r["% reach attempts"]) for r in rows] == [k, k + 1], fid
        assert m["outputs"][f"{fid}.png"]["data"] == f"{fid}.csv"
        assert m["outputs"][f"{fid}.csv"]["command"] == f"python -m replication figure {fid}"
    assert (tmp_path / "notes.csv").read_text() == "a user's file"  # not the package's: untouched
    assert not list(tmp_path.glob(".*.tmp"))
    # a second run draws nothing: both files of every figure are unchanged
    calls = []
    monkeypatch.setattr(rep, "FIGURES", {fid: rep.Figure(f.title, lambda c: calls.append(1)) for fid, f in fake.items()})
    out = rep.reproduce(tmp_path, _fake_ctx(), with_results=False)
    assert calls == [] and out["written"] == []


def test_a_missing_csv_is_written_again_without_touching_its_png(tmp_path, monkeypatch):
    from replication.publish import reproduce as rep

    monkeypatch.setattr(rep, "FIGURES", {"fig-reward": rep.Figure("t", lambda c: _tiny_figure(3.0))})
    rep.reproduce(tmp_path, _fake_ctx(), with_results=False)
    png = (tmp_path / "fig-reward.png").stat().st_mtime_ns
    (tmp_path / "fig-reward.csv").unlink()
    out = rep.reproduce(tmp_path, _fake_ctx(), with_results=False)
    assert out["written"] == ["fig-reward.csv"] and (tmp_path / "fig-reward.png").stat().st_mtime_ns == png


def test_every_figure_file_is_an_owned_output_name():
    assert {f"{fid}.{ext}" for fid in FIGURES for ext in ("png", "csv")} <= set(OUTPUT_NAMES)


def _book_pages():
    return {p.stem: p.read_text(encoding="utf-8") for p in sorted((ROOT / "book").glob("*.md"))}


def test_every_registered_figure_is_on_a_page_with_its_downloads_and_cite_sentence():
    pages = _book_pages()
    placed = {m for text in pages.values() for m in re.findall(r"```\{glue:figure\} ([\w-]+)", text)}
    assert placed == set(FIGURES), (set(FIGURES) - placed, placed - set(FIGURES))
    for fid in FIGURES:
        page = next(name for name, text in pages.items() if f"{{glue:figure}} {fid}\n" in text)
        text = pages[page]
        for needed in (f'book.figure_download("{fid}")', f"<_generated/{fid}.png>", f"<_generated/{fid}.csv>",
                       "<_generated/citation.bib>", f"python -m replication figure {fid}"):
            assert needed in text, (fid, page, needed)


def test_every_page_figure_is_glued_by_its_page():
    """A {glue:figure} needs its figure glued: by a chapter's report (``Page(figures=...)``) or a
    ``book.glue_figure`` cell on the page."""
    glued = set()
    for src in (ROOT / "replication" / "publish" / "report").glob("*.py"):
        for group in re.findall(r"Page\(figures=\(([^)]*)\)", src.read_text(encoding="utf-8")):
            glued |= set(re.findall(r'"([\w-]+)"', group))
    for name, text in _book_pages().items():
        for fid in re.findall(r"```\{glue:figure\} ([\w-]+)", text):
            assert fid in glued or f'book.glue_figure("{fid}")' in text, (name, fid)


@pytest.mark.book
@pytest.mark.slow
def test_the_built_books_manifest_lists_every_figure_with_its_csv():
    gen = ROOT / "book" / "_generated"
    assert (gen / "manifest.json").is_file(), "build the book first (bash tools/book.sh)"
    m = json.loads((gen / "manifest.json").read_text())
    for fid in FIGURES:
        for ext in ("png", "csv"):
            entry = m["outputs"].get(f"{fid}.{ext}")
            assert entry is not None, f"{fid}.{ext}"
            assert (gen / f"{fid}.{ext}").is_file()
        header = (gen / f"{fid}.csv").read_text(encoding="utf-8").splitlines()[0]
        assert "series" in header, (fid, header)


def test_a_readable_notebook_shows_each_glued_figure_and_value():
    import nbformat

    from replication.publish.sphinx_ext import readable_notebook

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("book.glue_page(page)"),
                nbformat.v4.new_markdown_cell("Seeds: {glue:text}`n`, name {glue:text}`s`, {glue:text}`x:.1f` cm.\n\n"
                                              "```{glue:figure} fig4a\n:name: fig-4a\n\nThe caption, "
                                              "{glue:text}`n` seeds.\n```\n\nAfter it; {glue:text}`missing` stays.")]
    glue = {"n": {"output_type": "display_data", "metadata": {}, "data": {"text/plain": "20"}},
            "s": {"output_type": "display_data", "metadata": {}, "data": {"text/plain": "'walking'"}},
            "x": {"output_type": "display_data", "metadata": {}, "data": {"text/plain": "22.8456"}},
            "fig4a": {"output_type": "display_data", "metadata": {},
                      "data": {"image/png": "iVBORw0KGgo=", "text/plain": "<Image>"}}}
    out = readable_notebook(nb, glue)
    nbformat.validate(out)
    kinds = [(c.cell_type, c.source.split("\n")[0][:30]) for c in out.cells]
    assert [k for k, _ in kinds] == ["code", "markdown", "code", "markdown", "markdown"], kinds
    assert out.cells[1].source == "Seeds: 20, name walking, 22.8 cm."
    assert out.cells[2].outputs[0]["data"]["image/png"] == "iVBORw0KGgo=" and "fig4a" in out.cells[2].source
    assert out.cells[3].source == "The caption, 20 seeds."
    assert out.cells[4].source == "After it; {glue:text}`missing` stays."
    assert nbformat.writes(readable_notebook(nb, glue)) == nbformat.writes(out)  # same chapter, same bytes


@pytest.mark.book
@pytest.mark.slow
def test_each_downloaded_chapter_opens_with_its_figures_as_image_outputs():
    import nbformat

    downloads = ROOT / "_build" / "html" / "_downloads"
    assert downloads.is_dir(), "build the book first (bash tools/book.sh)"
    for name, text in _book_pages().items():
        figs = re.findall(r"```\{glue:figure\} ([\w-]+)", text)
        found = list(downloads.glob(f"*/{name}.ipynb"))
        if not found:
            continue
        nb = nbformat.read(found[0], as_version=4)
        images = [c for c in nb.cells if c.cell_type == "code"
                  for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
        assert len(images) >= len(figs), (name, len(images), figs)
        assert all(c.get("execution_count") for c in nb.cells if c.cell_type == "code"
                   and not c.source.startswith("# Figure ")), name  # as the build executed it
        md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
        assert "{glue:figure}" not in md and "{glue:text}" not in md, name
