"""How to cite a reproduced figure: the git commit of the code and one sentence built from the
manifest that ``reproduce`` (or ``figure``) writes beside the figure."""
from __future__ import annotations

from pathlib import Path

from .reproduce import FIGURES, figure_command


def git_commit() -> dict:
    """``{"commit": sha, "dirty": bool}`` of the package's git checkout, or ``{"commit": None}``
    outside one (an installed package, a source archive).  Never touches the network."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": sha, "dirty": dirty}


def cite_figure(manifest: dict, fig_id: str) -> str:
    """How to cite one reproduced figure, from the manifest written beside it."""
    out = manifest["outputs"].get(f"{fig_id}.png")
    if out is None:
        raise KeyError(f"{fig_id}.png is not in this manifest: run `{figure_command(fig_id)}` first")
    git = manifest.get("git") or {}
    commit = git.get("commit")
    where = f"git commit {commit[:12]}{' (with local changes)' if git.get('dirty') else ''}" if commit \
        else "no git checkout"
    seeds = out["seeds"]
    seed_text = f"seeds {seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) \
        else f"seeds {seeds}"
    return (f"{FIGURES[fig_id][0]}, reproduced with reachable-by-walking-replication "
            f"{manifest['package_version']} ({where}; `{out['command']}`; {seed_text}"
            f"{', quick mode' if out.get('quick') else ''}; sha256 {out['sha256']}; "
            f"run took {manifest['runtime_s']:g} s).")
