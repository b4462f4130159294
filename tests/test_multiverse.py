"""The multiverse: a declaration that reads no verdict, a uniform seeded sampler, the drop rule,
every branch of the summary, and a reading inside the multiverse equal to that reading run alone."""
import json
import math

import numpy as np
import pytest

from replication.study import multiverse as mv
from replication.core.config import ReplicationConfig, open_choices
from replication.study.experiments import RunSpec, load_or_run

SPEC = RunSpec(seeds=(0, 1, 2), body="analytic", fast_training=True)


# --- the declaration ---------------------------------------------------------------------------
def test_the_declaration_comes_from_the_config_metadata_and_reads_no_verdict(monkeypatch):
    from replication.study import readings, scorecard

    def boom(*_a, **_k):
        raise AssertionError("the declaration read a result or a verdict")

    for mod, name in ((scorecard, "verdicts"), (scorecard, "robot_rows"), (readings, "run_many")):
        monkeypatch.setattr(mod, name, boom)
    d = mv.declaration()
    declared = {c["field"]: c for c in open_choices() if len(c["plausible"]) > 1}
    assert [c["field"] for c in d["choices"]] == list(declared)
    for c in d["choices"]:
        assert [v["value"] for v in c["values"]] == list(declared[c["field"]]["plausible"])
        assert c["default"] in c["retained"]
        for v in c["values"]:
            assert v["class"] in ("equivalent", "uncertain", "not equivalent") and v["reason"]
    assert mv.declaration_hash(d) == mv.declaration_hash(mv.declaration())


def test_the_not_equivalent_values_are_the_erratum_readings_with_their_reasons():
    e = {(x["field"], x["value"]): x["reason"] for x in mv.errata(mv.declaration())}
    assert set(e) == {("reach.reward_reading", "as_printed"), ("walk.reward_reading", "as_printed"),
                      ("walk.reward_reading", "as_described"), ("protocol.noise_mechanism", "none")}
    assert "erratum" in e[("reach.reward_reading", "as_printed")]
    fields = mv.sampled_fields(mv.declaration())
    assert "reach.reward_reading" not in fields and "walk.reward_reading" not in fields  # one value left
    assert "protocol.noise_mechanism" in fields


def test_a_default_declared_not_equivalent_is_refused(monkeypatch):
    from replication.core import config

    real = config.open_choices

    def patched():
        out = real()
        for c in out:
            if c["field"] == "protocol.noise_mechanism":
                c["excluded"] = {**c["excluded"], "coin": "x"}
        return out

    from replication.core import declaration

    monkeypatch.setattr(declaration, "open_choices", patched)
    with pytest.raises(config.ConfigError, match="protocol.noise_mechanism: the default 'coin'"):
        mv.declaration()


# --- the sampler ---------------------------------------------------------------------------------
def test_the_sampler_is_seeded_and_a_larger_sample_extends_a_smaller_one():
    d = mv.declaration()
    a, b = mv.sample(d, 50, seed=7), mv.sample(d, 120, seed=7)
    assert a == b[:50] and a == mv.sample(d, 50, seed=7) and a != mv.sample(d, 50, seed=8)
    for r in a:
        assert set(r) == set(mv.sampled_fields(d))
        for c in d["choices"]:
            if c["field"] in r:
                assert r[c["field"]] in c["retained"]


def test_the_samplers_value_counts_pass_a_chi_square_test_of_uniformity():
    d = mv.declaration()
    u = mv.uniformity(d, mv.sample(d, 3000))
    alpha = 0.01 / len(u)  # Bonferroni over the choices
    assert min(x["p"] for x in u.values()) > alpha, u
    skewed = [dict(r, **{"body.step_length_cm": 4.0}) for r in mv.sample(d, 300)]
    assert mv.uniformity(d, skewed)["body.step_length_cm"]["p"] < 1e-10  # the test can fail


@pytest.mark.parametrize("n", [0, -1, 2.5, True])
def test_the_sampler_refuses_a_bad_size(n):
    with pytest.raises(ValueError, match="readings ="):
        mv.sample(mv.declaration(), n)


def test_a_multiverse_whose_every_reading_is_dropped_says_so_before_any_run(monkeypatch):
    import sys

    from replication.core.config import ConfigError

    run_mod = sys.modules["replication.study.multiverse.run"]  # the module (the package exports its run())

    monkeypatch.setattr(run_mod, "sample", lambda d, n, s: [{"protocol.threshold_fraction": 2.0}] * n)
    with pytest.raises(ConfigError, match="every one of the 3 sampled readings was dropped"):
        mv.run(ReplicationConfig(), SPEC, n_readings=3, n_seeds=2)


