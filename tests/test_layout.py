"""The layering of the three packages, read from their source with ``ast``.

Rules (README, CONTRIBUTING): ``foammesh`` imports neither ``solvers`` nor ``analysis``;
``solvers`` never imports ``analysis``; ``solvers.dynamics`` imports neither
``solvers.models`` nor ``solvers.sweeps``; and no two modules import each other, at module
level or inside a function. Imports under ``if TYPE_CHECKING:`` do not run and do not count.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("foammesh", "solvers", "analysis")

#: (importing package, forbidden targets): a module under the first may import none of the second.
FORBIDDEN = (
    ("foammesh", ("solvers", "analysis")),
    ("solvers", ("analysis",)),
    ("solvers.dynamics", ("solvers.models", "solvers.sweeps")),
)


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imported(tree: ast.Module, name: str, is_package: bool) -> list[tuple[str, str | None]]:
    """``(module, imported name or None)`` of every import in ``tree`` (any depth), relative ones resolved.

    ``from X import Y`` gives ``(X, Y)``; ``import X`` gives ``(X, None)``. The body of an
    ``if TYPE_CHECKING:`` is skipped (its ``else`` branch is not).
    """
    package = name if is_package else name.rpartition(".")[0]
    out: list[tuple[str, str | None]] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            out.extend((alias.name, None) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.extend((mod, alias.name) for alias in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return out


def import_graph(root: Path, packages: tuple[str, ...] = PACKAGES) -> dict[str, set[str]]:
    """Module -> the modules of ``packages`` it imports (directly, at any depth of its code)."""
    files = {_module_name(p, root): p for pkg in packages for p in sorted((root / pkg).rglob("*.py"))}
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        targets: set[str] = set()
        for mod, item in _imported(tree, name, path.name == "__init__.py"):
            if item is not None and f"{mod}.{item}" in files:
                targets.add(f"{mod}.{item}")  # ``from package import submodule``
                continue
            parts = mod.split(".")
            while parts and ".".join(parts) not in files:  # ``import a.b.c``: the deepest module of ours
                parts.pop()
            if parts:
                targets.add(".".join(parts))
        targets.discard(name)
        graph[name] = targets
    return graph


def _within(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def mutual_imports(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Pairs of modules that import each other, each pair once (sorted)."""
    return sorted({(min(a, b), max(a, b)) for a, ts in graph.items() for b in ts if a in graph.get(b, set())})


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """``"importer -> imported"`` for every import the layering forbids."""
    return sorted(
        f"{a} -> {b}"
        for low, high in FORBIDDEN
        for a, ts in graph.items()
        if _within(a, low)
        for b in ts
        if any(_within(b, h) for h in high)
    )


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return import_graph(ROOT)


def test_every_package_is_read(graph: dict[str, set[str]]) -> None:
    for pkg in (*PACKAGES, "solvers.dynamics", "solvers.models", "solvers.sweeps", "analysis.measure"):
        assert pkg in graph
    assert "analysis.measure.pipeline" in graph["analysis.cli"]  # imported inside run_analyze


def test_no_two_modules_import_each_other(graph: dict[str, set[str]]) -> None:
    pairs = mutual_imports(graph)
    assert not pairs, "modules importing each other: " + "; ".join(f"{a} <-> {b}" for a, b in pairs)


def test_layers(graph: dict[str, set[str]]) -> None:
    bad = layer_violations(graph)
    assert not bad, "imports against the layering: " + "; ".join(bad)


def test_detector_sees_function_level_and_relative_imports(tmp_path: Path) -> None:
    """A planted cycle (one side relative, inside a function) and a planted layer breach are found;
    a cycle closed only under ``TYPE_CHECKING`` is not."""
    for pkg in PACKAGES:
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "__init__.py").write_text("")
    (tmp_path / "solvers" / "dynamics").mkdir()
    (tmp_path / "solvers" / "dynamics" / "__init__.py").write_text("")
    (tmp_path / "solvers" / "dynamics" / "a.py").write_text("from solvers.dynamics import b\n")
    (tmp_path / "solvers" / "dynamics" / "b.py").write_text("def f():\n    from . import a\n    from ..x import y\n")
    (tmp_path / "solvers" / "x.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import foammesh.m\ny = 1\n"
    )
    (tmp_path / "foammesh" / "m.py").write_text("import solvers.x\n")
    g = import_graph(tmp_path)
    assert g["solvers.dynamics.b"] == {"solvers.dynamics.a", "solvers.x"}
    assert mutual_imports(g) == [("solvers.dynamics.a", "solvers.dynamics.b")]
    assert layer_violations(g) == ["foammesh.m -> solvers.x"]
