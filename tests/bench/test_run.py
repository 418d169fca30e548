"""bench/run.py --json prints its JSON object alone on stdout."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

RUN = Path(__file__).resolve().parents[2] / "bench" / "run.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_run", RUN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_json_mode_keeps_every_other_output_off_stdout(monkeypatch, capfd):
    def noisy() -> float:
        print("a server banner")                                          # Python level
        subprocess.run([sys.executable, "-c", "print('child output')"], check=True)  # fd level
        return 1.5

    run = _module()
    monkeypatch.setattr(run, "discover", lambda: {"noisy_s": noisy})
    assert run.main(["--json"]) == 0
    out, err = capfd.readouterr()
    assert json.loads(out) == {"noisy_s": 1.5}
    assert "a server banner" in err and "child output" in err
