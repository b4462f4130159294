"""Every figure of the book and the results file, from one command.

``python -m replication reproduce [--out DIR] [--seeds N] [--quick]`` writes each figure (PNG), the
results file (``results.json``) and a manifest (sha256 of each output, package versions, seeds,
config).  Outputs whose inputs (code version, config, seeds, data checksums) are unchanged are
skipped.  Every file is written atomically.
"""
from __future__ import annotations

import contextlib
import io
import os
from dataclasses import asdict
from pathlib import Path

from .context import Context
from .lazy import LazyModule
from .io import atomic_write_bytes, atomic_write_json, code_version_hash, content_hash, sha256_file


figures = LazyModule("replication.figures")  # imported at the first figure drawn


def _fig4a(ctx):
    x, y, label = ctx.infant_curve_on_robot_scale()
    return figures.fig4a(ctx.results, x, y, label)


def _fig_key(ctx):
    x, y, label = ctx.infant_curve_on_robot_scale()
    return figures.fig_key(ctx.results, x, y, label)


FIGURES = {
    "fig1": ("Paper Fig. 1 (re-drawn, reconstructed data): far reaching by walking group", lambda c: figures.fig1_far_reach_by_walking_group(c.study2)),
    "fig-age": ("Study 1: 9- vs 12-month reach rate by distance", lambda c: figures.fig_infant_age_curves(c.study1)),
    "fig-power": ("Power of the infant designs", lambda c: figures.fig_power(c.power)),
    "fig-reward": ("Eq. 3 under each reading", lambda c: figures.fig_reward_readings()),
    "fig-learning": ("Exp. 1 learning curves across seeds", lambda c: figures.fig_learning_curves(c.results)),
    "fig-qmap": ("Q-value map and border of reachable space (Exp. 1)",
                 lambda c: figures.fig_q_map(c.cfg, c.results["exp1"], c.results["reach_threshold"])),
    "fig-qmap-exp2": ("Q-value map after walking (Exp. 2)",
                      lambda c: figures.fig_q_map(c.cfg, c.results["exp2_walking_blocked"], c.results["reach_threshold"])),
    "fig-robot-views": ("The simulated NAO and the ball at the five test distances, the distance from the shoulder drawn",
                        lambda c: figures.fig_robot_views(tuple(c.results["distances_cm"]))),
    "fig-depth": ("Familiar-size depth estimate against true distance", lambda c: figures.fig_depth_error(c.robot_data)),
    "fig-envelope": ("Reach envelope around the 21 cm border", lambda c: figures.fig_reach_envelope(c.robot_data)),
    "fig-walk": ("Walking sequence (physics): the torso advancing during and after each step", lambda c: figures.fig_walking_strip()),
    "fig-reach-setup": ("Exp. 1 set-up: reaching for balls at the second, third and fifth test distances",
                        lambda c: figures.fig_reach_snapshots(c.setup_distances((1, 2, 4)))),
    "fig-walk-reach-setup": ("Exp. 2 set-up (scripted: the steps each distance needs), walking, then "
                             "reaching, at the border and the two far test distances",
                             lambda c: figures.fig_reach_snapshots(
                                 c.setup_distances((2, 3, 4)), walk_steps=c.steps_needed_at(c.setup_distances((2, 3, 4))))),
    "fig4a": ("Paper Fig. 4a (reproduced): Exp. 1 reach attempts per distance", _fig4a),
    "fig-key": ("Key result: Exp. 1 reach attempts per distance beside the infants' (paper Fig. 4a), and Exp. 2 "
                "with walking blocked beside Exp. 1 (paper Fig. 4b)", _fig_key),
    "fig4b": ("Paper Fig. 4b (reproduced): Exp. 2 (walking blocked) beside Exp. 1", lambda c: figures.fig4b(c.results)),
    "fig-walking-enabled": ("Exp. 2 with walking enabled: success and reach error",
                            lambda c: figures.fig_walking_enabled(c.results)),
    "fig-sensitivity": ("Verdicts under each open choice", lambda c: figures.fig_sensitivity(c.sensitivity)),
    "fig-far-drift": ("Exp. 2 reach net's max-Q over the whole input range (the far-input drift)",
                      lambda c: figures.fig_far_input_drift(c.results)),
    "fig-trajectory": ("Beyond the paper: reach rates and border along walking experience",
                       lambda c: figures.fig_trajectory(c.results, c.study2)),
}