def test_a_reading_the_config_rejects_is_dropped_and_counted():
    cfgs, dropped = mv.configs(ReplicationConfig(), [{"reach.hidden_units": 5},
                                                     {"protocol.threshold_fraction": 2.0}])
    assert cfgs[0] is not None and cfgs[1] is None
    assert dropped == [{"reading": 1, "reason": dropped[0]["reason"]}]
    assert "protocol.threshold_fraction" in dropped[0]["reason"]


# --- the summary: each branch ------------------------------------------------------------------
DECL = {"choices": [
    {"field": "a.x", "default": 1, "values": [], "retained": [1, 2]},
    {"field": "b.y", "default": "p", "values": [], "retained": ["p", "q", "r"]}], "drop_rule": ""}


def _table(n=300, seed=0, rule=None):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        ch = {"a.x": [1, 2][rng.integers(2)], "b.y": ["p", "q", "r"][rng.integers(3)]}
        v = rule(ch, rng) if rule else {c: "replicated" for c in mv.CLAIMS}
        out.append({"reading": i, "choices": ch, "verdicts": v, "values": {}})
    return out


def _record(summary: dict, table: list[dict]) -> dict:
    """``summary`` with the rest of what ``multiverse.run`` writes (the readers take the whole record)."""
    primary = {c: "replicated" for c in mv.CLAIMS}
    return {**summary, "sampler_seed": 1, "readings_requested": len(table), "dropped": [], "seeds": [0],
            "seeds_per_reading": 1, "fast_training": True, "defaults_reading": {"verdicts": primary, "values": {}},
            "errata": [], "table": table}


def _by_a(ch, rng):  # a.x decides "border" (85 % vs 15 %); b.y nothing
    p = 0.85 if ch["a.x"] == 1 else 0.15
    v = {c: "not replicated" for c in mv.CLAIMS}
    v["border"] = "replicated" if rng.random() < p else "partially"
    return v


def test_shares_and_wilson_intervals():
    t = _table(rule=_by_a)
    s = mv.shares(t, "border")
    by = s["by_verdict"]
    assert s["readings"] == 300 and set(by) == {"replicated", "partially", "not replicated"}
    assert by["replicated"]["share"] + by["partially"]["share"] == 1.0 and by["not replicated"]["count"] == 0
    lo, hi = by["replicated"]["ci95"]
    assert lo < by["replicated"]["share"] < hi
    assert mv.wilson(0, 10)[0] == 0.0 and mv.wilson(10, 10)[1] == 1.0 and mv.wilson(0, 0) == [None, None]
    assert mv.wilson(5, 10) == pytest.approx([0.2366, 0.7634], abs=1e-4)  # the textbook value


def test_the_logistic_model_finds_the_deciding_choice_and_not_the_other():
    t = _table(rule=_by_a)
    m = mv.logistic(DECL, t, "border")
    assert m["status"] == "estimated" and [c["choice"] for c in m["choices"]] == ["a.x", "b.y"]
    a, b = m["choices"]
    assert a["p"] < 1e-10 and b["p"] > 0.01 and a["df"] == 1 and b["df"] == 2
    (odds,) = a["values"]
    assert odds["value"] == 2 and odds["odds_ratio_ci95"][1] < 0.2  # value 2 lowers the odds
    d = mv.decided_by(DECL, t, "border", m)
    assert [x["choice"] for x in d] == ["a.x", "a.x"]
    assert d[0]["replicated_share"] > 0.75 > 0.25 > d[1]["replicated_share"]


def test_the_logistic_model_says_when_it_cannot_be_estimated():
    same = _table()  # every reading replicates: nothing to model
    assert mv.logistic(DECL, same, "border")["status"].startswith("not estimable")
    assert mv.decided_by(DECL, same, "border", mv.logistic(DECL, same, "border")) == []

    def separated(ch, rng):  # value r of b.y never replicates: its odds ratio is not shown
        v = {c: "not replicated" for c in mv.CLAIMS}
        v["border"] = "not replicated" if ch["b.y"] == "r" else ("replicated" if rng.random() < 0.5 else "partially")
        return v

    few = _table(n=12, rule=_by_a)  # 12 readings for 4 parameters: too few to fit, said so
    assert mv.logistic(DECL, few, "border")["status"].startswith("not estimable: 12 readings for 4 parameters")
    m = mv.logistic(DECL, _table(rule=separated), "border")
    assert "separate" in m["status"]
    r = next(v for c in m["choices"] if c["choice"] == "b.y" for v in c["values"] if v["value"] == "r")
    assert r["separated"] and r["odds_ratio_ci95"] is None


