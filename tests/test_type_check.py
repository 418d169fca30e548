"""The type check is part of the README's test command, and it ignores nothing in bulk.

- the README's second command (and so `.ci/run`) runs `mypy` after installing the test
  extra and before pytest;
- `[tool.mypy]` checks app/, sim/, drivers/ and bench/, without a global
  `ignore_missing_imports`; the modules whose missing types it ignores are installed and
  really ship none (no `py.typed`, no stubs package), so a library that starts shipping
  types drops off the list;
- every `# type: ignore` in the checked folders names its error code and says why.

mypy itself runs in the README's command (zero errors), not here: it takes a minute.
"""

from __future__ import annotations

import importlib.util
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHECKED = ("app", "sim", "drivers", "bench")
IGNORE = re.compile(r"#\s*type:\s*ignore(?P<code>\[[\w\-, ]+\])?(?P<rest>.*)$")


def _mypy_config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]


def _test_command() -> str:
    lines = (ROOT / "README.md").read_text().splitlines()
    return next(line for line in lines if "python -m pytest" in line)


def test_the_readme_command_type_checks_before_the_tests():
    steps = [s.strip() for s in _test_command().split("&&")]
    assert "mypy" in steps
    install = steps.index("pip install -e '.[test]'")
    first_pytest = min(i for i, s in enumerate(steps) if s.startswith("python -m pytest"))
    assert install < steps.index("mypy") < first_pytest
    assert _test_command() in (ROOT / ".ci" / "run").read_text().splitlines()


def test_mypy_checks_every_package_and_ignores_no_import_in_bulk():
    config = _mypy_config()
    assert set(config["files"]) == set(CHECKED)
    assert config.get("check_untyped_defs") and config.get("warn_unused_ignores")
    assert "ignore_missing_imports" not in config
    overrides = config.get("overrides", [])
    assert all(o.get("module") for o in overrides)


def _has_types(module: str) -> bool:
    """The installed top-level package ships a py.typed marker or a stubs package."""
    top = module.split(".")[0]
    if any((Path(folder) / f"{top}-stubs").is_dir() for folder in sys.path):  # PEP 561 stubs
        return True
    spec = importlib.util.find_spec(top)
    assert spec is not None, f"{top}: listed in [tool.mypy.overrides] but not installed"
    folders = spec.submodule_search_locations or []
    return any((Path(f) / "py.typed").exists() for f in folders)


def test_missing_imports_are_ignored_only_for_untyped_libraries():
    ignored = [m for o in _mypy_config().get("overrides", []) if o.get("ignore_missing_imports")
               for m in ([o["module"]] if isinstance(o["module"], str) else o["module"])]
    assert ignored
    for module in ignored:
        assert module.split(".")[0] not in CHECKED, module
        assert not _has_types(module), f"{module} ships types now: drop it from the overrides"


def test_every_type_ignore_names_its_code_and_reason():
    bad = []
    for folder in CHECKED:
        for path in sorted((ROOT / folder).rglob("*.py")):
            for number, line in enumerate(path.read_text().splitlines(), 1):
                m = IGNORE.search(line)
                if m is None:
                    continue
                reason = m.group("rest").strip().lstrip("#").strip()
                if not m.group("code") or not reason:
                    bad.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not bad, "a `# type: ignore[code]  # reason` is needed:\n" + "\n".join(bad)


def test_the_ignore_pattern_tells_a_reasoned_ignore_from_a_bare_one():
    reasoned = IGNORE.search("x = f()  # type: ignore[attr-defined]  # set in __post_init__")
    bare = IGNORE.search("x = f()  # type: ignore")
    assert reasoned and reasoned.group("code") and reasoned.group("rest").strip("# ")
    assert bare and not bare.group("code")
