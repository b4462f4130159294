"""The shared context of a run: everything the figures, the results file, the scorecard and the
book's chapters draw, computed lazily, once, and cached on disk by content hash."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from .config import ReplicationConfig
from .infants.data import is_reconstructed
from .io import content_hash
from .lazy import LazyModule
from .settings import DEFAULT_SEEDS, QUICK_SEEDS

figures = LazyModule("replication.figures")  # imported at the first figure (not for a usage error)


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
        from .settings import cache_dir_from_env, env_bool, env_seeds, infant_data_from_env

        n = env_seeds()
        n = kw.pop("n_seeds", None) if n is None else n
        quick = env_bool("REPLICATION_QUICK")
        cache_dir_from_env()
        infant_data_from_env()
        return cls(n_seeds=n, quick=quick, **kw)

    @property
    def spec(self):
        from .experiments import RunSpec

        if self.quick:
            return RunSpec(seeds=tuple(range(self.n_seeds or QUICK_SEEDS)), robot_trials=60, fast_training=True)
        return RunSpec(seeds=tuple(range(self.n_seeds or DEFAULT_SEEDS)))

    def key(self) -> str:
        return content_hash(asdict(self.spec), self.cfg.to_dict(), self.quick)

    @cached_property
    def results(self) -> dict:
        from .experiments import load_or_run

        return load_or_run(self.cfg, self.spec, cache_dir=self.cache_dir, progress=self.progress)

    @cached_property
    def results_view(self):
        """The results typed (:class:`replication.views.Results`), built once from :attr:`results`."""
        from .views import Results

        return Results.from_dict(self.results)

    @cached_property
    def robot_data(self) -> dict:
        from .experiments import robot_data

        return robot_data(self.spec, self.cache_dir, self.progress,
                          success_tolerance_cm=self.cfg.protocol.success_tolerance_cm)

    @cached_property
    def study1(self) -> dict:
        from .infants import data, stats

        return stats.study1(data.load_study(1))

    @cached_property
    def study2(self) -> dict:
        from .infants import data, stats

        return stats.study2(data.load_study(2))

    @cached_property
    def power(self) -> dict:
        """Power of the primary tests (design sizes, swept assumptions) and a sample-size table."""
        from .infants import power

        n = 150 if self.quick else 400
        return {"curve": power.power_curve(np.random.default_rng(8), n_sims=n),
                "table": power.primary_power_table(np.random.default_rng(9), n_sims=n),
                "sample_size": power.sample_size_table(np.random.default_rng(10), n_sims=n),
                "assumptions": power.POWER_ASSUMPTIONS}

    @cached_property
    def null_sizes(self) -> dict:
        """Each primary test's rejection rate on data with no effect (its size), by simulation."""
        from .infants.operating import null_rejection_rates

        n = 200 if self.quick else 1000
        return {"n_sims": n, "rates": null_rejection_rates(np.random.default_rng(11), n)}

    @cached_property
    def sensitivity(self) -> dict:
        from .sensitivity import default_sweeps, sensitivity

        sweeps = default_sweeps()[:2] if self.quick else None
        return sensitivity(self.cfg, self.spec, sweeps, cache_dir=self.cache_dir, progress=self.progress)

    @cached_property
    def robustness(self) -> dict:
        """Every robot verdict over the declared factorial design (:mod:`replication.robustness`)."""
        from .robustness import robustness
        from .scorecard import robot_rows

        headline = {r["id"]: r["verdict"] for r in robot_rows(self.results)}
        return robustness(self.cfg, self.spec, headline, cache_dir=self.cache_dir, progress=self.progress)

    @property
    def infants_real(self) -> bool:
        return not is_reconstructed(self.study2["provenance"])

    @cached_property
    def infant_analysis(self) -> list[dict]:
        """Every infant effect claim's pre-declared test (:mod:`replication.infants.claims_analysis`)."""
        from .infants import claims_analysis, data

        return claims_analysis.analyse({1: data.load_study(1), 2: data.load_study(2)})

    @cached_property
    def scorecard_rows(self) -> list[dict]:
        """Every claim's row: robot claims from the results file, then the infant claims."""
        from .infants.data import claims
        from .scorecard import infant_rows, scorecard

        texts = {c["id"]: (c["text"], f"{c['source']} {c['page']}") for c in claims()}
        infant_curve = None
        if self.infants_real:
            infant_curve = [float(v) for v in self.study2["curve_non_walkers"].to_numpy()]
        from .robustness import robustness_entry

        rows = scorecard(self.results, infant_rows(self.infant_analysis, texts, self.infants_real),
                         infant_curve, None if infant_curve is None else "user-supplied non-walkers")
        for row in rows:  # robot rows: how the verdict fares over the robustness design
            entry = robustness_entry(self.robustness, row["id"])
            if entry is not None:
                row["robustness"] = entry
        return rows

    def test_distance(self, i: int) -> float:
        """The ``i``-th test distance of the headline run (cm; the protocol's order)."""
        return float(self.results["distances_cm"][i])

    def steps_needed_at(self, distances_cm) -> tuple:
        r = self.results
        return tuple(int(r["exp2_walking_enabled"]["steps_needed"][r["distances_cm"].index(float(d))])
                     for d in distances_cm)

    def setup_distances(self, positions) -> tuple:
        """Test distances by their position in the protocol (e.g. (1, 2, 4): near, border, far)."""
        return tuple(self.test_distance(i) for i in positions)

    def variant(self, execute_walking: bool = True, **overrides) -> dict:
        """Results with some config fields changed (dotted names), measured like the base run.

        ``execute_walking=False``: the walking-enabled outcome from the training body, as in the
        sensitivity rows (for pages that show no walking-enabled number; runs are then shared
        with the sensitivity analysis by content hash).
        """
        import dataclasses

        from .config import override
        from .experiments import load_or_run

        cfg = override(self.cfg, **overrides)
        spec = self.spec if execute_walking else dataclasses.replace(self.spec, execute_walking=False)
        return load_or_run(cfg, spec, cache_dir=self.cache_dir, progress=self.progress)

    def infant_curve_on_robot_scale(self):
        from .infants.reconstruct import ReconstructionParams

        r = self.results
        border = r["meta"]["body"]["reach_border_cm"] if "reach_border_cm" in r["meta"]["body"] \
            else r["meta"]["body"]["arm_reach_cm"]
        x, y = figures.infant_curve_on_robot_scale(self.study2, border, ReconstructionParams().boundary_cm)
        from .infants.data import RECONSTRUCTED_LABEL

        label = "12-month non-walkers, scaled by reach border"
        if is_reconstructed(self.study2["provenance"]):
            label += f" ({RECONSTRUCTED_LABEL})"
        return x, y, label
