import os
import sys

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """One short real pipeline run (2 seeds, the analytic body, 1,000-step training) for the tests
    of the results file's schema, its compiled check and its typed view: trained once a session.
    Tests get their own deep copy (fixture ``res`` in each module) and may change it."""
    from replication.core.config import ReplicationConfig, override
    from replication.study.experiments import RunSpec, run

    tiny = override(ReplicationConfig(), **{"training.reach_steps": 1000, "training.exp2_steps": 1000,
                                            "reach.temperature_decay_steps": 1000,
                                            "walk.temperature_decay_steps": 500})
    return run(tiny, RunSpec(seeds=(0, 1), body="analytic"), cache_dir=tmp_path_factory.mktemp("tiny-run"))


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """A private, empty cache so tests never reuse (or pollute) the book's cache."""
    d = tmp_path / "cache"
    monkeypatch.setenv("REPLICATION_CACHE", str(d))
    return d


@pytest.fixture(scope="session")
def robot_cache(tmp_path_factory):
    """One cache for the command-line tests of a session: the simulated robot's measurements (the
    walk-then-reach table takes minutes) are made once and shared; never the book's cache.

    With ``REPLICATION_SHARE_ROBOT_CACHE=DIR`` (``TEST_SERIAL=1 tools/test.sh``: the book's cache,
    built next), the session's robot measurements are copied there at the end: each entry keyed by this
    checkout's robot code version, never over an existing one (:func:`replication.core.cache.share_robot_entries`).
    So only real measurements may go in here: a test that fakes or corrupts one uses ``cache_dir``.

    With ``REPLICATION_ROBOT_CACHE_FROM=DIR`` (``tools/test.sh``: the book's cache, holding the
    walk-then-reach table it measured once for both), the session's cache starts with DIR's
    walk-then-reach rows (only those, whatever else DIR holds), copied by the same rule: a copied
    entry is found only under the key it was computed for, so starting from it is the same as
    measuring it.  Tests that need a measurement made from clean use ``cache_dir``."""
    d = tmp_path_factory.mktemp("robot-cache")
    source = os.environ.get("REPLICATION_ROBOT_CACHE_FROM")
    if source:
        from replication.core.cache import share_robot_entries

        share_robot_entries(source, d, kinds={"walk-then-reach-row"})
    yield d
    target = os.environ.get("REPLICATION_SHARE_ROBOT_CACHE")
    if target:
        from replication.core.cache import share_robot_entries

        share_robot_entries(d, target)


#: Files a user keeps in an output folder: the session's quick reproduction is written into a
#: folder holding them, so the test that a reproduction keeps a user's files reads the same run.
USER_FILES = {".draft.tmp": "draft", "notes.txt": "notes"}


@pytest.fixture(scope="session")
def quick_reproduction(robot_cache, tmp_path_factory):
    """One ``reproduce --quick --seeds 2`` of the session (a subprocess, in ``robot_cache``), into
    an output folder that already holds a user's files (:data:`USER_FILES`): the command-line
    tests that need a quick reproduction read this one instead of running their own.  Returns
    the output folder and the subprocess's result."""
    import subprocess

    out = tmp_path_factory.mktemp("quick-reproduction") / "out"
    out.mkdir()
    for name, text in USER_FILES.items():
        (out / name).write_text(text)
    env = {**os.environ, "REPLICATION_CACHE": str(robot_cache), "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-m", "replication", "reproduce", "--quick", "--seeds", "2", "--no-progress",
                        "--out", str(out)], capture_output=True, text=True, env=env, timeout=1800)
    return out, r