def figure_command(fig_id: str) -> str:
    return f"python -m replication figure {fig_id}"


def render_png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _data_checksums() -> dict:
    from .infants.data import DATA_DIR, ENV_VAR

    out = {p.name: sha256_file(p) for p in sorted(DATA_DIR.glob("*")) if p.is_file()}
    user = os.environ.get(ENV_VAR)
    if user:
        up = Path(user)
        files = sorted(up.glob("*.csv")) if up.is_dir() else [up]
        out.update({f"user:{f}": sha256_file(f) for f in files})
    return out


def input_hash(ctx: Context, fig_id: str) -> str:
    return content_hash(fig_id, code_version_hash(), ctx.key(), _data_checksums())


@contextlib.contextmanager
def out_lock(out_dir: Path):
    """An exclusive lock on the output folder: a second run refuses with a clear message."""
    import fcntl

    from .settings import SettingsError

    lock = out_dir / ".replication.lock"
    if (lock.exists() or lock.is_symlink()) and not _regular(lock):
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


#: The names of the files ``reproduce`` writes into ``--out`` (and the sweep's): the only files,
#: with their atomic writes' temporary ``.NAME.*.tmp`` files, it ever replaces or deletes there.
OUTPUT_NAMES = ("results.json", "scorecard.json", "manifest.json", *(f"{f}.png" for f in FIGURES))
SWEEP_NAMES = ("sweep.csv", "sweep.json", "sweep.png")


def _warn(text: str) -> None:
    import sys

    print(f"warning: {text}", file=sys.stderr)


def _regular(path: Path) -> bool:
    """A regular file, not a link, folder, FIFO or device (reading those could hang or leave --out)."""
    return path.is_file() and not path.is_symlink()


def remove_leftover_tmp(out_dir: Path, names=OUTPUT_NAMES) -> list[str]:
    """Temporary files a killed run left behind (atomic writes rename them into place): only
    ``.NAME.*.tmp`` of this package's own output ``names``; a user's ``.draft.tmp`` stays."""
    gone = []
    for name in names:
        for t in out_dir.glob(f".{glob_escape(name)}.*.tmp"):
            if _regular(t):
                t.unlink(missing_ok=True)
                gone.append(t.name)
    return gone


def glob_escape(name: str) -> str:
    import glob

    return glob.escape(name)


def check_targets(out_dir: Path, names) -> None:
    """Refuse, before any work, an output name that is taken by a folder, FIFO or device."""
    from .settings import SettingsError

    for name in names:
        p = out_dir / name
        if (p.exists() or p.is_symlink()) and not p.is_symlink() and not p.is_file():
            raise SettingsError(f"--out {out_dir}: {name} there is not a regular file (a folder, FIFO or "
                                "device); move it away or choose another folder")


def read_manifest(mpath: Path) -> dict:
    """The old manifest's ``outputs``, trusting nothing: a manifest that is not a regular file or
    not a JSON object is ignored, and so are entries naming anything but a regular file directly
    inside ``--out`` (each with a warning)."""
    if not (mpath.exists() or mpath.is_symlink()):
        return {}
    if not _regular(mpath):
        _warn(f"{mpath} is not a regular file; ignored")
        return {}
    try:
        if mpath.stat().st_size > 50_000_000:
            raise ValueError("larger than 50 MB")
        from .strictjson import strict_json_loads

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
        if not safe or ((path.exists() or path.is_symlink()) and not _regular(path)):
            _warn(f"{mpath}: entry {name[:80]!r} is not a regular file directly in {mpath.parent}; ignored")
            continue
        if _regular(path):  # an output since deleted is dropped silently, as before
            kept[name] = entry
    return kept


