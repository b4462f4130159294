"""The Monte-Carlo tests of large studies by pattern (issue 26 item 4): the same distribution as
the infant-by-infant path (p-values within Monte-Carlo error on seeded examples; exactly the same
where a test is exact), bounded chunks, and the size guard that replaced the 2,000-infant refusal."""
import numpy as np
import pytest
from scipy import stats as sps

from replication.infants import calibrated as cal, calibrated_compare as cmp, claims_analysis as ca
from replication.infants import inference, operating, patterns


@pytest.fixture
def pattern_path(monkeypatch):
    """Every test draws by pattern, whatever its number of infants."""
    monkeypatch.setattr(patterns, "PATTERN_ABOVE", 0)


def _mc_close(p1, p2, r1, r2, z=4.0):
    """Two Monte-Carlo p-values of the same test agree within ``z`` standard errors."""
    p = max(0.5 * (p1 + p2), 1 / min(r1, r2))
    return abs(p1 - p2) <= z * np.sqrt(p * (1 - p) * (1 / r1 + 1 / r2)) + 1e-12


def test_pattern_pmf_is_a_distribution_with_the_population_mean_of_the_null():
    for m, mean, s in ((9, 0.3, 2.0), (3, 0.05, 0.5), (6, 0.9, 0.0)):
        mu = cal.location(mean, s)
        pmf = patterns.pattern_pmf((m,), (mu,), s)
        assert pmf.shape == (m + 1,) and pmf.sum() == pytest.approx(1) and (pmf >= 0).all()
        assert pmf @ np.arange(m + 1) / m == pytest.approx(mean, abs=1e-9)
    joint = patterns.pattern_pmf((3, 6), (cal.location(0.4, 1.0), cal.location(0.2, 1.0)), 1.0)
    assert joint.shape == (4, 7) and joint.sum() == pytest.approx(1)
    assert joint.sum(1) @ np.arange(4) / 3 == pytest.approx(0.4, abs=1e-9)
    assert joint.sum(0) @ np.arange(7) / 6 == pytest.approx(0.2, abs=1e-9)


@pytest.mark.parametrize("seed,sa,sb", [(1, 0.5, 0.5), (2, 2.0, 0.5), (3, 1.0, 1.0)])
def test_relabellings_by_pattern_agree_with_shuffles(seed, sa, sb):
    """Seeded examples, 30 vs 60 infants (some with an effect): the pattern draws and the shuffles
    give the same permutation p within Monte-Carlo error."""
    rng = np.random.default_rng(seed)
    a = operating.simulate_group(rng, 1, 30, {"far": 0.3, "sigma": sa})
    b = operating.simulate_group(rng, 1, 60, {"far": 0.3 + 0.05 * seed, "sigma": sb})
    ra, rb = ca.rate(a["far_k"][0], a["far_m"][0]), ca.rate(b["far_k"][0], b["far_m"][0])
    R = 20_000
    shuffled = inference.studentized_permutation_test(ra, rb, np.random.default_rng(7), n_resamples=R)
    obs = float(cal.welch(ra, rb))
    by_pattern = patterns.permutation_p(ra, rb, obs, np.random.default_rng(8), R, "two-sided")
    assert "Monte-Carlo" in shuffled["method"]
    assert _mc_close(shuffled["p"], by_pattern, R, R), (shuffled["p"], by_pattern)


def test_forcing_the_pattern_path_leaves_an_exact_test_exact(pattern_path):
    a, b = np.array([0.0, 10, 20, 5]), np.array([30.0, 40, 25])
    r = inference.studentized_permutation_test(a, b, np.random.default_rng(0))
    assert "exact" in r["method"]
    import itertools
    x = np.r_[a, b]
    ts = [float(cal.welch(np.delete(x, list(c)), x[list(c)])) for c in itertools.combinations(range(7), 3)]
    obs = float(cal.welch(a, b))
    assert r["p"] == pytest.approx(np.mean(np.abs(ts) >= abs(obs) - 1e-9))


