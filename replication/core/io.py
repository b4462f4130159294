"""Atomic file output: a crash or interrupt never leaves a half-written file behind."""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


class DiskFullError(OSError):
    """No space left where a file was being written: names the folder, the bytes needed and free."""


def _disk_full(path: Path, needed: int) -> DiskFullError:
    import errno
    import shutil

    try:
        free = f"{shutil.disk_usage(path.parent).free:,} bytes free"
    except OSError:
        free = "free space unknown"
    return DiskFullError(errno.ENOSPC, f"no space left in {path.parent}: writing {path.name} needs "
                         f"{needed:,} bytes, {free}; free some space or choose another folder")


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """Write via a temporary file and a rename; the file's mode honours the umask (0644 under
    022), unlike ``mkstemp``'s 0600.  A full disk raises :class:`DiskFullError` (the old file
    stays whole)."""
    import errno

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):
            raise _disk_full(path, len(data)) from None
        raise
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
            raise _disk_full(path, len(data)) from None
        raise
    return path


def atomic_write_text(path: Path, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: Path, obj, sort_keys: bool = True) -> Path:
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=sort_keys, allow_nan=False) + "\n")


def json_array(a):
    """Array -> nested lists, rounded to 1e-6, NaN -> None (JSON has no NaN)."""
    a = np.asarray(a)
    if a.dtype == bool:
        return a.tolist()
    return nan_to_none(a.astype(float).round(6).tolist())


def nan_to_none(x):
    if isinstance(x, list):
        return [nan_to_none(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def git_commit() -> dict:
    """``{"commit": sha, "dirty": bool}`` of the package's git checkout, or ``{"commit": None}``
    outside one (an installed package, a source archive).  Never touches the network."""
    root = Path(__file__).resolve().parents[2]
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": sha, "dirty": dirty}


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path) -> str:
    return sha256_bytes(Path(path).read_bytes())


def content_hash(*parts) -> str:
    """A stable hash of JSON-serialisable parts (configs, seeds, versions)."""
    blob = json.dumps(parts, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def code_version_hash() -> str:
    """Hash of the package's own source: any code change invalidates caches.

    Computed once per process, so that one run keys all its outputs on one code version.
    """
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]
