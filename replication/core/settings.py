"""User settings from the command line and the environment, parsed strictly.

Every value is validated before any computation starts, and a bad one gets an error naming the
setting, the value and the fix (:class:`SettingsError`; the CLI exits 2).
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

MIN_SEEDS, MAX_SEEDS = 2, 1000
#: Independently trained seeds of a run: the default run's, and quick mode's (the smoke run).
DEFAULT_SEEDS, QUICK_SEEDS = 20, 5
#: The quick run's simulated robot trials (:func:`replication.study.experiments.quick_config`; the
#: default run's: ``robot.training_trials``).
QUICK_ROBOT_TRIALS = 60
# Memory per seed, roughly: 3 networks + 15 training snapshots of ~(62 x 20 + 20 x 62) floats,
# plus per-chunk random draws (2,000 steps x 6 uniforms): about 1 MB.
BYTES_PER_SEED = 1_000_000
TRUE, FALSE = ("1", "true", "yes", "on"), ("0", "false", "no", "off")


class SettingsError(ValueError):
    """A bad command-line option or environment variable (the message names it and the fix)."""


def parse_bool(text: str, name: str) -> bool:
    t = text.strip().lower()
    if t in TRUE:
        return True
    if t in FALSE:
        return False
    raise SettingsError(f"{name} = {text!r}: use one of 1/0, true/false, yes/no, on/off")


def parse_seeds(text, name: str = "--seeds") -> int:
    import re

    t = str(text).strip()
    if not re.fullmatch(r"[0-9]{1,30}", t):  # digits only: int() would read "3_0" as 30, "٣" as 3
        raise SettingsError(f"{name} = {text!r}: must be a whole number of seeds written in digits, e.g. 20")
    v = int(t)
    if v < MIN_SEEDS:
        raise SettingsError(f"{name} = {v}: need at least {MIN_SEEDS} seeds for a confidence interval")
    if v > MAX_SEEDS:
        raise SettingsError(f"{name} = {v}: at most {MAX_SEEDS} seeds (about "
                            f"{v * BYTES_PER_SEED / 1e9:.1f} GB for {v}; the CIs are already tight at 20)")
    return v


def env_bool(name: str, default: bool = False) -> bool:
    v = os.environ.get(name)
    return default if v is None else parse_bool(v, name)


def env_seeds(name: str = "REPLICATION_SEEDS") -> int | None:
    v = os.environ.get(name)
    return None if v is None else parse_seeds(v, name)


def _forbidden_out(p: Path) -> str | None:
    """Why ``p`` may not be an output folder: the root, the home folder, the repository root
    (or a folder holding one of them), where a run's files would mix with everything else."""
    try:
        r = p.expanduser().resolve()
    except (OSError, RuntimeError):
        return None
    repo = Path(__file__).resolve().parents[2]
    named = {Path(r.anchor): "the file-system root", Path.home().resolve(): "your home folder",
             repo: "the repository root"}
    for place, label in named.items():
        if r == place or r in place.parents:
            return label if r == place else f"a folder holding {label} ({place})"
    return None


def writable_dir(path, what: str) -> Path:
    """Create ``path`` if needed and prove it writable, before any computation.

    ``path`` must be a non-empty name that is not the file-system root, the home folder or the
    repository root (nor a folder above them)."""
    if path is None or str(path).strip() == "":
        raise SettingsError(f"{what} is empty: give a folder (or leave it out for the default)")
    p = Path(path)
    if "\0" in str(path):
        raise SettingsError(f"{what} {str(path)!r} holds a NUL character: give a folder name")
    why = _forbidden_out(p)
    if why and what == "--out":
        raise SettingsError(f"{what} {str(path)!r} is {why}: give a folder of its own, e.g. --out out")
    if (p.exists() or p.is_symlink()) and not p.is_dir():
        raise SettingsError(f"{what} {p} is a file, not a folder: give a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=p, prefix=".write-test-"):
            pass
    except (OSError, ValueError) as exc:
        raise SettingsError(f"{what} {p} is not writable ({exc.strerror or exc}): choose another folder") from None
    return p


def cache_dir_from_env() -> Path | None:
    v = os.environ.get("REPLICATION_CACHE")
    return None if v is None else writable_dir(v, "REPLICATION_CACHE")


def infant_data_from_env() -> Path | None:
    v = os.environ.get("REPLICATION_INFANT_DATA")
    if v is None:
        return None
    p = Path(v)
    if v == "" or not p.exists():
        raise SettingsError(f"REPLICATION_INFANT_DATA = {v!r}: no such file or folder; give a CSV or a "
                            "folder with study1.csv / study2.csv, or unset it for the reconstruction")
    return p