def test_a_large_group_test_relabels_by_pattern_with_memory_bounded_chunks(monkeypatch):
    """3,000 infants: the pattern path (the infant path would hold 20,000 x 3,000 labels); chunks
    of a few relabellings give the very same p (the draws are sequential)."""
    rng = np.random.default_rng(11)
    a = operating.simulate_group(rng, 1, 1000, {"far": 0.3, "sigma": 1.0})
    b = operating.simulate_group(rng, 1, 2000, {"far": 0.3, "sigma": 1.0})
    ra, rb = ca.rate(a["far_k"], a["far_m"]), ca.rate(b["far_k"], b["far_m"])
    r = inference.studentized_permutation_test(ra, rb, np.random.default_rng(3), n_resamples=2000)
    assert "by pattern" in r["method"] and 0 < r["p"][0] <= 1
    monkeypatch.setattr(patterns, "CHUNK_CELLS", 25)
    r2 = inference.studentized_permutation_test(ra, rb, np.random.default_rng(3), n_resamples=2000)
    assert r2["p"][0] == r["p"][0]


def _tables_both_ways(monkeypatch, build):
    infant = build(np.random.default_rng(21))
    monkeypatch.setattr(patterns, "PATTERN_ABOVE", 0)
    pattern = build(np.random.default_rng(22))
    monkeypatch.setattr(patterns, "PATTERN_ABOVE", 10**9)
    return infant, pattern


@pytest.mark.parametrize("which", ["mean", "change", "group"])
def test_null_tables_by_pattern_have_the_infant_simulations_distribution(monkeypatch, which):
    """Every grid point's null table (mixed designs: some infants with fewer trials) drawn both
    ways: the same distribution (two-sample Kolmogorov-Smirnov, Bonferroni over the grid)."""
    m = np.r_[np.full(14, 9), np.full(6, 6)]
    m1, m2 = np.r_[np.full(14, 3), np.full(6, 2)], np.r_[np.full(14, 6), np.full(6, 4)]
    build = {"mean": lambda rng: cal.mean_tables(m, 25.0, rng, n_sims=4000),
             "change": lambda rng: cmp.change_tables(m1, m2, 0.0, rng, n_sims=4000),
             "group": lambda rng: cmp.group_tables(m[:8], m, 0.0, rng, n_sims=4000, two_sided=True)}[which]
    infant, pattern = _tables_both_ways(monkeypatch, build)
    assert [g["mus"] for g in infant["grid"]] == [g["mus"] for g in pattern["grid"]]
    k = len(infant["tables"])
    for ti, tp in zip(infant["tables"], pattern["tables"]):
        fi, fp = np.isfinite(ti), np.isfinite(tp)
        assert abs(fi.mean() - fp.mean()) < 0.05  # zero-spread samples (infinite statistics) alike
        if fi.sum() > 100 and fp.sum() > 100:
            # rounded: the two paths compute an atom (e.g. -1) within 1e-12 of each other
            assert sps.ks_2samp(np.round(ti[fi], 8), np.round(tp[fp], 8)).pvalue > 0.001 / k


@pytest.mark.slow  # seconds: outside the fast loop, still in CI
def test_calibrated_p_values_agree_between_the_paths(monkeypatch):
    """Seeded data sets: the calibrated mean, change and group tests give the same p either way
    within Monte-Carlo error (the table's own SE, both tables)."""
    rng = np.random.default_rng(5)
    g = operating.simulate_group(rng, 6, 40, {"far": 0.3, "sigma": 1.0, "first": 0.35, "later": 0.25})
    h = operating.simulate_group(rng, 6, 30, {"far": 0.3, "sigma": 2.0})
    runs = []
    for above in (10**9, 0):
        monkeypatch.setattr(patterns, "PATTERN_ABOVE", above)
        r = np.random.default_rng(31 + above)
        runs.append((cal.mean_test(g["far_k"], g["far_m"][0], 28.0, "less", r, n_sims=20_000)["p"],
                     cmp.decline_test(g["first_k"], g["first_m"][0], g["later_k"], g["later_m"][0], r,
                                      n_sims=6000)["p"],
                     cmp.groups_test(h["far_k"], h["far_m"][0], g["far_k"], g["far_m"][0], r, n_sims=4000)["p"]))
    for (pi, pp), B in zip(zip(runs[0], runs[1]), (20_000, 6000, 4000)):
        for x, y in zip(pi, pp):
            # a sup over grid points of MC p-values: allow 5 SE of one table
            assert _mc_close(x, y, B, B, z=5.0), (x, y)


