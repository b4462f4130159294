"""The infant claims' pre-declared tests: exactness, size, every verdict branch, separation, and
the drop-in path a lab uses (`python -m replication infants analyse`)."""
import itertools
import json
import subprocess
import sys

import numpy as np
import pytest

from replication.infants import claims_analysis as ca
from replication.infants import data, inference, stats

RNG = lambda: np.random.default_rng(0)  # noqa: E731


def test_exact_permutation_p_matches_brute_force():
    a, b = np.array([0.0, 10, 20, 5]), np.array([30.0, 40, 25])
    x = np.r_[a, b]
    obs = b.mean() - a.mean()
    diffs = [x[list(c)].mean() - np.delete(x, list(c)).mean() for c in itertools.combinations(range(7), 3)]
    brute = np.mean(np.abs(diffs) >= abs(obs) - 1e-12)
    assert inference.permutation_test(a, b, RNG())["p"] == pytest.approx(brute)


def test_sign_flip_is_exact_and_one_sided():
    x = np.array([1.0, 2, 3, 4])
    r = inference.sign_flip_test(x, 0.0, RNG(), alternative="greater")
    assert r["p"] == pytest.approx(1 / 16) and "exact" in r["method"]


@pytest.mark.parametrize("x,delta,equivalent", [
    ([1, -1, 2, -2, 0, 1, -1, 0], 20, True), ([30, 25, 35, 28, 31, 27, 33, 29], 20, False),
    ([0, 0, 0, 0], 20, True), ([25, 25, 25], 20, False),  # zero spread: inside / outside the bounds
])
def test_tost(x, delta, equivalent):
    assert (inference.tost(np.array(x, float), delta)["p"] < 0.05) == equivalent


def test_primary_tests_hold_their_size_with_8_infants_a_group():
    """1,000 data sets with no effect (8 vs 8 / 8 vs 16, 3 far distances x 3 trials)."""
    rates = ca.null_rejection_rates(np.random.default_rng(2024), n_sims=1000)
    assert set(rates) and all(v <= 0.06 for v in rates.values()), rates


def _pers(far9=None, far12=None, change12=None):
    n = 8
    return {"age_group": np.array(["9m"] * n + ["12m"] * n), "walking_group": np.array(["unknown"] * 2 * n),
            "far": np.r_[far9 if far9 is not None else [5.0] * n, far12 if far12 is not None else [80.0] * n],
            "change": np.r_[[0.0] * n, change12 if change12 is not None else [0.0] * n],
            "first": np.full(2 * n, 50.0)}


@pytest.mark.parametrize("far9,far12,verdict", [
    ([0, 10, 5, 0, 10, 5, 0, 10], [80, 90, 70, 85, 95, 75, 80, 90], ca.REPLICATED),
    ([80, 90, 70, 85, 95, 75, 80, 90], [0, 10, 5, 0, 10, 5, 0, 10], ca.NOT),          # reversed
    ([50, 52, 48, 50, 51, 49, 50, 50], [50, 51, 49, 50, 52, 48, 50, 50], ca.NOT),     # equivalent
    ([0, 100, 0, 100, 20, 80, 40, 60], [10, 100, 0, 90, 40, 90, 30, 70], ca.INCONCLUSIVE),
])
def test_group_difference_rule(far9, far12, verdict):
    r = ca.s1_12m_more(_pers(np.array(far9, float), np.array(far12, float)), RNG())
    assert r["verdict"] == verdict


@pytest.mark.parametrize("change,verdict", [
    ([0, 5, -5, 2, -2, 0, 3, -3], ca.REPLICATED), ([-60, -50, -70, -40, -55, -65, -45, -60], ca.NOT),
    ([-30, 20, -40, 30, -50, 10, 0, -20], ca.INCONCLUSIVE),
])
def test_null_claim_needs_equivalence_not_a_large_p(change, verdict):
    assert ca.s1_12m_persistent(_pers(change12=np.array(change, float)), RNG())["verdict"] == verdict


