"""Many readings at once: batched runs equal single runs, a dask cluster equals the process, the
distance anchor."""
import json

import pytest

from replication.core.cache import cached_json, cached_json_many
from replication.core.config import ConfigError, ReplicationConfig, override
from replication.study.experiments import RunSpec, run
from replication.study.readings import run_many

SPEC = RunSpec(seeds=(0, 1, 2), body="analytic", fast_training=True)
READINGS = [{"protocol.distance_anchor": "border"}, {"protocol.distance_anchor": "printed"}, {"reach.hidden_units": 5},
            {"training.exp2_restart_reach_schedule": False}]


def _cfgs():
    return [override(ReplicationConfig(), **r) for r in READINGS]


def _same(a, b) -> bool:
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_a_reading_run_with_others_equals_the_reading_run_alone(tmp_path):
    together = run_many(_cfgs(), SPEC, cache_dir=tmp_path / "many")
    for i, cfg in enumerate(_cfgs()):
        alone = json.loads(json.dumps(run(cfg, SPEC, cache_dir=tmp_path / f"one{i}")))
        assert _same(together[i], alone), READINGS[i]


def test_run_many_reads_and_writes_the_same_cache_entries_as_one_run(tmp_path):
    calls = []
    first = cached_json("k", ["a"], lambda: calls.append("a") or {"v": 1}, tmp_path)
    out = cached_json_many("k", [["a"], ["b"]], lambda idx: calls.append(idx) or [{"v": 2}], tmp_path)
    assert out == [first, {"v": 2}] and calls == ["a", [1]]
    assert cached_json("k", ["b"], lambda: pytest.fail("recomputed"), tmp_path) == {"v": 2}


def test_readings_split_over_processes_give_the_results_of_one_process(tmp_path, monkeypatch):
    """``run_many`` splits the readings into work units over the machine's processes; the
    results are one process's, byte for byte."""
    from replication.study import readings

    one = run_many(_cfgs(), SPEC, cache_dir=tmp_path / "one", workers=1)
    units = []
    real = readings._work_units
    monkeypatch.setattr(readings, "_work_units", lambda *a: units.extend(real(*a)) or units)
    two = run_many(_cfgs(), SPEC, cache_dir=tmp_path / "two", workers=2)
    assert len(units) >= 2  # the split happened
    assert all(_same(a, b) for a, b in zip(one, two))
    # the cached entries are the same files
    names = sorted(f.name for f in (tmp_path / "one" / "results").glob("*.json"))
    assert names and names == sorted(f.name for f in (tmp_path / "two" / "results").glob("*.json"))
    for n in names:
        assert (tmp_path / "one" / "results" / n).read_bytes() == (tmp_path / "two" / "results" / n).read_bytes()


@pytest.mark.slow
def test_a_dask_cluster_gives_the_results_of_the_process(tmp_path):
    distributed = pytest.importorskip("distributed")
    here = run_many(_cfgs(), SPEC, cache_dir=tmp_path / "here")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                                  processes=True) as cluster, distributed.Client(cluster) as client:
        there = run_many(_cfgs(), SPEC, cache_dir=tmp_path / "there", scheduler=client)
    assert all(_same(a, b) for a, b in zip(here, there))


def test_the_border_anchor_adds_the_papers_offsets_to_the_measured_border():
    p = override(ReplicationConfig(), **{"protocol.distance_anchor": "border"}).protocol
    assert p.test_distances_cm(22.69) == (14.69, 16.69, 22.69, 24.69, 27.69)
    printed = override(ReplicationConfig(), **{"protocol.distance_anchor": "printed"}).protocol
    assert printed.test_distances_cm(22.69) == (13.0, 15.0, 21.0, 23.0, 26.0)
    with pytest.raises(ConfigError, match="distance_anchor"):
        p.test_distances_cm(float("nan"))
    with pytest.raises(ConfigError, match="distance_anchor"):
        override(ReplicationConfig(), **{"protocol.distance_anchor": "shoulder"})


def test_results_record_where_the_distances_came_from(tmp_path):
    r = run_many(_cfgs()[:2], SPEC, cache_dir=tmp_path)
    border = r[0]["distance_anchor"]["success_border_cm"]
    assert r[0]["distances_cm"] == [round(border + d - 21.0, 2) for d in (13, 15, 21, 23, 26)]
    assert r[1]["distances_cm"] == [13.0, 15.0, 21.0, 23.0, 26.0]
    assert r[0]["meta"]["config"]["protocol"]["distances_cm"] == [13.0, 15.0, 21.0, 23.0, 26.0]


def _workers_seen(_):
    from replication.robot.command_outcomes import default_workers

    return default_workers()


def test_a_pool_worker_runs_its_own_work_in_one_process():
    """No pool inside a pool's worker: more processes than cores would compete for them."""
    from replication.robot.command_outcomes import default_workers, run_in_processes

    assert run_in_processes(_workers_seen, [(0,), (1,)], workers=2) == [1, 1]
    assert default_workers(2) == 2  # the parent is no worker
