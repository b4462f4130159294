"""The infant studies chapter (``book/infants.md``): the design, the claims, the data schema and the reconstruction."""
from __future__ import annotations

from .format import g_list
from .page import Page


def fig1_caption(provenance: str) -> str:
    """The start of Fig. 1's caption: what the figure is, by its data (an illustration on
    reconstructed data; Paper Fig. 1 re-drawn only from a lab's file)."""
    from ...infants import data

    if data.is_reconstructed(provenance):
        return ("An illustration on reconstructed data, not the authors' (generated to follow the paper's "
                "claims), drawn in the layout of Paper Fig. 1")
    return f"Paper Fig. 1 re-drawn from {provenance}"


def page(ctx) -> Page:
    """The infant studies: the design, the claims, the data schema and the reconstruction."""
    import pandas as pd

    from ...infants import data, operating, reconstruct
    from . import tables

    page = Page(figures=("fig1", "fig-age"))
    f = page.facts
    s1, s2 = data.load_study(1), data.load_study(2)
    p = reconstruct.ReconstructionParams()
    f["s1_provenance"] = data.provenance_label(s1.provenance)
    f["s1_rows"] = len(s1)
    f["s2_rows"] = len(s2)
    f["infant_border"] = p.boundary_cm
    f["infant_d"] = g_list(p.distances_cm[:-1]) + f" and {p.distances_cm[-1]:g}"
    f["infant_far"] = g_list([d for d in p.distances_cm if d > p.boundary_cm])
    f["border_between"] = " and ".join(f"{d:g}" for d in (max(d for d in p.distances_cm if d <= p.boundary_cm),
                                                          min(d for d in p.distances_cm if d > p.boundary_cm)))
    f["s2_n"] = operating.DESIGN_N["infants"]
    f["fig1_what"] = fig1_caption(s2.provenance)
    page.table("claims", tables.claims_table(data.claims(), studies=(1, 2)),
               "The infant claims of Studies 1 and 2, where each is stated, and what kind of claim it is")
    columns = [c["name"] for c in data.table_schema()["fields"]]
    page.table("schema", pd.DataFrame([{
        "column": f"`{c['name']}`", "type": c["type"],  # the file's names and values: code
        "required": "yes" if c.get("constraints", {}).get("required") else "no",
        "allowed": ", ".join(f"`{v}`" for v in c.get("constraints", {}).get("enum", [])),
        "minimum": c.get("constraints", {}).get("minimum", ""),
        "meaning": tables.code_names(c["description"], columns)} for c in data.table_schema()["fields"]]),
        "The infant data's columns (from the Table Schema): type, whether required, allowed values and meaning",
        scroll=True)
    page.text("cross_row_rules", "\n".join(f"- {tables.code_names(rule, columns)}"
                                            for rule in data.package_descriptor()["x-cross-row-rules"]))
    page.table("parameters", pd.DataFrame(reconstruct.parameter_rows(p)), "Parameters of the reconstruction's generating model (round values "
               "chosen to follow the published directions; reconstructed, not the authors' data)", scroll=True)
    page.table("probabilities", pd.DataFrame(reconstruct.generating_probabilities(p)),
               "Reach probability (%) of a typical infant per distance, first and later presentations, under the "
               "reconstruction (reconstructed, not the authors' data)", scroll=True)
    page.table("first_rows", s1.to_frame().head(8), f"First rows of Study 1. {data.provenance_label(s1.provenance)}.",
               precision=3, preview=True)
    return page
