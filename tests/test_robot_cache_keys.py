"""The simulated robot's measurements are cached by the code they run, not the whole package's:
an edit to a figure or the trainer does not re-run PyBullet; an edit to the robot's code, or to a
setting a measurement reads (its key parts), does."""
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from replication.core import cache, io
from replication.core.config import ReplicationConfig, override

PKG = Path(cache.__file__).resolve().parents[1]  # the package: cache is in core/


def _copy_package(tmp_path) -> Path:
    root = tmp_path / "replication"
    shutil.copytree(PKG, root, ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _append(path: Path, text: str):
    path.write_text(path.read_text() + text)


def test_robot_code_version_follows_the_robot_code_and_nothing_else(tmp_path):
    root = _copy_package(tmp_path)
    v0 = cache.robot_code_version(root)
    assert v0 == cache.robot_code_version(PKG)
    # Not run by a measurement: a figure, the trainer, the io module's other functions.
    _append(root / "publish" / "figures" / "experiments.py", "\n# an edit\n")
    _append(root / "model" / "training.py", "\nX_EDIT = 1\n")
    io_py = root / "core" / "io.py"
    io_py.write_text(io_py.read_text().replace('"""A stable hash of JSON-serialisable parts',
                                               '"""An edited docstring: a stable hash of JSON parts'))
    assert cache.robot_code_version(root) == v0
    # Run by a measurement: any file of replication/robot/, and the functions it calls outside.
    _append(root / "robot" / "walk.py", "\n# an edit\n")
    v1 = cache.robot_code_version(root)
    assert v1 != v0
    io_py.write_text(io_py.read_text().replace("fh.flush()", "fh.flush()  # an edit"))
    assert cache.robot_code_version(root) not in (v0, v1)


def test_robot_kinds_are_keyed_by_the_robot_code_other_kinds_by_the_package():
    for kind in cache.ROBOT_KINDS:
        assert cache.code_version(kind) == "robot " + cache.robot_code_version()
    assert cache.code_version("results") == io.code_version_hash()


def _count(kind, key_parts, cache_dir):
    calls = []
    cache.cached_json(kind, key_parts, lambda: calls.append(1) or {"v": 1.0}, cache_dir)
    return len(calls)


def test_an_edit_elsewhere_keeps_robot_entries_and_an_edit_to_the_robot_code_drops_them(cache_dir, monkeypatch):
    # "infant-operating": a kind keyed by the whole package (and, unlike "results", with no schema
    # that would refuse this test's placeholder value)
    for kind in ("walk-then-reach-row", "infant-operating"):
        assert _count(kind, ["k"], cache_dir) == 1
        assert _count(kind, ["k"], cache_dir) == 0
    monkeypatch.setattr(io, "code_version_hash", lambda: "another package source")
    assert _count("walk-then-reach-row", ["k"], cache_dir) == 0  # the robot's measurement is kept
    assert _count("infant-operating", ["k"], cache_dir) == 1  # a package-keyed entry is recomputed
    monkeypatch.setattr(cache, "_robot_code_version_here", lambda: "another robot source")
    assert _count("walk-then-reach-row", ["k"], cache_dir) == 1


def test_the_settings_a_measurement_reads_are_its_key_parts(cache_dir, monkeypatch):
    """Each cached robot measurement is recomputed when one of its inputs changes (step length,
    step count, targets, lateral jitter; the robot data config and seed; the presentations'
    distances and offsets) and reused when nothing it reads changes."""
    from replication.robot import command_outcomes, training_data
    from replication.study.presentations import robot_presentations

    runs = []

    def fake_rows(counts, step_length_cm, targets, grid, progress=False, ball_below_cm=None):
        counts = list(counts)
        runs.append([(step_length_cm, n, tuple(targets), tuple(grid)) for n in counts])
        return [{"n_steps": n, "advance_cm": 0.0, "drift_cm": 0.0, "fell": False, "palms": []} for n in counts]

    monkeypatch.setattr(command_outcomes, "measure_walk_then_reach_rows", fake_rows)
    base = dict(step_length_cm=4.0, n_steps_max=2, targets_cm=[20.0, 21.0], lateral_jitter_cm=1.0, ball_below_cm=3.0)
    variants = [({}, [0, 1, 2]),
                ({"step_length_cm": 3.0}, [1, 2]),  # the standing row takes no step: shared
                ({"n_steps_max": 3}, [3]),  # the rows of 0-2 steps are the base table's
                ({"targets_cm": [20.0, 22.0]}, [0, 1, 2]), ({"lateral_jitter_cm": 0.5}, [0, 1, 2]),
                ({"ball_below_cm": 4.5}, [0, 1, 2])]
    for v, rows in variants:
        runs.clear()
        table = training_data.walk_then_reach(cache_dir=cache_dir, **{**base, **v})
        assert [n for n_run in runs for _s, n, _t, _g in n_run] == rows, v
        assert table["n_steps"] == list(range({**base, **v}["n_steps_max"] + 1))
        runs.clear()
        assert training_data.walk_then_reach(cache_dir=cache_dir, **{**base, **v}) == table and not runs

    collected = []
    monkeypatch.setattr(training_data, "collect",
                        lambda cfg, rng, progress=False: collected.append(cfg) or {"trials": {
                            "reached": [True], "hand_error_cm": [0.5]}, "border_probes": []})
    cfgs = [training_data.RobotDataConfig(), training_data.RobotDataConfig(n_trials=40),
            training_data.RobotDataConfig(step_length_cm=3.0), training_data.RobotDataConfig(ball_below_shoulder_cm=4.5)]
    for c in cfgs + cfgs:
        training_data.load_or_collect(c, 1, cache_dir, success_tolerance_cm=1.0)
    training_data.load_or_collect(cfgs[0], 2, cache_dir, success_tolerance_cm=1.0)
    training_data.load_or_collect(cfgs[0], 1, cache_dir, success_tolerance_cm=0.5)  # derived after
    assert len(collected) == 5

    measured = []

    def fake_presentations(d, lat, progress=False, ball_below_cm=None):
        measured.append((tuple(d), tuple(map(tuple, lat))))
        return {k: [[1.0] * len(lat[0])] * len(d) for k in ("estimate_cm", "hand_error_cm", "palm_ahead_cm")}

    from replication.study import presentations

    monkeypatch.setattr(presentations, "measure_presentations", fake_presentations)
    # the reach for the ball (the standing robot's command, cached per command on its own)
    monkeypatch.setattr(presentations, "command_palms", lambda step, cmds, progress=False, ball_below_cm=None: [
        {"palm_rel_initial_shoulder_cm": [t, y, -3.0], "advance_cm": 0.0, "fell": False,
         "ball_below_shoulder_cm": 3.0} for _n, t, y in cmds])
    cfg = override(ReplicationConfig(), **{"protocol.distances_cm": (22.5, 30.0), "protocol.trials_per_distance": 2})
    trained_only = override(cfg, **{"protocol.success_tolerance_cm": 0.5})  # not read by the measurement
    for c in (cfg, trained_only, override(cfg, **{"robot.lateral_jitter_cm": 0.5}),
              override(cfg, **{"protocol.distances_cm": (22.5, 31.0)}),
              override(cfg, **{"robot.ball_below_shoulder_cm": 4.5})):
        robot_presentations(c, np.random.default_rng(7), cache_dir)
    assert len(measured) == 4


def _trace_package_calls_under_robot(fn):
    """Run ``fn()`` and return the package functions outside ``replication/robot/`` that ran
    beneath a robot frame, as ``module:function``."""
    robot_dir = str(PKG / "robot") + os.sep
    pkg_dir = str(PKG) + os.sep
    seen = set()

    def under_robot(frame):
        f = frame.f_back
        while f is not None:
            if f.f_code.co_filename.startswith(robot_dir):
                return True
            f = f.f_back
        return False

    def profile(frame, event, arg):
        if event != "call":
            return
        fname = frame.f_code.co_filename
        if fname.startswith(pkg_dir) and not fname.startswith(robot_dir) and under_robot(frame):
            mod = "replication." + ".".join(Path(fname[len(pkg_dir):]).with_suffix("").parts)
            seen.add(f"{mod}:{frame.f_code.co_name}")

    sys.setprofile(profile)
    try:
        fn()
    finally:
        sys.setprofile(None)
    return seen


@pytest.mark.slow  # seconds: outside the fast loop, still in CI
def test_the_robot_measurements_run_no_package_code_outside_their_code_version(monkeypatch):
    """Every measurement cached under a robot kind, on small inputs, in this process: the package
    functions they run outside ``replication/robot/`` are exactly those hashed into the robot's code
    version (:data:`replication.core.cache.ROBOT_EXTERNAL_FUNCTIONS`)."""
    from replication.robot import command_outcomes, margins, training_data

    monkeypatch.setattr(os, "cpu_count", lambda: 1)  # one process: the tracer sees every call

    def measurements():
        training_data.collect(training_data.RobotDataConfig(n_trials=8, border_probe_cm=(22.0,),
                                                            walk_probe_steps=1), np.random.default_rng(1))
        command_outcomes.measure_walk_then_reach_rows([0], 4.0, [21.0], [-1.0, 1.0])
        command_outcomes.command_palms(4.0, [(1, 21.0, 0.5)])
        training_data.measure_presentations([22.5], [[0.3]])
        margins.reach_margins(below_cm=(0.0,), tolerance_cm=1.0)
        margins.compare_reach_paths(distances_cm=(22.5,), lateral_cm=(0.0,))

    seen = _trace_package_calls_under_robot(measurements)
    assert seen <= set(cache.ROBOT_EXTERNAL_FUNCTIONS), sorted(seen - set(cache.ROBOT_EXTERNAL_FUNCTIONS))
    assert seen, "the tracer saw no call outside replication/robot/ (the URDF is written by io)"



def test_sharing_copies_only_sound_robot_entries_of_this_code_version(tmp_path, monkeypatch):
    src, dst = tmp_path / "tests", tmp_path / "book"
    assert _count("walk-then-reach-row", ["mine"], src) == 1
    assert _count("results", ["trained"], src) == 1  # not a robot measurement: never shared
    with monkeypatch.context() as m:
        m.setattr(cache, "_robot_code_version_here", lambda: "another robot source")
        assert _count("walk-then-reach-row", ["stale"], src) == 1
    assert _count("presentations", ["corrupt"], src) == 1
    (corrupt,) = (src / "presentations").glob("*.json")
    corrupt.write_text(corrupt.read_text().replace('"v": 1.0', '"v": 2.0'))
    assert _count("robot-trials", ["existing"], src) == 1
    cache.cached_json("robot-trials", ["existing"], lambda: {"v": 3.0}, dst)  # another value: kept
    (existing,) = (dst / "robot-trials").glob("*.json")
    before = existing.read_bytes()
    assert cache.share_robot_entries(src, dst) == 1
    assert _count("walk-then-reach-row", ["mine"], dst) == 0  # found where its key puts it
    assert existing.read_bytes() == before
    assert not (dst / "results").exists() and not (dst / "presentations").exists()
    assert len(list((dst / "walk-then-reach-row").glob("*.json"))) == 1
    assert cache.share_robot_entries(src, dst) == 0


def test_sharing_can_be_limited_to_some_robot_kinds(tmp_path, monkeypatch):
    """tools/test.sh starts pytest's robot cache from the book's walk-then-reach rows only."""
    src, dst = tmp_path / "src", tmp_path / "dst"
    monkeypatch.setattr(cache, "_robot_code_version_here", lambda: "this robot source")
    cache.cached_json("walk-then-reach-row", ["row"], lambda: {"v": 1.0}, src)
    cache.cached_json("presentations", ["p"], lambda: {"v": 1.0}, src)
    assert cache.share_robot_entries(src, dst, kinds={"walk-then-reach-row"}) == 1
    assert not (dst / "presentations").exists()
    with pytest.raises(ValueError, match="results"):
        cache.share_robot_entries(src, dst, kinds={"results"})