@pytest.mark.parametrize("far9,verdict", [([0] * 8, ca.REPLICATED), ([80] * 8, ca.NOT),
                                          ([0, 50, 10, 40, 20, 60, 5, 30], ca.INCONCLUSIVE)])
def test_alignment_rule(far9, verdict):
    assert ca.s1_9m_aligned(_pers(far9=np.array(far9, float)), RNG())["verdict"] == verdict


def _csv(tmp_path, name, study):
    src = data.reconstructed_path(study).read_text()
    p = tmp_path / name
    p.write_text(src)
    return p


def _analyse_cli(path):
    r = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(path), "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.mark.parametrize("layout", ["study1_only", "study2_only", "folder"])
def test_infants_analyse_names_every_effect_claim(tmp_path, layout):
    if layout == "study1_only":
        path = _csv(tmp_path, "mine.csv", 1)
    elif layout == "study2_only":
        path = _csv(tmp_path, "mine.csv", 2)
    else:
        _csv(tmp_path, "study1.csv", 1)
        _csv(tmp_path, "study2.csv", 2)
        path = tmp_path
    out = _analyse_cli(path)
    ids = [c["id"] for c in out["claims"]]
    assert ids == ca.effect_claim_ids()
    for c in out["claims"]:
        assert {"id", "estimand", "test", "estimate", "ci95", "p", "verdict"} <= set(c)
        study = ca.STUDY_OF[c["id"]]
        absent = (layout == "study1_only" and study == 2) or (layout == "study2_only" and study == 1)
        assert (c["verdict"] == "untestable") == absent


def test_a_folder_file_with_the_other_study_is_refused(tmp_path):
    (tmp_path / "study1.csv").write_text(data.reconstructed_path(2).read_text())
    r = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "study != 1" in r.stderr


def test_separated_data_get_a_labelled_finite_answer(tmp_path):
    d = data.load_study(1)
    far = (d["distance_cm"] > ca.unreachable_beyond_cm()) & (d["age_group"] == "9m")
    cols = dict(d.columns)
    cols["reached"] = np.where(far, 0, cols["reached"])
    cols["contact"] = np.where(far, 0, cols["contact"])
    sep = data.InfantData(cols, d.provenance, d.path)
    s1 = stats.study1(sep)
    assert s1["mixed"].table is None and "separation" in " ".join(s1["mixed"].notes)
    row = ca.analyse({1: sep, 2: None})[0]
    assert row["id"] == "s1_12m_more" and np.isfinite(row["estimate"]) and 0 < row["p"] <= 1


def _edge_file(tmp_path, name, keep):
    src = data.reconstructed_path(1).read_text().splitlines()
    p = tmp_path / name
    p.write_text("\n".join(line for line in src if keep(line)) + "\n")
    return p


@pytest.mark.parametrize("name,keep", [
    ("no_far.csv", lambda l: not (l.startswith("s1-9m-01,") and l.split(",")[4] in ("47", "60", "70"))),
    ("no_later.csv", lambda l: not (l.startswith("s1-12m-01,") and l.split(",")[5] in ("1", "2"))),
    ("only_12m.csv", lambda l: not l.startswith("s1-9m-")),
])
def test_analyse_json_exits_0_and_names_every_exclusion(tmp_path, name, keep):
    """An infant with no far trials (or no later presentations) is a reported exclusion, never a
    NaN, and `--json` exits 0 on every file the loader accepts."""
    out = _analyse_cli(_edge_file(tmp_path, name, keep))
    text = json.dumps(out)
    assert "NaN" not in text and "Infinity" not in text
    for c in out["claims"]:
        for v in (c["estimate"], c["p"]):
            assert v is None or isinstance(v, (dict, float, int))
    if name == "no_far.csv":
        assert any("s1-9m-01: no trials at the unreachable" in e for e in out["claims"][0]["exclusions"])
    if name == "no_later.csv":
        pers = next(c for c in out["claims"] if c["id"] == "s1_12m_persistent")
        assert any("s1-12m-01" in e for e in pers["exclusions"])
    if name == "only_12m.csv":
        assert out["claims"][0]["verdict"] == "untestable"
