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


def test_every_benchmark_module_loads_and_names_callables():
    # a renamed import in one bench_*.py (GAIN_PRESETS -> FAULT_PRESETS) broke all of run.py
    found = _module().discover()
    modules = sorted(RUN.parent.glob("bench_*.py"))
    assert len(found) >= len(modules)
    assert all(callable(fn) for fn in found.values())
    assert all(name == name.strip() and " " not in name for name in found)
