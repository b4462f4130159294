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


def test_every_declared_null_holds_its_level_fast_subset():
    """The size benchmark's check on a seeded subset (the benchmark runs every null with 2,000)."""
    from replication.infants import operating

    rows = operating.size_table(np.random.default_rng(2024), 600,
                                claims=["s1_9m_aligned", "s1_12m_persistent", "s2_first_trial"])
    assert rows and all(r["size"] <= 0.05 + 2 * r["mc_se"] for r in rows), rows


def test_studentized_permutation_holds_where_the_raw_difference_does_not():
    """8 vs 16 infants, equal population means, infant SDs 2 (small group) and 0.5."""
    from replication.infants import calibrated_compare as cmp, operating

    rng = np.random.default_rng(5)
    a = operating.simulate_group(rng, 1500, 8, {"far": 0.3, "sigma": 2.0})
    b = operating.simulate_group(rng, 1500, 16, {"far": 0.3, "sigma": 0.5})
    ra, rb = ca.rate(a["far_k"], a["far_m"]), ca.rate(b["far_k"], b["far_m"])
    stud = inference.studentized_permutation_test(ra, rb, rng, n_resamples=1000)["p"]
    tab = cmp.group_tables(a["far_m"][0], b["far_m"][0], 0.0, rng, two_sided=True)
    calp = cmp.groups_test(a["far_k"], a["far_m"][0], b["far_k"], b["far_m"][0], rng, tables=tab)["p"]
    combined = np.mean(np.maximum(stud, calp) < 0.05)
    assert combined <= 0.05 + 2 * np.sqrt(0.05 * 0.95 / 1500), combined


def _p(groups, col="age_group"):
    """A per-infant table from (near reaches of 6, first of 3, later of 6) per infant and group."""
    rows = [(f"{g}-{j}", g, *c) for g, infants in groups.items() for j, c in enumerate(infants)]
    n = len(rows)
    p = {"infant_id": np.array([r[0] for r in rows]),
         "age_group": np.array([r[1] if col == "age_group" else "12m" for r in rows]),
         "walking_group": np.array([r[1] if col == "walking_group" else "unknown" for r in rows])}
    for kind, i, m in (("near", 2, 6), ("first", 3, 3), ("later", 4, 6)):
        p[f"{kind}_k"], p[f"{kind}_m"] = np.array([r[i] for r in rows]), np.full(n, m)
    p["far_k"], p["far_m"] = p["first_k"] + p["later_k"], p["first_m"] + p["later_m"]
    p.update(excluded=[], no_change=[], no_near=[])
    return p


NEVER = [(0, 0, 0)] * 8
ALWAYS = [(6, 3, 6)] * 8
HIGH = [(6, 3, 6), (6, 2, 4), (6, 3, 5), (6, 2, 5), (6, 3, 6), (6, 2, 4), (6, 3, 6), (6, 2, 5)]
LOW_FAR = [(6, 0, 0), (5, 0, 1), (6, 0, 0), (6, 1, 0), (5, 0, 0), (6, 0, 0), (6, 0, 1), (5, 0, 0)]
MIXED = [(3, 0, 6), (3, 3, 0), (2, 1, 3), (4, 3, 2), (3, 0, 5), (1, 2, 2), (5, 1, 4), (3, 2, 3)]
SPREAD_A = [(3, 0, 0), (3, 3, 6), (3, 0, 1), (3, 3, 5), (3, 1, 0), (3, 3, 6), (3, 0, 0), (3, 2, 6)]
SPREAD_B = [(3, 3, 6), (3, 0, 1), (3, 3, 6), (3, 1, 2), (3, 3, 6), (3, 0, 0), (3, 3, 6), (3, 2, 3)]
NEAR_BOUNDARY = [(4, 0, 2), (3, 1, 0), (5, 0, 4), (2, 2, 1), (4, 0, 0), (3, 1, 3), (5, 0, 1), (4, 2, 2)]
DECLINE = [(6, 3, 0), (6, 3, 1), (6, 2, 0), (6, 3, 1), (6, 3, 0), (6, 2, 0), (6, 3, 0), (6, 3, 1)]


def _verdict(cid, groups, col="age_group"):
    return ca.analyse_claim(cid, _p(groups, col), RNG())