def test_the_paper_world_counts_readings_replicating_every_claim_and_their_enrichment():
    def world(ch, rng):
        ok = ch["a.x"] == 1 and ch["b.y"] == "q"
        return {c: "replicated" if ok or c != "border" else "partially" for c in mv.CLAIMS}

    t = _table(rule=world)
    pw = mv.paper_world(DECL, t)
    n = sum(r["choices"]["a.x"] == 1 and r["choices"]["b.y"] == "q" for r in t)
    assert pw["readings"] == n and pw["share"] == n / 300
    assert pw["at_least"][str(len(mv.CLAIMS))] == n and pw["at_least"]["1"] == 300
    top = {(e["choice"], e["value"]) for e in pw["enrichment"][:2]}
    assert top == {("a.x", 1), ("b.y", "q")}
    none = mv.paper_world(DECL, _table(rule=_by_a))
    assert none["readings"] == 0 and none["enrichment"] == []


def test_stability_compares_the_first_half_with_the_whole_and_can_fail():
    assert mv.stability(_table(rule=_by_a))["all_within"]
    drift = _table(rule=_by_a)
    for r in drift[:150]:
        r["verdicts"]["border"] = "replicated"
    for r in drift[150:]:
        r["verdicts"]["border"] = "partially"
    assert not mv.stability(drift)["all_within"]


def test_scorecard_entry_carries_the_shares_intervals_and_what_decides():
    t = _table(rule=_by_a)
    s = mv.summarise(DECL, t, primary={"border": "replicated"})
    s["seeds_per_reading"] = 3
    e = mv.scorecard_entry(s, "border")
    assert set(e) == {"shares", "ci95", "readings", "seeds_per_reading", "decided_by"}
    assert set(e["shares"]) == {"replicated", "partially", "not"} and e["shares"]["not"] == 0.0
    assert e["decided_by"][0]["choice"] == "a.x" and e["readings"] == 300
    assert mv.scorecard_entry(s, "exp1_infant_match") is None
    assert s["claims"]["border"]["primary_verdict"] == "replicated"


def test_the_opening_leads_with_the_multiverse_then_the_primary_reading_under_both_placements():
    from replication.publish.report.multiverse_tables import multiverse_sentence, opening

    decl = mv.declaration()
    table = _table(rule=_by_a)
    for r in table:  # choices of the real declaration, so that the labels are the book's
        r["choices"] = {"protocol.threshold_fraction": 0.25 if r["choices"]["a.x"] == 1 else 0.75}
    d = {"choices": [c for c in decl["choices"] if c["field"] == "protocol.threshold_fraction"], "drop_rule": ""}
    s = _record(mv.summarise(d, table), table)
    robot = [{"verdict": v} for v in ("replicated", "replicated", "partially", "not replicated", "untestable")]
    text = opening(robot, [{"verdict": "untestable"}] * 3, s,
                   {"anchor": "printed", "counts": {"replicated": 1, "partially": 3}})
    rep = s["claims"]["border"]["shares"]["by_verdict"]["replicated"]["share"]
    assert "over 300 readings drawn at random" in text and f"in {100 * rep:.0f} %" in text
    assert text.index("over 300") < text.index("primary reading")  # the multiverse first
    assert "2 replicated, 1 partially replicated and 1 not replicated" in text
    assert "at the paper's printed distances: 1 replicated and 3 partially replicated" in text
    assert "all of them at once in none" in text
    assert "hang on** threshold (share of reward scale)" in text  # what decides, in words
    assert "4 claims, most about infants, cannot be tested" in text
    assert "0 of the 300 readings replicate every claim" in multiverse_sentence(s)
    for c in s["claims"].values():  # no choice decides anything: said so
        c["decided_by"] = []
    assert "No single choice clearly decides" in opening(robot, [], s, {"anchor": "printed", "counts": {}})


# --- the whole thing, on the analytic body ------------------------------------------------------
@pytest.fixture(scope="module")
def small(tmp_path_factory):
    cache = tmp_path_factory.mktemp("mv-cache")
    out = mv.run(ReplicationConfig(), SPEC, n_readings=6, n_seeds=3, cache_dir=cache)
    return out, cache


def test_a_reading_inside_the_multiverse_equals_that_reading_run_alone(small, tmp_path):
    from replication.core.config import override
    from replication.study.scorecard import verdicts

    out, _cache = small
    json.dumps(out, allow_nan=False)  # the whole record is strict JSON
    assert len(out["table"]) == 6 and out["dropped"] == [] and out["seeds_per_reading"] == 3
    for r in out["table"][:2]:
        alone = load_or_run(override(ReplicationConfig(), **r["choices"]), mv.reading_spec(SPEC, 3),
                            cache_dir=tmp_path)  # another cache: computed afresh, alone
        assert {c: verdicts(alone)[c] for c in mv.CLAIMS} == r["verdicts"]
        assert mv.key_values(alone) == r["values"]


