"""Size of every infant claim's tests under every null its claim declares (``null_family`` in
``data/infants/claims.json``): the rejection rate at alpha = 0.05, with its Monte-Carlo SE.

Prints one line per claim and null, ``size CLAIM NULL : p (MC SE s)``, flags any size above
alpha + 2 MC SE, then the 95 % intervals' coverage at each claim's operating points
(``coverage CLAIM POINT ESTIMAND : c``), then the secondary GEE's size with robust (sandwich) and with bias-reduced
covariance.  The claims' own code runs (vectorised over data sets; permutation tests with 2,000
seeded Monte-Carlo relabellings).  Exit status 1 if a size exceeds alpha + 2 MC SE.
Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_infant_test_size.py [n_sims (default 2000)]``
(about two minutes on 2 cores); ``... --oc N`` prints the verdict operating characteristics
(``oc CLAIM DESIGN TRUTH : ...``) from N data sets per row instead; ``... --pattern-path N_SIMS
[INFANTS]`` prints the size table of the large-study path instead (every Monte-Carlo test drawn by
pattern, :mod:`replication.infants.patterns`), at the design's numbers of infants or at ``INFANTS``
in every group.  Measured 2026-12-15: ``--pattern-path 1000`` (design sizes) 0 of 42 nulls above
alpha + 2 MC SE, largest 0.054 (SE 0.007); ``--pattern-path 2000 300`` 0 of 42, largest 0.058
(SE 0.005, the group TOST at 40 -> 60 %; the infant-by-infant path at 300 a group: 0.0525).
"""
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from replication.infants.claims_analysis import unreachable_beyond_cm  # noqa: E402
from replication.infants.operating import interval_coverage, operating_characteristics, size_table  # noqa: E402


def gee_sizes(rng, n_sims):
    import pandas as pd
    import statsmodels.api as sm
    import statsmodels.formula.api as smf
    from scipy import stats

    dists = np.array([30, 37, 47, 60, 70.0])
    rej = {"robust, normal": 0, "bias-reduced, t(14)": 0}
    for _ in range(n_sims):
        u = 0.8 * rng.standard_normal(16)
        logit = 2.0 - 0.12 * (dists[None, :, None] - 42) + u[:, None, None]
        y = rng.random((16, 5, 3)) < 1 / (1 + np.exp(-logit))
        df = pd.DataFrame({"infant_id": np.repeat(np.arange(16), 15), "age12": np.repeat(np.r_[np.zeros(8), np.ones(8)], 15),
                           "distance": np.tile(np.repeat(dists, 3), 16), "reached": y.reshape(-1).astype(float)})
        df = df[df["distance"] > unreachable_beyond_cm()]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = smf.gee("reached ~ age12 + C(distance)", groups="infant_id", data=df,
                        family=sm.families.Binomial(), cov_struct=sm.cov_struct.Exchangeable())
            for key, kw in (("robust, normal", {}), ("bias-reduced, t(14)", {"cov_type": "bias_reduced"})):
                try:
                    r = m.fit(**kw)
                    z = r.params["age12"] / r.bse["age12"]
                    p = 2 * (stats.norm.sf(abs(z)) if key.startswith("robust") else stats.t.sf(abs(z), 16 - 2))
                    rej[key] += p < 0.05
                except Exception:  # noqa: BLE001 - a failed fit does not reject
                    pass
    return {k: v / n_sims for k, v in rej.items()}


if __name__ == "__main__":
    if "--oc" in sys.argv:  # verdict operating characteristics instead: --oc N_SIMS
        n_oc = int(sys.argv[sys.argv.index("--oc") + 1])
        for r in operating_characteristics(np.random.default_rng(2026), n_oc):
            print(f"oc {r['claim']} {r['design']} ({r['infants']}) {r['truth']} : replicated {r['replicated']:.3f}, "
                  f"not replicated {r['not replicated']:.3f}, inconclusive {r['inconclusive']:.3f} (n {n_oc})")
        sys.exit(0)
    pattern = "--pattern-path" in sys.argv
    if pattern:  # the large-study path at any size: relabellings and null tables by pattern
        from replication.infants import patterns

        patterns.PATTERN_ABOVE = 0
        args = sys.argv[sys.argv.index("--pattern-path") + 1:]
        n, n_infants = int(args[0]) if args else 2000, int(args[1]) if len(args) > 1 else None
    else:
        n, n_infants = (int(sys.argv[1]) if len(sys.argv) > 1 else 2000), None
    t0 = time.perf_counter()
    rows = size_table(np.random.default_rng(2024), n, n_override=n_infants)
    bad = 0
    for r in rows:
        flag = "" if r["holds"] else "  EXCEEDS alpha + 2 MC SE"
        bad += not r["holds"]
        print(f"size {r['claim']} {r['null']} : {r['size']:.4f} (MC SE {r['mc_se']:.4f}){flag}")
    print(f"# {len(rows)} nulls x {n} data sets in {time.perf_counter() - t0:.0f} s; "
          f"{bad} exceed alpha + 2 MC SE" + (f" (pattern path, {n_infants or 'design'} infants a group)" if pattern else ""))
    if pattern:
        sys.exit(1 if bad else 0)
    for r in interval_coverage(np.random.default_rng(2025), min(n, 1000)):
        print(f"coverage {r['claim']} {r['point']} {r['estimand']} : {r['coverage']:.3f} "
              f"(MC SE {r['mc_se']:.3f}, mean width {r['mean width']:.1f})")
    for k, v in gee_sizes(np.random.default_rng(7), min(n, 400)).items():
        print(f"secondary GEE (age, 8 vs 8) {k} : {v:.4f} (MC SE {np.sqrt(v * (1 - v) / min(n, 400)):.4f})")
    sys.exit(1 if bad else 0)
