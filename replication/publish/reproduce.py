"""Every figure of the book and the results file, from one command.

``python -m replication reproduce [--out DIR] [--seeds N] [--quick]`` writes each figure (PNG) with
its data (``<id>.csv``: the numbers the figure draws, read from the same Figure by
:func:`replication.publish.figdata.figure_csv`, so the two cannot disagree), the results file
(``results.json``) and a manifest (sha256 of each output, package versions, seeds,
config).  Outputs whose inputs (code version, config, seeds, data checksums) are unchanged are
skipped.  Every file is written atomically.  The folder's lock, leftovers, data checksums and the
manifest are :mod:`replication.publish.outputs`'; this module holds the figure registry (:data:`FIGURES`)
and the run.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .context import Context
from ..core.io import atomic_write_bytes, atomic_write_json, atomic_write_text, code_version_hash, content_hash
from ..core.lazy import LazyModule
from .outputs import Manifest, data_checksums, output_folder, render_png, run_fields
from ..core.paper import BORDER_CM

figures = LazyModule("replication.publish.figures")  # imported at the first figure drawn


@dataclass(frozen=True)
class Figure:
    """One registered figure: its description (the alt text, the ``list`` line, the manifest's
    title) and how it is drawn from a run's :class:`~replication.publish.context.Context`.

    It unpacks as ``(title, build)`` (and ``figure[0]``, ``figure[1]``), as the registry's
    entries did when they were pairs."""

    title: str
    build: Callable[[Context], object]
    #: Laid out to be read on a phone: the layout check (:func:`replication.publish.figcheck.check_layout`)
    #: then also fails on text under 8 px at a phone's displayed width.
    phone: bool = False

    def __iter__(self):
        return iter((self.title, self.build))

    def __getitem__(self, i):
        return (self.title, self.build)[i]


def _fig4a(ctx):
    x, y, label = ctx.infant_curve_on_robot_scale()
    return figures.fig4a(ctx.results_record, x, y, label)


def _fig_key(ctx):
    x, y, label = ctx.infant_curve_on_robot_scale()
    return figures.fig_key(ctx.results_record, x, y, label)


def _fig_walk_reach_setup(ctx):
    distances = ctx.setup_distances((2, 3, 4))
    return figures.fig_reach_snapshots(distances, walk_steps=ctx.steps_needed_at(distances),
                                       step_length_cm=ctx.cfg.body.step_length_cm,
                                       ball_below_cm=ctx.cfg.robot.ball_below_shoulder_cm)


#: Every figure, by id, in the order ``reproduce`` writes them and ``list`` shows them.
FIGURES: dict[str, Figure] = {
    "fig1": Figure("Far reaching by walking group in the layout of Paper Fig. 1: an illustration on "
                   "reconstructed data (re-drawn only from a lab's file)",
                   lambda c: figures.fig1_far_reach_by_walking_group(c.study2), phone=True),
    "fig-age": Figure("Study 1: 9- vs 12-month reach rate by distance",
                      lambda c: figures.fig_infant_age_curves(c.study1), phone=True),
    "fig-power": Figure("Power of the infant designs", lambda c: figures.fig_power(c.power), phone=True),
    "fig-reward": Figure("Eq. 3 under each reading", lambda c: figures.fig_reward_readings(), phone=True),
    "fig-learning": Figure("Exp. 1 learning curves across seeds",
                           lambda c: figures.fig_learning_curves(c.results_record), phone=True),
    "fig-qmap": Figure("Q-value map and border of reachable space (Exp. 1)",
                       lambda c: figures.fig_q_map(c.cfg, c.results.exp1,
                                                   c.results.reach_threshold), phone=True),
    "fig-qmap-exp2": Figure("Q-value map after walking (Exp. 2)",
                            lambda c: figures.fig_q_map(c.cfg, c.results.exp2_walking_blocked,
                                                        c.results.reach_threshold), phone=True),
    "fig-robot-views": Figure("The simulated NAO and the ball at the five test distances, the distance from the "
                              "shoulder drawn", lambda c: figures.fig_robot_views(tuple(c.results.distances_cm),
                                                                c.cfg.robot.ball_below_shoulder_cm),
                              phone=True),
    "fig-depth": Figure("Familiar-size depth estimate against true distance",
                        lambda c: figures.fig_depth_error(c.robot_data), phone=True),
    "fig-envelope": Figure(f"Reach envelope of the simulated arm around the paper's {BORDER_CM:g} cm border "
                           "(the robot's own measured border is marked in the figure)",
                           lambda c: figures.fig_reach_envelope(c.robot_data), phone=True),
    "fig-walk": Figure("Walking sequence (physics): the torso advancing during and after each step",
                       lambda c: figures.fig_walking_strip(step_length_cm=c.cfg.body.step_length_cm), phone=True),
    "fig-reach-setup": Figure("Exp. 1 set-up: reaching for balls at the second, third and fifth test distances",
                              # the free robot standing (0 steps): the body Exp. 1 trains and tests on
                              lambda c: figures.fig_reach_snapshots(c.setup_distances((1, 2, 4)), walk_steps=(0, 0, 0),
                                                                    ball_below_cm=c.cfg.robot.ball_below_shoulder_cm),
                              phone=True),
    "fig-walk-reach-setup": Figure("Exp. 2 set-up (scripted: the steps each distance needs), walking, then "
                                   "reaching, at the border and the two far test distances", _fig_walk_reach_setup,
                                   phone=True),
    "fig4a": Figure("Paper Fig. 4a (reproduced): Exp. 1 reach attempts per distance", _fig4a, phone=True),
    "fig-key": Figure("Key result: Exp. 1 reach attempts per distance beside the infants' (paper Fig. 4a), and "
                      "Exp. 2 with walking blocked beside Exp. 1 (paper Fig. 4b)", _fig_key, phone=True),
    "fig4b": Figure("Paper Fig. 4b (reproduced): Exp. 2 (walking blocked) beside Exp. 1",
                    lambda c: figures.fig4b(c.results_record), phone=True),
    "fig-walking-enabled": Figure("Exp. 2 with walking enabled: success and reach error",
                                  lambda c: figures.fig_walking_enabled(c.results_record), phone=True),
    "fig-sensitivity": Figure("Verdicts under each open choice",
                              lambda c: figures.fig_sensitivity(c.sensitivity), phone=True),
    "fig-far-drift": Figure("Exp. 2 reach net's max-Q over the whole input range (the far-input drift)",
                            lambda c: figures.fig_far_input_drift(c.results_record), phone=True),
    "fig-multiverse": Figure("The multiverse: share of readings giving each verdict, per claim",
                             lambda c: figures.fig_multiverse_shares(c.multiverse), phone=True),
    "fig-spec-curve": Figure("Specification curve: the multiverse's readings sorted by the far reach rate after "
                             "walking (walking blocked), coloured by the far-became-reachable verdict",
                             lambda c: figures.fig_spec_curve(c.multiverse, "exp2_became_reachable",
                                                              "exp2_far_reach_percent",
                                                              "far reach after walking (%)"), phone=True),
    "fig-spec-curve-border": Figure("Specification curve: the multiverse's readings sorted by the learned border's "
                                    "offset from this body's border, coloured by the border verdict",
                                    lambda c: figures.fig_spec_curve(c.multiverse, "border", "border_offset_cm",
                                                                     "learned − body border (cm)"), phone=True),
    "fig-trajectory": Figure("Beyond the paper: reach rates and border along walking experience",
                             lambda c: figures.fig_trajectory(c.results_record, c.study2), phone=True),
}


def figure_command(fig_id: str) -> str:
    return f"python -m replication figure {fig_id}"


def input_hash(ctx: Context, fig_id: str) -> str:
    return content_hash(fig_id, code_version_hash(), ctx.key(), data_checksums())


#: The names of the files ``reproduce`` writes into ``--out``: the only files, with their atomic
#: writes' temporary ``.NAME.*.tmp`` files, it ever replaces or deletes there.
OUTPUT_NAMES = ("results.json", "scorecard.json", "multiverse.json", "multiverse.csv", "manifest.json",
                *(f"{f}.{ext}" for f in FIGURES for ext in ("png", "csv")))


#: The files ``multiverse`` writes into its ``--out`` (the only ones it replaces there).
MULTIVERSE_NAMES = ("multiverse.json", "multiverse.csv")


def multiverse_csv(mv: dict) -> str:
    """``multiverse.csv``'s text: one row per reading (:func:`replication.study.multiverse.csv_rows`)."""
    import csv
    import io

    from ..study.multiverse import csv_rows

    rows = csv_rows(mv)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]) if rows else ["reading"], lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def write_multiverse(out_dir: Path, mv: dict) -> None:
    """``multiverse.json`` (everything :func:`replication.study.multiverse.run` returns) and
    ``multiverse.csv`` (one row per reading), each written atomically."""
    atomic_write_json(out_dir / "multiverse.json", mv)
    atomic_write_text(out_dir / "multiverse.csv", multiverse_csv(mv))


