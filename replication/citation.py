"""How to cite a reproduced figure: the git commit of the code and one sentence built from the
manifest that ``reproduce`` (or ``figure``) writes beside the figure."""
from __future__ import annotations

from .io import git_commit  # noqa: F401 (where callers of citation.git_commit find it)
from .reproduce import FIGURES, figure_command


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
