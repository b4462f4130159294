import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # the oracle module


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """A private, empty cache so tests never reuse (or pollute) the book's cache."""
    d = tmp_path / "cache"
    monkeypatch.setenv("REPLICATION_CACHE", str(d))
    return d


@pytest.fixture(scope="session")
def robot_cache(tmp_path_factory):
    """One cache for the command-line tests of a session: the simulated robot's measurements (the
    walk-then-reach table takes minutes) are made once and shared; never the book's cache."""
    return tmp_path_factory.mktemp("robot-cache")