def figure_files(fig_id: str) -> tuple[str, str]:
    """The files ``reproduce`` writes for figure ``fig_id``: its PNG and its data as CSV."""
    return f"{fig_id}.png", f"{fig_id}.csv"


class _Drawn:
    """One figure drawn at most once per run, giving both of its files' bytes (the CSV is read
    from the Figure before the PNG render closes it)."""

    def __init__(self, fig: Figure, ctx: Context):
        self.fig, self.ctx, self._bytes = fig, ctx, None

    def files(self) -> tuple[bytes, bytes]:
        if self._bytes is None:
            from .figdata import figure_csv

            f = self.fig.build(self.ctx)
            data = figure_csv(f)
            self._bytes = (render_png(f), data)
        return self._bytes


def reproduce(out_dir: Path, ctx: Context, only=None, with_results: bool = True) -> dict:
    """Write figures (all, or ``only``; each as PNG and CSV), results.json, scorecard.json and
    manifest.json.

    Outputs whose inputs are unchanged are skipped.  The folder is locked for the run
    (:func:`replication.publish.outputs.output_folder`); the manifest (:class:`replication.publish.outputs.Manifest`)
    is written last and describes the files beside it.
    """
    import time

    from tqdm.auto import tqdm

    from ..core.settings import writable_dir

    started = time.perf_counter()

    out_dir = writable_dir(out_dir, "--out")
    ids = list(FIGURES) if only is None else list(only)
    targets = ["manifest.json", *(("results.json", "scorecard.json", "multiverse.json", "multiverse.csv")
                                  if with_results else ()),
               *(name for f in ids for name in figure_files(f))]
    with output_folder(out_dir, targets, OUTPUT_NAMES):
        manifest = Manifest(out_dir, ctx.key(), {"seeds": list(ctx.spec.seeds), "quick": ctx.quick})
        if with_results:
            res_hash = content_hash("results", code_version_hash(), ctx.key())
            manifest.keep_or_write("results.json", res_hash, lambda p: atomic_write_json(p, ctx.results_record))
            manifest.keep_or_write("scorecard.json", content_hash("scorecard", res_hash, data_checksums()),
                                   lambda p: atomic_write_json(p, {"schema": "reachable-by-walking-scorecard/1",
                                                                   "rows": ctx.scorecard_rows}))
            mv_hash = content_hash("multiverse", res_hash, data_checksums())
            manifest.keep_or_write("multiverse.json", mv_hash, lambda p: atomic_write_json(p, ctx.multiverse))
            manifest.keep_or_write("multiverse.csv", mv_hash, lambda p: atomic_write_text(p, multiverse_csv(ctx.multiverse)))
        for fig_id in tqdm(ids, desc="figures", disable=not ctx.progress):
            fig, drawn = FIGURES[fig_id], _Drawn(FIGURES[fig_id], ctx)
            png, csv = figure_files(fig_id)
            for k, (name, kind) in enumerate(((png, "figure"), (csv, "figure data"))):
                manifest.keep_or_write(name, input_hash(ctx, fig_id),
                                       lambda p, k=k: atomic_write_bytes(p, drawn.files()[k]),
                                       title=fig.title, command=figure_command(fig_id), kind=kind,
                                       **({"data": csv} if name == png else {"figure": png}))
        return manifest.write(run_fields(ctx, time.perf_counter() - started))
