"""Every figure of the book and the results file, from one command.

``python -m replication reproduce [--out DIR] [--seeds N] [--quick]`` writes each figure (PNG), the
results file (``results.json``) and a manifest (sha256 of each output, package versions, seeds,
config).  Outputs whose inputs (code version, config, seeds, data checksums) are unchanged are
skipped.  Every file is written atomically.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path

from . import figures
from .config import ReplicationConfig
from .io import atomic_write_bytes, atomic_write_json, code_version_hash, content_hash, sha256_file


@dataclass
class Context:
    """Everything the figures draw, computed lazily and cached (on disk by content hash)."""

    n_seeds: int | None = None  # None: 20, or 5 in quick mode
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
            return RunSpec(seeds=tuple(range(self.n_seeds or 5)), robot_trials=60, fast_training=True)
        return RunSpec(seeds=tuple(range(self.n_seeds or 20)))

    def key(self) -> str:
        return content_hash(asdict(self.spec), self.cfg.to_dict(), self.quick)

    @cached_property
    def results(self) -> dict:
        from .experiments import load_or_run

        return load_or_run(self.cfg, self.spec, cache_dir=self.cache_dir, progress=self.progress)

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
        import numpy as np

        from .infants import power

        n = 150 if self.quick else 400
        return {"curve": power.power_curve(np.random.default_rng(8), n_sims=n),
                "table": power.primary_power_table(np.random.default_rng(9), n_sims=n),
                "sample_size": power.sample_size_table(np.random.default_rng(10), n_sims=n),
                "assumptions": power.POWER_ASSUMPTIONS}

    @cached_property
    def null_sizes(self) -> dict:
        """Each primary test's rejection rate on data with no effect (its size), by simulation."""
        import numpy as np

        from .infants.claims_analysis import null_rejection_rates

        n = 200 if self.quick else 1000
        return {"n_sims": n, "rates": null_rejection_rates(np.random.default_rng(11), n)}

    @cached_property
    def sensitivity(self) -> dict:
        from .sensitivity import default_sweeps, sensitivity

        sweeps = default_sweeps()[:2] if self.quick else None
        return sensitivity(self.cfg, self.spec, sweeps, cache_dir=self.cache_dir, progress=self.progress)

    @property
    def infants_real(self) -> bool:
        return not self.study2["provenance"].startswith("Reconstructed")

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
        return scorecard(self.results, infant_rows(self.infant_analysis, texts, self.infants_real),
                         infant_curve, None if infant_curve is None else "user-supplied non-walkers")

    def steps_needed_at(self, distances_cm) -> tuple:
        r = self.results
        return tuple(int(r["exp2_walking_enabled"]["steps_needed"][r["distances_cm"].index(float(d))])
                     for d in distances_cm)

    def variant(self, **overrides) -> dict:
        """Results with some config fields changed (dotted names), measured like the base run.

        Cached by content hash, so the model chapter and the sensitivity analysis share runs.
        """
        from .config import override
        from .experiments import load_or_run

        cfg = override(self.cfg, **overrides)
        return load_or_run(cfg, self.spec, cache_dir=self.cache_dir, progress=self.progress)

    def infant_curve_on_robot_scale(self):
        from .infants.reconstruct import ReconstructionParams

        r = self.results
        border = r["meta"]["body"]["reach_border_cm"] if "reach_border_cm" in r["meta"]["body"] \
            else r["meta"]["body"]["arm_reach_cm"]
        x, y = figures.infant_curve_on_robot_scale(self.study2, border, ReconstructionParams().boundary_cm)
        from .infants.data import RECONSTRUCTED_LABEL

        label = "12-month non-walkers, scaled by reach border"
        if self.study2["provenance"].startswith("Reconstructed"):
            label += f" ({RECONSTRUCTED_LABEL})"
        return x, y, label


def _fig4a(ctx):
    x, y, label = ctx.infant_curve_on_robot_scale()
    return figures.fig4a(ctx.results, x, y, label)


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
    "fig-robot-views": ("The simulated NAO and the ball at the five test distances", lambda c: figures.fig_robot_views()),
    "fig-depth": ("Familiar-size depth estimate against true distance", lambda c: figures.fig_depth_error(c.robot_data)),
    "fig-envelope": ("Reach envelope around the 21 cm border", lambda c: figures.fig_reach_envelope(c.robot_data)),
    "fig-walk": ("Walking sequence (physics)", lambda c: figures.fig_walking_strip()),
    "fig-reach-setup": ("Exp. 1 set-up: reaching for balls at 15, 21 and 26 cm",
                        lambda c: figures.fig_reach_snapshots((15, 21, 26))),
    "fig-walk-reach-setup": ("Exp. 2 set-up (scripted: the steps each distance needs), walking, then "
                             "reaching, at 21, 23 and 26 cm",
                             lambda c: figures.fig_reach_snapshots((21, 23, 26), walk_steps=c.steps_needed_at((21, 23, 26)))),
    "fig4a": ("Paper Fig. 4a (reproduced): Exp. 1 reach attempts per distance", _fig4a),
    "fig4b": ("Paper Fig. 4b (reproduced): Exp. 2 (walking blocked) beside Exp. 1", lambda c: figures.fig4b(c.results)),
    "fig-walking-enabled": ("Exp. 2 with walking enabled: success and reach error",
                            lambda c: figures.fig_walking_enabled(c.results)),
    "fig-sensitivity": ("Verdicts under each open choice", lambda c: figures.fig_sensitivity(c.sensitivity)),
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
def _out_lock(out_dir: Path):
    """An exclusive lock on the output folder: a second run refuses with a clear message."""
    import fcntl

    from .settings import SettingsError

    fh = open(out_dir / ".replication.lock", "a")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise SettingsError(f"--out {out_dir}: another `python -m replication` run is writing "
                                "there; wait for it or choose another folder") from None
        yield
    finally:
        fh.close()


def _remove_leftover_tmp(out_dir: Path) -> list[str]:
    """Temporary files a killed run left behind (atomic writes rename them into place)."""
    gone = []
    for t in out_dir.glob(".*.tmp"):
        t.unlink(missing_ok=True)
        gone.append(t.name)
    return gone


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
    with _out_lock(out_dir):
        _remove_leftover_tmp(out_dir)
        mpath = out_dir / "manifest.json"
        try:
            old = json.loads(mpath.read_text()) if mpath.exists() else {"outputs": {}}
            old_outputs = dict(old.get("outputs", {}))
        except ValueError:
            old_outputs = {}
        mpath.unlink(missing_ok=True)
        outputs, skipped, written = {}, [], []
        run_key = ctx.key()

        def keep_or_write(name: str, input_hash: str, write, **extra):
            path = out_dir / name
            prev = old_outputs.get(name, {})
            if path.exists() and prev.get("input_hash") == input_hash and prev.get("sha256") == sha256_file(path):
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
        ids = list(FIGURES) if only is None else list(only)
        for fig_id in tqdm(ids, desc="figures", disable=not ctx.progress):
            keep_or_write(f"{fig_id}.png", input_hash(ctx, fig_id),
                          lambda p, f=fig_id: atomic_write_bytes(p, render_png(FIGURES[f][1](ctx))),
                          title=FIGURES[fig_id][0], command=figure_command(fig_id))
        for name, entry in old_outputs.items():  # untouched outputs: keep if still intact
            path = out_dir / name
            if name not in outputs and path.exists() and entry.get("sha256") == sha256_file(path):
                outputs[name] = entry
        from . import __version__

        from .citation import git_commit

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