def test_the_mean_interval_by_pattern_agrees(monkeypatch):
    k = np.array([2, 0, 3, 1, 1, 0, 4, 2] * 3)
    lo_hi = cal.mean_interval(k, np.full(24, 9), np.random.default_rng(1))
    monkeypatch.setattr(patterns, "PATTERN_ABOVE", 0)
    lo_hi_p = cal.mean_interval(k, np.full(24, 9), np.random.default_rng(1))
    assert np.abs(np.asarray(lo_hi) - np.asarray(lo_hi_p)).max() <= 2.0, (lo_hi, lo_hi_p)


@pytest.mark.slow  # seconds: outside the fast loop, still in CI
def test_every_claim_on_the_shipped_study_2_agrees_between_the_paths(monkeypatch):
    """The shipped Study 2 file analysed both ways: the same verdicts and estimates, p-values
    within Monte-Carlo error."""
    from replication.infants.data import load_study

    studies = {1: None, 2: load_study(2)}
    infant = {r["id"]: r for r in ca.analyse(studies)}
    monkeypatch.setattr(patterns, "PATTERN_ABOVE", 0)
    pattern = {r["id"]: r for r in ca.analyse(studies)}
    assert "by pattern" in pattern["s2_walkers_more"]["test"] or "exact" in pattern["s2_walkers_more"]["test"]
    for cid, r in infant.items():
        q = pattern[cid]
        assert q["verdict"] == r["verdict"] and q["estimate"] == r["estimate"], cid
        for key, p in (r["p_values"] or {}).items():
            assert abs(p - q["p_values"][key]) <= 0.02 + 0.2 * p, (cid, key, p, q["p_values"][key])


def test_the_size_guard_names_its_bounds(monkeypatch, tmp_path):
    """Above PATTERN_ABOVE infants a study with too many outcome patterns is refused before any test
    runs, naming the count and the bound; the infant bound is stated in memory terms."""
    from replication.infants.data import InfantDataError, load_study

    studies = {2: load_study(2)}
    monkeypatch.setattr(patterns, "PATTERN_ABOVE", 10)
    ca.check_design_size(studies)  # 24 infants, the protocol's trials: few patterns
    monkeypatch.setattr(patterns, "MAX_PATTERNS", 5)
    with pytest.raises(InfantDataError, match=r"24 infants .* outcome patterns; .* at most 5 "):
        ca.check_design_size(studies)
    monkeypatch.setattr(ca, "MAX_ANALYSED_INFANTS", 10)
    with pytest.raises(InfantDataError, match=r"24 infants; .* at most 10 infants .* GB"):
        ca.check_design_size(studies)


@pytest.mark.slow
@pytest.mark.parametrize("n_infants", [None, 300])
def test_the_pattern_path_holds_its_level_under_unequal_spread_floor_and_ceiling(pattern_path, n_infants):
    """The group claim's declared nulls (equal means with unequal infant SDs, at the floor and the
    ceiling; equivalence margins at the floor, ceiling and mid-range) on the pattern path, at the
    design's 8 vs 16 infants and at 300 a group: every size within alpha + 2 MC SE (seeded)."""
    rows = operating.size_table(np.random.default_rng(2024), 200, claims=["s2_walkers_more"], n_override=n_infants)
    assert rows and all(r["size"] <= 0.05 + 2 * r["mc_se"] for r in rows), rows


@pytest.mark.slow
def test_infants_analyse_runs_a_study_above_the_old_refusal_by_pattern(tmp_path):
    """`infants analyse --json` on a seeded 2,100-infant file (above the former 2,000-infant
    refusal; every group above PATTERN_ABOVE): exit 0, finite answers, the tests drawn by pattern."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
    from bench_infant_large import write_file

    f = tmp_path / "large.csv"
    assert write_file(f, 2_100) == 2_100 * 15
    r = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", "--json", str(f)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    rows = {c["id"]: c for c in out["claims"]}
    assert out["data"]["study2"]["infants"] == 2_100
    assert "drawn by pattern" in rows["s2_walkers_more"]["test"]
    for cid in ("s2_walkers_more", "s2_first_trial", "s2_nonwalkers_adjust"):
        assert rows[cid]["verdict"] in ("replicated", "not replicated", "inconclusive"), rows[cid]
        assert all(0 < p <= 1 for p in rows[cid]["p_values"].values()), rows[cid]