def test_the_multiverse_reports_its_declaration_sampler_and_errata(small):
    out, _cache = small
    assert out["schema"] == mv.SCHEMA and out["sampler_seed"] == mv.SAMPLER_SEED
    assert out["declaration_hash"] == mv.declaration_hash(mv.declaration())
    assert [r["choices"] for r in out["table"]] == mv.sample(mv.declaration(), 6)
    assert {(e["field"], e["value"]) for e in out["errata"]} == {(e["field"], e["value"])
                                                                   for e in mv.errata(mv.declaration())}
    assert set(out["defaults_reading"]["verdicts"]) == set(mv.CLAIMS)
    rows = mv.csv_rows(out)
    assert len(rows) == 6 and rows[0]["reading"] == 0 and "verdict: border" in rows[0]
    assert all(isinstance(v, (int, float, str)) for r in rows for v in r.values())


def test_a_rerun_reuses_every_finished_reading(small, monkeypatch):
    from replication.study import experiments

    out, cache = small

    def no_training(*_a, **_k):
        raise AssertionError("a finished reading was trained again")

    monkeypatch.setattr(experiments, "train_both_batch", no_training)
    import replication.study.readings as readings

    monkeypatch.setattr(readings, "train_both_batch", no_training)
    again = mv.run(ReplicationConfig(), SPEC, n_readings=6, n_seeds=3, cache_dir=cache)
    assert json.dumps(again, sort_keys=True) == json.dumps(out, sort_keys=True)


def test_the_readings_default_sizes_bound_the_monte_carlo_error():
    assert math.sqrt(0.25 / mv.READINGS) <= 0.025  # the worst case, a share of one half
    assert mv.SEEDS_PER_READING >= 10


# --- a killed run, and two runs at once (subprocesses: slow) ------------------------------------
def _cli(out, cache, readings=80):
    import os
    import subprocess
    import sys

    env = {**os.environ, "REPLICATION_CACHE": str(cache), "PYTHONHASHSEED": "0"}
    cmd = [sys.executable, "-m", "replication", "multiverse", "--body", "analytic", "--quick", "--seeds", "2",
           "--readings", str(readings), "--no-progress", "--out", str(out)]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _results_entries(cache):
    return list((cache / "results").glob("*.json")) if (cache / "results").is_dir() else []


def _intact(cache):
    """Every cache entry parses and its checksum matches (the cache's own lookup, no warning)."""
    import warnings

    from replication.core.cache import CacheWarning, _lookup, _MISSING

    n = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        for p in _results_entries(cache):
            entry = json.loads(p.read_text())
            assert _lookup(p, entry["kind"], entry["key_parts"]) is not _MISSING
            n += 1
    return n


@pytest.mark.slow
def test_a_multiverse_killed_midway_reuses_its_finished_readings_and_writes_the_same_files(tmp_path):
    import signal
    import time

    ref = _cli(tmp_path / "ref", tmp_path / "cache-ref")
    assert ref.wait(600) == 0, ref.stderr.read()
    cache = tmp_path / "cache"
    p = _cli(tmp_path / "out", cache)
    t0 = time.time()
    while len(_results_entries(cache)) < mv.CHUNK and p.poll() is None and time.time() - t0 < 600:
        time.sleep(0.05)
    assert p.poll() is None, "the run finished before it could be killed: give it more readings"
    p.send_signal(signal.SIGKILL)
    p.wait(60)
    done = len(_results_entries(cache))
    assert mv.CHUNK <= done < 80  # some readings were finished, not all
    assert not (tmp_path / "out" / "multiverse.json").exists()  # nothing half-written
    again = _cli(tmp_path / "out", cache)
    assert again.wait(600) == 0, again.stderr.read()
    for name in ("multiverse.json", "multiverse.csv"):
        assert (tmp_path / "out" / name).read_bytes() == (tmp_path / "ref" / name).read_bytes()
    assert _intact(cache) >= done


@pytest.mark.slow
def test_two_multiverses_sharing_one_cache_both_finish_with_identical_files(tmp_path):
    cache = tmp_path / "cache"
    a, b = _cli(tmp_path / "a", cache, 60), _cli(tmp_path / "b", cache, 60)
    assert a.wait(600) == 0, a.stderr.read()
    assert b.wait(600) == 0, b.stderr.read()
    for name in ("multiverse.json", "multiverse.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert _intact(cache) >= 60
