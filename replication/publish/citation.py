"""How to cite a reproduced figure: the git commit of the code and one sentence built from the
manifest that ``reproduce`` (or ``figure``) writes beside the figure."""
from __future__ import annotations

from pathlib import Path

import yaml

from ..core.io import git_commit  # noqa: F401 (where callers of citation.git_commit find it)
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
            f"{', quick mode' if out.get('quick') else ''}; sha256 {out['sha256']}).")


def _bib_escape(text: str) -> str:
    return str(text).replace("&", r"\&").replace("%", r"\%")


def _bib_people(people) -> str:
    names = []
    for p in people:
        if "family-names" in p:
            names.append(f"{p['family-names']}, {p.get('given-names', '')}".strip(", "))
        else:
            names.append("{" + p["name"] + "}")
    return " and ".join(names)


def bibtex(cff_path: Path | None = None) -> str:
    """BibTeX entries for the package and the paper (``preferred-citation``), made from
    ``CITATION.cff`` so that the two citation files cannot disagree."""
    cff_path = cff_path or Path(__file__).resolve().parents[2] / "CITATION.cff"
    cff = yaml.safe_load(cff_path.read_text(encoding="utf-8"))
    year = str(cff.get("date-released", ""))[:4]
    pkg = [f"@software{{reachable_by_walking_replication_{str(cff['version']).replace('.', '_')},",
           f"  title = {{{_bib_escape(cff['title'])}}},",
           f"  author = {{{_bib_people(cff['authors'])}}},",
           f"  version = {{{cff['version']}}},", f"  year = {{{year}}},",
           f"  license = {{{cff.get('license', '')}}},", "}"]
    pc = cff["preferred-citation"]
    paper = ["@inproceedings{grzyb2012reachable,", f"  title = {{{_bib_escape(pc['title'])}}},",
             f"  author = {{{_bib_people(pc['authors'])}}},",
             f"  booktitle = {{{_bib_escape(pc.get('collection-title', ''))}}},",
             f"  publisher = {{{_bib_escape((pc.get('publisher') or {}).get('name', ''))}}},",
             f"  year = {{{pc['year']}}},"]
    if pc.get("url"):
        paper.append(f"  url = {{{pc['url']}}},")
    paper.append("}")
    return "\n".join(pkg) + "\n\n" + "\n".join(paper) + "\n"
