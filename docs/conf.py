"""Sphinx configuration for the foammesh documentation.

The API reference is generated at every build from the packages that exist
(``foammesh``, ``solvers``, ``analysis``): one page per public module, written
to ``api/generated/`` before Sphinx reads the sources, so a module added to a
package appears in the reference without editing the docs. Build with::

    sphinx-build -W -b html docs docs/_build/html
"""

from __future__ import annotations

import pkgutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))

import foammesh  # noqa: E402  (needs the repository on sys.path first)

PACKAGES = ("foammesh", "solvers", "analysis")
GENERATED = DOCS / "api" / "generated"

project = "foammesh"
author = "the foammesh developers"
copyright = "the foammesh developers"  # noqa: A001  (Sphinx's name for it)
release = foammesh.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]

exclude_patterns = ["_build"]
html_theme = "alabaster"
html_static_path: list[str] = []

# numpy-style docstrings. Attributes sections become :ivar: fields so that the
# annotated fields of dataclasses are not described twice.
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True
napoleon_use_rtype = False
# Parameters as one field list with the type text as written ("(nv, 2) float64"),
# not split into cross-reference attempts.
napoleon_use_param = False
napoleon_use_keyword = False

autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"members": True, "show-inheritance": True}


def _public_modules(package: str) -> list[str]:
    """Dotted names of the package's public modules (no leading underscore), found without importing.

    A folder of modules without ``__init__.py`` counts too (a namespace package).
    """
    folder = ROOT / package
    if not folder.is_dir() or not any(folder.glob("*.py")):
        return []
    names = [package]
    for info in pkgutil.walk_packages([str(ROOT / package)], prefix=package + "."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def _heading(text: str, char: str) -> str:
    return f"{text}\n{char * len(text)}\n"


def _write_if_changed(path: Path, text: str) -> None:
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)


def _generate_api() -> None:
    """Write api/generated/index.rst and one page per public module of every existing package."""
    GENERATED.mkdir(parents=True, exist_ok=True)
    keep = {"index.rst"}
    packages = []
    for package in PACKAGES:
        modules = _public_modules(package)
        if not modules:
            continue
        packages.append(package)
        for name in modules:
            is_package = (ROOT / Path(*name.split("."))).is_dir()
            body = [_heading(f"``{name}``", "="), f".. automodule:: {name}"]
            if is_package:
                # Only what the package itself defines: the names it re-exports are
                # documented once, in the modules below.
                body += ["   :ignore-module-all:", ""]
                children = [m for m in modules if m.rpartition(".")[0] == name]
                if children:
                    body += [".. toctree::", "   :maxdepth: 1", ""] + [f"   {m}" for m in children]
            text = "\n".join(body) + "\n"
            keep.add(f"{name}.rst")
            _write_if_changed(GENERATED / f"{name}.rst", text)
    index = [
        _heading("API reference", "="),
        "Generated from the docstrings. Units are SI (m, Pa, J, s) unless a mesh comes",
        "from an image (pixels); arc heights follow the sign convention of :doc:`../../concepts`.",
        "",
        ".. toctree::",
        "   :maxdepth: 2",
        "",
    ] + [f"   {p}" for p in packages]
    _write_if_changed(GENERATED / "index.rst", "\n".join(index) + "\n")
    for stale in GENERATED.glob("*.rst"):
        if stale.name not in keep:
            stale.unlink()


_generate_api()
