"""`make lab` (tools/lab.sh): JupyterLab starts -- as root too, headless -- and serves a chapter as
a notebook through the server's contents API; then it is stopped.

Needs the optional lab extra in ``.venv-lab`` (``make lab`` creates it; so does
``bash tools/lab.sh --version``, which installs and exits).  Skipped when it is absent; CI runs it
by creating the extra first: ``bash tools/lab.sh --version && .venv/bin/python -m pytest
tests/test_lab.py -m slow``.
"""
import json
import os
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.slow


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_lab_script_passes_allow_root_as_root_and_no_browser_when_headless():
    text = (ROOT / "tools" / "lab.sh").read_text()
    assert "--allow-root" in text and '"$(id -u)" = 0' in text
    assert "--no-browser" in text and "DISPLAY" in text


@pytest.mark.skipif(not (ROOT / ".venv-lab" / "bin" / "jupyter").exists(),
                    reason="the lab extra is not installed (bash tools/lab.sh --version creates .venv-lab)")
def test_make_lab_serves_a_chapter_as_a_notebook():
    port, token = _free_port(), "replication-lab-test"
    env = {**os.environ, "LAB_HEADLESS": "1"}
    env.pop("DISPLAY", None)
    proc = subprocess.Popen(["bash", "tools/lab.sh", f"--port={port}", "--ServerApp.ip=127.0.0.1",
                             f"--IdentityProvider.token={token}", "--ServerApp.open_browser=False"],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        url = f"http://127.0.0.1:{port}/api/contents/experiment1.md?type=notebook&content=1"
        req = urllib.request.Request(url, headers={"Authorization": f"token {token}"})
        model, last = None, None
        deadline = time.time() + 240
        while time.time() < deadline and proc.poll() is None:
            try:
                with urllib.request.urlopen(req, timeout=10) as r:
                    model = json.loads(r.read())
                break
            except OSError as e:
                last = e
                time.sleep(2)
        assert model is not None, (f"the lab server did not answer ({last}); its output: "
                                   + (proc.stdout.read().decode(errors="replace")[-2000:] if proc.poll() is not None else ""))
        assert model["type"] == "notebook"
        cells = model["content"]["cells"]
        code = [c for c in cells if c["cell_type"] == "code"]
        assert code and any("replication" in "".join(c["source"]) for c in code)
        assert model["content"]["metadata"]["kernelspec"]["name"] == "python3"
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
