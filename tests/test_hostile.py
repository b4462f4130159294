"""Hostile, huge and careless input (issue 26), table-driven: each case's exit status, the words its
one-line message must hold, that no work started when the input is refused, and that no file
outside ``--out`` changed.  The command line runs in this process (``replication.__main__.main``)
with the expensive steps replaced by tripwires; the full runs are marked slow."""
import errno
import hashlib
import json
import os
from pathlib import Path

import pytest

from replication import __main__ as cli

REPO = Path(__file__).resolve().parent.parent
STUDY1 = REPO / "data" / "infants" / "study1_reconstructed_not_authors_data.csv"
STUDY2 = REPO / "data" / "infants" / "study2_reconstructed_not_authors_data.csv"


def _tree(root: Path, skip: Path | None = None) -> dict:
    out = {}
    for p in sorted(root.rglob("*")):
        if skip is not None and (p == skip or skip in p.parents):
            continue
        if p.is_symlink() or not p.is_file():
            out[str(p.relative_to(root))] = "special" if not p.is_dir() else "dir"
        else:
            out[str(p.relative_to(root))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture
def world(tmp_path, monkeypatch):
    """A user's folder: notes and a draft beside the output folder, the working directory inside;
    the book's cache and infant-data settings cleared; the expensive steps are tripwires."""
    for var in ("REPLICATION_INFANT_DATA", "REPLICATION_SEEDS", "REPLICATION_QUICK"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("REPLICATION_CACHE", str(tmp_path / "cache"))
    (tmp_path / "cache").mkdir()
    (tmp_path / "notes.txt").write_text("the user's notes\n")
    (tmp_path / ".draft.tmp").write_text("the user's draft\n")
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    (cwd / "notes.txt").write_text("more notes\n")
    monkeypatch.chdir(cwd)

    def tripwire(*a, **k):
        raise AssertionError("work started although the input should have been refused")

    for target in ("replication.study.experiments.load_or_run", "replication.study.readings.run_many",
                   "replication.publish.reproduce.render_png"):
        monkeypatch.setattr(target, tripwire)
    monkeypatch.setattr(cli, "_sweep_locked", tripwire)
    return tmp_path


def _bad_csv(w):
    (w / "bad.csv").write_text("infant_id,study\nx,3\n")
    return {"REPLICATION_INFANT_DATA": str(w / "bad.csv")}


def _study1_only(w):
    return {"REPLICATION_INFANT_DATA": str(STUDY1)}


def _empty_folder(w):
    (w / "empty").mkdir()
    return {"REPLICATION_INFANT_DATA": str(w / "empty")}


def _fifo(w):
    os.mkfifo(w / "fifo.csv")
    return {"REPLICATION_INFANT_DATA": str(w / "fifo.csv")}


def _phantom(w, prefix):
    lines = STUDY2.read_text().splitlines()
    head = [i for i, ln in enumerate(lines) if not ln.startswith("#")][0]
    lines.insert(head + 1, prefix + lines[head + 1])
    (w / "phantom.csv").write_text("\n".join(lines) + "\n")
    return {"REPLICATION_INFANT_DATA": str(w / "phantom.csv")}


def _toml(w, data: bytes):
    (w / "c.toml").write_bytes(data)
    return {}


def _toml_fifo(w):
    os.mkfifo(w / "c.toml")
    return {}


def _folder_at(name):
    def setup(w):
        (w / "out" / name).mkdir(parents=True)
        return {}
    return setup


SIXTY = ",".join(str(h) for h in range(5, 65))
# id, argv (OUT = the output folder, W = the user's folder), setup -> env, exit status, message words
CASES = [
    ("out-empty", ["results", "--quick", "--out", ""], None, 2, ["--out is empty"]),
    ("out-blank", ["results", "--quick", "--out", "  "], None, 2, ["--out is empty"]),
    ("out-root", ["results", "--quick", "--out", "/"], None, 2, ["file-system root"]),
    ("out-home", ["figure", "fig-reward", "--out", str(Path.home())], None, 2, ["home folder"]),
    ("out-repo", ["reproduce", "--quick", "--out", str(REPO)], None, 2, ["repository root"]),
    ("out-above-repo", ["reproduce", "--quick", "--out", str(REPO.parent)], None, 2, ["holding"]),
    ("out-is-file", ["results", "--quick", "--out", "W/notes.txt"], None, 2, ["is a file"]),
    ("sweep-out-root", ["sweep", "--quick", "--set", "reach.hidden_units=5", "--out", "/"], None, 2,
     ["file-system root"]),
    ("infants-bad-csv", ["results", "--quick", "--out", "OUT"], _bad_csv, 2, ["bad.csv"]),
    ("infants-study1-only", ["results", "--quick", "--out", "OUT"], _study1_only, 2, ["no Study 2 rows"]),
    ("infants-empty-folder", ["reproduce", "--quick", "--out", "OUT"], _empty_folder, 2, ["neither study1.csv"]),
    ("infants-fifo", ["results", "--quick", "--out", "OUT"], _fifo, 2, ["not a regular file"]),
    ("infants-zero-width-space", ["results", "--quick", "--out", "OUT"], lambda w: _phantom(w, "\u200b"), 2,
     ["invisible characters", "row"]),
    ("infants-hash-row", ["results", "--quick", "--out", "OUT"], lambda w: _phantom(w, "#"), 2, ["leading '#'"]),
    ("hidden-units-1e9", ["results", "--quick", "--out", "OUT", "--set", "reach.hidden_units=1000000000"], None, 2,
     ["reach.hidden_units", "at most 10,000 hidden units"]),
    ("trials-1e9", ["results", "--quick", "--out", "OUT", "--set", "protocol.trials_per_distance=1000000000"],
     None, 2, ["protocol.trials_per_distance", "at most 10,000 trials"]),
    ("steps-1e12", ["results", "--quick", "--out", "OUT", "--set", "training.reach_steps=1000000000000"], None, 2,
     ["training.reach_steps", "at most 10,000,000 steps"]),
    ("high-cm-1e308", ["results", "--quick", "--out", "OUT", "--set", "coding.high_cm=1e308"], None, 2,
     ["coding.high_cm", "at most 10,000 cm"]),
    ("learning-rate-1e308", ["results", "--quick", "--out", "OUT", "--set", "reach.learning_rate0=1e308"], None, 2,
     ["reach.learning_rate0", "at most 10"]),
    ("nan", ["results", "--quick", "--out", "OUT", "--set", "body.arm_reach_cm=nan"], None, 2, ["finite"]),
    ("inf-distance", ["results", "--quick", "--out", "OUT", "--set", "protocol.distances_cm=13,inf"], None, 2,
     ["finite"]),
    ("toml-latin1", ["results", "--quick", "--out", "OUT", "--config", "W/c.toml"],
     lambda w: _toml(w, "[reach]\n# caf\u00e9\nhidden_units = 5\n".encode("latin-1")), 2, ["not UTF-8"]),
    ("toml-utf16", ["results", "--quick", "--out", "OUT", "--config", "W/c.toml"],
     lambda w: _toml(w, "[reach]\nhidden_units = 5\n".encode("utf-16")), 2, ["not UTF-8"]),
    ("toml-fifo", ["results", "--quick", "--out", "OUT", "--config", "W/c.toml"], _toml_fifo, 2,
     ["not a regular file"]),
    ("toml-bad-type", ["results", "--quick", "--out", "OUT", "--config", "W/c.toml"],
     lambda w: _toml(w, b"[reach]\nhidden_units = \"many\"\n"), 2, ["reach.hidden_units", "whole number"]),
    ("results-json-is-folder", ["results", "--quick", "--out", "OUT"], _folder_at("results.json"), 2,
     ["results.json", "not a regular file"]),
    ("lock-is-folder", ["figure", "fig-reward", "--out", "OUT"], _folder_at(".replication.lock"), 2,
     ["not a regular file"]),
    ("sweep-too-big", ["sweep", "--set", f"reach.hidden_units={SIXTY}", "--out", "OUT"], None, 2,
     ["1,220 trained runs", "--yes"]),
    ("sweep-64e6", ["sweep", "--quick", "--set", "reach.hidden_units=" + ",".join(["5"] * 400),
                    "--set", "walk.hidden_units=" + ",".join(["5"] * 400),
                    "--set", "protocol.trials_per_distance=" + ",".join(["5"] * 400), "--out", "OUT"], None, 2,
     ["64,000,000 combinations"]),
    ("sweep-bad-late", ["sweep", "--quick", "--set", "reach.hidden_units=5,20,0", "--out", "OUT"], None, 2,
     ["sweep combination reach.hidden_units=0", "need >= 1 hidden unit"]),
    ("sweep-twice", ["sweep", "--quick", "--set", "reach.hidden_units=5", "--set", "reach.hidden_units=6",
                     "--out", "OUT"], None, 2, ["given twice"]),
    ("infants-analyse-fifo", ["infants", "analyse", "W/fifo.csv"], _fifo, 2, ["not a regular file"]),
    ("infants-analyse-missing", ["infants", "analyse", "W/none.csv"], None, 2, ["no such file"]),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_hostile_input_is_refused_before_any_work(world, monkeypatch, capsys, case):
    _id, argv, setup, status, words = case
    env = setup(world) if setup else {}
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    out = world / "out"
    argv = [str(out) if a == "OUT" else a.replace("W/", f"{world}/") for a in argv]
    before = _tree(world, skip=out)
    rc = cli.main(argv)
    err = capsys.readouterr().err
    assert rc == status, err
    lines = [ln for ln in err.splitlines() if not ln.startswith(("warning:", "sweep:"))]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for w in words:
        assert w in err, (w, err)
    assert "Traceback" not in err
    assert _tree(world, skip=out) == before  # no file outside --out changed
    assert not (out / "results.json").is_file()


def test_user_files_in_out_survive_figure_and_only_own_leftovers_go(world, monkeypatch, capsys):
    monkeypatch.undo()  # the real reproduce, for one cheap figure
    monkeypatch.setenv("REPLICATION_CACHE", str(world / "cache"))
    monkeypatch.chdir(world / "cwd")
    out = world / "o"
    out.mkdir()
    (out / ".draft.tmp").write_text("draft")
    (out / "notes.txt").write_text("notes")
    (out / ".fig-reward.png.x1y2.tmp").write_text("half-written by a killed run")
    (out / "manifest.json").write_text(json.dumps({"outputs": {"/etc/hostname": {"sha256": "x"},
                                                               "../notes.txt": {"sha256": "x"},
                                                               "notes.txt": "not an entry"}}))
    before = _tree(world, skip=out)
    assert cli.main(["figure", "fig-reward", "--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("ignored") == 3, err
    assert (out / ".draft.tmp").read_text() == "draft" and (out / "notes.txt").read_text() == "notes"
    assert not (out / ".fig-reward.png.x1y2.tmp").exists()
    m = json.loads((out / "manifest.json").read_text())
    assert set(m["outputs"]) == {"fig-reward.png", "fig-reward.csv"}
    assert _tree(world, skip=out) == before


@pytest.mark.parametrize("manifest", [b"[1, 2]", b'{"outputs": []}', b"\xff\xfe", b'{"outputs": {}, "outputs": {}}',
                                      b"[" * 100_000])
def test_a_hostile_manifest_is_ignored_with_a_warning(tmp_path, capsys, manifest):
    from replication.publish.outputs import read_manifest

    (tmp_path / "manifest.json").write_bytes(manifest)
    assert read_manifest(tmp_path / "manifest.json") == {}
    assert "warning:" in capsys.readouterr().err


def test_sweep_keeps_user_files_takes_the_lock_and_writes_its_own(world, monkeypatch, capsys):
    import matplotlib.pyplot as plt

    out = world / "o"
    out.mkdir()
    (out / ".draft.tmp").write_text("draft")
    (out / "notes.txt").write_text("notes")
    (out / ".sweep.csv.ab12.tmp").write_text("half")
    monkeypatch.undo()
    monkeypatch.setenv("REPLICATION_CACHE", str(world / "cache"))
    row = {"value": "-", "verdicts": {"border": "replicated"}, "exp1_border_true_cm": 21.0,
           "exp2_reach_percent": {"13": 90.0}}
    monkeypatch.setattr("replication.study.sensitivity.sensitivity",
                        lambda *a, **k: {"claims": ["border"], "rows": [row, {**row, "value": "H=5"}]})
    monkeypatch.setattr("replication.publish.figures.fig_sensitivity", lambda table: plt.figure(figsize=(1, 1)))
    assert cli.main(["sweep", "--quick", "--set", "reach.hidden_units=5", "--out", str(out), "--no-progress"]) == 0
    assert (out / ".draft.tmp").read_text() == "draft" and (out / "notes.txt").read_text() == "notes"
    assert not (out / ".sweep.csv.ab12.tmp").exists()
    assert {"sweep.csv", "sweep.json", "sweep.png"} <= {p.name for p in out.iterdir()}
    import fcntl

    with open(out / ".replication.lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert cli.main(["sweep", "--quick", "--set", "reach.hidden_units=5", "--out", str(out)]) == 2
    assert "another" in capsys.readouterr().err


def test_ctrl_c_exits_130_with_one_line(world, monkeypatch, capsys):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("replication.publish.reproduce.reproduce", interrupted)
    assert cli.main(["results", "--quick", "--out", str(world / "o")]) == 130
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "interrupted" in err


def test_a_full_disk_names_the_folder_and_the_space(world, monkeypatch, capsys):
    import replication.core.io as rio

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(rio.os, "fsync", full)
    out = world / "o"
    old = dict(os.environ)
    monkeypatch.undo()
    os.environ.update({k: v for k, v in old.items() if k.startswith("REPLICATION_")})
    monkeypatch.setattr(rio.os, "fsync", full)
    monkeypatch.chdir(world / "cwd")
    assert cli.main(["figure", "fig-reward", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert f"no space left in {out}" in err and "bytes free" in err and "needs" in err
    assert not list(out.glob(".*.tmp"))


@pytest.mark.parametrize("text,needle", [
    ('{"schema": NaN}', "NaN"), ('{"schema": Infinity}', "Infinity"), ('{"a": 1, "a": 2}', "duplicate key"),
    ("[" * 100_000 + "]" * 100_000, "nested deeper"), ("[1]", "not a JSON object")])
def test_load_results_trusts_nothing(tmp_path, text, needle):
    from replication.study.results import ResultsError, load_results

    p = tmp_path / "r.json"
    p.write_text(text)
    with pytest.raises(ResultsError, match=needle):
        load_results(p)


def test_rates_are_typed_0_to_100():
    from replication.study.results import ResultsError, schema, validate
    import jsonschema

    s = schema()
    v = jsonschema.Draft202012Validator({"$defs": s["$defs"], "$ref": "#/$defs/percent_summary"})
    good = {"per_seed": [[50.0, None]], "mean": [50.0, None], "ci95_low": [0.0, None], "ci95_high": [100.0, None]}
    assert not list(v.iter_errors(good))
    for bad in (200.0, -1.0, "50"):
        assert list(v.iter_errors({**good, "mean": [bad, None]})), bad
    with pytest.raises(ResultsError):
        validate({"schema": "x"})


def test_cache_entries_that_are_not_regular_files_or_break_the_schema_are_recomputed(tmp_path):
    from replication.core.cache import CacheWarning, _checksum, _entry_path, cached_json

    calls = []
    path, parts = _entry_path("demo", ["k"], tmp_path)
    path.parent.mkdir(parents=True)
    path.mkdir()  # a folder where the entry should be
    with pytest.warns(CacheWarning):
        assert cached_json("demo", ["k"], lambda: calls.append(1) or {"v": 1}, tmp_path) == {"v": 1}
    path.rmdir()
    os.mkfifo(path)  # a FIFO would hang a reader
    with pytest.warns(CacheWarning):
        assert cached_json("demo", ["k"], lambda: calls.append(1) or {"v": 2}, tmp_path) == {"v": 2}
    assert len(calls) == 2
    # a results entry edited with its checksum recomputed: refused by the schema, recomputed
    rpath, rparts = _entry_path("results", ["r"], tmp_path)
    value = {"schema": "edited"}
    rpath.parent.mkdir(parents=True, exist_ok=True)
    rpath.write_text(json.dumps({"schema": "replication-cache/1", "kind": "results", "key_parts": rparts,
                                 "sha256": _checksum(value), "value": value}))
    with pytest.warns(CacheWarning, match="results"):
        cached_json("results", ["r"], lambda: calls.append(1) or value, tmp_path)
    assert len(calls) == 3


def test_markup_from_data_and_config_is_escaped_in_the_html():
    """An infant_id and a provenance (a lab's file name) carrying markup, through the book's table
    helper and the explorer's embedded JSON: the parsed HTML holds no element made from them."""
    from html.parser import HTMLParser

    import pandas as pd

    from replication.publish.book import labelled
    from replication.publish.explorer import script_json

    evil = "<img src=x onerror=alert(1)>"
    html = labelled(pd.DataFrame({"infant_id": [evil], "<b>col</b>": [1.0]}),
                    "User-supplied data: /tmp/<script>alert(2)</script>.csv").to_html()
    page = html + f'<script type="application/json">{script_json({"label": "<!--<script>" + evil + "</script>"})}</script>'

    class Tags(HTMLParser):
        def __init__(self):
            super().__init__()
            self.tags, self.script_text = [], []

        def handle_starttag(self, tag, attrs):
            self.tags.append(tag)

        def handle_data(self, data):
            if self.lasttag == "script":
                self.script_text.append(data)

    t = Tags()
    t.feed(page)
    assert "img" not in t.tags and "b" not in t.tags and t.tags.count("script") == 1, t.tags
    assert evil in html.replace("&lt;", "<").replace("&gt;", ">")  # shown as text, not lost
    assert json.loads(t.script_text[0])["label"].endswith(evil + "</script>")


def test_canonical_reading_equals_frictionless():
    """The linear-time reading of a plain file gives frictionless's rows exactly; anything not
    plain falls back to frictionless (same errors as before)."""
    from replication.infants import checks, data, fastrows

    ts = data.table_schema()
    for f in (STUDY1, STUDY2):
        lines = f.read_text().splitlines()
        lines = lines[:12] + [""] + lines[12:]  # a blank row inside
        n_lead = sum(1 for _ in iter(lambda it=iter(lines): next(it).startswith("#"), False))
        header = lines[n_lead].split(",")
        text = "\n".join(lines)
        fast = checks.schema_rows(text, header, n_lead + 1, ts, str(f))
        real = fastrows.canonical_rows
        fastrows.canonical_rows = lambda *a: None
        try:
            slow = checks.schema_rows(text, header, n_lead + 1, ts, str(f))
        finally:
            fastrows.canonical_rows = real
        assert [r for r, _ in fast] == [r for r, _ in slow]
        assert all(a == {k: (float(v) if k in ("distance_cm", "walking_experience_weeks") and v is not None else v)
                         for k, v in b.items()} for (_, a), (_, b) in zip(fast, slow))
    spec = {fl["name"]: fl for fl in ts["fields"]}
    fields = [spec["infant_id"], spec["study"]]
    for text in ("infant_id,study\na,+1", "infant_id,study\na, 1", "infant_id,study\n\"a\",1", "infant_id,study\na,3",
                 "infant_id,study\n a,1", "infant_id,study\na,1,2", "infant_id,study\na,1e0"):
        assert fastrows.canonical_rows(text, ["infant_id", "study"], 1, fields, []) is None, text


def test_per_infant_is_linear_and_names_the_left_out():
    from replication.infants.claims_analysis import per_infant
    from replication.infants.data import load_trials

    d = load_trials(STUDY2)
    p = per_infant(d)
    assert len(p["infant_id"]) == len(set(d["infant_id"].tolist()))
    near = d.where(d["distance_cm"] < 42)
    q = per_infant(near)
    assert len(q["infant_id"]) == 0 and len(q["excluded"]) == len(p["infant_id"])


@pytest.mark.slow
def test_reproduce_keeps_a_users_files(quick_reproduction):
    # The session's quick reproduction was written into a folder holding a user's files
    # (conftest.USER_FILES): whether they are kept does not depend on how many seeds are trained
    # (the outputs are all written anew), so this reads that run instead of running its own.
    from conftest import USER_FILES

    out, r = quick_reproduction
    assert r.returncode == 0, r.stderr[-2000:]
    assert {name: (out / name).read_text() for name in USER_FILES} == USER_FILES


def test_a_study_too_large_for_the_monte_carlo_tests_is_refused_before_they_run(world, monkeypatch, capsys):
    import replication.infants.claims_analysis as ca

    monkeypatch.setattr(ca, "MAX_ANALYSED_INFANTS", 10)
    monkeypatch.setattr(ca, "analyse_claim", lambda *a, **k: pytest.fail("a test ran"))
    before = _tree(world)
    assert cli.main(["infants", "analyse", str(STUDY2)]) == 2
    monkeypatch.setenv("REPLICATION_INFANT_DATA", str(STUDY2))
    assert cli.main(["results", "--quick", "--out", str(world / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("24 infants" in e and "at most 10 infants" in e for e in err), err
    assert _tree(world, skip=world / "out") == {k: v for k, v in before.items() if not k.startswith("out")}


@pytest.mark.parametrize("path", ["http://example.org/x.csv", "/etc/hostname", "../x.csv"])
def test_package_validation_never_leaves_the_package_folder(tmp_path, path):
    from replication.infants.package import validate

    d = tmp_path / "datapackage.json"
    d.write_text(json.dumps({"name": "x", "resources": [{"name": "r", "path": path}]}))
    errors = validate(d)
    assert errors and errors[0]["type"] == "resource-path" and path in errors[0]["message"]
