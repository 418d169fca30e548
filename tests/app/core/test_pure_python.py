"""With NUMBA_DISABLE_JIT=1 the kernels run as plain Python (to debug them) and give the
compiled results."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
SCRIPT = """
import json, sys
sys.path.insert(0, "tests/data")
import make_golden_core as g
r = g.tracking("proposed", "simulation")
print(json.dumps({k: v[-1].tolist() for k, v in r.items()}))
"""


def _run(disable_jit: bool) -> dict:
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1" if disable_jit else "0"}
    env["PYTHONPATH"] = str(ROOT)
    script = SCRIPT.replace('g.tracking("proposed", "simulation")',
                            'g.tracking("proposed", "simulation", duration=0.7)')
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True, timeout=600).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_plain_python_kernels_give_the_compiled_results():
    compiled, plain = _run(False), _run(True)
    assert compiled.keys() == plain.keys()
    for key in compiled:
        np.testing.assert_allclose(plain[key], compiled[key], rtol=1e-12, atol=1e-12,
                                   err_msg=key)
