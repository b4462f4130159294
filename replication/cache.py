"""Where content-hashed intermediate results live (robot trials, trained networks)."""
from __future__ import annotations

import os
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent


def default_cache_dir() -> Path:
    """``$REPLICATION_CACHE`` or ``.cache/`` at the repository root."""
    return Path(os.environ.get("REPLICATION_CACHE", _ROOT / ".cache"))


def cache_path(cache_dir, kind: str, key: str, suffix: str = ".json") -> Path:
    return Path(cache_dir) / kind / f"{key}{suffix}"
