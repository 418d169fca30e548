"""The docs and the docstrings point at things that exist, inside the repository.

- every `docs/NAME.md` cited anywhere (code, README, docs) is a page of docs/;
- every dotted project name (`app.core.tick.period`, `sim.lidar.LidarConfig`) in a
  docstring, comment, README or doc page imports or is an attribute of what does
  (names that only start like a package, such as a variable called `app`, are
  recognized by their second part: it must be a module of that package);
- every repository path (`app/haptics/loop.py`, `sim/worlds/README.md`) in them exists;
- nothing cites notes outside the repository.
"""

from __future__ import annotations

import importlib
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("app", "sim", "drivers")
DOTTED = re.compile(r"\b((?:app|sim|drivers)(?:\.[A-Za-z_][A-Za-z_0-9]*)+)")
PATH = re.compile(r"(?<![\w./-])((?:app|sim|drivers|bench|tests|web_assets|docs)/[\w/.-]*\w)")
DOC = re.compile(r"docs/([\w-]+\.md)")
OUTSIDE = re.compile(r"\.\./shared|\bshared/|\bnotes/|\bthe notes\b|\bspec (?:section|§)", re.I)
# Files a run writes, named in prose as paths under an output directory.
OUTPUT_NAMES = {"metrics.json", "summary.md", "report.md", "best_gains.toml"}


def sources() -> list[Path]:
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
             *sorted((ROOT / "sim" / "worlds").glob("*.md"))]
    for package in (*PACKAGES, "bench", "web_assets"):
        files += sorted((ROOT / package).rglob("*.py"))
    return files


def _lines(path: Path):
    """(file:line, text) of what a reader reads: a page's lines, or a module's comments and
    strings (its code may call a variable `sim` or `app`)."""
    if path.suffix != ".py":
        for number, line in enumerate(path.read_text().splitlines(), 1):
            yield f"{path.relative_to(ROOT)}:{number}", line
        return
    with path.open() as f:
        for tok in tokenize.generate_tokens(f.readline):
            if tok.type in (tokenize.COMMENT, tokenize.STRING):
                for k, line in enumerate(tok.string.splitlines()):
                    yield f"{path.relative_to(ROOT)}:{tok.start[0] + k}", line


def resolves(name: str) -> bool:
    """`name` is a module, or an attribute chain of the longest importable prefix."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        for attr in parts[k:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def _names_a_module(name: str) -> bool:
    first, second = name.split(".")[:2]
    base = ROOT / first / second
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def test_cited_doc_pages_exist():
    pages = {p.name for p in (ROOT / "docs").glob("*.md")}
    missing = [f"{where}: docs/{page}" for path in sources() for where, line in _lines(path)
               for page in DOC.findall(line) if page not in pages]
    assert missing == []


@pytest.mark.filterwarnings("ignore")
def test_dotted_project_names_resolve():
    stale = [f"{where}: {name}" for path in sources() for where, line in _lines(path)
             for name in {m.rstrip(".") for m in DOTTED.findall(line)}
             if _names_a_module(name) and not resolves(name)]
    assert stale == []


def test_repository_paths_exist():
    missing = []
    for path in sources():
        for where, line in _lines(path):
            for ref in PATH.findall(line):
                ref = ref.rstrip(".")
                if Path(ref).name in OUTPUT_NAMES or "*" in ref or ref.endswith("_"):
                    continue
                if not (ROOT / ref).exists():
                    missing.append(f"{where}: {ref}")
    assert missing == []


def test_nothing_cites_notes_outside_the_repository():
    found = [f"{where}: {line.strip()}" for path in sources() for where, line in _lines(path)
             if OUTSIDE.search(line)]
    assert found == []
