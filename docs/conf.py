"""Sphinx configuration of the smithpred documentation (``make docs``).

The API reference has one page per public module, written into ``api/`` at every build from a
walk over the package, so a new module or subpackage appears without editing these files;
docstrings are numpydoc-style and parsed by napoleon. The mathematics pages are MyST Markdown
(readable on a forge as well).
"""

import pkgutil
import re
import shutil
from pathlib import Path

import smithpred

project = "smithpred"
author = "the smithpred developers"
copyright = "2026, the smithpred developers"
release = smithpred.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
root_doc = "index"

autodoc_default_options = {"show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"

napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = False
napoleon_use_rtype = False

# Cross-references: types written in docstrings ("array_like", "DelayLTI") are not all
# resolvable; a missing target is not an error, a malformed page is.
nitpicky = False
# ... and a word of a type that names attributes of several classes ("omega") is ambiguous only
suppress_warnings = ["ref.python"]

myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

html_theme = "alabaster"
html_title = f"smithpred {release}"


# Docstrings write magnitudes as |G(jω)|, which reStructuredText would read as substitution
# references: escape the bars, except in inline literals and doctest lines (shown verbatim).
_LITERAL = re.compile(r"(``.*?``)")


def _escape_bars(app, what, name, obj, options, lines):
    for k, line in enumerate(lines):
        if "|" not in line or line.lstrip().startswith((">>>", "...")):
            continue
        parts = _LITERAL.split(line)
        lines[k] = "".join(p if p.startswith("``") else p.replace("|", r"\|") for p in parts)


def _public_modules() -> list[tuple[str, bool]]:
    """(name, is_package) of smithpred and every module whose dotted name has no ``_`` part."""
    found = [("smithpred", True)]
    for info in pkgutil.walk_packages(smithpred.__path__, "smithpred."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            found.append((info.name, info.ispkg))
    return sorted(found)


def _write_api_pages(app):
    """One page per module in ``api/`` (not checked in): packages show their docstring (their
    names are documented where they are defined), modules their members (``__all__``)."""
    out = Path(app.srcdir) / "api"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    for name, is_package in _public_modules():
        body = f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n"
        if not is_package:
            body += "   :members:\n"
        (out / f"{name}.rst").write_text(body, encoding="utf-8")


def setup(app):
    app.connect("builder-inited", _write_api_pages)
    app.connect("autodoc-process-docstring", _escape_bars)