def reproduce(out_dir: Path, ctx: Context, only=None, with_results: bool = True) -> dict:
    """Write figures (all, or ``only``), results.json, scorecard.json and manifest.json.

    Outputs whose inputs are unchanged are skipped.  The folder is locked for the run; the old
    manifest is read, then removed before anything is written, and the new one is written last,
    recording the sha256 of the bytes on disk -- so a manifest always describes the files beside
    it, and an interrupted run leaves no manifest (its partial outputs are detectable).  Entries
    of outputs this run did not touch are kept only if their file still matches them.
    """
    import time

    from tqdm.auto import tqdm

    from .results import versions
    from .settings import writable_dir

    started = time.perf_counter()

    out_dir = writable_dir(out_dir, "--out")
    ids = list(FIGURES) if only is None else list(only)
    with out_lock(out_dir):
        targets = ["manifest.json", *(("results.json", "scorecard.json") if with_results else ()),
                   *(f"{f}.png" for f in ids)]
        check_targets(out_dir, targets)
        remove_leftover_tmp(out_dir)
        mpath = out_dir / "manifest.json"
        old_outputs = read_manifest(mpath)
        mpath.unlink(missing_ok=True)
        outputs, skipped, written = {}, [], []
        run_key = ctx.key()

        def keep_or_write(name: str, input_hash: str, write, **extra):
            path = out_dir / name
            prev = old_outputs.get(name, {})
            if _regular(path) and prev.get("input_hash") == input_hash and prev.get("sha256") == sha256_file(path):
                skipped.append(name)
            else:
                write(path)
                written.append(name)
            outputs[name] = {"input_hash": input_hash, "sha256": sha256_file(path), "run_key": run_key,
                             "seeds": list(ctx.spec.seeds), "quick": ctx.quick, **extra}

        if with_results:
            res_hash = content_hash("results", code_version_hash(), ctx.key())
            keep_or_write("results.json", res_hash, lambda p: atomic_write_json(p, ctx.results))
            keep_or_write("scorecard.json", content_hash("scorecard", res_hash, _data_checksums()),
                          lambda p: atomic_write_json(p, {"schema": "reachable-by-walking-scorecard/1",
                                                          "rows": ctx.scorecard_rows}))
        for fig_id in tqdm(ids, desc="figures", disable=not ctx.progress):
            keep_or_write(f"{fig_id}.png", input_hash(ctx, fig_id),
                          lambda p, f=fig_id: atomic_write_bytes(p, render_png(FIGURES[f][1](ctx))),
                          title=FIGURES[fig_id][0], command=figure_command(fig_id))
        for name, entry in old_outputs.items():  # untouched outputs: keep if still intact
            path = out_dir / name
            if name not in outputs and _regular(path) and entry.get("sha256") == sha256_file(path):
                outputs[name] = entry
        from . import __version__

        from .io import git_commit

        # git commit and runtime describe this run; they are not inputs of any output file.
        manifest = {"package_version": __version__, "code_version": code_version_hash(),
                    "git": git_commit(), "runtime_s": round(time.perf_counter() - started, 1),
                    "seeds": list(ctx.spec.seeds), "quick": ctx.quick, "run_spec": asdict(ctx.spec),
                    "config": ctx.cfg.to_dict(), "config_hash": content_hash(ctx.cfg.to_dict()),
                    "versions": versions(), "data": _data_checksums(),
                    "run_key": run_key,
                    "mixed_runs": sorted({e.get("run_key", "?") for e in outputs.values()}) != [run_key],
                    "outputs": dict(sorted(outputs.items()))}
        atomic_write_json(mpath, manifest)
    return {"written": written, "skipped": skipped, "manifest": str(mpath)}
