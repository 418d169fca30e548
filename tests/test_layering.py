"""sim/ and drivers/ never import app/ (they are reusable without the application)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def imported_modules(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


def test_sim_and_drivers_never_import_app():
    offenders = []
    for package in ("sim", "drivers"):
        for path in (ROOT / package).rglob("*.py"):
            offenders += [f"{path.relative_to(ROOT)}: {m}" for m in imported_modules(path)
                          if m == "app" or m.startswith("app.")]
    assert offenders == []