@pytest.mark.parametrize("g9,g12,verdict", [
    (LOW_FAR, HIGH, ca.REPLICATED), (HIGH, LOW_FAR, ca.NOT), (HIGH * 2, HIGH * 2, ca.NOT),  # equivalent
    (SPREAD_A, SPREAD_B, ca.INCONCLUSIVE)])
def test_group_difference_rule(g9, g12, verdict):
    assert _verdict("s1_12m_more", {"9m": g9, "12m": g12})["verdict"] == verdict


@pytest.mark.parametrize("g9,verdict", [
    (LOW_FAR, ca.REPLICATED), (HIGH, ca.NOT),
    (NEVER, ca.NOT),  # never reaching is not "aligned": the near rate is far below 50 %
    (NEAR_BOUNDARY, ca.INCONCLUSIVE)])
def test_alignment_rule(g9, verdict):
    assert _verdict("s1_9m_aligned", {"9m": g9, "12m": HIGH})["verdict"] == verdict


@pytest.mark.parametrize("g12,verdict", [
    (HIGH * 2, ca.REPLICATED), (ALWAYS, ca.REPLICATED), (DECLINE, ca.NOT),
    (NEVER, ca.NOT),  # never reaching is not "persistently reaching", though nothing changes
    (MIXED, ca.INCONCLUSIVE)])
@pytest.mark.slow
def test_persistence_needs_reaching_and_equivalence_not_a_large_p(g12, verdict):
    r = _verdict("s1_12m_persistent", {"9m": HIGH, "12m": g12})
    assert r["verdict"] == verdict
    assert all(0 < v <= 1 for v in r["p_values"].values())  # never p = 0, even with zero spread


@pytest.mark.parametrize("infants,verdict", [
    (HIGH * 3, ca.REPLICATED), (LOW_FAR * 3, ca.NOT), (HIGH[:4] + LOW_FAR[:4], ca.INCONCLUSIVE)])
def test_most_infants_is_a_share_of_infants(infants, verdict):
    groups = {"non_walker": infants[:len(infants) // 3], "walker_with_help": infants[len(infants) // 3:]}
    assert _verdict("s2_first_trial", groups, "walking_group")["verdict"] == verdict


def test_a_few_eager_infants_do_not_make_most():
    """7 of 16 infants reach on every first presentation, 9 on one of three: the mean first-
    presentation rate is 62 % (above one half), but only 44 % of the infants reached on most."""
    infants = [(6, 3, 6)] * 7 + [(6, 1, 2)] * 9
    r = _verdict("s2_first_trial", {"non_walker": infants[:8], "walker_with_help": infants[8:]}, "walking_group")
    assert r["estimate"] == pytest.approx(100 * 7 / 16) and r["verdict"] == ca.INCONCLUSIVE


@pytest.mark.parametrize("nw,wk,verdict", [
    (DECLINE * 2, HIGH * 2, ca.REPLICATED), (HIGH * 2, HIGH * 2, ca.NOT),  # non-walkers do not change
    (DECLINE, NEVER * 2, ca.NOT),  # walkers who never reach did not "keep reaching"
    (MIXED, MIXED * 2, ca.INCONCLUSIVE)])
@pytest.mark.slow
def test_adjustment_rule(nw, wk, verdict):
    r = _verdict("s2_nonwalkers_adjust", {"non_walker": nw, "independent_walker": wk}, "walking_group")
    assert r["verdict"] == verdict


def test_untestable_rows_say_why_and_tiny_designs_report_the_smallest_p():
    r = _verdict("s1_12m_more", {"9m": HIGH[:1], "12m": HIGH})
    assert r["verdict"] == ca.UNTESTABLE and "at least 2" in r["reason"]
    r = _verdict("s2_first_trial", {"non_walker": HIGH[:2], "walker_with_help": HIGH[:2]}, "walking_group")
    assert r["smallest_p"]["share above 50 %"] == pytest.approx(1 / 16)
    assert any("smallest attainable p" in n for n in r["notes"])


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


@pytest.mark.slow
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
        assert {"id", "estimand", "test", "estimate", "ci95", "p", "verdict", "rule_outcome", "evidence"} <= set(c)
        study = ca.STUDY_OF[c["id"]]
        absent = (layout == "study1_only" and study == 2) or (layout == "study2_only" and study == 1)
        assert (c["rule_outcome"] == "untestable") == absent
        # copies of the reconstruction (their "Reconstructed" header kept): never a verdict
        assert c["verdict"] == ("untestable" if absent else ca.PIPELINE_CHECK) and c["evidence"] is False


def _lab_csv(tmp_path, name, study):
    """A file labelled as a lab's own: the reconstruction's rows without its "Reconstructed" header."""
    src = data.reconstructed_path(study).read_text().splitlines()
    p = tmp_path / name
    p.write_text("\n".join(line for line in src if not line.startswith("#")) + "\n")
    return p


@pytest.mark.slow
def test_only_a_labs_file_gets_verdicts_on_the_command_line(tmp_path):
    """The same rows give verdicts when the file is a lab's and a pipeline check when its header
    says reconstructed, in --json and in the text output."""
    lab = _analyse_cli(_lab_csv(tmp_path, "lab.csv", 2))
    rec = _analyse_cli(_csv(tmp_path, "rec.csv", 2))
    assert lab["data"]["study2"]["provenance"].startswith("User-supplied data")
    for a, b in zip(lab["claims"], rec["claims"]):
        if ca.STUDY_OF[a["id"]] != 2:
            continue
        assert a["evidence"] is True and a["verdict"] == a["rule_outcome"] in (*ca.VERDICTS, ca.UNTESTABLE)
        assert b["evidence"] is False and b["verdict"] == ca.PIPELINE_CHECK
        assert b["rule_outcome"] == a["rule_outcome"] and b["estimate"] == a["estimate"]
    text = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(tmp_path / "rec.csv")],
                          capture_output=True, text=True).stdout
    assert "pipeline check (rule gives:" in text and "not evidence" in text
    text = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(tmp_path / "lab.csv")],
                          capture_output=True, text=True).stdout
    assert "pipeline check" not in text


