"""The output folder (``--out``) every writing command shares: its lock, the leftovers of a killed
run, the checksums of the data the outputs depend on, and the manifest that describes the files.

``reproduce`` (:func:`replication.publish.reproduce.reproduce`) and ``sweep`` (``replication.__main__``)
both open the folder with :func:`output_folder`: an exclusive lock (a second run refuses), a
refusal before any work if an output name is taken by a folder, FIFO or device, and the removal
of the package's own temporary ``.NAME.*.tmp`` files (a user's files stay).  ``reproduce`` then
records its outputs in a :class:`Manifest` (read from the old one, trusting nothing; written last).
"""
from __future__ import annotations

import contextlib
import io
import os
import sys
from pathlib import Path

from ..core.io import atomic_write_json, code_version_hash, content_hash, sha256_file
from ..core.settings import SettingsError

LOCK_NAME = ".replication.lock"
MANIFEST_NAME = "manifest.json"


def render_png(fig) -> bytes:
    """A matplotlib figure as PNG bytes, without the software tag (the same figure, the same
    bytes), and closed; saved in the figures' style (:func:`replication.publish.figures.style`:
    its dpi is read as the file is written)."""
    import matplotlib.pyplot as plt

    from .figures import style

    buf = io.BytesIO()
    with style():
        fig.savefig(buf, format="png", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def data_checksums() -> dict:
    """The sha256 of every infant data file the outputs depend on: the package's own files and,
    with ``REPLICATION_INFANT_DATA`` set, the user's (``user:PATH``)."""
    from ..infants.data import DATA_DIR, ENV_VAR

    out = {p.name: sha256_file(p) for p in sorted(DATA_DIR.glob("*")) if p.is_file()}
    user = os.environ.get(ENV_VAR)
    if user:
        up = Path(user)
        files = sorted(up.glob("*.csv")) if up.is_dir() else [up]
        out.update({f"user:{f}": sha256_file(f) for f in files})
    return out


def _warn(text: str) -> None:
    print(f"warning: {text}", file=sys.stderr)


def regular(path: Path) -> bool:
    """A regular file, not a link, folder, FIFO or device (reading those could hang or leave --out)."""
    return path.is_file() and not path.is_symlink()


@contextlib.contextmanager
def out_lock(out_dir: Path):
    """An exclusive lock on the output folder: a second run refuses with a clear message."""
    import fcntl

    lock = out_dir / LOCK_NAME
    if (lock.exists() or lock.is_symlink()) and not regular(lock):
        raise SettingsError(f"--out {out_dir}: {lock.name} there is not a regular file; remove it or "
                            "choose another folder")
    fh = open(lock, "a")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise SettingsError(f"--out {out_dir}: another `python -m replication` run is writing "
                                "there; wait for it or choose another folder") from None
        yield
    finally:
        fh.close()


def glob_escape(name: str) -> str:
    import glob

    return glob.escape(name)


def remove_leftover_tmp(out_dir: Path, names) -> list[str]:
    """Temporary files a killed run left behind (atomic writes rename them into place): only
    ``.NAME.*.tmp`` of this package's own output ``names``; a user's ``.draft.tmp`` stays."""
    gone = []
    for name in names:
        for t in out_dir.glob(f".{glob_escape(name)}.*.tmp"):
            if regular(t):
                t.unlink(missing_ok=True)
                gone.append(t.name)
    return gone


def check_targets(out_dir: Path, names) -> None:
    """Refuse, before any work, an output name that is taken by a folder, FIFO or device."""
    for name in names:
        p = out_dir / name
        if (p.exists() or p.is_symlink()) and not p.is_symlink() and not p.is_file():
            raise SettingsError(f"--out {out_dir}: {name} there is not a regular file (a folder, FIFO or "
                                "device); move it away or choose another folder")


@contextlib.contextmanager
def output_folder(out_dir: Path, targets, owned):
    """The output folder opened for writing: locked for the block, the ``targets`` about to be
    written checked (:func:`check_targets`), and the leftovers of the ``owned`` names (every name
    the command ever writes there) removed (:func:`remove_leftover_tmp`)."""
    with out_lock(out_dir):
        check_targets(out_dir, targets)
        remove_leftover_tmp(out_dir, owned)
        yield out_dir


def read_manifest(mpath: Path) -> dict:
    """The old manifest's ``outputs``, trusting nothing: a manifest that is not a regular file or
    not a JSON object is ignored, and so are entries naming anything but a regular file directly
    inside ``--out`` (each with a warning)."""
    if not (mpath.exists() or mpath.is_symlink()):
        return {}
    if not regular(mpath):
        _warn(f"{mpath} is not a regular file; ignored")
        return {}
    try:
        if mpath.stat().st_size > 50_000_000:
            raise ValueError("larger than 50 MB")
        from ..core.strictjson import strict_json_loads

        old = strict_json_loads(mpath.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        _warn(f"{mpath} is not a readable manifest ({exc}); ignored")
        return {}
    outputs = old.get("outputs") if isinstance(old, dict) else None
    if not isinstance(outputs, dict):
        _warn(f"{mpath} has no 'outputs' object; ignored")
        return {}
    kept = {}
    for name, entry in outputs.items():
        safe = isinstance(entry, dict) and name not in ("", ".", "..") and Path(name).name == name \
            and "\0" not in name
        path = mpath.parent / name
        if not safe or ((path.exists() or path.is_symlink()) and not regular(path)):
            _warn(f"{mpath}: entry {name[:80]!r} is not a regular file directly in {mpath.parent}; ignored")
            continue
        if regular(path):  # an output since deleted is dropped silently, as before
            kept[name] = entry
    return kept


class Manifest:
    """The manifest of one run's outputs in a locked folder.

    Opening reads the old manifest (:func:`read_manifest`) and removes it before anything is
    written; :meth:`keep_or_write` skips an output whose input hash and bytes are unchanged and
    writes it otherwise; :meth:`write` writes the new manifest last, recording the sha256 of the
    bytes on disk -- so a manifest always describes the files beside it, and an interrupted run
    leaves no manifest.  Entries of outputs this run did not touch are kept only if their file
    still matches them.
    """

    def __init__(self, out_dir: Path, run_key: str, entry: dict):
        self.out_dir, self.run_key, self.entry = out_dir, run_key, entry
        self.path = out_dir / MANIFEST_NAME
        self.old = read_manifest(self.path)
        self.path.unlink(missing_ok=True)
        self.outputs, self.skipped, self.written = {}, [], []

    def keep_or_write(self, name: str, input_hash: str, write, **extra) -> None:
        """Output ``name`` (written by ``write(path)`` unless unchanged) and its manifest entry:
        input hash, sha256, run key, the run's ``entry`` fields and ``extra``."""
        path = self.out_dir / name
        prev = self.old.get(name, {})
        if regular(path) and prev.get("input_hash") == input_hash and prev.get("sha256") == sha256_file(path):
            self.skipped.append(name)
        else:
            write(path)
            self.written.append(name)
        self.outputs[name] = {"input_hash": input_hash, "sha256": sha256_file(path), "run_key": self.run_key,
                              **self.entry, **extra}

    def write(self, fields: dict) -> dict:
        """Write the manifest: ``fields`` (what describes the run), then the run key, whether its
        outputs come from several runs, and every output's entry.  Returns what was written,
        skipped and the manifest's path."""
        for name, entry in self.old.items():  # untouched outputs: keep if still intact
            path = self.out_dir / name
            if name not in self.outputs and regular(path) and entry.get("sha256") == sha256_file(path):
                self.outputs[name] = entry
        manifest = {**fields, "run_key": self.run_key,
                    "mixed_runs": sorted({e.get("run_key", "?") for e in self.outputs.values()}) != [self.run_key],
                    "outputs": dict(sorted(self.outputs.items()))}
        atomic_write_json(self.path, manifest)
        return {"written": self.written, "skipped": self.skipped, "manifest": str(self.path)}


def run_fields(ctx, runtime_s: float) -> dict:
    """What describes a run in its manifest (package and code version, git commit, runtime, seeds,
    run spec, config and its hash, package versions, the data's checksums).  The git commit and
    runtime describe this run; they are not inputs of any output file."""
    from dataclasses import asdict

    from .. import __version__
    from ..core.io import git_commit
    from ..study.results import versions

    return {"package_version": __version__, "code_version": code_version_hash(),
            "git": git_commit(), "runtime_s": round(runtime_s, 1),
            "seeds": list(ctx.spec.seeds), "quick": ctx.quick, "run_spec": asdict(ctx.spec),
            "config": ctx.cfg.to_dict(), "config_hash": content_hash(ctx.cfg.to_dict()),
            "versions": versions(), "data": data_checksums()}
