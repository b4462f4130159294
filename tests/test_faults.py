"""Faults and bad input: strict settings, output folders checked before any computation, the
manifest always describes the files beside it, file modes honour the umask."""
import json
import os
import stat
import subprocess
import sys

import pytest

from replication.core import settings
from replication.core.io import atomic_write_bytes

PY = [sys.executable, "-m", "replication"]


def _run(args, **env):
    e = {**os.environ, "MPLBACKEND": "Agg", **env}
    return subprocess.run(PY + args, capture_output=True, text=True, env=e)


@pytest.mark.parametrize("text,value", [("1", True), ("TRUE", True), ("yes", True), ("On", True),
                                        ("0", False), ("False", False), ("no", False), ("OFF", False)])
def test_booleans_parse_strictly(text, value):
    assert settings.parse_bool(text, "X") is value


@pytest.mark.parametrize("text", ["maybe", "", "2", "nein"])
def test_bad_booleans_name_the_variable(text):
    with pytest.raises(settings.SettingsError, match="REPLICATION_QUICK"):
        settings.parse_bool(text, "REPLICATION_QUICK")


@pytest.mark.parametrize("text,needle", [("abc", "whole number"), ("0", "at least 2"), ("1", "at least 2"),
                                         ("1000000000", "GB")])
@pytest.mark.slow
def test_seeds_from_the_environment_are_checked_like_the_option(monkeypatch, text, needle):
    monkeypatch.setenv("REPLICATION_SEEDS", text)
    with pytest.raises(settings.SettingsError, match="REPLICATION_SEEDS") as e:
        settings.env_seeds()
    assert needle in str(e.value)
    r = _run(["figure", "fig-reward", "--seeds", text, "--out", "/tmp/unused-out"])
    assert r.returncode == 2 and needle in r.stderr


def test_quick_with_seeds_honours_both():
    from replication.publish.context import Context

    assert len(Context(n_seeds=7, quick=True).spec.seeds) == 7
    assert len(Context(quick=True).spec.seeds) == 5 and len(Context().spec.seeds) == 20


@pytest.mark.parametrize("setup,needle", [
    ("file", "is a file"), ("under_file", "not writable"), ("readonly", "not writable")])
@pytest.mark.slow
def test_bad_out_folders_fail_before_any_computation(tmp_path, setup, needle):
    if setup == "file":
        out = tmp_path / "f"
        out.write_text("x")
    elif setup == "under_file":
        (tmp_path / "f").write_text("x")
        out = tmp_path / "f" / "out"
    else:
        out = tmp_path / "ro"
        out.mkdir()
        out.chmod(0o500)
        if os.access(out, os.W_OK):  # root ignores the mode bits
            pytest.skip("running as root: a read-only folder is still writable")
    r = _run(["results", "--quick", "--out", str(out)])
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("var,value,needle", [
    ("REPLICATION_CACHE", "", "is empty"), ("REPLICATION_INFANT_DATA", "/no/such/file.csv", "no such file"),
    ("REPLICATION_QUICK", "maybe", "REPLICATION_QUICK")])
@pytest.mark.slow
def test_bad_environment_fails_before_any_computation(tmp_path, var, value, needle):
    r = _run(["results", "--out", str(tmp_path / "o")], **{var: value}) if var != "REPLICATION_QUICK" else None
    if r is None:
        from replication.publish.context import Context

        os.environ[var] = value
        try:
            with pytest.raises(settings.SettingsError, match=needle):
                Context.from_env()
        finally:
            del os.environ[var]
        return
    assert r.returncode == 2 and needle in r.stderr
    assert not (tmp_path / "o" / "results.json").exists()


def test_files_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        p = atomic_write_bytes(tmp_path / "a.bin", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o644


@pytest.mark.slow
def test_figure_updates_the_manifest_and_leftover_tmp_files_are_removed(tmp_path):
    (tmp_path / ".results.json.abc.tmp").write_text("half")
    r = _run(["figure", "fig-reward", "--out", str(tmp_path), "--no-progress"])
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert "fig-reward.png" in m["outputs"] and not list(tmp_path.glob(".*.tmp"))
    assert m["outputs"]["fig-reward.png"]["command"] == "python -m replication figure fig-reward"


@pytest.mark.slow
def test_a_second_run_on_a_locked_folder_refuses(tmp_path):
    import fcntl

    tmp_path.mkdir(exist_ok=True)
    with open(tmp_path / ".replication.lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        r = _run(["figure", "fig-reward", "--out", str(tmp_path), "--no-progress"])
    assert r.returncode == 2 and "another" in r.stderr


def test_an_unreachable_scheduler_is_one_line_and_status_2_and_without_one_an_oserror_propagates(capsys):
    """The one handler ``sweep`` and ``multiverse`` share (:func:`replication.publish.multiverse_command.on_scheduler`)."""
    from replication.publish.multiverse_command import on_scheduler

    def lost():
        raise ConnectionRefusedError("connection refused")

    assert on_scheduler("tcp://127.0.0.1:8786", lambda: 7) == (7, None)
    assert on_scheduler("tcp://127.0.0.1:8786", lost) == (None, 2)
    assert capsys.readouterr().err == "error: --scheduler tcp://127.0.0.1:8786: connection refused\n"
    with pytest.raises(ConnectionRefusedError):
        on_scheduler(None, lost)
