"""The command line: usage errors, one figure, and byte-identical reproduction."""
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow  # subprocess or simulator tests: outside the fast loop (pytest -m "not slow")

PY = [sys.executable, "-m", "replication"]


def _run(args, env=None, **kw):
    return subprocess.run(PY + args, capture_output=True, text=True, env=env, **kw)


@pytest.mark.parametrize("args,needle", [
    ([], "usage"),
    (["frobnicate"], "invalid choice"),
    (["figure", "fig99"], "invalid choice"),
    (["reproduce", "--seeds", "1"], "at least 2 seeds"),
    (["reproduce", "--seeds", "many"], "whole number"),
])
def test_bad_arguments_exit_2_with_usage(args, needle):
    r = _run(args)
    assert r.returncode == 2
    assert needle in r.stderr


def test_help_documents_the_figure_ids():
    r = _run(["figure", "--help"])
    assert r.returncode == 0
    for fid in ("fig1", "fig4a", "fig4b"):
        assert fid in r.stdout


def test_reproduce_quick_is_byte_identical_and_skips_unchanged(tmp_path, robot_cache, quick_reproduction):
    """Run a: the session's quick reproduction (its cache warm or not); run b: a fresh cache
    holding only a copy of run a's robot measurements.  Their outputs must be byte-identical:
    what this checks is the pipeline's determinism (training, tests, figures, every derived value
    computed anew), not PyBullet's twice -- a robot measurement's repeatability is checked apart
    (``tests/test_robot.py``'s process-split tests, ``benchmarks/check_libm_dependence.py``).  Two
    seeds (the fewest the command takes): whether a fresh run reproduces a cached one byte for
    byte does not depend on how many seeds are trained."""
    import json
    import os

    from conftest import USER_FILES

    from replication.core.cache import ROBOT_KINDS, share_robot_entries

    a, ra = quick_reproduction
    assert ra.returncode == 0, ra.stderr[-2000:]
    cache_b = tmp_path / "cache-b"
    assert share_robot_entries(robot_cache, cache_b) > 0  # every robot measurement; all else anew
    assert {p.name for p in cache_b.iterdir()} <= ROBOT_KINDS

    def robot_entries():
        return sorted(str(p.relative_to(cache_b)) for k in ROBOT_KINDS for p in (cache_b / k).glob("*.json"))

    shared = robot_entries()
    env = {**os.environ, "REPLICATION_CACHE": str(cache_b), "MPLBACKEND": "Agg"}
    b = tmp_path / "out-b"
    r = _run(["reproduce", "--quick", "--seeds", "2", "--no-progress", "--out", str(b)], env=env, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    assert robot_entries() == shared  # run b measured nothing in PyBullet: it read run a's measurements
    names = sorted(p.name for p in a.iterdir() if p.name not in USER_FILES)
    assert names == sorted(p.name for p in b.iterdir())
    assert {"results.json", "manifest.json", "fig1.png", "fig4a.png", "fig4b.png"} <= set(names)
    from replication.publish.reproduce import FIGURES

    # a CSV beside every PNG, and the manifest lists every registered figure's two files
    figure_csvs = {n[:-4] for n in names if n.endswith(".csv") and n != "multiverse.csv"}  # a data file, no figure
    assert {n[:-4] for n in names if n.endswith(".png")} == figure_csvs == set(FIGURES)
    assert {"multiverse.json", "multiverse.csv", "scorecard.json"} <= set(names)
    for n in names:
        if n != "manifest.json":
            assert (a / n).read_bytes() == (b / n).read_bytes(), n
    m = json.loads((a / "manifest.json").read_text())
    assert m["outputs"]["fig4a.png"]["command"] == "python -m replication figure fig4a"
    assert len(m["outputs"]["fig4a.png"]["sha256"]) == 64
    assert set(m["outputs"]) >= {f"{fid}.{ext}" for fid in FIGURES for ext in ("png", "csv")}
    env = {**os.environ, "REPLICATION_CACHE": str(robot_cache), "MPLBACKEND": "Agg"}
    r = _run(["reproduce", "--quick", "--seeds", "2", "--no-progress", "--out", str(a)], env=env, timeout=600)
    assert r.returncode == 0 and "wrote 0," in r.stdout


def test_atomic_write_leaves_no_partial_file(tmp_path):
    from replication.core.io import atomic_write_bytes

    target = tmp_path / "x.bin"
    atomic_write_bytes(target, b"old")

    class Boom(bytes):
        pass

    import replication.core.io as io_mod

    real = io_mod.os.replace

    def failing_replace(*a, **k):
        raise KeyboardInterrupt

    io_mod.os.replace = failing_replace
    try:
        with pytest.raises(KeyboardInterrupt):
            atomic_write_bytes(target, b"new content")
    finally:
        io_mod.os.replace = real
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.bin"]


def test_one_figure_by_id(tmp_path):
    r = _run(["figure", "fig-reward", "--out", str(tmp_path), "--no-progress"])
    assert r.returncode == 0, r.stderr
    png = tmp_path / "fig-reward.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_list_names_every_figure():
    from replication.publish.reproduce import FIGURES

    r = _run(["list"])
    assert r.returncode == 0
    assert all(fid in r.stdout for fid in FIGURES)


def test_cite_figure_names_version_commit_command_seeds_and_sha():
    from replication.publish.citation import cite_figure, git_commit

    entry = {"sha256": "ab" * 32, "command": "python -m replication figure fig4a", "seeds": list(range(20)),
             "quick": False}
    m = {"package_version": "9.9.9", "runtime_s": 12.5, "git": {"commit": "0123456789abcdef", "dirty": True},
         "outputs": {"fig4a.png": entry}}
    text = cite_figure(m, "fig4a")
    for part in ("9.9.9", "git commit 0123456789ab (with local changes)", "`python -m replication figure fig4a`",
                 "seeds 0-19", "sha256 " + "ab" * 32):
        assert part in text, part
    assert "12.5" not in text and "took" not in text  # a run's duration is no part of a citation
    m["git"] = {"commit": None}
    assert "no git checkout" in cite_figure(m, "fig4a")
    with pytest.raises(KeyError, match="figure fig4b"):
        cite_figure(m, "fig4b")
    g = git_commit()
    assert g["commit"] is None or len(g["commit"]) == 40
