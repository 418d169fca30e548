"""The import rules of README.md "Architecture": each layer imports only the layers below it.

Every module of app/, sim/ and drivers/ is parsed with `ast`; every import in it
counts, at module level or inside a function (a lazy import is a dependency
too), and in a module that calls `importlib.import_module`, every string
literal naming a project module counts as an import (app/cli.py's command
modules). `if TYPE_CHECKING:` imports are not exempt (there are none today): a
type needed from a higher layer means the hand-off belongs in the lower one, as
a Protocol or an ABC. bench/, tests/ and web_assets/make_meshes.py (scripts)
may import anything; app/, sim/ and drivers/ never import them as code.

LAYERS is the README's table (one home for the rule: the README states it,
`test_readme_states_these_layers` keeps the two equal).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("sim", "drivers", "app")
NEVER_IMPORTED = ("bench", "tests", "web_assets")

# Lowest first; a layer imports only earlier rows; packages on one row do not import
# each other. Same as README.md "Architecture".
LAYERS: tuple[tuple[str, ...], ...] = (
    ("sim",),
    ("drivers",),
    ("app.errors",),
    ("app.output_paths", "app.interrupts"),
    ("app.core",),
    ("app.model",),
    ("app.devices",),
    ("app.control",),
    ("app.haptics",),
    ("app.teleop",),
    ("app.scene",),
    ("app.recording",),
    ("app.session",),
    ("app.reproduce", "app.research"),
    ("app.ui",),
    ("app.cli",),
)


@dataclass(frozen=True)
class Import:
    """`module` (dotted, absolute) imported by the file `path` at `line`."""

    path: Path
    line: int
    module: str


def module_name(path: Path, root: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_project_module(module: str, root: Path) -> bool:
    base = root.joinpath(*module.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def _absolute(node: ast.ImportFrom, path: Path, root: Path) -> str:
    """The module an ImportFrom names, with relative imports resolved against `path`."""
    if node.level == 0:
        return node.module or ""
    package = module_name(path, root).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    package = package[:len(package) - (node.level - 1)]
    return ".".join(package + ([node.module] if node.module else []))


def imports_of(path: Path, root: Path) -> Iterator[Import]:
    tree = ast.parse(path.read_text(), filename=str(path))
    dynamic = False
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (Import(path, node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node, path, root)
            for alias in node.names:  # `from app import errors` imports app.errors
                sub = f"{base}.{alias.name}"
                yield Import(path, node.lineno, sub if is_project_module(sub, root) else base)
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
              and node.func.attr == "import_module"):
            dynamic = True
    if dynamic:
        for node in ast.walk(tree):
            if (isinstance(node, ast.Constant) and isinstance(node.value, str)
                    and re.fullmatch(r"[a-z_]+(\.[a-z_0-9]+)+", node.value)
                    and node.value.split(".")[0] in SCANNED
                    and is_project_module(node.value, root)):
                yield Import(path, node.lineno, node.value)


def layer_of(module: str) -> tuple[int, str] | None:
    """(rank, package) of the layer holding `module`, None for a module outside them."""
    for rank, packages in enumerate(LAYERS):
        for package in packages:
            if module == package or module.startswith(package + "."):
                return rank, package
    return None


def project_files(root: Path) -> Iterator[Path]:
    for package in SCANNED:
        yield from sorted((root / package).rglob("*.py"))


def rule_violations(root: Path) -> list[str]:
    """One line per import against the layer rules: file:line, the import, the rule broken."""
    found = []
    for path in project_files(root):
        source = module_name(path, root)
        if source == "app":  # the package's own __init__ holds no code
            continue
        own = layer_of(source)
        where = f"{path.relative_to(root)}"
        if own is None:
            found.append(f"{where}: module {source} is in no layer; add its package to "
                         "README.md 'Architecture' and LAYERS")
            continue
        rank, package = own
        for imp in imports_of(path, root):
            top = imp.module.split(".")[0]
            if top in NEVER_IMPORTED:
                found.append(f"{where}:{imp.line}: imports {imp.module}; app/, sim/ and "
                             f"drivers/ never import {top}/")
                continue
            if top not in SCANNED:
                continue  # a third-party or standard-library module
            target = layer_of(imp.module)
            if target is None:
                found.append(f"{where}:{imp.line}: imports {imp.module}, which is in no layer")
            elif target[1] == package:
                continue
            elif target[0] == rank:
                found.append(f"{where}:{imp.line}: imports {imp.module}; {package} and "
                             f"{target[1]} share a layer and must not import each other")
            elif target[0] > rank:
                found.append(f"{where}:{imp.line}: imports {imp.module}; {package} (layer "
                             f"{rank}) may import only lower layers, {target[1]} is layer "
                             f"{target[0]}")
    return found


def package_graph(root: Path) -> dict[str, set[str]]:
    """Which layer package imports which (whatever the rules say)."""
    graph: dict[str, set[str]] = {}
    for path in project_files(root):
        own = layer_of(module_name(path, root))
        if own is None:
            continue
        for imp in imports_of(path, root):
            target = layer_of(imp.module)
            if target is not None and target[1] != own[1]:
                graph.setdefault(own[1], set()).add(target[1])
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle as [a, b, ..., a], or None."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def readme_layers(readme: Path) -> tuple[tuple[str, ...], ...]:
    """The layer table of README.md "## Architecture": rows `| n | `pkg`, `pkg` | ... |`."""
    text = readme.read_text()
    assert "\n## Architecture\n" in text, f"{readme}: no '## Architecture' section"
    section = text.split("\n## Architecture\n", 1)[1].split("\n## ", 1)[0]
    rows: list[tuple[str, ...]] = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0].isdigit():
            assert int(cells[0]) == len(rows), f"README layer table: row {line!r} out of order"
            rows.append(tuple(re.findall(r"`([a-z_.]+)`", cells[1])))
    return tuple(rows)


# -- the rules on this tree ---------------------------------------------------------------

def test_every_import_follows_the_layers():
    assert rule_violations(ROOT) == []


def test_no_import_cycles_between_layers():
    assert find_cycle(package_graph(ROOT)) is None


def test_sim_and_drivers_never_import_app():
    offenders = [f"{path.relative_to(ROOT)}:{imp.line}: {imp.module}"
                 for package in ("sim", "drivers")
                 for path in sorted((ROOT / package).rglob("*.py"))
                 for imp in imports_of(path, ROOT)
                 if imp.module == "app" or imp.module.startswith("app.")]
    assert offenders == []


def test_readme_states_these_layers():
    assert readme_layers(ROOT / "README.md") == LAYERS


def test_every_app_package_has_a_layer():
    packages = {f"app.{p.stem if p.suffix else p.name}" for p in (ROOT / "app").iterdir()
                if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()}
    assert sorted(p for p in packages if layer_of(p) is None) == []


# -- the checker finds what it should -----------------------------------------------------

def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    for package in SCANNED:
        (tmp_path / package).mkdir(exist_ok=True)
    return tmp_path


def test_checker_names_file_import_and_rule(tmp_path):
    root = _tree(tmp_path, {
        "app/__init__.py": "",
        "app/core/__init__.py": "",
        "app/core/k.py": "def f():\n    from app.ui import panel\n",  # a lazy upward import
        "app/ui/__init__.py": "",
        "app/ui/panel.py": "from ..core import k\n",                    # relative, downward
        "app/research/__init__.py": "",
        "app/research/r.py": "import app.reproduce.t\nimport bench.run\n",
        "app/reproduce/__init__.py": "",
        "app/reproduce/t.py": "",
        "bench/run.py": "",
    })
    found = rule_violations(root)
    assert found == [
        "app/core/k.py:2: imports app.ui.panel; app.core (layer 4) may import only lower "
        "layers, app.ui is layer 14",
        "app/research/r.py:1: imports app.reproduce.t; app.research and app.reproduce share "
        "a layer and must not import each other",
        "app/research/r.py:2: imports bench.run; app/, sim/ and drivers/ never import bench/",
    ]
    assert find_cycle(package_graph(root)) == ["app.core", "app.ui", "app.core"]


def test_checker_sees_dynamic_imports_and_unlayered_modules(tmp_path):
    root = _tree(tmp_path, {
        "app/__init__.py": "",
        "app/errors.py": "import importlib\nNAMES = ['app.cli']\n"
                         "def load(n):\n    return importlib.import_module(n)\n",
        "app/cli.py": "",
        "app/extra.py": "",
    })
    assert rule_violations(root) == [
        "app/errors.py:2: imports app.cli; app.errors (layer 2) may import only lower "
        "layers, app.cli is layer 15",
        "app/extra.py: module app.extra is in no layer; add its package to README.md "
        "'Architecture' and LAYERS",
    ]


def test_readme_table_is_read_row_by_row(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("# x\n\n## Architecture\n\n| layer | packages |\n|---|---|\n"
                      "| 0 | `sim` |\n| 1 | `app.a`, `app.b` (equal) |\n\n## Next\n| 2 | `no` |\n")
    assert readme_layers(readme) == (("sim",), ("app.a", "app.b"))
