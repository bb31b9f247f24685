"""``make lab``: JupyterLab starts on ``notebooks/`` with the kernel ``python3``, prints its
URL, serves the chapters, and stops with its process group."""

from __future__ import annotations

import json
import os
import queue
import re
import signal
import socket
import subprocess
import threading
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_make_lab_starts_and_prints_its_url(tmp_path):
    if not (ROOT / ".venv" / "bin" / "jupyter-lab").exists():
        pytest.fail("jupyterlab is not installed in .venv (requirements.lock; make)")
    port = _free_port()
    env = dict(os.environ, JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"))
    # -o: the venv is used as it is (this test must not reinstall it)
    proc = subprocess.Popen(
        ["make", "--no-print-directory", "-o", ".venv/.installed", "lab",
         f"LAB_ARGS=--no-browser --port {port} --ServerApp.port_retries=0 "
         f"--ServerApp.ip=127.0.0.1"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout],
                     daemon=True).start()
    try:
        url, seen, deadline = None, [], time.monotonic() + 120
        while url is None and time.monotonic() < deadline:
            try:
                line = lines.get(timeout=1)
            except queue.Empty:
                assert proc.poll() is None, "make lab ended:\n" + "".join(seen)
                continue
            seen.append(line)
            match = re.search(rf"(http://127\.0\.0\.1:{port}/lab\?token=(\w+))", line)
            if match:
                url, token = match.group(1), match.group(2)
        assert url, "no URL printed:\n" + "".join(seen)
        base = f"http://127.0.0.1:{port}/api"
        # straight to the local server, whatever proxy the environment names
        opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
        contents, deadline = None, time.monotonic() + 30
        while contents is None:  # the URL may be printed just before the socket accepts
            try:
                contents = json.load(opener.open(f"{base}/contents?token={token}", timeout=30))
            except OSError as exc:
                if time.monotonic() > deadline:
                    raise AssertionError(f"{exc}; output:\n{''.join(seen)}") from None
                time.sleep(0.5)
        names = {c["name"] for c in contents["content"]}
        assert "single_pendulum.ipynb" in names, names  # the root is notebooks/
        specs = json.load(opener.open(f"{base}/kernelspecs?token={token}", timeout=30))
        assert specs["default"] == "python3" and "python3" in specs["kernelspecs"]
    finally:
        try:  # make, the shell and jupyter: the test's group (gone if make lab ended)
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=30)
        except ProcessLookupError:
            proc.wait()
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