def _row(**kw):
    return {"id": "s1_12m_more", "estimate": 12.0, "ci95": [1.0, 2.0], "p": 0.01, "verdict": ca.REPLICATED,
            "rule": "r", "test": "t", **kw}


@pytest.mark.parametrize("provenance,verdict,evidence", [
    (data.RECONSTRUCTED_LABEL, ca.PIPELINE_CHECK, False),  # the reconstruction: a pipeline check
    ("User-supplied data: lab.csv", ca.REPLICATED, True),  # a lab's file: the rule's verdict
    (None, ca.REPLICATED, False)])  # no such study: nothing tested (its row is untestable anyway)
def test_label_verdict_gives_verdicts_only_on_a_labs_data(provenance, verdict, evidence):
    r = ca.label_verdict(_row(), provenance)
    assert (r["verdict"], r["evidence"], r["rule_outcome"]) == (verdict, evidence, ca.REPLICATED)


@pytest.mark.slow
def test_a_folder_file_with_the_other_study_is_refused(tmp_path):
    (tmp_path / "study1.csv").write_text(data.reconstructed_path(2).read_text())
    r = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "study != 1" in r.stderr


@pytest.mark.slow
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
@pytest.mark.slow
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
        assert out["claims"][0]["rule_outcome"] == "untestable"


def _double_coded(tmp_path):
    """Study 1 with a second coder (coder 2, every 7th far reach flipped), coder 2's rows first."""
    lines = data.reconstructed_path(1).read_text().splitlines()
    head = [ln for ln in lines if ln.startswith("#")] + [next(ln for ln in lines if ln.startswith("infant_id"))]
    body = [ln for ln in lines if not ln.startswith("#") and not ln.startswith("infant_id")]
    second = []
    for j, ln in enumerate(body):
        c = ln.split(",")
        if j % 7 == 0 and float(c[4]) > 42:
            c[6] = str(1 - int(c[6]))
        c[-1] = "2"
        second.append(",".join(c))
    p = tmp_path / "double.csv"
    p.write_text("\n".join(head + second + body) + "\n")
    return p


