"""The paper's robot and model claims (the infant claims live in ``data/infants/claims.json``).

One source: the claim texts and sections are :data:`replication.scorecard.CLAIMS`.
"""
from .scorecard import CLAIMS

ROBOT_CLAIMS = [{"id": cid, "claim": text, "section": section} for cid, (text, section) in CLAIMS.items()]

#: The paper's own words about each figure it shows (its images are not available): the caption,
#: and the sentence that states what the figure shows.  Quotations, shown beside the reproduced
#: figures; nothing here is a result.
PAPER_FIGURES = {
    "fig1": {"label": "Paper Fig. 1", "section": "§2",
             "caption": "Mean percentage of reaches to objects placed at far distances for 12-month "
                        "olds: non-walkers, walkers with help, and independent walkers.",
             "claim": "As is clearly seen, walkers (with and without help) reached more for distant "
                      "distances than non-walkers."},
    "fig4a": {"label": "Paper Fig. 4a", "section": "§4",
              "caption": "Mean reaching attempts to various distances in the empirical experiment with "
                         "infants and the robot experiment.",
              "claim": "As it can be seen, the results obtained with the robot closely match the "
                       "empirical results with human infants."},
    "fig4b": {"label": "Paper Fig. 4b", "section": "§4",
              "caption": "Mean reaching attempts to various distances in the empirical experiment with "
                         "infants and the robot experiment.",
              "claim": "It can be seen, that the representation of the near space has changed, and the "
                       "distances that previously were unreachable now became reachable."},
}


def paper_figure_note(fig_id: str) -> str:
    """Markdown for the box beside a reproduced figure: the paper's caption and claim, quoted."""
    f = PAPER_FIGURES[fig_id]
    return (f"**{f['label']} in the paper** ({f['section']}; the paper's image is not reproduced here). "
            f"Its caption: *\u201c{f['caption']}\u201d* What the text says it shows: "
            f"*\u201c{f['claim']}\u201d*")
