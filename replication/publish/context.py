"""The shared context of a run: what the figures, the results file, the scorecard and the book's
chapters draw, each computed lazily, once, by the domain that owns it (and cached on disk by
content hash there).

The context decides nothing itself: the robot run and the pipeline are :mod:`replication.study.experiments`'
(:func:`~replication.study.experiments.run_spec`, :func:`~replication.study.experiments.load_or_run`,
:func:`~replication.study.experiments.robot_data`), the infant analyses :mod:`replication.infants.analyses`',
the scorecard's assembly :mod:`replication.study.scorecard_rows`', the sensitivity and multiverse
analyses their modules'.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path

from ..core.config import ReplicationConfig
from ..infants import analyses
from ..core.io import content_hash
from ..core.lazy import LazyModule

figures = LazyModule("replication.publish.figures")  # imported at the first figure (not for a usage error)


class _NotJSON(Exception):
    """A derived value JSON cannot hold (it is then used uncached): carries the value."""

    def __init__(self, value):
        super().__init__("a derived value JSON cannot hold")
        self.value = value


@dataclass
class Context:
    """Everything the figures draw, computed lazily and cached (on disk by content hash)."""

    n_seeds: int | None = None  # None: settings.DEFAULT_SEEDS, or QUICK_SEEDS in quick mode
    quick: bool = False
    cache_dir: Path | None = None
    progress: bool = False
    cfg: ReplicationConfig = field(default_factory=ReplicationConfig)

    @classmethod
    def from_env(cls, **kw) -> "Context":
        """The book's context: ``REPLICATION_SEEDS`` and ``REPLICATION_QUICK`` override defaults
        (parsed strictly: a bad value is an error naming the variable)."""
        from ..core.settings import cache_dir_from_env, env_bool, env_seeds, infant_data_from_env

        n = env_seeds()
        n = kw.pop("n_seeds", None) if n is None else n
        quick = env_bool("REPLICATION_QUICK")
        cache_dir_from_env()
        infant_data_from_env()
        return cls(n_seeds=n, quick=quick, **kw)

    @property
    def spec(self):
        from ..study.experiments import run_spec

        return run_spec(self.n_seeds, self.quick)

    def key(self) -> str:
        return content_hash(asdict(self.spec), self.cfg.to_dict(), self.quick)

    @cached_property
    def _derived_inputs(self) -> list:
        """What a derived value depends on besides the context and the package source: the sha256
        of every infant data file (the package's data folder -- the trials, claims.json with its
        alpha and pre-registrations, the schema -- and a lab's file) and the libraries' versions."""
        import pandas

        from .outputs import data_checksums
        from ..study.results import versions

        return [data_checksums(), {**versions(), "pandas": pandas.__version__}]

    def _derived(self, kind: str, compute):
        """``compute()``, a JSON value derived from this context's runs or infant data, cached on disk
        (:func:`replication.core.cache.cached_json`: keyed by the context, :attr:`_derived_inputs` and
        the package's source) so that each chapter, executed in its own process, reads it instead
        of recomputing it (the sensitivity and multiverse tables re-read every reading's results;
        the infant analyses and test sizes re-run their simulations).  A value JSON cannot hold
        (NaN, say, from a lab's data) is returned as computed, uncached."""
        import json

        from ..core.cache import cached_json

        def _checked():
            value = compute()
            try:
                json.dumps(value, allow_nan=False)
            except (TypeError, ValueError):
                raise _NotJSON(value) from None
            return value

        try:
            return cached_json(f"derived-{kind}", [self.key(), *self._derived_inputs], _checked, self.cache_dir,
                               keep_order=True)  # the pages show these in the computed order
        except _NotJSON as uncached:
            return uncached.value

    @cached_property
    def results_record(self) -> dict:
        """The results file's dictionary as written (``results.json``; :attr:`results` reads it typed)."""
        from ..study.experiments import load_or_run

        return load_or_run(self.cfg, self.spec, cache_dir=self.cache_dir, progress=self.progress)

    @cached_property
    def results(self):
        """The results typed (:class:`replication.study.views.Results`), built once from :attr:`results_record`."""
        from ..study.views import Results

        return Results.from_dict(self.results_record)

    @cached_property
    def robot_data(self) -> dict:
        from ..study.experiments import robot_data, run_config

        return robot_data(run_config(self.cfg, self.spec), self.spec, self.cache_dir, self.progress)

    @cached_property
    def study1(self) -> dict:
        return analyses.study_summary(1)

    @cached_property
    def study2(self) -> dict:
        return analyses.study_summary(2)

    @cached_property
    def power(self) -> dict:
        """Power of the primary tests (:func:`replication.infants.analyses.power`)."""
        return self._derived("power", lambda: analyses.power(self.quick))

    @cached_property
    def null_sizes(self) -> dict:
        """Each primary test's size (:func:`replication.infants.analyses.null_sizes`)."""
        return self._derived("null-sizes", lambda: analyses.null_sizes(self.quick))

    @cached_property
    def sensitivity(self) -> dict:
        from ..study.sensitivity import default_sweeps, sensitivity

        sweeps = default_sweeps()[:2] if self.quick else None
        return self._derived("sensitivity", lambda: sensitivity(self.cfg, self.spec, sweeps, cache_dir=self.cache_dir,
                                                                progress=self.progress))

    @cached_property
    def multiverse(self) -> dict:
        """Every robot verdict over random readings of the declared open choices
        (:mod:`replication.study.multiverse`; fewer readings and seeds in quick mode)."""
        from ..study import multiverse as mv

        n, s = (mv.QUICK_READINGS, mv.QUICK_SEEDS_PER_READING) if self.quick else (mv.READINGS, mv.SEEDS_PER_READING)
        return self._derived("multiverse", lambda: mv.run(
            self.cfg, self.spec, n_readings=n, n_seeds=s, cache_dir=self.cache_dir, progress=self.progress))

    @cached_property
    def sensitivity_explorer_html(self) -> str:
        """The sensitivity explorer (:func:`replication.publish.explorer.explorer_html`, 38 small figures)."""
        from .explorer import explorer_html

        return self._derived("sensitivity-explorer", lambda: explorer_html(self.sensitivity))

    @cached_property
    def multiverse_explorer_html(self) -> str:
        """The multiverse explorer (:func:`replication.publish.explorer.multiverse_explorer_html`)."""
        from .explorer import multiverse_explorer_html
        from ..study.sensitivity import claim_labels

        labels = claim_labels(self.cfg.protocol.success_tolerance_cm)
        return self._derived("multiverse-explorer", lambda: multiverse_explorer_html(self.multiverse, labels))

    @property
    def infants_real(self) -> bool:
        return analyses.is_real(self.study2)

    @cached_property
    def infant_analysis(self) -> list[dict]:
        """Every infant effect claim's pre-declared test (:func:`replication.infants.analyses.claim_analysis`)."""
        return self._derived("infant-analysis", analyses.claim_analysis)

    @cached_property
    def scorecard_rows(self) -> list[dict]:
        """Every claim's row (:func:`replication.study.scorecard_rows.scorecard_rows`)."""
        from ..study.scorecard_rows import scorecard_rows

        return scorecard_rows(self.results_record, self.infant_analysis, self.study2, self.multiverse)

    def test_distance(self, i: int) -> float:
        """The ``i``-th test distance of the headline run (cm; the protocol's order)."""
        return float(self.results_record["distances_cm"][i])

    def steps_needed_at(self, distances_cm) -> tuple:
        r = self.results_record
        return tuple(int(r["exp2_walking_enabled"]["steps_needed"][r["distances_cm"].index(float(d))])
                     for d in distances_cm)

    def setup_distances(self, positions) -> tuple:
        """Test distances by their position in the protocol (e.g. (1, 2, 4): near, border, far)."""
        return tuple(self.test_distance(i) for i in positions)

    def variant(self, execute_reach_for_ball: bool = True, **overrides) -> dict:
        """Results with some config fields changed (dotted names), measured like the base run.

        ``execute_reach_for_ball=False``: the presentations' reach for the ball from the training
        body, as in the sensitivity rows (for pages that show no Exp. 1 reach success; runs are
        then shared with the sensitivity analysis by content hash).
        """
        import dataclasses

        from ..core.config import override
        from ..study.experiments import load_or_run

        cfg = override(self.cfg, **overrides)
        spec = self.spec if execute_reach_for_ball else dataclasses.replace(self.spec, execute_reach_for_ball=False)
        return load_or_run(cfg, spec, cache_dir=self.cache_dir, progress=self.progress)

    def infant_curve_on_robot_scale(self):
        """The 12-month non-walkers' curve, distances scaled by the robot's reach border over the
        infants' (Fig. 4a), and its legend."""
        from ..infants.data import unreachable_beyond_cm

        body = self.results_record["meta"]["body"]
        border = body["reach_border_cm"] if "reach_border_cm" in body else body["arm_reach_cm"]
        x, y = figures.infant_curve_on_robot_scale(self.study2, border, unreachable_beyond_cm())
        return x, y, analyses.non_walker_label(self.study2)