@pytest.mark.slow
def test_the_analysed_coder_is_chosen_explicitly_and_reported(tmp_path):
    p = _double_coded(tmp_path)
    default = _analyse_cli(p)
    assert default["data"]["study1"]["coder"] == "1" and default["data"]["study1"]["coders"] == ["2", "1"]
    rel = default["data"]["study1"]["reliability"]
    assert rel["n_double_coded"] == 240 and 0 < rel["kappa_reached"] < 1
    r = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(p), "--coder", "2", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and json.loads(r.stdout)["data"]["study1"]["coder"] == "2"
    text = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(p)],
                          capture_output=True, text=True).stdout
    assert "coder '1'" in text and "Cohen's kappa" in text and "reached" in text
    bad = subprocess.run([sys.executable, "-m", "replication", "infants", "analyse", str(p), "--coder", "9"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "coded no row" in bad.stderr and "['2', '1']" in bad.stderr


@pytest.mark.slow
def test_json_carries_n_every_p_and_reasons(tmp_path):
    out = _analyse_cli(_csv(tmp_path, "mine.csv", 2))
    for c in out["claims"]:
        if c["rule_outcome"] == "untestable":
            assert c["reason"]
        else:
            assert c["n"] and isinstance(c["p_values"], dict) and c["smallest_p"]
    adj = next(c for c in out["claims"] if c["id"] == "s2_nonwalkers_adjust")
    assert {"non-walkers decline", "walkers decline"} <= set(adj["p_values"])
    assert out["data"]["study2"]["infants"] == 24


@pytest.mark.slow
def test_an_unknown_walking_group_is_named_when_left_out(tmp_path):
    src = data.reconstructed_path(2).read_text().replace("s2-non_walker-01,2,12m,non_walker,",
                                                         "s2-non_walker-01,2,12m,unknown,")
    p = tmp_path / "unk.csv"
    p.write_text(src)
    out = _analyse_cli(p)
    row = next(c for c in out["claims"] if c["id"] == "s2_walkers_more")
    assert row["n"]["non-walkers"] == 7 and any("s2-non_walker-01" in e for e in row["exclusions"])


def test_study2_gee_uses_t_and_detects_separation():
    d = data.load_study(2)
    s2 = stats.study2(d)
    assert "t(" in s2["gee"].name and s2["walkers_vs_non_walkers"]["reference"].startswith("t(")
    far = d["distance_cm"] > ca.unreachable_beyond_cm()
    cols = dict(d.columns)
    nw = far & (d["walking_group"] == "non_walker")
    cols["reached"] = np.where(nw, 0, cols["reached"])
    cols["contact"] = np.where(nw, 0, cols["contact"])
    sep = stats.study2(data.InfantData(cols, d.provenance, d.path))
    assert sep["gee"].table is None and "separation" in " ".join(sep["gee"].notes)
    assert sep["walkers_vs_non_walkers"] is None and sep["adjustment"] is None


def test_calibrated_building_blocks():
    from scipy.special import expit

    from replication.infants import calibrated as cal

    z, w = np.polynomial.hermite_e.hermegauss(120)
    for mean, sd in ((0.25, 2.0), (0.05, 1.0), (0.9, 0.5)):
        mu = cal.location(mean, sd)
        assert float(w @ expit(mu + sd * z) / w.sum()) == pytest.approx(mean, abs=1e-9)
    t = cal.studentized(np.array([[10.0, 10, 10], [30, 30, 30], [20, 20, 20]]), 20.0)
    assert t.tolist() == [-np.inf, np.inf, 0.0]
    p, _ = cal.sup_p([-np.inf], [np.sort(np.r_[-np.inf, np.zeros(9)])], "less")
    assert p[0] == pytest.approx(2 / 11)  # ties count; never 0
    r = cal.mean_test(np.zeros(8), np.full(8, 9), 25.0, "less", RNG())
    assert 0 < r["smallest_p"] <= r["p"] < 0.05
    lo, hi = inference.clopper_pearson(np.array(0), 10)
    assert lo == 0 and hi == pytest.approx(100 * (1 - 0.025 ** 0.1))


@pytest.mark.slow
def test_walkers_who_decline_refute_the_adjustment_claim():
    r = _verdict("s2_nonwalkers_adjust", {"non_walker": DECLINE * 2, "independent_walker": DECLINE * 2},
                 "walking_group")
    assert r["verdict"] == ca.NOT and r["p_values"]["walkers decline"] < 0.05


def test_mean_interval_inverts_the_calibrated_test():
    from replication.infants import calibrated as cal

    k = np.array([0, 1, 0, 2, 1, 0, 0, 1])
    lo, hi = cal.mean_interval(k, np.full(8, 9), RNG())
    m = 100 * k.mean() / 9
    assert 0 <= lo < m < hi < 25
    # its upper end is where the calibrated one-sided test starts to reject at 2.5 %
    assert cal.mean_test(k, np.full(8, 9), hi + 1, "less", RNG())["p"] < 0.025 < \
        cal.mean_test(k, np.full(8, 9), hi - 1, "less", RNG())["p"]
