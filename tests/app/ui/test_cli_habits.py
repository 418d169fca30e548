"""CLI habits: the bare command is `ui` with all of its options; --version; bad ui options."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from app.cli import _bare_ui, main


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_bare_options_mean_ui():
    assert _bare_ui([]) and _bare_ui(["--no-browser", "--port", "9000"])
    assert _bare_ui(["--device", "emulated"]) and _bare_ui(["--foxglove"])
    assert not _bare_ui(["--version"]) and not _bare_ui(["-h"]) and not _bare_ui(["run", "x"])


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("haptic-teleop ") and out.split()[1][0].isdigit()


def test_bare_bad_option_is_the_ui_error(capsys):
    assert main(["--port", "70000", "--no-browser"]) == 2
    assert "--port 70000" in capsys.readouterr().err
    assert main(["--foxglove", "70000", "--no-browser"]) == 2
    assert "--foxglove 70000" in capsys.readouterr().err


def test_bare_command_with_port_serves_the_ui():
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "--no-browser", "--port",
                             str(port)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        end = time.monotonic() + 120
        line = ""
        while "UI at" not in line and time.monotonic() < end:
            line = proc.stdout.readline()
            assert line or proc.poll() is None, "the UI exited"
        assert f"http://127.0.0.1:{port}/" in line
        page = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30).read()
        assert b"<html" in page.lower()
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
