"""Your own variant: --config / --set on the commands, config show/diff, and a user's sweep."""
import json
import os
import subprocess
import sys

import pytest

from replication.core.config import ConfigError
from replication.core.overrides import build_config, parse_sets, sweep_grid

pytestmark = pytest.mark.slow  # subprocess or simulator tests: outside the fast loop (pytest -m "not slow")

PY = [sys.executable, "-m", "replication"]


@pytest.fixture(scope="module")
def shared_cache(robot_cache):
    return robot_cache


def _run(args, cache):
    env = {**os.environ, "REPLICATION_CACHE": str(cache), "MPLBACKEND": "Agg"}
    return subprocess.run(PY + args, capture_output=True, text=True, env=env)


def test_values_parse_with_the_fields_type(tmp_path):
    assert parse_sets(["reach.hidden_units=5", "training.exp2_reach_from_exp1=false",
                       "protocol.threshold_fraction=none", "protocol.distances_cm=13,21"]) == {
        "reach.hidden_units": 5, "training.exp2_reach_from_exp1": False,
        "protocol.threshold_fraction": None, "protocol.distances_cm": (13.0, 21.0)}
    f = tmp_path / "v.toml"
    f.write_text("[reach]\nhidden_units = 7\n[protocol]\ndistances_cm = [13, 21]\n")
    cfg = build_config(f, ["walk.hidden_units=3"])
    assert cfg.reach.hidden_units == 7 and cfg.walk.hidden_units == 3 and cfg.protocol.distances_cm == (13, 21)
    assert len(sweep_grid(["reach.hidden_units=5,20", "walk.hidden_units=3,4"])) == 4
    for bad in (["reach.hidden_units=5.5"], ["reach.nope=1"], ["nope.x=1"], ["reach.hidden_units"]):
        with pytest.raises(ConfigError):
            parse_sets(bad)


@pytest.mark.parametrize("args", [["results", "--set", "reach.hidden_units=x"],
                                  ["config", "show", "--set", "reach.nope=1"]])
def test_a_wrong_field_or_value_exits_2_with_the_config_message(tmp_path, args):
    r = _run(args + ["--out", str(tmp_path)] if args[0] != "config" else args, tmp_path)
    assert r.returncode == 2 and "error:" in r.stderr and "Traceback" not in r.stderr


def test_results_with_an_override_record_it(tmp_path, shared_cache):
    # two seeds: that the override is recorded does not depend on how many seeds are trained
    r = _run(["results", "--quick", "--seeds", "2", "--no-progress", "--set", "reach.hidden_units=5",
              "--out", str(tmp_path)], shared_cache)
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["meta"]["config"]["reach"]["hidden_units"] == 5
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert m["config"]["reach"]["hidden_units"] == 5 and m["config_hash"]
    d = _run(["config", "diff", "--set", "reach.hidden_units=5"], shared_cache)
    assert d.returncode == 0 and d.stdout.count("\n") == 1 and "reach.hidden_units" in d.stdout


def test_a_users_sweep_writes_table_json_and_figure(tmp_path, shared_cache):
    r = _run(["sweep", "--quick", "--no-progress", "--set", "protocol.noise_mechanism=flip,none",
              "--out", str(tmp_path)], shared_cache)
    assert r.returncode == 0, r.stderr
    rows = json.loads((tmp_path / "sweep.json").read_text())["rows"]
    assert [x["value"] for x in rows][1:] == ["flip", "none"]
    assert (tmp_path / "sweep.csv").read_text().count("\n") == 4  # header, base, 2 variants
    assert (tmp_path / "sweep.png").read_bytes()[:4] == b"\x89PNG"
