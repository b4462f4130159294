"""The one cache: keys hold everything a value depends on; corrupt or edited entries are
reported (naming the file) and recomputed, never used."""
import json

import numpy as np
import pytest

from replication.core import cache
from replication.core.config import ReplicationConfig, override
from replication.study.presentations import robot_presentations


def test_changing_the_tolerance_gives_a_fresh_answer_from_the_same_raw_measurements(cache_dir):
    cfg = override(ReplicationConfig(), **{"protocol.distances_cm": (22.5,), "protocol.trials_per_distance": 1,
                                           "robot.lateral_jitter_cm": 0.0})
    strict = override(cfg, **{"protocol.success_tolerance_cm": 0.1})
    a = robot_presentations(cfg, np.random.default_rng(1), cache_dir)
    b = robot_presentations(strict, np.random.default_rng(1), cache_dir)
    assert len(list((cache_dir / "presentations").glob("*.json"))) == 1  # raw measurement shared
    assert a["hand_error_cm"][0, 0] == b["hand_error_cm"][0, 0]
    err = a["hand_error_cm"][0, 0]
    assert a["success"][0, 0] == (err < 1.0) and b["success"][0, 0] == (err < 0.1)


@pytest.mark.parametrize("corrupt", ["[]", "null", '{"schema": "replication-cache/1"', "edit", "kind"])
def test_corrupt_entries_are_reported_and_recomputed(cache_dir, corrupt):
    calls = []

    def compute():
        calls.append(1)
        return {"x": [1.0, 2.0]}

    assert cache.cached_json("probe", ["k"], compute, cache_dir) == {"x": [1.0, 2.0]}
    (path,) = list((cache_dir / "probe").glob("*.json"))
    entry = json.loads(path.read_text())
    if corrupt == "edit":
        entry["value"]["x"][0] = 99.0  # a valid JSON with an edited value
        path.write_text(json.dumps(entry))
    elif corrupt == "kind":
        entry["kind"] = "other"
        path.write_text(json.dumps(entry))
    else:
        path.write_text(corrupt)
    with pytest.warns(cache.CacheWarning, match=str(path)):
        assert cache.cached_json("probe", ["k"], compute, cache_dir) == {"x": [1.0, 2.0]}
    assert len(calls) == 2
    assert cache.cached_json("probe", ["k"], compute, cache_dir) == {"x": [1.0, 2.0]} and len(calls) == 2


def test_keep_order_gives_a_hit_the_fresh_values_key_order(tmp_path):
    """A table's columns come from a dictionary's order: with ``keep_order`` a cache hit iterates
    as the fresh value does; without it, as the entry is written (sorted keys)."""
    value = {"zeta": {"b": 1, "a": 2}, "alpha": [{"y": 1, "x": 2}]}
    fresh = cache.cached_json("order-test", ["k"], lambda: value, tmp_path, keep_order=True)
    hit = cache.cached_json("order-test", ["k"], lambda: pytest.fail("recomputed"), tmp_path, keep_order=True)
    assert json.dumps(fresh) == json.dumps(hit) == json.dumps(value)
    cache.cached_json("order-test", ["sorted"], lambda: value, tmp_path)
    hit = cache.cached_json("order-test", ["sorted"], lambda: pytest.fail("recomputed"), tmp_path)
    assert hit == value and list(hit) == ["alpha", "zeta"]


def test_derived_values_follow_the_infant_data_and_the_libraries(tmp_path, monkeypatch):
    """A value derived from the runs or the infant data is keyed by every infant data file's bytes
    (a lab's file, an edit of it, the package's claims.json) and the libraries' versions; a value
    JSON cannot hold is returned uncached."""
    from replication.publish import context, outputs
    from replication.infants.data import ENV_VAR

    def inputs():
        return context.Context(cache_dir=tmp_path)._derived_inputs

    monkeypatch.delenv(ENV_VAR, raising=False)
    base = inputs()
    assert "claims.json" in base[0] and "numpy" in base[1]
    f = tmp_path / "lab.csv"
    f.write_text("a,b\n1,2\n")
    monkeypatch.setenv(ENV_VAR, str(f))
    one = inputs()
    f.write_text("a,b\n1,3\n")
    assert len({json.dumps(x, sort_keys=True) for x in (base, one, inputs())}) == 3
    monkeypatch.delenv(ENV_VAR)
    real = outputs.data_checksums()
    monkeypatch.setattr(outputs, "data_checksums", lambda: {**real, "claims.json": "edited"})
    assert inputs() != base

    ctx = context.Context(cache_dir=tmp_path)
    calls = []
    nan = ctx._derived("nan-test", lambda: calls.append(1) or {"x": float("nan")})
    assert nan["x"] != nan["x"] and ctx._derived("nan-test", lambda: calls.append(1) or {"x": 1.0}) == {"x": 1.0}
    assert len(calls) == 2  # not cached: computed each time


def test_a_cached_run_is_checked_by_the_check_its_owner_registered(cache_dir, monkeypatch):
    """``results`` entries are validated by :func:`replication.study.results.validate`, registered
    from the study layer (core names no module above it); a bad entry is recomputed, and reading a
    validated kind with no check registered is an error, never an unchecked read."""
    import warnings

    from replication.core import cache
    from replication.study import results

    assert cache.VALIDATORS["results"] is results.validate
    cache.cached_json("results", ["planted"], lambda: {"schema": "not a results file"}, cache_dir)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        again = cache.cached_json("results", ["planted"], lambda: {"recomputed": True}, cache_dir)
    assert again == {"recomputed": True}
    assert any("recomputing" in str(x.message) and "cache entry (results)" in str(x.message) for x in w)
    monkeypatch.setattr(cache, "VALIDATORS", {})
    monkeypatch.setattr(cache, "_VALIDATED", set())
    with pytest.raises(RuntimeError, match="before its check is registered"):
        cache.cached_json("results", ["planted"], lambda: {}, cache_dir)
    with pytest.raises(ValueError, match="VALIDATED_KINDS"):
        cache.register_validator("probe", lambda v, where: v)
